"""Every stored or cached byte a result is read from is vouched for by a manifest that names its
case, its inputs' hash and its code revision (verify.store.manifest): well-formed edits of a
record, a one-bit flip, another case's files, another input's entry and an edited report
record are "damaged, not used" (references and report: the run fails naming the file; cache:
solved again)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from test_suite import CASE, model_fe  # tests/verify on sys.path (rootdir-relative imports)

from verify.cases.case_file import load_case, load_suite
from verify.cli import main
from verify.store.fe_store import (
    CURVE,
    LOADING_FIELDS,
    RECORD,
    SLIP_FIELDS,
    DamagedResult,
    load_fe,
    save_fe,
)
from verify.store.integrity import DamagedFile
from verify.store.manifest import (
    MANIFEST,
    Identity,
    check_manifest,
    specimen_hash,
    write_manifest,
)
from verify.suite.run import case_dir, fe_dir, run_case

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "reference"
PAPER = {c.name: c for c in load_suite("paper")}
SHIPPED = ROOT / "cases" / "measured" / "synthetic-paper-n20.csv"


def _edit_record(change):
    def edit(folder: Path) -> None:
        path = folder / RECORD
        record = json.loads(path.read_text())
        change(record)
        path.write_text(json.dumps(record, indent=2) + "\n")  # well-formed, of this schema

    return edit


def _scale_onsets(r):
    r["slip_onset_mm"] = {k: v * 1.05 for k, v in r["slip_onset_mm"].items()}


def _set_meta(key, value):
    return lambda r: r["meta"].__setitem__(key, value)


RECORD_EDITS = {
    "slip onsets x1.05": _scale_onsets,
    "onsets removed": lambda r: r.__setitem__("slip_onset_mm", {}),
    "newton_iterations = 1": _set_meta("newton_iterations", 1),
    'wall_time = "abc"': _set_meta("wall_time", "abc"),
}


def _flip_bit(path: Path, at: int = 40) -> None:
    data = bytearray(path.read_bytes())
    data[at] ^= 0x01
    path.write_bytes(bytes(data))


@pytest.fixture
def stored(tmp_path):
    """A copy of the stored fig4b-n20 entry (its case has slip onsets) in a reference folder."""
    folder = tmp_path / "reference" / "fig4b-n20"
    shutil.copytree(REFERENCE / "fig4b-n20", folder)
    return folder


# --- the manifest itself ----------------------------------------------------------------------


def test_a_manifest_lists_every_file_and_names_case_inputs_and_revision(tmp_path):
    (tmp_path / "a.csv").write_text("x\n1\n")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.png").write_bytes(b"\x89PNG")
    (tmp_path / ".lock").write_text("")
    ident = Identity("c", specimen_hash({"specimen": {"n": 1}}), "abc")
    write_manifest(tmp_path, ident)
    found = check_manifest(tmp_path, "c", ident.specimen)
    assert found.identity == ident and set(found.files) == {"a.csv", "sub/b.png"}
    data = json.loads((tmp_path / MANIFEST).read_text())
    assert data["schema"] == 1 and data["revision"] == "abc"


def test_the_inputs_hash_is_canonical():
    """Key order and a table written as {} or left out give the same hash; any value differs."""
    a = {"specimen": {"n": 1, "p": 0.5}, "mesh": {}, "solver": {"w_max": 8.0}}
    b = {"solver": {"w_max": 8.0}, "specimen": {"p": 0.5, "n": 1}, "configuration": {}}
    assert specimen_hash(a) == specimen_hash(b)
    assert specimen_hash(a) != specimen_hash({**a, "solver": {"w_max": 8.5}})


@pytest.mark.parametrize(
    ("tamper", "named", "why"),
    [
        (lambda d: _flip_bit(d / "a.csv", 2), "a.csv", "sha256 differs"),
        (lambda d: (d / "a.csv").unlink(), "a.csv", "missing"),
        (lambda d: (d / "extra.png").write_bytes(b"x"), "extra.png", "not in the manifest"),
        (lambda d: (d / MANIFEST).unlink(), MANIFEST, "no manifest"),
        (lambda d: (d / MANIFEST).write_text("{"), MANIFEST, "not a JSON record"),
        (lambda d: (d / MANIFEST).write_text('{"schema": 2}'), MANIFEST, "schema 2, expected 1"),
        (lambda d: (d / MANIFEST).write_text('{"schema": 1}'), MANIFEST, "not a manifest"),
    ],
)
def test_a_file_the_manifest_does_not_vouch_for_is_named(tmp_path, tamper, named, why):
    (tmp_path / "a.csv").write_text("x\n1\n")
    write_manifest(tmp_path, Identity("c", "sha256:0", "r"))
    tamper(tmp_path)
    with pytest.raises(DamagedFile, match=f"{named}: damaged.*{why}"):
        check_manifest(tmp_path, "c")


def test_another_case_or_other_inputs_are_refused(tmp_path):
    (tmp_path / "a.csv").write_text("x\n1\n")
    write_manifest(tmp_path, Identity("c", "sha256:0", "r"))
    with pytest.raises(DamagedFile, match="the entry of case 'c', not 'd'"):
        check_manifest(tmp_path, "d")
    with pytest.raises(DamagedFile, match="other inputs than the case's"):
        check_manifest(tmp_path, "c", "sha256:1")


# --- the stored references ---------------------------------------------------------------------


def test_every_stored_reference_is_vouched_for_as_its_case_and_inputs():
    entries = [d for d in REFERENCE.iterdir() if (d / RECORD).is_file()]
    assert len(entries) == len(PAPER) == 27  # 19 three-point, 8 cantilever cases
    for folder in entries:
        case = PAPER[folder.name]
        load_fe(folder, case.name, specimen_hash(case.inputs()))
        found = check_manifest(folder, case.name)
        assert (
            found.identity.revision
            == json.loads((folder / RECORD).read_text())["provenance"]["revision"]
        )
        # the uniform load's fields at its field_pressures too (the slip front against the load)
        loading = {LOADING_FIELDS} if case.configuration.field_pressures else set()
        assert set(found.files) == {RECORD, CURVE, SLIP_FIELDS, "slip_wmax.png"} | loading


@pytest.mark.parametrize("how", RECORD_EDITS)
def test_a_well_formed_edit_of_a_reference_record_fails_its_case(stored, how):
    case = PAPER["fig4b-n20"]
    _edit_record(RECORD_EDITS[how])(stored)
    with pytest.raises(DamagedResult, match=f"{stored / RECORD}: damaged, not used: its sha256"):
        load_fe(stored)
    out = stored.parents[1] / "out"
    outcome = run_case(case, out, stored.parents[1] / "c", None, lambda m: None, stored.parent)  # type: ignore[arg-type]
    assert outcome.status == "error" and str(stored / RECORD) in outcome.message


@pytest.mark.parametrize("how", RECORD_EDITS)
def test_compare_refuses_an_edited_fe_reference(stored, how, capsys):
    _edit_record(RECORD_EDITS[how])(stored)
    out = stored.parents[1] / "cmp"
    argv = ["compare", "--measured", str(SHIPPED), "--preset", "paper-n20"]
    argv += ["--fe-reference", str(stored), "--out", str(out), "--no-plot"]
    assert main(argv) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1 and str(stored / RECORD) in err[0], err


def test_another_cases_files_in_a_cases_folder_are_not_used(stored):
    case = PAPER["fig4b-n20"]
    spec = specimen_hash(case.inputs())
    other = REFERENCE / "fig4b-n16"
    for name in (CURVE, RECORD):  # its data beside this entry's manifest
        shutil.copyfile(other / name, stored / name)
    with pytest.raises(DamagedResult, match=f"{stored / CURVE}: damaged, not used: its sha256"):
        load_fe(stored, case.name, spec)
    shutil.rmtree(stored)
    shutil.copytree(other, stored)  # the whole other entry
    with pytest.raises(DamagedResult, match="the entry of case 'fig4b-n16', not 'fig4b-n20'"):
        load_fe(stored, case.name, spec)


def test_an_entry_of_other_inputs_is_not_used(tmp_path):
    """The entry stored for a case before its inputs changed (same name, another pressure)."""
    reference = tmp_path / "reference"
    old = tmp_path / "old.toml"
    old.write_text(CASE.format(name="a-n20", n=20))
    new = tmp_path / "new.toml"
    new.write_text(
        CASE.format(name="a-n20", n=20).replace("n_layers = 20", "n_layers = 20\npressure = 0.05")
    )
    before, after = load_case(old), load_case(new)
    save_fe(model_fe(before), reference / "a-n20", {"case": "a-n20", **before.inputs()})
    load_fe(reference / "a-n20", "a-n20", specimen_hash(before.inputs()))
    outcome = run_case(after, tmp_path / "o", tmp_path / "c", None, lambda m: None, reference)  # type: ignore[arg-type]
    assert outcome.status == "error" and "other inputs than the case's" in outcome.message


def test_a_garbage_slip_image_is_refused_not_copied(stored):
    case = PAPER["fig4b-n20"]
    (stored / "slip_wmax.png").write_bytes(b"not a png")
    out = stored.parents[1] / "out"
    outcome = run_case(case, out, stored.parents[1] / "c", None, lambda m: None, stored.parent)  # type: ignore[arg-type]
    assert outcome.status == "error" and str(stored / "slip_wmax.png") in outcome.message
    assert not list(case_dir(out, case).glob("fe-*.png"))


# --- the cache: damaged entries are solved again -------------------------------------------------


@pytest.fixture
def case(tmp_path, monkeypatch):
    import verify.suite.run

    monkeypatch.setattr(verify.suite.run, "checkout_fe_code", lambda: "code")
    monkeypatch.setattr(verify.suite.run, "plot_case", lambda *a: None)
    p = tmp_path / "a.toml"
    p.write_text(CASE.format(name="a-n20", n=20))
    return load_case(p)


def _solving(calls):
    def solve(c, work, steps):
        calls.append(c.name)
        (work / "fe").mkdir(parents=True, exist_ok=True)
        (work / "fe" / "slip_step0001.png").write_bytes(b"\x89PNG image")  # the run's files
        return model_fe(c)

    return solve


CACHE_DAMAGE = {
    **{f"record: {k}": _edit_record(v) for k, v in RECORD_EDITS.items()},
    "one bit of the record": lambda d: _flip_bit(d / RECORD),
    "one bit of the curve": lambda d: _flip_bit(d / CURVE),
    "one bit of a run's image": lambda d: _flip_bit(d / "fe" / "slip_step0001.png", 2),
    "a file added": lambda d: (d / "fe" / "slip_step0002.png").write_bytes(b"x"),
    "no manifest": lambda d: (d / MANIFEST).unlink(),
}


@pytest.mark.parametrize("how", CACHE_DAMAGE)
def test_a_damaged_cache_entry_is_solved_again_not_used(tmp_path, case, how):
    out, cache, calls = tmp_path / "out", tmp_path / "cache", []
    assert run_case(case, out, cache, _solving(calls), lambda m: None).status == "pass"
    CACHE_DAMAGE[how](fe_dir(cache, case))
    lines: list[str] = []
    outcome = run_case(case, out, cache, _solving(calls), lines.append)
    assert outcome.status == "pass" and not outcome.cached and len(calls) == 2
    assert any("damaged cache entry, solving again" in line for line in lines), lines
    check_manifest(fe_dir(cache, case), case.name, specimen_hash(case.inputs()))  # whole again


def test_another_cases_entry_under_a_cache_key_is_solved_again(tmp_path, case):
    out, cache, calls = tmp_path / "out", tmp_path / "cache", []
    other = tmp_path / "b.toml"
    other.write_text(CASE.format(name="b-n16", n=16))
    b = load_case(other)
    run_case(b, out, cache, _solving(calls), lambda m: None)
    shutil.copytree(fe_dir(cache, b), fe_dir(cache, case))  # b's entry under a's key
    outcome = run_case(case, out, cache, _solving(calls), lambda m: None)
    assert not outcome.cached and calls == ["b-n16", "a-n20"]


# --- the report's case records ------------------------------------------------------------


@pytest.fixture
def report(tmp_path, case):
    """A run of one case into ``out`` and its cases folder for ``--report-only``."""
    cases = tmp_path / "cases"
    cases.mkdir()
    shutil.copyfile(case.path, cases / "a.toml")
    out = tmp_path / "out"
    run_case(case, out, tmp_path / "cache", _solving([]), lambda m: None)
    (case_dir(out, case) / "curve.png").write_bytes(b"\x89PNG curve")
    from verify.suite.run import seal_case_dir

    seal_case_dir(case, out)  # with the plot the fixture left out
    return cases, out, case_dir(out, case)


def _report_only(cases, out, capsys):
    code = main(["verify", "--cases-dir", str(cases), "--out", str(out), "--report-only"])
    return code, [line for line in capsys.readouterr().err.splitlines() if line.strip()]


def _pass_to_fail(folder):
    path = folder / "case.json"
    path.write_text(path.read_text().replace('"status": "pass"', '"status": "FAIL"', 1))
    return "case.json"


def _seconds(folder):
    path = folder / "case.json"
    record = json.loads(path.read_text())
    record["checks"][0]["fe"] *= 1.05
    path.write_text(json.dumps(record, indent=2) + "\n")
    return "case.json"


def _image(folder):
    (folder / "fe-slip_step0001.png").write_bytes(b"garbage")
    return "fe-slip_step0001.png"


def _extra(folder):
    (folder / "fe-extra.png").write_bytes(b"\x89PNG")
    return "fe-extra.png"


def _inputs(folder):
    write_manifest(folder, Identity("a-n20", "sha256:" + "1" * 64, "r"))
    return MANIFEST


@pytest.mark.parametrize("tamper", [_pass_to_fail, _seconds, _image, _extra, _inputs])
def test_report_only_refuses_a_case_folder_its_manifest_does_not_vouch_for(report, tamper, capsys):
    cases, out, folder = report
    code, err = _report_only(cases, out, capsys)
    assert code == 0, err
    named = tamper(folder)
    code, err = _report_only(cases, out, capsys)
    assert code == 2 and len(err) == 1 and str(folder / named) in err[0], err
    assert "Traceback" not in err[0]


# --- a reader reads only listed files ---------------------------------------------------------


def _listing_only(folder: Path, names: list[str]) -> None:
    """The folder's manifest written again of the same identity, listing only ``names``."""
    m = json.loads((folder / MANIFEST).read_text())
    write_manifest(folder, Identity(m["case"], m["specimen"], m["revision"]), names)


def test_a_reference_manifest_that_omits_a_file_is_refused(stored):
    """Its record and curve listed, its slip fields and image left out: the entry is not used
    (neither by a run's reference nor through compare --fe-reference)."""
    case = PAPER["fig4b-n20"]
    _listing_only(stored, [RECORD, CURVE])
    with pytest.raises(
        DamagedResult, match=f"{stored / MANIFEST}: .*not the manifest of the whole"
    ):
        load_fe(stored, case.name, specimen_hash(case.inputs()))
    out = stored.parents[1] / "out"
    outcome = run_case(case, out, stored.parents[1] / "c", None, lambda m: None, stored.parent)  # type: ignore[arg-type]
    assert outcome.status == "error" and str(stored / MANIFEST) in outcome.message


def test_compare_refuses_a_reference_manifest_that_omits_a_file(stored, capsys):
    _listing_only(stored, [RECORD, CURVE, "slip_fields_wmax.csv.gz"])
    out = stored.parents[1] / "cmp"
    argv = ["compare", "--measured", str(SHIPPED), "--preset", "paper-n20"]
    argv += ["--fe-reference", str(stored), "--out", str(out), "--no-plot"]
    assert main(argv) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1 and str(stored / MANIFEST) in err[0], err


def test_report_only_refuses_a_case_manifest_that_omits_an_image(report, capsys):
    """The manifest lists case.json but not the images the report embeds."""
    cases, out, folder = report
    _listing_only(folder, ["case.json"])
    code, err = _report_only(cases, out, capsys)
    assert code == 2 and len(err) == 1 and str(folder / MANIFEST) in err[0], err


def test_the_strategy_comparison_must_list_the_table_it_reads(tmp_path):
    from verify.report.strategies import (
        CSV_NAME,
        JSON_NAME,
        MANIFEST_NAME,
        compared_references,
        read_rows,
        read_strategies,
    )
    from verify.store.integrity import Damaged

    shutil.copyfile(REFERENCE / CSV_NAME, tmp_path / CSV_NAME)
    shutil.copyfile(REFERENCE / JSON_NAME, tmp_path / JSON_NAME)
    cases = [r.case for r in read_rows(tmp_path / CSV_NAME)]
    ident = Identity("strategy_agreement", compared_references(tmp_path, cases), "r")
    write_manifest(tmp_path, ident, [CSV_NAME, JSON_NAME], MANIFEST_NAME)
    assert not isinstance(read_strategies(tmp_path), Damaged)  # both listed: read
    write_manifest(tmp_path, ident, [JSON_NAME], MANIFEST_NAME)
    found = read_strategies(tmp_path)
    assert isinstance(found, Damaged) and found.name == CSV_NAME, found
    assert f"not in {MANIFEST_NAME}" in found.reason


def test_compare_names_an_edited_reference_damaged_not_of_another_specimen(stored, capsys):
    """The record's stated specimen edited: the entry is damaged (its manifest is checked before
    its record is read), not "of another specimen"."""
    _edit_record(lambda r: r["provenance"]["specimen"].__setitem__("n_layers", 8))(stored)
    out = stored.parents[1] / "cmp"
    argv = ["compare", "--measured", str(SHIPPED), "--preset", "paper-n20"]
    argv += ["--fe-reference", str(stored), "--out", str(out), "--no-plot"]
    assert main(argv) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1 and f"{stored / RECORD}: damaged, not used: its sha256" in err[0], err


def test_slip_fields_its_manifest_does_not_vouch_for_are_not_drawn(stored):
    from verify.report.slip_images import read_case_slip

    case = PAPER["fig4b-n20"]
    assert read_case_slip(case, stored) is not None
    shutil.copyfile(
        REFERENCE / "fig4b-n16" / "slip_fields_wmax.csv.gz", stored / "slip_fields_wmax.csv.gz"
    )
    with pytest.raises(DamagedResult, match="slip_fields_wmax.csv.gz: damaged, not used"):
        read_case_slip(case, stored)


def test_the_report_shows_no_revision_its_manifest_does_not_vouch_for(report):
    from verify.report.revisions import fe_revisions
    from verify.store.records import CaseRecord

    _, out, folder = report
    record = CaseRecord.from_json(json.loads((folder / "case.json").read_text()))
    entry = record.fe_folder(folder)
    assert entry is not None and (entry / RECORD).is_file()
    _edit_record(lambda r: r["provenance"].__setitem__("revision", "f" * 40))(entry)
    assert fe_revisions([record], out) == {"unknown": (record.name,)}
