"""The bridge from the FE packages to the comparison: renumbering, slip onset, a real solve."""

from __future__ import annotations

import numpy as np
import pytest

from verify.cases import load_case
from verify.fe_runner import SLIP_ONSET_FRACTION, slip_onset, solve_case


def test_slip_onset_renumbers_and_interpolates():
    w = np.array([0.0, 0.1, 0.2, 0.3, 0.4])
    loading = np.array([True, True, True, True, False])
    frac = np.array(  # mesh interfaces k = 0, 1, 2 (from the bottom) of n = 4 layers
        [[0, 0, 0], [0, 0.2, 0], [0, 0.8, 0], [0.6, 1.0, 0.0], [1.0, 1.0, 1.0]], dtype=float
    )
    onset = slip_onset(w, loading, frac)
    assert set(onset) == {3, 2}  # k = 0 -> j = 3, k = 1 -> j = 2; k = 2 only slips unloading
    assert onset[2] == pytest.approx(0.15)
    assert onset[3] == pytest.approx(0.2 + 0.1 * 0.5 / 0.6)


def test_the_onset_the_solver_locates_is_the_one_the_comparison_reads():
    """fem re-takes the step passing this slip fraction short; verify interpolates it."""
    from fem.settings import SolverSettings

    assert SolverSettings().onset_fraction == SLIP_ONSET_FRACTION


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
