"""The verification machinery: case files, metrics, caching/resume, failures, report, ranks.

FE is replaced here by the analytical model itself (a solver that returns the clamped model's
cycle, optionally perturbed), so each metric's verdict is known in advance.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import analytic
from verify.cases.case_file import CaseError, load_case, load_suite
from verify.compare.metrics import FECurve, compare_case
from verify.report.page import ReportContent, read_records, write_report
from verify.store.fe_store import LOADING_FIELDS, SLIP_FIELDS, has_fe, load_fe, save_fe
from verify.store.io import write_csv
from verify.store.records import CaseRecord
from verify.suite.run import assigned, run_cases

CASE = """
[case]
name = "{name}"
study = "Fig. 4b"
claim = "a claim"
suites = ["quick"]

[specimen]
preset = "paper-n20"
n_layers = {n}

[solver]
w_max = 8.0

[[check]]
metric = "pre_slip_stiffness"
rtol = 0.01

[[check]]
metric = "load_at"
w = 6.0
against = "clamped"
rtol = 0.02

[[check]]
metric = "load_at"
w = 6.0
against = "simply_supported"
rtol = 0.02
expect = "finding"

[[check]]
metric = "energy"
rtol = 0.02

[[check]]
metric = "first_slip_load"
rtol = 0.01

[[check]]
metric = "slip_order"
minimum = 1.0

[[check]]
metric = "between_bounds"
minimum = 0.9
"""


def model_fe(case, scale=1.0):
    """The clamped model's cycle as if it were an FE result."""
    spec = case.specimen
    cyc = analytic.load_unload_cycle(spec, case.w_max, "clamped")
    w, f, branch = cyc.as_table()
    # densify so that metrics see many points
    wl = np.linspace(0, case.w_max, 161)
    fl = cyc.loading(wl)
    wu = np.linspace(case.w_max, cyc.residual_deflection, 81)[1:]
    fu = cyc.unloading_load(wu)
    onset = {
        j: e.deflection
        for e in analytic.slip_sequence(spec).events
        for j in e.interfaces
        if e.deflection <= case.w_max
    }
    return FECurve(
        np.r_[wl, wu],
        scale * np.r_[fl, fu],
        np.r_[np.zeros(wl.size, bool), np.ones(wu.size, bool)],
        onset,
        {"fake": True},
    )


@pytest.fixture
def cases_dir(tmp_path):
    d = tmp_path / "cases"
    d.mkdir()
    (d / "a.toml").write_text(CASE.format(name="a-n20", n=20))
    (d / "b.toml").write_text(CASE.format(name="b-n16", n=16))
    return d


def test_case_file_is_read(cases_dir):
    case = load_case(cases_dir / "a.toml")
    assert case.specimen.n_layers == 20 and case.w_max == 8.0
    assert [c.metric for c in case.checks][:2] == ["pre_slip_stiffness", "load_at"]
    assert case.key() == load_case(cases_dir / "a.toml").key()
    assert case.key() != load_case(cases_dir / "b.toml").key()
    assert [c.name for c in load_suite("quick", cases_dir)] == ["a-n20", "b-n16"]
    with pytest.raises(CaseError, match="no case of the paper suite"):
        load_suite("paper", cases_dir)


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        ('claim = "a claim"', "", "claim"),
        ('suites = ["quick"]', 'suites = ["nightly"]', "suites"),
        ("n_layers = 20", "n_layers = -2", "n_layers"),
        ("n_layers = 20", "layers = 2", "layers"),
        ('metric = "energy"', 'metric = "colour"', "unknown metric"),
        ("w = 6.0\nagainst", "against", "needs w"),
        ("w_max = 8.0", "w_max = -1.0", "w_max"),
        ("w_max = 8.0", "w_max = nan", "w_max"),
        ("w_max = 8.0", "w_max = 8.0\nstall_iterations = 3", r"\[solver\] stall_iterations"),
        ('expect = "finding"', 'expect = "maybe"', "expect"),
        ("rtol = 0.01", "", "tolerance"),
    ],
)
def test_bad_case_files_name_the_key(tmp_path, old, new, match):
    text = CASE.format(name="x", n=20)
    assert old in text
    p = tmp_path / "x.toml"
    p.write_text(text.replace(old, new, 1))
    with pytest.raises(CaseError, match=match):
        load_case(p)


def test_metrics_on_the_model_itself(cases_dir):
    case = load_case(cases_dir / "a.toml")
    results = {r.check.label: r for r in compare_case(case, model_fe(case))}
    assert all(r.status in ("pass", "finding") for r in results.values()), results
    assert results["load_at @ 6 mm vs simply_supported"].status == "finding"  # ss is softer
    assert results["pre_slip_stiffness vs clamped"].error < 1e-9
    assert results["energy vs clamped"].error < 1e-3


def test_metrics_catch_a_wrong_curve(cases_dir):
    case = load_case(cases_dir / "a.toml")
    results = {r.check.label: r for r in compare_case(case, model_fe(case, scale=1.05))}
    assert results["pre_slip_stiffness vs clamped"].status == "FAIL"
    assert results["load_at @ 6 mm vs clamped"].status == "FAIL"
    fe = model_fe(case)
    reordered = dict(fe.slip_onset)
    outer = min(reordered)
    reordered[outer], reordered[10] = reordered[10], reordered[outer]  # outer slips first
    wrong = FECurve(fe.w, fe.force, fe.unloading, reordered)
    r = {x.check.label: x for x in compare_case(case, wrong)}["slip_order vs clamped"]
    assert r.status == "FAIL" and r.fe < 1.0


def test_store_round_trip(tmp_path, cases_dir):
    fe = model_fe(load_case(cases_dir / "a.toml"))
    assert not has_fe(tmp_path / "x")
    save_fe(fe, tmp_path / "x", provenance={"who": "test"})
    back = load_fe(tmp_path / "x")
    assert back.w == pytest.approx(fe.w) and back.force == pytest.approx(fe.force)
    assert (back.unloading == fe.unloading).all() and back.slip_onset == pytest.approx(
        fe.slip_onset
    )


def test_run_resumes_from_cache_and_survives_a_failure(tmp_path, cases_dir):
    cases = load_suite("quick", cases_dir)
    calls = []

    def solve(case, work, progress):
        calls.append(case.name)
        if case.name == "b-n16":
            raise RuntimeError("Newton did not converge at w = 3.2 mm")
        return model_fe(case)

    out, cache = tmp_path / "out", tmp_path / "cache"
    outcomes = run_cases(cases, out, cache, solve, progress=lambda m: None)
    assert [o.status for o in outcomes] == ["pass", "error"]
    assert "w = 3.2 mm" in outcomes[1].message
    calls.clear()
    outcomes = run_cases(cases, out, cache, solve, progress=lambda m: None)
    assert calls == ["b-n16"]  # a-n20 came from the cache, the failed one is tried again
    assert outcomes[0].cached
    records = read_records(out, [c.name for c in cases] + ["never-run"])
    assert [r.status for r in records] == ["pass", "error", "missing"]
    ok = write_report(out, ReportContent(records, "test", ["a note"]))
    assert not ok
    md = (out / "summary.md").read_text()
    assert "Verdict: FAIL" in md and "a note" in md and "ERROR" in md and "MISSING" in md
    html = (out / "index.html").read_text()
    assert "data:image/png;base64," in html  # the plot of a-n20 is embedded
    rec = json.loads((out / "cases" / "a-n20" / "case.json").read_text())
    assert rec["status"] == "pass" and rec["fe_meta"] == {"fake": True}


def test_verdict_passes_when_all_pass(tmp_path, cases_dir):
    cases = load_suite("quick", cases_dir)
    out = tmp_path / "out"
    run_cases(cases, out, tmp_path / "c", lambda c, w, p: model_fe(c), progress=lambda m: None)
    assert write_report(out, ReportContent(read_records(out, [c.name for c in cases]), "t"))
    assert "Verdict: PASS" in (out / "summary.md").read_text()


def test_ranks_share_the_cases():
    items = list(range(7))
    shares = [assigned(items, r, 3) for r in range(3)]  # type: ignore[arg-type]
    assert sorted(sum(shares, [])) == items and shares[0] == [0, 3, 6]


def test_case_files_in_the_repo_are_valid():
    from verify.cases.case_file import CASES_DIR

    for suite in ("quick", "paper"):
        for case in load_suite(suite, CASES_DIR):
            assert case.claim and case.checks


def test_verify_command_end_to_end(tmp_path, cases_dir, monkeypatch, capsys):
    import verify.cli.verify as cmd
    from verify.cli import main

    monkeypatch.setattr(cmd, "_solver", lambda: lambda c, w, p: model_fe(c))
    monkeypatch.setattr(cmd, "REFERENCE_DIR", tmp_path / "reference")
    out, cache = tmp_path / "out", tmp_path / "cache"
    common = ["--cases-dir", str(cases_dir), "--out", str(out), "--cache", str(cache)]
    assert main(["verify", *common, "--list"]) == 0
    assert "a-n20" in capsys.readouterr().out
    # one case per cluster job, then the report
    assert main(["verify", *common, "--case-index", "1"]) == 0
    assert not (out / "summary.md").exists()
    assert main(["verify", *common, "--report-only"]) == 1  # a-n20 not run yet: missing
    assert main(["verify", *common, "--store-reference"]) == 0
    assert "Verdict: PASS" in (out / "summary.md").read_text()
    ref = json.loads((tmp_path / "reference" / "a-n20" / "fe_record.json").read_text())
    assert ref["provenance"]["specimen"]["n_layers"] == 20
    assert "numpy" in ref["provenance"]["software"] and ref["provenance"]["revision"]
    # compare against the stored reference without solving
    monkeypatch.setattr(cmd, "_solver", lambda: pytest.fail("must not solve"))
    assert main(["verify", *common, "--use-reference", "--out", str(tmp_path / "o2")]) == 0
    assert "Solution strategies" not in (tmp_path / "o2" / "summary.md").read_text()
    # a strategy comparison stored beside the references appears in the report
    row = dict(case="a-n20", loading_dev=1e-4, unloading_dev=2e-5, F_wmax_rel=1e-6)
    row |= dict(loop_energy_rel=3e-5, ref_steps=9, cand_steps=12, ref_iterations=40)
    row |= dict(cand_iterations=70, ref_median=4, cand_median=5, ref_seconds=1.0, cand_seconds=2.0)
    write_csv(tmp_path / "reference" / "strategy_agreement.csv", rows=[row])
    from verify.report.strategies import seal_strategies

    seal_strategies(tmp_path / "reference", "test")
    assert main(["verify", *common, "--use-reference", "--out", str(tmp_path / "o3")]) == 0
    assert "## Solution strategies" in (tmp_path / "o3" / "summary.md").read_text()
    assert main(["verify", *common, "--case-index", "7"]) == 2
    assert "--case-index" in capsys.readouterr().err


def test_a_change_of_the_fe_code_does_not_reuse_the_cache(tmp_path, cases_dir, monkeypatch):
    """The cache key holds the case inputs and a hash of the fem/meshes sources."""
    import verify.suite.run

    cases = load_suite("quick", cases_dir)[:1]
    calls = []

    def solve(case, work, progress):
        calls.append(case.name)
        return model_fe(case)

    # a fixed fingerprint first: the real one changes whenever someone edits fem/ meanwhile
    monkeypatch.setattr(verify.suite.run, "checkout_fe_code", lambda: "c0de")
    out, cache = tmp_path / "out", tmp_path / "cache"
    run_cases(cases, out, cache, solve, progress=lambda m: None)
    run_cases(cases, out, cache, solve, progress=lambda m: None)
    assert calls == ["a-n20"]  # same code: reused
    monkeypatch.setattr(verify.suite.run, "checkout_fe_code", lambda: "0ther0de")
    run_cases(cases, out, cache, solve, progress=lambda m: None)
    assert calls == ["a-n20", "a-n20"]  # other FE code: solved again


def test_slip_fields_of_a_run_record_of_another_schema_are_not_kept(tmp_path):
    """A run.json of another schema version (or of none) is refused naming it, nothing kept."""
    from fem.output import SCHEMA, RunRecordError
    from verify.store.fe_store import save_slip_fields

    src, dest = tmp_path / "fe", tmp_path / "ref"
    src.mkdir()
    steps = {"phase": ["vacuum", "load"], "w_mm": [0.0, 1.0]}
    for record, shown in (({"schema": SCHEMA + 1, "steps": steps}, SCHEMA + 1), ({}, "none")):
        (src / "run.json").write_text(json.dumps(record))
        message = f"{src / 'run.json'}: damaged, not used: schema {shown}, expected {SCHEMA}"
        with pytest.raises(RunRecordError, match=message):
            save_slip_fields(src, dest)
    assert not dest.exists()


def test_slip_fields_of_the_peak_step_are_kept_rounded(tmp_path):
    import gzip

    from fem.output import SCHEMA, run_files, write_run_record
    from verify.store.fe_store import SLIP_IMAGE, peak_step, save_slip_fields

    src, dest = tmp_path / "fe", tmp_path / "ref"
    src.mkdir()
    dest.mkdir()
    steps = {"phase": ["vacuum", "load", "load", "unload"], "w_mm": [0.0, 1.0, 2.0, 1.5]}
    assert peak_step({"steps": steps}) == 2
    (src / "fields_step0001.csv").write_text("interface,x,slip,status\n0,0.5,1e-3,1\n")
    (src / "fields_step0002.csv").write_text("interface,x,slip,status\n0,0.5,0.123456789012,1\n")
    (src / "slip_step0002.png").write_bytes(b"png")
    write_run_record(src, {"schema": SCHEMA, "steps": steps}, run_files(src))
    written = save_slip_fields(src, dest)
    assert [p.name for p in written] == [SLIP_FIELDS, SLIP_IMAGE]
    with gzip.open(dest / SLIP_FIELDS, "rt") as f:
        assert f.read() == "interface,x,slip,status\n0,0.5,0.123457,1\n"
    assert (dest / SLIP_IMAGE).read_bytes() == b"png"
    assert not (dest / LOADING_FIELDS).exists()  # kept only when asked (field_pressures)


def test_the_loading_steps_fields_are_kept_when_asked(tmp_path):
    """A uniform load's fields at its field_pressures: one file, each row after its step."""
    import gzip

    from fem.output import SCHEMA, run_files, write_run_record
    from verify.store.fe_store import save_slip_fields

    src, dest = tmp_path / "fe", tmp_path / "ref"
    src.mkdir()
    dest.mkdir()
    steps = {
        "phase": ["vacuum", "load", "load", "load", "unload"],
        "w_mm": [0.0, 1.0, 1.5, 2.0, 1.5],
        "F_N": [0.0, 0.5, 0.75, 1.0, 0.5],
    }
    for i in (1, 3, 4):  # a loading step, the peak, an unloading step
        (src / f"fields_step{i:04d}.csv").write_text(f"interface,x,status\n1,0.{i}23456789,1\n")
    write_run_record(src, {"schema": SCHEMA, "steps": steps}, run_files(src))
    written = save_slip_fields(src, dest, loading=True)
    assert [p.name for p in written] == [SLIP_FIELDS, LOADING_FIELDS]
    with gzip.open(dest / LOADING_FIELDS, "rt") as f:
        assert f.read() == "step,w_mm,F_N,interface,x,status\n1,1,0.5,1,0.123457,1\n"


def test_expected_failures_are_known_disagreements_until_they_pass(tmp_path):
    """expect = "fail": a violated check is a known disagreement (the case passes); a check
    that holds is an unexpected pass (the case fails, like a strict xfail)."""
    from verify.suite.run import console_line, run_case

    text = CASE.format(name="x", n=20).replace(
        'rtol = 0.02\nexpect = "finding"', 'rtol = 0.02\nexpect = "fail"\nreason = "the paper"'
    )
    p = tmp_path / "x.toml"
    p.write_text(text)
    case = load_case(p)
    # the simply supported model at 6 mm is 9% below the clamped one: violated, as declared
    out = tmp_path / "out"
    outcome = run_case(case, out, tmp_path / "c", lambda c, w, s: model_fe(c), lambda m: None)
    known = [r for r in outcome.checks if r.check.expect == "fail"]
    assert [r.status for r in known] == ["known-disagreement"] and outcome.status == "pass"
    assert known[0].message == "the paper"
    line = console_line(outcome, "solved")
    assert line.startswith("[x] pass (") and "known disagreement: load_at @ 6 mm" in line
    record = json.loads((out / "cases" / "x" / "case.json").read_text())
    assert "known-disagreement" in [c["status"] for c in record["checks"]]
    assert record["fe_source"] == "solved" and not Path(record["fe_output"]).is_absolute()
    # relative to the case folder: it resolves to the cache entry from any working folder
    stored = CaseRecord.from_json(record).fe_folder(out / "cases" / "x")
    assert stored is not None and stored.is_relative_to((tmp_path / "c").resolve())
    # the same check made to hold: an unexpected pass fails the case and names the check
    holds = text.replace(
        'against = "simply_supported"\nrtol = 0.02', 'against = "clamped"\nrtol = 0.02', 1
    )
    p.write_text(holds)
    case2 = load_case(p)
    outcome = run_case(case2, out, tmp_path / "c", lambda c, w, s: model_fe(c), lambda m: None)
    assert outcome.status == "FAIL"
    assert [r.status for r in outcome.checks if r.check.expect == "fail"] == ["unexpected-pass"]
    line = console_line(outcome)
    assert "unexpected-pass load_at @ 6 mm vs clamped: FE" in line and "tolerance 0.02" in line


def test_a_failing_case_prints_the_check_with_value_reference_and_tolerance(tmp_path):
    from verify.suite.run import run_case

    p = tmp_path / "a.toml"
    p.write_text(CASE.format(name="a", n=20))
    lines: list[str] = []
    steps: list[str] = []

    def solve(case, work, step_lines):
        step_lines("a step line")
        return model_fe(case, scale=1.1)

    outcome = run_case(load_case(p), tmp_path / "o", tmp_path / "c", solve, lines.append)
    # no step lines by default: the solve's start (its fewest steps) and the result
    assert outcome.status == "FAIL" and len(lines) == 2, lines
    assert lines[0].startswith("[a] solving: at least ")
    assert "FAIL pre_slip_stiffness vs clamped: FE" in lines[1] and "vs model" in lines[1]
    assert "rtol error 0.1, tolerance 0.01" in lines[1]
    run_case(load_case(p), tmp_path / "o", tmp_path / "c2", solve, lines.append, None, steps.append)
    assert steps == ["a step line"]  # with --verbose


def test_the_record_names_the_revision_that_solved_not_the_one_at_store_time(tmp_path, monkeypatch):
    """A checkout changed during a long solve: the stored revision is the one read before."""
    import verify.store.provenance
    from verify.suite.run import run_case

    revisions = iter(["aaaa", "bbbb-dirty"])
    monkeypatch.setattr(verify.store.provenance, "code_revision", lambda: next(revisions))
    p = tmp_path / "x.toml"
    p.write_text(CASE.format(name="x", n=20))

    def solve(case, work, steps):
        verify.store.provenance.code_revision()  # the checkout moves on while the case solves
        return model_fe(case)

    outcome = run_case(load_case(p), tmp_path / "out", tmp_path / "c", solve, lambda m: None)
    assert outcome.source == "solved"
    record = json.loads((Path(outcome.fe_output) / "fe_record.json").read_text())
    assert record["provenance"]["revision"] == "aaaa"
    assert record["provenance"]["created"].endswith("+00:00")


def test_a_solve_starts_with_the_fewest_steps_it_takes():
    """Between a case's start and its result line a solve shows how long it is at least."""
    from verify.cases.case_file import CASES_DIR, load_case
    from verify.suite.run import solving_line

    case = load_case(CASES_DIR / "fig4b-n20.toml")  # 0.05 .. 0.4 mm, then 0.5 mm to 8 mm
    assert solving_line(case) == (
        "[fig4b-n20] solving: at least 19 load increments and the unloading (--verbose shows them)"
    )
