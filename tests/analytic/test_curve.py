"""Loading curve, Masing unloading and hysteresis energy of the analytical model."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analytic import (
    HYPOTHESES,
    Specimen,
    deflection_at,
    dissipated_energy,
    first_slip_deflection,
    jammed_stiffness,
    load_at,
    load_unload_cycle,
    loading_curve,
    slip_sequence,
    work_input,
    work_returned,
)

specimens = st.builds(
    Specimen,
    n_layers=st.integers(2, 24),
    friction=st.floats(0.1, 0.8),
    pressure=st.floats(0.01, 0.1),
    span=st.floats(50.0, 150.0),
)


@settings(max_examples=50, deadline=None)
@given(spec=specimens, hypothesis=st.sampled_from(HYPOTHESES))
def test_loading_curve_is_continuous_monotone_and_softening(spec, hypothesis):
    curve = loading_curve(spec, hypothesis)
    w = np.linspace(0, 3 * curve.deflection[-1] + 1, 2001)
    f = curve(w)
    assert f[0] == 0 and np.all(np.diff(f) > 0)
    slopes = np.diff(curve.load) / np.diff(curve.deflection)
    assert slopes[0] == pytest.approx(jammed_stiffness(spec))
    # continuity: no jump anywhere (a jump would show as a slope far above the pre-slip one)
    assert np.max(np.diff(f) / np.diff(w)) <= slopes[0] * (1 + 1e-9)
    # the curve passes through the critical points
    seq = slip_sequence(spec, hypothesis)
    assert curve(seq.deflections) == pytest.approx(seq.loads, rel=1e-12)
    # full-slip branch after the last slip
    far = curve.deflection[-1] + np.array([1.0, 2.0])
    assert np.diff(curve(far))[0] == pytest.approx(seq.full_slip_stiffness, rel=1e-9)
    assert deflection_at(curve, f[1:]) == pytest.approx(w[1:], rel=1e-9)


@pytest.mark.parametrize("n", [8, 12, 16, 20])
def test_clamped_model_is_stiffer_after_first_slip(n):
    spec = Specimen(n_layers=n)
    w = np.linspace(0, 20, 401)
    cl, ss = loading_curve(spec, "clamped")(w), loading_curve(spec, "simply_supported")(w)
    w0 = first_slip_deflection(spec)
    assert cl[w <= w0] == pytest.approx(ss[w <= w0])
    assert np.all(cl[w > w0 * 1.01] > ss[w > w0 * 1.01])


def test_load_at_is_vectorised_and_rejects_negative_deflection():
    curve = loading_curve(Specimen())
    assert curve(np.zeros((3, 4))).shape == (3, 4)
    assert float(curve(0.5)) == pytest.approx(0.5 * jammed_stiffness(Specimen()))
    with pytest.raises(ValueError, match="deflection"):
        load_at(curve, -1.0)


@pytest.mark.parametrize("hypothesis", HYPOTHESES)
@pytest.mark.parametrize("n", [4, 12, 20])
@pytest.mark.parametrize("w_max", [0.5, 3.0, 8.0, 40.0])
def test_unloading_branch(n, hypothesis, w_max):
    spec = Specimen(n_layers=n, span=60.0)
    cyc = load_unload_cycle(spec, w_max, hypothesis)
    assert cyc.unload_deflection[0] == w_max and cyc.unload_force[0] == cyc.peak_load
    assert cyc.unload_force[-1] == 0.0
    assert np.all(np.diff(cyc.unload_deflection) < 0) and np.all(np.diff(cyc.unload_force) < 0)
    # at reversal everything sticks: the unloading starts with the pre-slip stiffness
    k_start = (cyc.unload_force[0] - cyc.unload_force[1]) / (
        cyc.unload_deflection[0] - cyc.unload_deflection[1]
    )
    assert k_start == pytest.approx(jammed_stiffness(spec))
    # the unloading branch lies on or below the loading one (dissipation)
    w = np.linspace(cyc.residual_deflection, w_max, 200)
    assert np.all(cyc.unloading_load(w) <= cyc.loading(w) * (1 + 1e-12) + 1e-12)
    assert 0.0 <= cyc.residual_deflection < w_max
    # Masing: dF = 2 f(dw / 2) on the unloading branch
    dw = w_max - w
    assert cyc.peak_load - cyc.unloading_load(w) == pytest.approx(
        2 * cyc.loading(dw / 2), rel=1e-9, abs=1e-12
    )


def test_no_dissipation_without_slip():
    """Fig. 4d: the 8-layer stack stays pre-slip up to 8 mm (w0 = 11.2 mm): a closed line."""
    spec = Specimen(n_layers=8)
    cyc = load_unload_cycle(spec, 8.0)
    assert cyc.residual_deflection == pytest.approx(0.0, abs=1e-12)
    assert dissipated_energy(spec, 8.0) == pytest.approx(0.0, abs=1e-12)
    assert work_input(cyc) == pytest.approx(0.5 * jammed_stiffness(spec) * 8.0**2)


@pytest.mark.parametrize("hypothesis", HYPOTHESES)
def test_energy_rises_with_n(hypothesis):
    energies = [dissipated_energy(Specimen(n_layers=n), 8.0, hypothesis) for n in (12, 16, 20)]
    assert 0 < energies[0] < energies[1] < energies[2]


def _linear_fit_r2(x, y):
    coef = np.polyfit(x, y, 1)
    resid = y - np.polyval(coef, x)
    return 1 - np.sum(resid**2) / np.sum((y - np.mean(y)) ** 2), coef


def test_energy_almost_linear_in_pressure_and_friction():
    """Fig. 4e,f and Section 5.5: dissipation scales almost linearly with p and with mu."""
    base = Specimen()
    p = np.array([0.024, 0.048, 0.068])
    e_p = np.array([dissipated_energy(base.with_(pressure=x), 8.0) for x in p])
    r2, _ = _linear_fit_r2(p, e_p)
    assert r2 > 0.98
    mu = np.array([0.2, 0.3, 0.4, 0.5])
    e_mu = np.array([dissipated_energy(base.with_(friction=m, pressure=0.07), 8.0) for m in mu])
    r2, _ = _linear_fit_r2(mu, e_mu)
    assert r2 > 0.98
    assert np.all(np.diff(e_mu) > 0)


def test_energy_depends_on_mu_times_p_only():
    a = dissipated_energy(Specimen(friction=0.4, pressure=0.07), 8.0)
    b = dissipated_energy(Specimen(friction=0.56, pressure=0.05), 8.0)
    assert a == pytest.approx(b, rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(spec=specimens, w_max=st.floats(0.1, 30.0))
def test_energy_balance_and_sign(spec, w_max):
    cyc = load_unload_cycle(spec, w_max)
    e = work_input(cyc) - work_returned(cyc)
    assert e >= -1e-9 * work_input(cyc)
    assert e == pytest.approx(dissipated_energy(spec, w_max))
    assert work_returned(cyc) >= 0


def test_bad_cycle_input():
    with pytest.raises(ValueError, match="w_max"):
        load_unload_cycle(Specimen(), 0.0)
    cyc = load_unload_cycle(Specimen(), 4.0)
    with pytest.raises(ValueError, match="unloading branch"):
        cyc.unloading_load(5.0)
    w, f, branch = cyc.as_table()
    assert w.shape == f.shape == branch.shape and set(branch) == {0.0, 1.0}
