"""Every closed form agrees with the slip derivation (``analytic.slip``) over its whole
documented domain: the first slip (Eqs. 8, 12) for every n >= 2 the model accepts, odd n
included; Eqs. 8-11 and 12-15 (Eq. 14 corrected) for every even n; any specimen within the
model's range (``analytic.specimen.LIMITS``); and the inputs outside it are refused."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analytic import (
    ClosedFormError,
    Specimen,
    critical_loads,
    deflection_increments,
    first_slip_deflection,
    first_slip_load,
    slip_sequence,
)
from analytic.specimen import LIMITS, MAX_LAYERS, SpecimenError


def _in_range(name: str) -> st.SearchStrategy[float]:
    low, high, _ = LIMITS[name]
    # spread over the decades of the range (a uniform draw would never see the small end)
    return st.floats(min_value=0.0, max_value=1.0).map(lambda t: low * (high / low) ** t)


specimens = st.builds(
    Specimen,
    n_layers=st.integers(2, 120),
    thickness=_in_range("thickness"),
    width=_in_range("width"),
    span=_in_range("span"),
    youngs_modulus=_in_range("youngs_modulus"),
    poisson_ratio=st.floats(0.0, 0.49),
    friction=_in_range("friction") | st.just(0.0),
    pressure=_in_range("pressure"),
)


@settings(max_examples=150, deadline=None)
@given(spec=specimens)
def test_first_slip_agrees_with_the_derivation_for_any_n(spec):
    first = slip_sequence(spec).events[0]
    assert first_slip_load(spec) == pytest.approx(first.load, rel=1e-9, abs=0)
    assert first_slip_deflection(spec) == pytest.approx(first.deflection, rel=1e-9, abs=0)


@settings(max_examples=80, deadline=None)
@given(spec=specimens.filter(lambda s: s.n_layers % 2 == 0 and s.slip_stress > 0))
def test_eqs_8_to_15_agree_with_the_derivation_for_any_even_n(spec):
    for hyp in ("clamped", "simply_supported"):
        seq = slip_sequence(spec, hyp)
        assert critical_loads(spec) == pytest.approx(seq.load_increments, rel=1e-8)
        assert deflection_increments(spec, hyp) == pytest.approx(
            seq.deflection_increments, rel=1e-8
        )


@pytest.mark.parametrize("n", [2, 3, 5, 7, 9, 11, 21, 101, 999, MAX_LAYERS - 1, MAX_LAYERS])
def test_first_slip_at_the_ends_of_the_domain(n):
    spec = Specimen(n_layers=n)
    first = slip_sequence(spec).events[0]
    assert first_slip_load(spec) == pytest.approx(first.load, rel=1e-9)
    assert first_slip_deflection(spec) == pytest.approx(first.deflection, rel=1e-9)
    assert first.interfaces == ((n // 2,) if n % 2 == 0 else (n // 2, n // 2 + 1))


def test_the_largest_even_stack_agrees_with_eqs_8_to_15():
    spec = Specimen(n_layers=MAX_LAYERS)
    seq = slip_sequence(spec)
    assert len(seq.events) == MAX_LAYERS // 2  # every symmetric pair together
    assert critical_loads(spec) == pytest.approx(seq.load_increments, rel=1e-7)
    assert deflection_increments(spec) == pytest.approx(seq.deflection_increments, rel=1e-7)


def test_outside_the_domain_is_refused():
    with pytest.raises(ClosedFormError, match="n_layers"):
        first_slip_load(Specimen(n_layers=1))
    with pytest.raises(ClosedFormError, match="n_layers"):
        first_slip_deflection(Specimen(n_layers=1))
    with pytest.raises(ClosedFormError, match="even"):
        critical_loads(Specimen(n_layers=7))
    with pytest.raises(SpecimenError, match=f"<= {MAX_LAYERS}"):
        Specimen(n_layers=MAX_LAYERS + 1)
    for name, (low, high, _) in LIMITS.items():
        with pytest.raises(SpecimenError, match=name):
            Specimen(**{name: high * 10})
        with pytest.raises(SpecimenError, match=name):
            Specimen(**{name: low / 10})
