"""The report's overview table: one row per case, from the stored reference data (no FE)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

import analytic
from verify.cases.case_file import load_case
from verify.report.overview import COLUMNS, markdown_overview, overview_row

ROOT = Path(__file__).resolve().parents[2]
CASES = ["fig4b-n20", "fig5a-Lh0"]


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    import verify.cli.verify as cmd
    from verify.cli import main

    tmp = tmp_path_factory.mktemp("overview")
    out = tmp / "report"
    solver = cmd._solver
    cmd._solver = lambda: pytest.fail("must not solve")
    try:
        args = ["verify", "--suite", "paper", "--use-reference", "--out", str(out)]
        main([*args, "--cache", str(tmp / "cache"), *sum((["--case", c] for c in CASES), [])])
    except SystemExit:
        pass  # a failing check exits 1; the report is written anyway
    finally:
        cmd._solver = solver
    with open(out / "overview.csv") as f:
        rows = {r["case"]: r for r in csv.DictReader(f)}
    return out, rows


def _stored_loading(name):
    with open(ROOT / "reference" / name / "fe_curve.csv") as f:
        data = [(float(r["w_mm"]), float(r["F_N"]), int(r["unloading"])) for r in csv.DictReader(f)]
    w, F, unl = map(np.array, zip(*data, strict=True))
    return w[unl == 0], F[unl == 0]


def test_one_row_per_case_with_every_column(report):
    out, rows = report
    assert sorted(rows) == sorted(CASES)
    assert all(list(r) == list(COLUMNS) for r in rows.values())
    text = (out / "summary.md").read_text()
    assert "## Overview" in text and text.index("## Overview") < text.index("## Studies")
    assert "<h2 id='overview'>Overview</h2>" in (out / "index.html").read_text()


def test_loads_are_the_stored_curve_and_the_models(report):
    _, rows = report
    spec = load_case(ROOT / "cases" / "fig4b-n20.toml").specimen
    w, F = _stored_loading("fig4b-n20")
    row = rows["fig4b-n20"]
    assert float(row["fe_load_N"]) == pytest.approx(np.interp(8.0, w, F), rel=1e-12)
    for hyp in ("clamped", "simply_supported"):
        model = float(analytic.load_at(analytic.loading_curve(spec, hyp), 8.0))
        assert float(row[f"{hyp}_load_N"]) == pytest.approx(model, rel=1e-12)


def test_max_excess_over_clamped_is_computed_past_the_first_slip(report):
    _, rows = report
    spec = load_case(ROOT / "cases" / "fig5a-Lh0.toml").specimen
    w, F = _stored_loading("fig5a-Lh0")
    past = w > analytic.first_slip_deflection(spec)
    model = analytic.load_at(analytic.loading_curve(spec, "clamped"), w[past])
    expected = np.max(F[past] / model - 1)
    assert float(rows["fig5a-Lh0"]["max_excess_over_clamped"]) == pytest.approx(expected)
    assert expected < 0  # L_h = 0: the FE stays below the clamped model (it follows the SS one)


def test_ratios_are_those_of_the_checks(report):
    out, rows = report
    record = json.loads((out / "cases" / "fig4b-n20" / "case.json").read_text())
    pre = next(c for c in record["checks"] if c["metric"] == "pre_slip_stiffness")
    assert float(rows["fig4b-n20"]["pre_slip_K_ratio"]) == pytest.approx(pre["fe"] / pre["model"])
    assert rows["fig5a-Lh0"]["first_slip_w_ratio"] == "nan"  # the case has no such check


def test_a_case_without_fe_has_empty_cells():
    from verify.store.records import CaseRecord

    record = CaseRecord(name="x", study="", claim="", status="error", message="no mesh")
    row = overview_row(record, None)
    assert row["status"] == "error" and np.isnan(row["fe_load_N"])
    line = markdown_overview([row])[-1]
    assert line.startswith("| x | error |") and "nan" not in line


def test_the_fe_dissipation_is_shown_beside_the_loop_energy(report):
    """Both FE energies in the CSV and the table row (40.61 and 43.58 N mm at n = 20), with the
    sentence on what separates them in the overview's text."""
    from verify.report.overview import ENERGY_NOTE

    out, rows = report
    record = json.loads((ROOT / "reference" / "fig4b-n20" / "fe_record.json").read_text())
    row = rows["fig4b-n20"]
    assert float(row["fe_dissipation_Nmm"]) == record["meta"]["dissipation_N_mm"]
    assert float(row["fe_dissipation_Nmm"]) == pytest.approx(40.61, abs=0.005)
    assert float(row["fe_energy_Nmm"]) == pytest.approx(43.58, abs=0.005)
    text = (out / "summary.md").read_text()
    line = next(t for t in text.splitlines() if t.startswith("| [fig4b-n20]"))
    assert "| 43.58 / " in line and "| 40.61 |" in line
    assert "FE friction dissipation [N mm]" in text and ENERGY_NOTE in text
