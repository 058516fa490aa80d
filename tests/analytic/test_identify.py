"""Friction identified from a curve: synthetic model curves (coverage) and the stored FE curves
(bias from model error, a finding), and the scaled model it uses (analytic.scaling)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

import analytic
from analytic import HYPOTHESES, dissipated_energy, load_unload_cycle, loading_curve, preset
from analytic.identify import IdentificationError, identify, parse_parameters
from analytic.scaling import scales, shape

REFERENCE = Path(__file__).resolve().parents[2] / "reference"


@pytest.mark.parametrize("hyp", HYPOTHESES)
@pytest.mark.parametrize(
    "changes",
    [
        {},
        {"n_layers": 7, "thickness": 0.13, "youngs_modulus": 2500.0},
        {"friction": 0.2, "pressure": 0.024, "width": 30.0, "span": 80.0, "n_layers": 12},
    ],
)
def test_scaled_shape_is_the_model(hyp, changes):
    spec = preset("paper-n20").with_(**changes)
    curve, (f_s, w_s) = shape(spec.n_layers, hyp), scales(spec)
    w = np.linspace(0.0, 9.0, 777)
    ref = loading_curve(spec, hyp)(w)
    assert curve.load(w, f_s, w_s) == pytest.approx(ref, rel=1e-12, abs=1e-12 * ref.max())
    cyc = load_unload_cycle(spec, 7.5, hyp)
    wu = np.linspace(cyc.residual_deflection, 7.5, 301)
    assert curve.unload(wu, 7.5, f_s, w_s) == pytest.approx(
        cyc.unloading_load(wu), abs=1e-12 * ref.max()
    )
    assert float(curve.energy(7.5, f_s, w_s)) == pytest.approx(
        dissipated_energy(spec, 7.5, hyp), rel=1e-10
    )


def test_scaled_model_refuses_mu_p_zero():
    with pytest.raises(ValueError, match="mu p = 0"):
        scales(preset("paper-n20").with_(friction=0.0))


def _synthetic(spec, hyp, sigma, seed, points=120):
    cyc = load_unload_cycle(spec, 8.0, hyp)
    wl = np.linspace(0.0, 8.0, points)
    wu = np.linspace(8.0, cyc.residual_deflection, points // 2)[1:]
    w = np.concatenate([wl, wu])
    f = np.concatenate([cyc.loading(wl), cyc.unloading_load(wu)])
    unl = np.arange(w.size) >= wl.size
    return w, f + np.random.default_rng(seed).normal(0.0, sigma, w.size), unl


@pytest.mark.parametrize("hyp", HYPOTHESES)
def test_mu_recovered_within_interval_on_model_curves(hyp):
    """40 noisy model curves (sd 0.1 N, about 1% of the peak): the 95% interval covers the true
    mu in a plausible share (binomial: 38 expected, <= 33 has probability < 1%)."""
    truth = preset("paper-mu0.4")
    covered, errors = 0, []
    for seed in range(40):
        w, f, unl = _synthetic(truth, hyp, 0.1, seed)
        r = identify(truth.with_(friction=0.55), w, f, unl, hypothesis=hyp)
        covered += r.covers("mu", 0.4)
        errors.append(r.estimate["friction"] - 0.4)
        assert r.rms_residual == pytest.approx(0.1, rel=0.25)
    print(f"{hyp}: coverage {covered}/40, mean error {np.mean(errors):+.2e}")
    assert covered >= 34
    assert abs(np.mean(errors)) < 3 * np.std(errors) / np.sqrt(40)  # unbiased


def test_mu_and_e_recovered_and_bootstrap():
    truth = preset("paper-n16").with_(friction=0.35, youngs_modulus=2100.0)
    w, f, unl = _synthetic(truth, "clamped", 0.05, 3, points=200)
    r = identify(preset("paper-n16"), w, f, unl, parameters=["mu", "E"], bootstrap=60, seed=1)
    assert r.covers("mu", 0.35) and r.covers("E", 2100.0)
    for p, value in (("friction", 0.35), ("youngs_modulus", 2100.0)):
        lo, hi = r.bootstrap_interval[p]
        assert lo < value < hi or abs(r.estimate[p] / value - 1) < 0.01
    assert r.specimen.friction == r.estimate["friction"]
    assert "bootstrap (60)" in r.summary()


def test_bad_input():
    spec = preset("paper-n20")
    with pytest.raises(IdentificationError, match="cannot fit 'nu'"):
        parse_parameters(["nu"])
    with pytest.raises(IdentificationError, match="finite"):
        identify(spec, np.array([0.0, 1.0, np.nan, 2.0]), np.ones(4))
    with pytest.raises(IdentificationError, match="at least 3"):
        identify(spec, np.array([0.0, 1.0]), np.ones(2))
    with pytest.raises(IdentificationError, match="pressure"):
        identify(spec.with_(pressure=0.0), np.linspace(0, 1, 9), np.ones(9))


def _fe_curve(case):
    with open(REFERENCE / case / "fe_curve.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    cols = {k: np.array([float(r[k]) for r in rows]) for k in ("w_mm", "F_N", "unloading")}
    return cols["w_mm"], cols["F_N"], cols["unloading"] == 1


# Model error, measured (README "Measured curves, friction and scatter"): mu fitted by the
# clamped model to the noise-free FE loop (reference/fig4f-mu*, 70 kPa, to 8 mm and back)
# is high by these fractions, because the FE is stiffer than the model at large deflection;
# fitted only up to 2 w0 it is low (the FE's first knee is rounder than the model's).
FE_BIAS_LOOP = {0.2: 0.0028, 0.3: 0.0104, 0.4: 0.0191, 0.5: 0.0271}
FE_BIAS_2W0 = {0.2: -0.0371, 0.3: -0.0323, 0.4: -0.0251, 0.5: -0.0158}


@pytest.mark.parametrize("mu", sorted(FE_BIAS_LOOP))
def test_mu_from_fe_curves_bias_is_the_model_error(mu):
    spec = preset(f"paper-mu{mu}")
    w, f, unl = _fe_curve(f"fig4f-mu{mu}")
    start = spec.with_(friction=0.55)
    loop = identify(start, w, f, unl)
    assert loop.estimate["friction"] / mu - 1 == pytest.approx(FE_BIAS_LOOP[mu], abs=0.001)
    w0 = analytic.first_slip_deflection(spec)
    early = identify(start, w, f, unl, w_fit_max=2 * w0)
    assert early.estimate["friction"] / mu - 1 == pytest.approx(FE_BIAS_2W0[mu], abs=0.001)
    # with noise (sd 0.05 N): the stated interval is the noise's, not the model error's
    rng = np.random.default_rng(7)
    noisy = identify(start, w, f + rng.normal(0.0, 0.05, f.size), unl)
    lo, hi = noisy.interval["friction"]
    print(
        f"mu = {mu}: loop fit {loop.estimate['friction']:.4f}, "
        f"noisy {noisy.estimate['friction']:.4f}"
        f" [{lo:.4f}, {hi:.4f}] covers: {lo <= mu <= hi}; up to 2 w0: "
        f"{early.estimate['friction']:.4f}"
    )
    assert abs(noisy.estimate["friction"] / mu - 1) < 0.05
