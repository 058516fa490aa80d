"""The bridge from the FE packages to the comparison: renumbering, slip onset, a real solve."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from verify.cases.case_file import load_case
from verify.suite.fe_runner import fe_curve, slip_onset, solve_case


def test_slip_onset_renumbers_and_interpolates():
    w = np.array([0.0, 0.1, 0.2, 0.3, 0.4])
    loading = np.array([True, True, True, True, False])
    frac = np.array(  # mesh interfaces k = 0, 1, 2 (from the bottom) of n = 4 layers
        [[0, 0, 0], [0, 0.2, 0], [0, 0.8, 0], [0.6, 1.0, 0.0], [1.0, 1.0, 1.0]], dtype=float
    )
    onset = slip_onset(w, loading, frac, 0.5)
    assert set(onset) == {3, 2}  # k = 0 -> j = 3, k = 1 -> j = 2; k = 2 only slips unloading
    assert onset[2] == pytest.approx(0.15)
    assert onset[3] == pytest.approx(0.2 + 0.1 * 0.5 / 0.6)
    later = slip_onset(w, loading, frac, 0.9)
    assert set(later) == {2} and later[2] == pytest.approx(0.2 + 0.1 * 0.1 / 0.2)


class _Result:
    """What ``fe_curve`` reads of a ``fem.FEResult``: one interface slipping linearly in w."""

    w = np.array([0.0, 0.0, 0.5, 1.0, 1.5, 0.5])
    F = np.array([0.0, 0.0, 1.0, 2.0, 2.5, 0.0])
    phase = np.array(["vacuum", "load", "load", "load", "load", "unload"])
    iterations = np.array([1, 2, 3, 3, 4, 2])
    cuts = np.zeros(6, dtype=int)
    dissipation = np.array([0.0, 0.0, 0.0, 0.1, 0.3, 0.5])
    slip_fraction = np.array([[0.0], [0.0], [0.2], [0.6], [1.0], [1.0]])
    metadata = {"wall_time": 1.0, "settings": {}, "specimen": {}}

    def energy_balance_error(self):
        return np.zeros(6)


def test_the_onset_is_read_at_the_cases_onset_fraction(tmp_path):
    """fem re-takes the step that passes the case's ``onset_fraction`` short; verify reads the
    onset at the same fraction, taken from the case's settings (no second constant)."""
    text = (Path(__file__).resolve().parents[2] / "cases" / "quick-n4-cycle.toml").read_text()
    p = tmp_path / "late.toml"
    p.write_text(text.replace("[solver]\n", "[solver]\nonset_fraction = 0.8\n", 1))
    case = load_case(p)
    assert case.settings.path.onset_fraction == 0.8
    assert case.key() != _quick_key()  # an FE input: a cache entry of its own
    half = fe_curve(_Result(), 0.5)
    late = fe_curve(_Result(), case.settings.path.onset_fraction)
    assert half.slip_onset == {1: pytest.approx(0.5 + 0.5 * 0.3 / 0.4)}
    assert late.slip_onset == {1: pytest.approx(1.0 + 0.5 * 0.2 / 0.4)}
    assert "settings" not in late.meta and late.meta["steps"] == 6


def _quick_key() -> str:
    return load_case(Path(__file__).resolve().parents[2] / "cases" / "quick-n4-cycle.toml").key()


def test_solve_case_on_a_tiny_stack(tmp_path):
    """Two layers, coarse: a real mesh + solve + curve, as the suite runs it."""
    text = """
[case]
name = "tiny"
claim = "test"
suites = ["quick"]
[specimen]
n_layers = 2
span = 20.0
overhang = 2.0
pressure = 0.0068
[mesh]
element_length = 2.0
[solver]
w_max = 0.8
initial_increment = 0.1
max_increment = 0.2
[[check]]
metric = "pre_slip_stiffness"
rtol = 0.02
"""
    p = tmp_path / "tiny.toml"
    p.write_text(text)
    case = load_case(p)
    messages: list[str] = []
    fe = solve_case(case, tmp_path / "work", messages.append)
    assert any("load step" in m for m in messages) and any("unload" in m for m in messages)
    assert fe.unloading.any() and (~fe.unloading).any()
    assert fe.w[~fe.unloading].max() == pytest.approx(0.8)
    assert abs(fe.force[-1]) < 1e-3 * fe.force.max()
    assert fe.slip_onset and set(fe.slip_onset) == {1}
    assert fe.meta["steps"] == fe.w.size and fe.meta["newton_iterations"] > 0


def test_solve_case_on_rollers_from_the_support_table(tmp_path):
    """The same tiny stack with ``[support] type = "roller"``: the case's solve runs on the
    rollers (its record says so, it writes the support files) and not on point supports."""
    import json

    text = """
[case]
name = "tiny-rollers"
claim = "test"
suites = ["quick"]
[specimen]
n_layers = 2
span = 20.0
overhang = 2.0
pressure = 0.0068
[mesh]
element_length = 2.0
[solver]
w_max = 0.4
unload = false
initial_increment = 0.1
max_increment = 0.2
[support]
type = "roller"
radius = 2.5
[[check]]
metric = "pre_slip_stiffness"
rtol = 0.02
"""
    p = tmp_path / "tiny-rollers.toml"
    p.write_text(text)
    rollers = solve_case(load_case(p), tmp_path / "rollers", lambda m: None)
    run = tmp_path / "rollers" / "fe"
    record = json.loads((run / "run.json").read_text())
    assert record["support"] == {"kind": "roller", "radius_mm": 2.5, "friction": 0.0}
    assert (run / "support_reaction.csv").is_file() and list(run.glob("support_step*.csv"))
    p.write_text(text.replace('[support]\ntype = "roller"\nradius = 2.5\n', ""))
    point = solve_case(load_case(p), tmp_path / "point", lambda m: None)
    assert json.loads((tmp_path / "point" / "fe" / "run.json").read_text())["support"] == {
        "kind": "point"
    }
    assert not list((tmp_path / "point" / "fe").glob("support_*"))
    assert rollers.force[-1] != pytest.approx(point.force[-1], rel=1e-6)


def test_solve_case_shows_a_uniform_loads_steps_with_their_pressure(tmp_path):
    """A load-controlled case's step lines give q and the tip's deflection, as recorded."""
    import csv

    case = load_case(Path(__file__).resolve().parents[2] / "cases" / "cantilever-n2-uniform.toml")
    messages: list[str] = []
    solve_case(case, tmp_path / "work", messages.append)
    steps = [m for m in messages if " step " in m]
    with (tmp_path / "work" / "fe" / "curve.csv").open() as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    assert len(steps) == len(rows) - 1 and all(" q = " in m for m in steps)
    for line, row in zip(steps, rows[1:], strict=True):
        assert f"w = {float(row['w_mm']):8.4f} mm" in line
