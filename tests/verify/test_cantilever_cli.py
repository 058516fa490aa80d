"""The cantilever on the command line: `layerjam analytic` and `layerjam solve` with
--configuration cantilever-tip | cantilever-uniform (checked before any work, exit 2)."""

from __future__ import annotations

import csv
import json

import pytest

from analytic import Cantilever, Specimen
from analytic import cantilever as model
from verify.cli import main

SHEETS = ["--n-layers", "4", "--pressure", "0.0068", "--friction", "0.55"]


def _rows(path):
    with path.open() as f:
        return list(csv.DictReader(f))


def test_analytic_tip_load_writes_the_cantilevers_slip_table(tmp_path, capsys):
    out = tmp_path / "tip"
    argv = ["analytic", "--configuration", "cantilever-tip", "--length", "20", *SHEETS]
    assert main([*argv, "--w-max", "0.6", "--out", str(out), "--no-plot"]) == 0
    cant = Cantilever(Specimen(n_layers=4, pressure=0.0068, friction=0.55), 20.0, "tip")
    text = capsys.readouterr().out
    assert f"P_0 = {model.first_slip_load(cant):.5g} N" in text
    events = _rows(out / "events_simply_supported.csv")
    seq = model.tip_slip_sequence(cant)
    assert [float(e["load_N"]) for e in events] == pytest.approx(list(seq.loads), rel=1e-12)
    curve = _rows(out / "curve.csv")
    w, p = float(curve[100]["w_mm"]), float(curve[100]["P_simply_supported_N"])
    assert p == pytest.approx(float(model.tip_loading_curve(cant)(w)), rel=1e-12)
    assert {"cycle_clamped.csv", "cycle_simply_supported.csv"} <= {f.name for f in out.iterdir()}


def test_analytic_uniform_load_from_a_cantilever_preset(tmp_path, capsys):
    out = tmp_path / "uniform"
    argv = ["analytic", "--configuration", "cantilever-uniform"]
    assert main([*argv, "--cantilever-preset", "cantilever-n4-distributed", "--out", str(out)]) == 0
    cant = model.cantilever_preset("cantilever-n4-distributed")
    rows = _rows(out / "curve.csv")
    assert float(rows[-1]["P_N"]) == pytest.approx(model.distributed_limit_load(cant))
    assert float(rows[-1]["front_mm"]) == pytest.approx(
        model.slip_front(cant, float(rows[-1]["P_N"]))
    )
    assert (out / "curve.png").is_file() and (out / "cycle.csv").is_file()
    assert "L_c = 10 mm" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "name"),
    [
        (["--configuration", "cantilever-tip", "--q-max", "0.001"], "--q-max"),
        (["--configuration", "cantilever-uniform", "--w-max", "1"], "--w-max"),
        (["--q-max", "0.001"], "--q-max"),
        (["--length", "20"], "--length"),
        (["--configuration", "cantilever-tip", "--length", "-1"], "--length"),
        (["--configuration", "cantilever-tip", "--length", "20", "--w-max", "30"], "--w-max"),
        (["--configuration", "cantilever-uniform", "--q-max", "1"], "--q-max"),
        (["--configuration", "cantilever"], "--configuration"),
        (
            [
                "--configuration",
                "cantilever-tip",
                "--preset",
                "paper-n8",
                "--cantilever-preset",
                "cantilever-n4",
            ],
            "--cantilever-preset",
        ),
    ],
)
def test_analytic_refuses_a_bad_configuration_before_writing(tmp_path, capsys, argv, name):
    out = tmp_path / "out"
    assert main(["analytic", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert name in err and err.count("\n") == 1
    assert not out.exists()


@pytest.mark.parametrize(
    ("argv", "name"),
    [
        (["--configuration", "cantilever-tip", "--q-max", "0.001"], "--q-max"),
        (["--configuration", "cantilever-uniform", "--w-max", "1", "--q-max", "0.001"], "--w-max"),
        (["--configuration", "cantilever-uniform"], "--q-max"),
        (["--configuration", "cantilever-uniform", "--q-max", "-1"], "--q-max"),
        (["--configuration", "cantilever-tip", "--q-increment", "0.001"], "--q-increment"),
        (["--length", "20"], "--length"),
        (["--configuration", "cantilever-tip", "--length", "0"], "--length"),
        (["--configuration", "cantilever-tip", "--support", "roller"], "--support"),
        (
            ["--configuration", "cantilever-uniform", "--q-max", "0.001", "--fields-at", "0.002"],
            "--fields-at",
        ),
    ],
)
def test_solve_refuses_a_bad_configuration_before_any_work(tmp_path, capsys, argv, name):
    out = tmp_path / "out"
    assert main(["solve", *argv, *SHEETS, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert name in err and err.count("\n") == 1
    assert not out.exists()


def _solve(tmp_path, *argv):
    out = tmp_path / "run"
    base = ["solve", "--length", "20", *SHEETS, "--element-length", "1", "--quiet"]
    assert main([*base, *argv, "--out", str(out)]) == 0
    return out, json.loads((out / "run.json").read_text())


def test_solve_runs_the_tip_loaded_cantilever(tmp_path):
    out, run = _solve(
        tmp_path, "--configuration", "cantilever-tip", "--w-max", "0.2", "--max-increment", "0.05"
    )
    assert run["configuration"] == "cantilever_tip"
    assert run["length"] == pytest.approx(20.0)
    rows = _rows(out / "curve.csv")
    cant = Cantilever(Specimen(n_layers=4, pressure=0.0068, friction=0.55), 20.0, "tip")
    peak = max(rows, key=lambda r: float(r["w_mm"]))
    k = float(peak["F_N"]) / float(peak["w_mm"])  # pre-slip: w_max = 0.2 < w_0 = 0.29 mm
    assert k == pytest.approx(model.pre_slip_stiffness(cant), rel=0.01)


def test_solve_runs_the_uniformly_loaded_cantilever(tmp_path):
    q_slip = 0.05984 / (60.0 * 20.0)  # P_0 / (b L_c) [MPa]
    out, run = _solve(
        tmp_path,
        "--configuration",
        "cantilever-uniform",
        "--q-max",
        f"{0.5 * q_slip}",
        "--q-increment",
        f"{0.25 * q_slip}",
        "--no-unload",
    )
    assert run["configuration"] == "cantilever_distributed"
    rows = _rows(out / "curve.csv")
    cant = Cantilever(Specimen(n_layers=4, pressure=0.0068, friction=0.55), 20.0, "distributed")
    peak = max(rows, key=lambda r: float(r["F_N"]))
    k = float(peak["F_N"]) / float(peak["w_mm"])
    assert k == pytest.approx(model.pre_slip_stiffness(cant), rel=0.02)


def test_solve_shows_the_uniform_loads_progress_in_pressure(tmp_path, capsys):
    """The console's step lines under a uniform load: q and the tip's deflection, the bar
    following q up and back down to 100%."""
    q_slip = 0.05984 / (60.0 * 20.0)  # P_0 / (b L_c) [MPa]
    argv = ["solve", "--length", "20", *SHEETS, "--element-length", "1"]
    argv += ["--configuration", "cantilever-uniform", "--q-max", f"{0.5 * q_slip}"]
    argv += ["--q-increment", f"{0.25 * q_slip}", "--out", str(tmp_path / "run")]
    assert main(argv) == 0
    lines = [line for line in capsys.readouterr().out.splitlines() if line.startswith("[")]
    rows = _rows(tmp_path / "run" / "curve.csv")
    assert len(lines) == len(rows) - 1  # every step but the vacuum's
    done = [int(line.split("]")[1].split("%")[0]) for line in lines]
    assert done == sorted(done) and done[-1] == 100
    for line, row in zip(lines, rows[1:], strict=True):
        assert " q = " in line and f"w = {float(row['w_mm']):8.4f} mm" in line
