"""The published closed forms (Eqs. 8-15) against the derivation, and the paper's numbers.

A disagreement between the paper's equations and the mechanics is pinned here: if someone
"fixes" the published form or breaks the derivation, these tests say so.
"""

from __future__ import annotations

import numpy as np
import pytest

from analytic import (
    ClosedFormError,
    Specimen,
    critical_loads,
    critical_points,
    deflection_increments,
    deflection_increments_published,
    first_slip_deflection,
    first_slip_load,
    slip_sequence,
)
from analytic.closed_form import _eq11_denominator, _eq11_numerator

EVEN_N = list(range(2, 101, 2))


@pytest.mark.parametrize("n", EVEN_N)
def test_loads_eqs_8_to_11_match_the_derivation(n):
    spec = Specimen(n_layers=n, pressure=0.05, friction=0.4)
    derived = slip_sequence(spec).load_increments
    assert critical_loads(spec) == pytest.approx(derived, rel=1e-10)


@pytest.mark.parametrize("hypothesis", ["clamped", "simply_supported"])
@pytest.mark.parametrize("n", EVEN_N)
def test_deflections_eqs_12_to_15_match_the_derivation(n, hypothesis):
    spec = Specimen(n_layers=n)
    derived = slip_sequence(spec, hypothesis).deflection_increments
    assert deflection_increments(spec, hypothesis) == pytest.approx(derived, rel=1e-10)


@pytest.mark.parametrize("n", range(6, 101, 2))
def test_published_eq_14_is_half_the_derivation(n):
    """Finding: Eq. 14 has 6 where the mechanics (and Eq. 15 at i = 2) give 3."""
    spec = Specimen(n_layers=n)
    derived = slip_sequence(spec).deflection_increments
    published = deflection_increments_published(spec)
    ratio = published / derived
    assert ratio[2] == pytest.approx(0.5, rel=1e-10)
    assert np.delete(ratio, 2) == pytest.approx(np.ones(n // 2 - 1), rel=1e-10)
    # Eq. 15 evaluated at i = 2 is the corrected Eq. 14
    c = spec.slip_stress * spec.span**3 / (spec.plane_strain_modulus * spec.thickness**2)
    assert c / (3 * _eq11_denominator(n, 2)) == pytest.approx(derived[2], rel=1e-12)


def test_eq_11_reduces_to_eq_10_but_not_to_eq_9():
    for n in range(6, 60, 2):
        eq10 = (n**2 - 6 * n + 12) / (n**2 - 6 * n + 8)
        assert _eq11_numerator(n, 2) / _eq11_denominator(n, 2) == pytest.approx(eq10)
        eq9_over_2mpbh_3 = n / (2 * (n - 2))
        assert _eq11_numerator(n, 1) / _eq11_denominator(n, 1) != pytest.approx(eq9_over_2mpbh_3)


def test_predecessor_model_has_four_times_the_deflections():
    spec = Specimen(n_layers=20)
    ss = deflection_increments(spec, "simply_supported")
    cl = deflection_increments(spec, "clamped")
    assert ss[0] == pytest.approx(cl[0])
    assert ss[1:] == pytest.approx(4 * cl[1:])


def test_w0_of_the_8_layer_specimen():
    """Section 5.1 quotes w0 = 11.3 mm; Eq. 12 with E_bar gives 11.18 mm (-1.1%)."""
    spec = Specimen(n_layers=8)
    w0 = first_slip_deflection(spec)
    assert w0 == pytest.approx(11.179, abs=1e-3)
    assert abs(w0 / 11.3 - 1) < 0.015
    assert first_slip_deflection(spec, plane_strain=False) == pytest.approx(11.458, abs=1e-3)
    assert critical_points(spec)[1][0] == pytest.approx(w0)


def test_first_slip_of_the_20_layer_specimen():
    spec = Specimen()
    assert first_slip_load(spec) == pytest.approx(4 * 0.55 * 0.068 * 60 * 0.1 * 20 / 3)
    assert first_slip_deflection(spec) == pytest.approx(1.7887, abs=1e-4)  # notes: 1.79 mm


@pytest.mark.parametrize("n", [1, 3, 7, 21])
def test_odd_n_is_refused_by_the_closed_forms(n):
    with pytest.raises(ClosedFormError, match="n_layers"):
        critical_loads(Specimen(n_layers=n))
    with pytest.raises(ClosedFormError, match="n_layers"):
        deflection_increments(Specimen(n_layers=n))
    assert len(slip_sequence(Specimen(n_layers=n)).events) == n // 2  # the derivation copes


def test_critical_points_published_flag():
    spec = Specimen(n_layers=12)
    _, w_pub = critical_points(spec, published=True)
    _, w = critical_points(spec)
    assert np.all(w_pub[2:] < w[2:])
    assert w_pub[:2] == pytest.approx(w[:2])
