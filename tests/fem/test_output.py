"""Outputs of a run (CSV, JSON, XDMF) and the ``layerjam solve`` entry points."""

import argparse
import csv
import json

import numpy as np
import pytest

from fem import cli


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("solve")
    parser = argparse.ArgumentParser()
    cli.add_arguments(parser)
    args = parser.parse_args(
        [
            "--n-layers",
            "2",
            "--span",
            "20",
            "--overhang",
            "5",
            "--pressure",
            "0.0034",
            "--w-max",
            "0.2",
            "--max-increment",
            "0.05",
            "--fields-at",
            "0.1",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    assert cli.run(args) == 0
    return out


def test_curve_csv(run_dir):
    rows = list(csv.DictReader(open(run_dir / "curve.csv")))
    w = np.array([float(r["w_mm"]) for r in rows])
    F = np.array([float(r["F_N"]) for r in rows])
    assert rows[0]["phase"] == "vacuum" and rows[-1]["phase"] == "unload"
    assert w.max() == pytest.approx(0.2)
    assert F.max() > 0 and abs(F[-1]) < 1e-3 * F.max()
    assert {"iterations", "cuts", "dissipation_Nmm", "slip_fraction_0"} <= set(rows[0])


def test_every_step_records_the_residual_and_the_rule_that_accepted_it(run_dir):
    """Accepted at |R| <= rtol ("rtol") or, with a vanishing correction, 100 rtol ("stalled")."""
    from fem.settings import NewtonSettings

    rtol = NewtonSettings().rtol
    rows = list(csv.DictReader(open(run_dir / "curve.csv")))
    limit = {"rtol": rtol, "stalled": 100 * rtol}
    for r in rows:
        assert r["rule"] in limit, r
        assert 0.0 <= float(r["residual"]) <= limit[r["rule"]], r
    steps = json.load(open(run_dir / "run.json"))["steps"]
    assert steps["rule"] == [r["rule"] for r in rows]
    assert steps["residual"] == [float(r["residual"]) for r in rows]
    # the history of the accepted attempt: one residual per iteration and the one before
    # them, ending at the accepted one; one status count per Jacobian after the first
    for its, hist, changes, res in zip(
        steps["iterations"],
        steps["residual_history"],
        steps["status_changes"],
        steps["residual"],
        strict=True,
    ):
        assert len(hist) == its + 1 and hist[-1] == res
        assert len(changes) == max(its - 1, 0) and all(c >= 0 for c in changes)
    assert any(sum(c) > 0 for c in steps["status_changes"])  # the stack slips: pairs flip


def test_json_record(run_dir):
    rec = json.load(open(run_dir / "run.json"))
    assert rec["specimen"]["n_layers"] == 2
    assert rec["settings"]["contact"]["k_normal"] > 0
    assert rec["settings"]["path"]["max_increment"] == 0.05
    assert len(rec["steps"]["iterations"]) == rec["steps"]["n"]
    assert {"dolfinx", "petsc", "numpy"} <= set(rec["software"])
    assert rec["wall_time"] > 0 and rec["dofs"] > 0
    assert rec["mesh"]["cells"] > 0


def test_fields_and_xdmf(run_dir):
    fields = sorted(run_dir.glob("fields_step*.csv"))
    assert len(fields) == 3  # w = 0.1, w_max, end of unloading
    rows = list(csv.DictReader(open(fields[0])))
    assert {"x", "slip", "traction_ratio", "pressure", "status"} <= set(rows[0])
    ratio = np.array([float(r["traction_ratio"]) for r in rows])
    assert np.all(np.abs(ratio) <= 1 + 1e-9)  # Coulomb
    assert (run_dir / "displacement.xdmf").exists() and (run_dir / "displacement.h5").exists()


def test_bad_parameters_give_exit_code_2(tmp_path, capsys):
    parser = argparse.ArgumentParser()
    cli.add_arguments(parser)
    args = parser.parse_args(["--friction", "-1", "--out", str(tmp_path)])
    assert cli.run(args) == 2
    assert "friction" in capsys.readouterr().err
