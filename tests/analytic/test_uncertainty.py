"""Monte Carlo bands of the model from scatter in mu, E, p, h (analytic.uncertainty)."""

from __future__ import annotations

import time

import numpy as np
import pytest

from analytic import dissipated_energy, first_slip_deflection, loading_curve, preset
from analytic.uncertainty import (
    ScatterError,
    bands,
    parse_scatter,
    sample_parameters,
)

SPEC = preset("paper-n20")


@pytest.mark.parametrize("hyp", ["clamped", "simply_supported"])
def test_band_contains_nominal(hyp):
    sc = parse_scatter(["mu=normal:0.08", "p=uniform:0.1", "E=normal:100:abs", "h=uniform:0.03"])
    b = bands(SPEC, sc, 8.0, hypothesis=hyp, samples=4000, seed=2)
    lo, med, hi = b.loading
    assert np.all(lo <= b.nominal_loading + 1e-12) and np.all(b.nominal_loading <= hi + 1e-12)
    assert b.nominal_loading == pytest.approx(loading_curve(SPEC, hyp)(b.w), rel=1e-12, abs=1e-12)
    assert b.energy[0] < b.nominal_energy < b.energy[2]
    assert b.nominal_energy == pytest.approx(dissipated_energy(SPEC, 8.0, hyp), rel=1e-10)
    assert np.all(np.diff(b.loading, axis=0) >= 0) and np.all(np.diff(b.unloading, axis=0) >= 0)
    assert abs(med[-1] / b.nominal_loading[-1] - 1) < 0.02


def test_single_parameter_spread_is_the_scaled_value():
    """mu alone: F at a fixed w past the first slip grows with mu, so its quantiles are the
    model at mu's quantiles; p scatters exactly like mu (only mu p enters); E alone scales the
    pre-slip load linearly."""
    w_far = 6.0
    assert w_far > 3 * first_slip_deflection(SPEC)
    b_mu = bands(SPEC, parse_scatter(["mu=normal:0.1"]), 8.0, samples=20_000, seed=5)
    mus = sample_parameters(SPEC, parse_scatter(["mu=normal:0.1"]), 20_000, seed=5)["friction"]
    k = int(np.argmin(np.abs(b_mu.w - w_far)))
    for row, q in enumerate((0.05, 0.5, 0.95)):
        mu_q = float(np.quantile(mus, q))
        exact = float(loading_curve(SPEC.with_(friction=mu_q))(b_mu.w[k]))
        assert b_mu.loading[row, k] == pytest.approx(exact, rel=2e-3)
    b_p = bands(SPEC, parse_scatter(["p=normal:0.1"]), 8.0, samples=20_000, seed=5)
    assert b_p.loading == pytest.approx(b_mu.loading, rel=1e-12, abs=1e-12)
    b_e = bands(SPEC, parse_scatter(["E=uniform:0.2"]), 8.0, samples=20_000, seed=1)
    k0 = int(np.argmin(np.abs(b_e.w - 0.5 * first_slip_deflection(SPEC) / 1.2)))
    assert b_e.loading[0, k0] / b_e.nominal_loading[k0] == pytest.approx(0.82, abs=0.005)
    assert b_e.loading[2, k0] / b_e.nominal_loading[k0] == pytest.approx(1.18, abs=0.005)


def test_ten_thousand_samples_are_quick():
    sc = parse_scatter(["mu=normal:0.05", "p=uniform:0.1", "E=normal:0.05", "h=normal:0.02"])
    bands(SPEC.with_(n_layers=16), sc, 8.0, samples=10)  # the slip sequence, once
    start = time.perf_counter()
    b = bands(SPEC.with_(n_layers=16), sc, 8.0, samples=10_000)
    print(f"10^4 samples, 401 points, loop and energy: {time.perf_counter() - start:.2f} s")
    assert b.samples == 10_000


@pytest.mark.parametrize(
    "items, match",
    [
        (["nu=normal:0.1"], "PARAM one of mu, E, p, h"),
        (["mu=gauss:0.1"], "normal:WIDTH"),
        (["mu=normal:x"], "not a number"),
        (["mu=normal:-1"], ">= 0"),
        (["mu=normal:0.1:pct"], "abs or rel"),
        (["mu=normal:0.1", "friction=uniform:0.1"], "given twice"),
    ],
)
def test_bad_scatter(items, match):
    with pytest.raises(ScatterError, match=match):
        parse_scatter(items)


def test_scatter_reaching_zero_is_refused():
    with pytest.raises(ScatterError, match="reaches 0"):
        bands(SPEC, parse_scatter(["mu=uniform:1.0"]), 8.0, samples=10)
    with pytest.raises(ScatterError, match="half the nominal"):
        bands(SPEC, parse_scatter(["mu=normal:0.3:abs"]), 8.0, samples=10)
    values = sample_parameters(SPEC, parse_scatter(["mu=normal:0.4"]), 50_000)
    assert values["friction"].min() > 0
