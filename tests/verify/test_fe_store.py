"""Stored FE results are trusted only when whole: checksums in the record (written last),
each stored file corrupted in each way, damaged cache entries solved again, damaged reference
entries an error naming the file, incomplete curves never stored, files 0644, one solve per
case for two runs on one cache."""

from __future__ import annotations

import json
import multiprocessing
import os
import stat
import time
from pathlib import Path

import numpy as np
import pytest
from test_suite import CASE, model_fe  # tests/verify on sys.path (rootdir-relative imports)

from analytic.files import atomic_write_text
from verify.cases.case_file import load_case
from verify.compare.metrics import FECurve
from verify.store.fe_store import (
    CURVE,
    RECORD,
    SCHEMA,
    SLIP_FIELDS,
    DamagedResult,
    IncompleteResult,
    damage,
    load_fe,
    save_fe,
)
from verify.store.io import write_csv
from verify.suite.run import fe_dir, run_case

REFERENCE = Path(__file__).resolve().parents[2] / "reference"


def of(case):
    """A provenance naming ``case`` and its inputs (what the entry's manifest is of)."""
    return {"case": case.name, **case.inputs(), "revision": "test"}


def curve(n: int = 41) -> FECurve:
    w = np.r_[np.linspace(0, 2, n), np.linspace(2, 0.5, 10)[1:]]
    f = 3.0 * w
    unloading = np.r_[np.zeros(n, bool), np.ones(9, bool)]
    return FECurve(w, f, unloading, {1: 0.5}, {"steps": n + 9})


def _cut_mid_row(text: str) -> str:
    return text[: len(text) // 2 + 3]


def _cut_at_row(text: str) -> str:
    lines = text.splitlines(keepends=True)
    return "".join(lines[: len(lines) // 2])


def _scaled(text: str) -> str:
    lines = text.splitlines(keepends=True)
    out = [lines[0]]
    for line in lines[1:]:
        w, f, u = line.strip().split(",")
        out.append(f"{w},{float(f) * 1.1!r},{u}\n")
    return "".join(out)


def _header_only(text: str) -> str:
    return text.splitlines(keepends=True)[0]


CURVE_DAMAGE = {
    "cut mid-row": _cut_mid_row,
    "truncated at a row": _cut_at_row,
    "scaled values": _scaled,
    "header only": _header_only,
    "empty": lambda text: "",
}
RECORD_DAMAGE = {
    "garbled": lambda text: text[: len(text) // 2],
    "not JSON": lambda text: "<html>",
    "a list": lambda text: "[]",
    "no checksums": lambda text: json.dumps(
        {k: v for k, v in json.loads(text).items() if k != "checksums"}
    ),
    "another schema": lambda text: json.dumps({**json.loads(text), "schema": SCHEMA + 1}),
    "no schema": lambda text: json.dumps(
        {k: v for k, v in json.loads(text).items() if k != "schema"}
    ),
    "no meta": lambda text: json.dumps({k: v for k, v in json.loads(text).items() if k != "meta"}),
    "wrong onsets": lambda text: json.dumps({**json.loads(text), "slip_onset_mm": {"x": 1}}),
}


def test_round_trip_and_checksums_written_last(tmp_path):
    save_fe(curve(), tmp_path, {"who": "test"})
    record = json.loads((tmp_path / RECORD).read_text())
    assert list(record)[-1] == "checksums" and set(record["checksums"]) == {CURVE}
    back = load_fe(tmp_path)
    assert back.w == pytest.approx(curve().w) and back.slip_onset == {1: 0.5}
    assert damage(tmp_path) is None


@pytest.mark.parametrize("how", CURVE_DAMAGE)
def test_a_damaged_curve_is_refused_naming_the_file(tmp_path, how):
    save_fe(curve(), tmp_path)
    path = tmp_path / CURVE
    path.write_text(CURVE_DAMAGE[how](path.read_text()))
    with pytest.raises(DamagedResult, match=f"{path}: damaged"):
        load_fe(tmp_path)


@pytest.mark.parametrize("how", RECORD_DAMAGE)
def test_a_damaged_record_is_refused_naming_the_file(tmp_path, how):
    save_fe(curve(), tmp_path)
    path = tmp_path / RECORD
    path.write_text(RECORD_DAMAGE[how](path.read_text()))
    with pytest.raises(DamagedResult, match=f"{path}: damaged"):
        load_fe(tmp_path)


def test_a_damaged_slip_field_file_is_refused(tmp_path):
    (tmp_path / SLIP_FIELDS).write_bytes(b"\x1f\x8b data")
    save_fe(curve(), tmp_path)
    assert "slip_fields_wmax.csv.gz" in json.loads((tmp_path / RECORD).read_text())["checksums"]
    (tmp_path / SLIP_FIELDS).write_bytes(b"\x1f\x8b dat")
    with pytest.raises(DamagedResult, match="slip_fields_wmax.csv.gz: damaged"):
        load_fe(tmp_path)
    (tmp_path / SLIP_FIELDS).unlink()
    with pytest.raises(DamagedResult, match="missing"):
        load_fe(tmp_path)


@pytest.mark.parametrize(
    ("w", "f", "match"),
    [
        ([0.0], [0.0], "1 point"),
        ([0.0, 0.0], [0.0, 0.0], "past the vacuum"),
        ([0.0, 1.0, np.nan], [0.0, 1.0, 2.0], "NaN"),
        ([0.0, 1.0, 2.0], [0.0, np.nan, 2.0], "NaN"),
    ],
)
def test_an_incomplete_curve_is_never_stored(tmp_path, w, f, match):
    bad = FECurve(np.array(w), np.array(f), np.zeros(len(w), bool))
    with pytest.raises(IncompleteResult, match=match):
        save_fe(bad, tmp_path)
    assert not (tmp_path / RECORD).exists()


def test_a_curve_short_of_w_max_is_not_stored(tmp_path):
    with pytest.raises(IncompleteResult, match="before w_max"):
        save_fe(curve(), tmp_path, w_max=4.0)


def test_the_committed_references_carry_checksums_and_are_whole():
    folders = [d for d in REFERENCE.iterdir() if (d / RECORD).is_file()]
    assert len(folders) == 27  # 19 three-point (4 the cantilevers' half models), 8 cantilever
    for d in folders:
        assert "checksums" in json.loads((d / RECORD).read_text()), d
        assert damage(d) is None, d


def test_a_record_without_checksums_is_damaged(tmp_path):
    save_fe(curve(), tmp_path, {"who": "old"})
    record = json.loads((tmp_path / RECORD).read_text())
    del record["checksums"]
    (tmp_path / RECORD).write_text(json.dumps(record, indent=2) + "\n")
    with pytest.raises(DamagedResult, match="no object checksums"):
        load_fe(tmp_path)


# --- the suite: damaged cache solved again, damaged reference an error ----------------------


@pytest.fixture
def case(tmp_path, monkeypatch):
    import verify.suite.run

    # a fixed code fingerprint (others may edit fem/ meanwhile) and no plots (speed)
    monkeypatch.setattr(verify.suite.run, "checkout_fe_code", lambda: "code")
    monkeypatch.setattr(verify.suite.run, "plot_case", lambda *a: None)
    p = tmp_path / "a.toml"
    p.write_text(CASE.format(name="a-n20", n=20))
    return load_case(p)


@pytest.mark.parametrize("how", [*CURVE_DAMAGE, *RECORD_DAMAGE])
def test_a_damaged_cache_entry_is_solved_again(tmp_path, case, how):
    out, cache = tmp_path / "out", tmp_path / "cache"
    calls = []

    def solve(c, work, steps):
        calls.append(c.name)
        return model_fe(c)

    lines: list[str] = []
    assert run_case(case, out, cache, solve, lines.append).status == "pass"
    target = fe_dir(cache, case) / (CURVE if how in CURVE_DAMAGE else RECORD)
    damage_of = CURVE_DAMAGE.get(how) or RECORD_DAMAGE[how]
    target.write_text(damage_of(target.read_text()))
    outcome = run_case(case, out, cache, solve, lines.append)
    assert outcome.status == "pass" and not outcome.cached and calls == ["a-n20", "a-n20"]
    assert any("damaged cache entry" in line and str(target) in line for line in lines)
    assert damage(fe_dir(cache, case)) is None  # whole again


@pytest.mark.parametrize("how", CURVE_DAMAGE)
def test_a_damaged_reference_entry_is_an_error_naming_the_file(tmp_path, case, how):
    reference = tmp_path / "reference"
    save_fe(model_fe(case), reference / case.name, of(case))
    target = reference / case.name / CURVE
    target.write_text(CURVE_DAMAGE[how](target.read_text()))
    outcome = run_case(case, tmp_path / "out", tmp_path / "c", None, lambda m: None, reference)  # type: ignore[arg-type]
    assert outcome.status == "error" and str(target) in outcome.message


@pytest.mark.parametrize(("found", "shown"), [(SCHEMA + 1, str(SCHEMA + 1)), (None, "none")])
def test_a_reference_of_another_schema_fails_the_case_naming_the_file(tmp_path, case, found, shown):
    """A stored reference of another schema version, or of none (one written before records
    carried it), is not used: the case is an error naming the file and both versions."""
    reference = tmp_path / "reference"
    save_fe(model_fe(case), reference / case.name, of(case))
    target = reference / case.name / RECORD
    record = {k: v for k, v in json.loads(target.read_text()).items() if k != "schema"}
    target.write_text(json.dumps(record if found is None else {"schema": found, **record}))
    outcome = run_case(case, tmp_path / "out", tmp_path / "c", None, lambda m: None, reference)  # type: ignore[arg-type]
    assert outcome.status == "error"
    assert f"{target}: damaged, not used: schema {shown}, expected {SCHEMA}" in outcome.message


def test_the_committed_references_are_of_the_current_schema():
    for d in (d for d in REFERENCE.iterdir() if (d / RECORD).is_file()):
        assert json.loads((d / RECORD).read_text())["schema"] == SCHEMA, d


def test_a_failed_or_nan_solve_leaves_no_complete_entry(tmp_path, case):
    def nan_solve(c, work, steps):
        fe = model_fe(c)
        return FECurve(fe.w[:1], fe.force[:1] * np.nan, fe.unloading[:1])

    def killed(c, work, steps):
        raise KeyboardInterrupt

    out, cache = tmp_path / "out", tmp_path / "cache"
    outcome = run_case(case, out, cache, nan_solve, lambda m: None)
    assert outcome.status == "error" and "IncompleteResult" in outcome.message
    assert not (fe_dir(cache, case) / RECORD).exists()
    with pytest.raises(KeyboardInterrupt):
        run_case(case, out, cache, killed, lambda m: None)
    assert not (fe_dir(cache, case) / RECORD).exists()


# --- file modes ----------------------------------------------------------------------------


def test_atomic_files_are_0644_under_umask_022(tmp_path):
    old = os.umask(0o022)
    try:
        for p in (
            atomic_write_text(tmp_path / "a.txt", "x"),
            write_csv(tmp_path / "b.csv", columns={"a": [1.0]}),
        ):
            assert stat.S_IMODE(p.stat().st_mode) == 0o644
        os.umask(0o077)
        p = atomic_write_text(tmp_path / "c.txt", "x")
        assert stat.S_IMODE(p.stat().st_mode) == 0o600  # the umask is respected
    finally:
        os.umask(old)


# --- two runs on one cache -------------------------------------------------------------------


def _slow_solve(case, work, steps):
    with open(work.parent / "solves.log", "a") as f:
        f.write(f"{os.getpid()} {case.name}\n")
    time.sleep(1.5)
    return model_fe(case)


def _run_one(case_file: str, root: str, tag: str) -> str:
    import verify.suite.run

    verify.suite.run.fe_code_fingerprint = lambda: "code"  # type: ignore[assignment]
    verify.suite.run.plot_case = lambda *a: None  # type: ignore[assignment]
    c = load_case(case_file)
    outcome = run_case(c, Path(root) / f"out-{tag}", Path(root) / "cache", _slow_solve, print)
    return f"{outcome.status} {outcome.cached}"


def test_two_runs_on_one_fresh_cache_solve_a_case_once(tmp_path, case):
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(2) as pool:
        jobs = [pool.apply_async(_run_one, (str(case.path), str(tmp_path), tag)) for tag in "ab"]
        results = sorted(j.get(timeout=60) for j in jobs)
    solves = (tmp_path / "cache" / "solves.log").read_text().splitlines()
    assert len(solves) == 1, solves
    assert results == ["pass False", "pass True"]  # one solved, the other waited and read it
