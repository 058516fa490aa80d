"""The reference folder's index (``verify.store.reference_index``): a whole, self-consistent
entry of another commit (its manifest rewritten by another revision, of the same inputs) is
refused by every reader of a reference entry, as is a folder with entries and no index, or an
index without the entry's line; two writers both land their line; the index itself, hostile,
is damaged and named."""

from __future__ import annotations

import json
import multiprocessing
import shutil
import threading
import time
from pathlib import Path

import pytest

from verify.cases.case_file import load_suite
from verify.store.fe_store import DamagedResult, load_fe
from verify.store.integrity import Damaged, DamagedFile
from verify.store.manifest import MANIFEST, Identity, check_manifest, specimen_hash, write_manifest
from verify.store.reference_index import (
    INDEX,
    check_indexed,
    index_lock,
    read_index,
    read_study_indexed,
    update_index,
)

REPO = Path(__file__).resolve().parents[2]
REFERENCE = REPO / "reference"
CASE = "fig4b-n8"
LISTED = f"{CASE}/{MANIFEST}"


def _case(name: str = CASE):
    return next(c for c in load_suite("paper") if c.name == name)


@pytest.fixture
def ref(tmp_path):
    """A reference folder of one FE entry (the checkout's), with the checkout's index."""
    folder = tmp_path / "reference"
    folder.mkdir()
    shutil.copytree(REFERENCE / CASE, folder / CASE)
    shutil.copy2(REFERENCE / INDEX, folder / INDEX)
    return folder


def _other_commit(ref: Path) -> Path:
    """The entry rebuilt whole and self-consistent by another revision of the same inputs."""
    entry = ref / CASE
    identity = check_manifest(entry, CASE).identity
    write_manifest(entry, Identity(identity.case, identity.specimen, "0" * 40))
    check_manifest(entry, CASE, identity.specimen, whole=True)  # its manifest holds
    return entry / MANIFEST


def test_the_checked_in_index_lists_every_stored_manifest():
    lines = read_index(REFERENCE)
    assert lines is not None
    stored = sorted(p.relative_to(REFERENCE).as_posix() for p in REFERENCE.glob("*/" + MANIFEST))
    stored = [s for s in stored if not s.startswith("report/")]
    assert sorted(lines) == sorted([*stored, "strategy_agreement.manifest.json"])
    for name in lines:
        check_indexed(REFERENCE, name)


def test_an_entry_of_another_revision_is_refused_by_load_fe(ref):
    manifest = _other_commit(ref)
    spec = specimen_hash(_case().inputs())
    with pytest.raises(DamagedResult, match="is not the manifest .* lists") as err:
        load_fe(ref / CASE, CASE, spec)
    assert str(manifest) in str(err.value) and "another commit" in str(err.value)


def _verify(ref: Path, out: Path, capsys) -> tuple[int, str]:
    from verify.cli import main

    argv = ["verify", "--suite", "paper", "--use-reference", "--reference-dir", str(ref)]
    code = main([*argv, "--case", CASE, "--out", str(out)])
    return code, capsys.readouterr().out


def test_verify_use_reference_fails_naming_an_entry_of_another_revision(ref, tmp_path, capsys):
    code, out = _verify(ref, tmp_path / "ok", capsys)
    assert code == 0, out
    manifest = _other_commit(ref)
    code, out = _verify(ref, tmp_path / "old", capsys)
    assert code == 1 and f"{manifest}: damaged, not used:" in out and "another commit" in out


@pytest.mark.parametrize("damage", ["no index", "no line"])
def test_verify_use_reference_fails_without_the_index_or_its_line(damage, ref, tmp_path, capsys):
    if damage == "no index":
        (ref / INDEX).unlink()
        named = f"{ref / INDEX}: damaged, not used: missing"
    else:
        lines = read_index(ref) or {}
        del lines[LISTED]
        (ref / INDEX).write_text(json.dumps({"schema": 1, "manifests": lines}))
        named = f"{ref / LISTED}: damaged, not used: not in {ref / INDEX}"
    code, out = _verify(ref, tmp_path / "out", capsys)
    assert code == 1 and named in out, out


def test_compare_fe_reference_refuses_an_entry_of_another_revision(ref, tmp_path, capsys):
    from verify.cli import main

    manifest = _other_commit(ref)
    curve = tmp_path / "curve.csv"
    curve.write_text("w_mm,F_N\n0,0\n1,1\n2,2\n3,3\n")
    argv = ["compare", "--measured", str(curve), "--preset", "paper-n8"]
    code = main([*argv, "--fe-reference", str(ref / CASE), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and str(manifest) in err and "another commit" in err, err


def test_a_comparison_files_fe_reference_needs_the_index(ref, tmp_path):
    from verify.cases.case_file import CaseError
    from verify.measured.comparison_file import load_comparison

    (tmp_path / "curve.csv").write_text("w_mm,F_N\n0,0\n1,1\n")
    toml = tmp_path / "c.toml"
    toml.write_text(
        '[comparison]\nname = "c"\n[specimen]\npreset = "paper-n8"\n'
        f'[measured]\nfile = "curve.csv"\nfe_reference = "{CASE}"\n'
    )
    (ref / INDEX).unlink()
    with pytest.raises(CaseError, match=f"fe_reference: {ref / INDEX}: damaged, not used"):
        load_comparison(toml, ref)


def test_two_writers_wait_for_the_lock(ref):
    """A writer holding the lock holds the other off until it has written its line."""
    (ref / "second").mkdir()
    (ref / "second" / MANIFEST).write_text("{}")
    with index_lock(ref):
        writer = threading.Thread(target=update_index, args=(ref, [f"second/{MANIFEST}"]))
        writer.start()
        time.sleep(0.3)
        assert writer.is_alive()  # waiting for the lock
        assert f"second/{MANIFEST}" not in (read_index(ref) or {})
    writer.join(10)
    assert f"second/{MANIFEST}" in (read_index(ref) or {})


def _write_lines(ref: Path, start: int, count: int) -> None:
    for i in range(start, start + count):
        update_index(ref, [f"e{i}/{MANIFEST}"])


def test_concurrent_index_updates_from_two_processes_all_land(ref):
    for i in range(40):
        (ref / f"e{i}").mkdir()
        (ref / f"e{i}" / MANIFEST).write_text(json.dumps({"i": i}))
    context = multiprocessing.get_context("fork")
    workers = [context.Process(target=_write_lines, args=(ref, k * 20, 20)) for k in range(2)]
    for w in workers:
        w.start()
    for w in workers:
        w.join(60)
        assert w.exitcode == 0
    lines = read_index(ref) or {}
    assert {f"e{i}/{MANIFEST}" for i in range(40)} <= set(lines) and LISTED in lines


@pytest.mark.parametrize(
    "text, why",
    [
        ("", "not a JSON record"),
        ('{"schema": 1, "manif', "not a JSON record"),
        ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
        ("[1, 2]", "schema none"),
        ('{"schema": 2, "manifests": {}}', "schema 2, expected 1"),
        ('{"schema": true, "manifests": {}}', "schema True"),
        ('{"schema": 1}', "not a reference index"),
        ('{"schema": 1, "manifests": []}', "not a reference index"),
        ('{"schema": 1, "manifests": {"fig4b-n8/manifest.json": 1}}', "not a reference index"),
        ('{"schema": 1, "manifests": {}}', "not in"),
        ('{"schema": 1, "manifests": {"fig4b-n8/manifest.json": "sha256:00"}}', "is not the"),
        ('{"schema": 1, "manifests": {"../fig4b-n8/manifest.json": "x"}}', "not in"),
    ],
)
def test_a_hostile_index_is_damaged_and_named(text, why, ref):
    (ref / INDEX).write_text(text)
    with pytest.raises(DamagedFile, match=why) as err:
        check_indexed(ref, LISTED)
    named = ref / INDEX if "not in" not in why and "is not the" not in why else ref / LISTED
    assert str(named) in str(err.value)
    with pytest.raises(DamagedResult):
        load_fe(ref / CASE, reference=True)


@pytest.mark.parametrize("kind", ["folder", "fifo", "dangling link"])
def test_an_index_that_is_not_a_file_is_damaged(kind, ref):
    import os

    (ref / INDEX).unlink()
    if kind == "folder":
        (ref / INDEX).mkdir()
    elif kind == "fifo":
        os.mkfifo(ref / INDEX)
    else:
        (ref / INDEX).symlink_to(ref / "nowhere.json")
    with pytest.raises(DamagedFile, match=str(ref / INDEX)):
        check_indexed(ref, LISTED)


def test_an_entry_whose_manifest_is_gone_is_not_the_listed_one(ref):
    (ref / CASE / MANIFEST).unlink()
    with pytest.raises(DamagedFile, match="is not the manifest"):
        check_indexed(ref, LISTED)


def test_a_cache_entry_needs_no_index(ref, tmp_path):
    """A folder whose parent has no index (a cache entry, a solve's folder) is read as before."""
    cache = tmp_path / "cache"
    cache.mkdir()
    shutil.copytree(ref / CASE, cache / CASE)
    assert load_fe(cache / CASE, CASE).w.size > 2
    with pytest.raises(DamagedResult, match="missing"):
        load_fe(cache / CASE, CASE, reference=True)


def test_the_stored_studies_are_read_only_as_the_index_lists_them(tmp_path):
    from verify.report import results_page
    from verify.studies import roller_files, vacuum_files

    ref = tmp_path / "reference"
    ref.mkdir()
    for study in (roller_files, vacuum_files):
        shutil.copytree(REFERENCE / study.FOLDER, ref / study.FOLDER)
    shutil.copy2(REFERENCE / INDEX, ref / INDEX)
    assert not isinstance(read_study_indexed(roller_files, ref), Damaged)
    lines = read_index(ref) or {}
    del lines[f"{roller_files.FOLDER}/{MANIFEST}"]
    (ref / INDEX).write_text(json.dumps({"schema": 1, "manifests": lines}))
    found = read_study_indexed(roller_files, ref)
    assert isinstance(found, Damaged) and found.name == MANIFEST and "not in" in found.reason
    assert not isinstance(read_study_indexed(vacuum_files, ref), Damaged)
    with pytest.raises(DamagedFile, match=str(ref / roller_files.FOLDER / MANIFEST)):
        results_page.rollers(ref)
    (ref / INDEX).unlink()
    found = read_study_indexed(vacuum_files, ref)
    assert isinstance(found, Damaged) and found.name == INDEX


def test_the_report_shows_a_study_of_another_commit_damaged(tmp_path):
    """The report's strategy section: its manifest must be the one the index lists."""
    from verify.report.page import stored_strategies
    from verify.report.strategies import CSV_NAME, JSON_NAME, MANIFEST_NAME

    ref = tmp_path / "reference"
    shutil.copytree(REFERENCE, ref, ignore=shutil.ignore_patterns("report", "rollers", "vac*"))
    assert not isinstance(stored_strategies(ref), Damaged)
    identity = check_manifest(ref, None, None, MANIFEST_NAME).identity
    older = Identity(identity.case, identity.specimen, "0" * 40)
    write_manifest(ref, older, [CSV_NAME, JSON_NAME], MANIFEST_NAME)
    found = stored_strategies(ref)
    assert isinstance(found, Damaged) and "another commit" in found.reason


def test_compared_references_checks_the_entries_manifests(tmp_path):
    from verify.report.strategies import CSV_NAME, read_strategies

    ref = tmp_path / "reference"
    shutil.copytree(REFERENCE, ref, ignore=shutil.ignore_patterns("report", "rollers", "vac*"))
    assert not isinstance(read_strategies(ref), Damaged)
    first = (ref / CSV_NAME).read_text().splitlines()[1].split(",")[0]  # its first case
    curve = ref / first / "fe_curve.csv"
    curve.write_text(curve.read_text() + "\n")  # the entry damaged, its manifest's case intact
    found = read_strategies(ref)
    assert isinstance(found, Damaged) and found.name == f"{first}/fe_curve.csv", found


def test_results_page_refuses_a_case_folder_of_other_inputs(tmp_path, capsys, monkeypatch):
    from verify.report import results_page

    folder = tmp_path / "reference" / "report" / "cases" / "fig4b-n20"
    shutil.copytree(REFERENCE / "report" / "cases" / "fig4b-n20", folder)
    assert results_page.declared_checks(tmp_path / "reference")  # of the case file's inputs
    other = specimen_hash({**_case("fig4b-n20").inputs(), "mesh": {"element_length": 9.0}})
    write_manifest(folder, Identity("fig4b-n20", other, "r"))  # whole, of other inputs
    monkeypatch.setattr(results_page, "render", results_page.declared_checks)
    argv = ["--reference", str(tmp_path / "reference"), "--out", str(tmp_path / "results.md")]
    assert results_page.main([*argv, "--readme", str(tmp_path / "none.md")]) == 2
    err = capsys.readouterr().err
    assert str(folder / MANIFEST) in err and "other inputs" in err and err.count("\n") == 1


def test_the_report_labels_an_entry_of_reference_dir_reference(tmp_path):
    from verify.report.page import fe_source
    from verify.store.records import CaseRecord

    record = CaseRecord(name=CASE, study="", claim="", status="pass", cached=True)
    elsewhere = tmp_path / "elsewhere"
    assert fe_source(record, {CASE: elsewhere / CASE}, elsewhere) == "reference"
    assert fe_source(record, {CASE: tmp_path / "cache" / CASE}, elsewhere) == "cached"


def test_a_cache_entry_of_other_fe_code_is_solved_again(tmp_path):
    """A whole cache entry solved by other FE code (its record's ``fe_code``), copied under the
    checkout's key, is not used as cached."""
    from tests.verify.test_manifest import _solving
    from tests.verify.test_suite import CASE as CASE_TOML
    from verify.cases.case_file import load_case
    from verify.store.fe_store import read_record, save_fe
    from verify.suite.run import fe_dir, run_case

    path = tmp_path / "a.toml"
    path.write_text(CASE_TOML.format(name="a-n20", n=20))
    case = load_case(path)
    out, cache, calls = tmp_path / "out", tmp_path / "cache", []
    assert run_case(case, out, cache, _solving(calls), lambda m: None).status == "pass"
    work = fe_dir(cache, case)
    assert run_case(case, out, cache, _solving(calls), lambda m: None).cached
    prov = read_record(work)["provenance"]
    save_fe(load_fe(work), work, {**prov, "fe_code": "0badc0de"})  # whole, of other FE code
    lines: list[str] = []
    outcome = run_case(case, out, cache, _solving(calls), lines.append)
    assert not outcome.cached and len(calls) == 2
    assert any("solved by FE code '0badc0de'" in line for line in lines), lines
