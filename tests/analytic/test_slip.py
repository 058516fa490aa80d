"""The slip sequence derived from the beam mechanics: physics, scaling laws, any n."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analytic import HYPOTHESES, Specimen, interface_shear, slip_sequence
from analytic.slip import cohesive_blocks, shear_rates

specimens = st.builds(
    Specimen,
    n_layers=st.integers(2, 30),
    thickness=st.floats(0.02, 1.0),
    width=st.floats(5.0, 100.0),
    span=st.floats(20.0, 300.0),
    youngs_modulus=st.floats(100.0, 1e5),
    poisson_ratio=st.floats(0.0, 0.45),
    friction=st.floats(0.05, 1.0),
    pressure=st.floats(0.001, 0.1),
)


def test_four_layers_by_hand():
    """Eqs. 1, 4 and 5: F0 = 2 mu p A / 3, F1 = F0 / 4, w1 with 192 and I = 4 b h^3 / 3."""
    spec = Specimen(n_layers=4)
    seq = slip_sequence(spec)
    mp, b, h, e = spec.slip_stress, spec.width, spec.thickness, spec.plane_strain_modulus
    f0 = 2 * mp * 4 * b * h / 3
    assert seq.load_increments == pytest.approx([f0, f0 / 4], rel=1e-13)
    w0 = 2 * f0 * spec.span**3 / (48 * e * 16 * b * h**3 / 3)
    w1 = 2 * (f0 / 4) * spec.span**3 / (192 * e * 4 * b * h**3 / 3)
    assert seq.deflection_increments == pytest.approx([w0, w1], rel=1e-13)
    assert seq.full_slip_stiffness == pytest.approx(192 * e * 4 * b * h**3 / 12 / spec.span**3)
    assert [e.interfaces for e in seq.events] == [(2,), (1, 3)]


@pytest.mark.parametrize("n", [*range(2, 41), 99, 100])
def test_slip_starts_at_the_centre_and_spreads_outward(n):
    seq = slip_sequence(Specimen(n_layers=n))
    seen = [j for e in seq.events for j in e.interfaces]
    assert sorted(seen) == list(range(1, n))  # every interface slips exactly once
    middle = n / 2
    for e in seq.events:  # symmetric pairs, one distance from the middle per event
        distances = {abs(j - middle) for j in e.interfaces}
        assert len(distances) == 1
        assert len(e.interfaces) == (1 if n % 2 == 0 and e.index == 0 else 2)
    distances = [abs(e.interfaces[0] - middle) for e in seq.events]
    assert distances == sorted(distances)
    assert len(seq.events) == n // 2


@pytest.mark.parametrize("hypothesis", HYPOTHESES)
@pytest.mark.parametrize("n", [2, 3, 4, 7, 12, 20])
def test_stiffness_falls_from_jammed_to_free_layers(n, hypothesis):
    spec = Specimen(n_layers=n)
    k = slip_sequence(spec, hypothesis).stiffnesses
    e_b_l = spec.plane_strain_modulus * spec.width / spec.span**3
    assert k[0] == pytest.approx(48 * e_b_l * (n * spec.thickness) ** 3 / 12)
    c = 192 if hypothesis == "clamped" else 48
    assert k[-1] == pytest.approx(c * e_b_l * n * spec.thickness**3 / 12)
    assert np.all(np.diff(k[1:]) < 0)  # after the first slip every event softens the stack
    if hypothesis == "simply_supported":
        assert np.all(np.diff(k) < 0)


def test_shear_never_exceeds_the_friction_limit():
    spec = Specimen(n_layers=16)
    seq = slip_sequence(spec)
    for e in seq.events:
        for v in (e.load / 2 * (1 - 1e-9), e.load / 2):
            tau = interface_shear(spec, v)
            assert tau.max() <= spec.slip_stress * (1 + 1e-12)
    tau = interface_shear(spec, seq.events[-1].load)  # beyond the last slip
    assert np.allclose(tau, spec.slip_stress)


def test_first_slip_shear_is_jourawskis_parabola():
    spec = Specimen(n_layers=10)
    v0 = slip_sequence(spec).events[0].load_increment
    tau = interface_shear(spec, v0)
    y = (np.arange(1, 10) - 5) * spec.thickness  # interface heights from the mid-plane
    half = spec.stack_thickness / 2
    expected = 1.5 * v0 / (spec.width * spec.stack_thickness) * (1 - (y / half) ** 2)
    assert tau == pytest.approx(expected, rel=1e-12)
    assert tau.max() == pytest.approx(spec.slip_stress)


def test_shear_rates_share_the_load_by_stiffness():
    spec = Specimen(n_layers=6)
    slipped = np.array([False, False, True, True, False])
    assert cohesive_blocks(slipped) == [(0, 3), (3, 1), (4, 2)]
    rate, ei = shear_rates(spec, slipped)
    h, b = spec.thickness, spec.width
    assert ei == pytest.approx(spec.plane_strain_modulus * b * h**3 / 12 * (27 + 1 + 8))
    # block (0, 3) takes 27/36 of dV; Jourawski at d = h and 2h of its 3h: 6 d (t - d) / (b t^3)
    jourawski_3 = 6 * h * 2 * h / (b * (3 * h) ** 3)
    assert rate[0] == pytest.approx(27 / 36 * jourawski_3) and rate[1] == pytest.approx(rate[0])
    assert rate[4] == pytest.approx(8 / 36 * 6 * h * h / (b * (2 * h) ** 3))
    assert rate[2] == 0 and rate[3] == 0


@settings(max_examples=60, deadline=None)
@given(spec=specimens, factor=st.floats(0.2, 5.0))
def test_scaling_laws(spec, factor):
    """F_i prop. to mu p b h and w_i prop. to mu p L^3 / (E h^2) (Eqs. 8-15), at fixed n."""
    base = slip_sequence(spec)
    for change, f_scale, w_scale in [
        ({"pressure": spec.pressure * factor}, factor, factor),
        ({"friction": spec.friction * factor}, factor, factor),
        ({"width": spec.width * factor}, factor, 1.0),
        ({"thickness": spec.thickness * factor}, factor, factor**-2),
        ({"span": spec.span * factor}, 1.0, factor**3),
        ({"youngs_modulus": spec.youngs_modulus * factor}, 1.0, 1 / factor),
    ]:
        other = slip_sequence(spec.with_(**change))
        assert other.load_increments == pytest.approx(base.load_increments * f_scale, rel=1e-9)
        assert other.deflection_increments == pytest.approx(
            base.deflection_increments * w_scale, rel=1e-9
        )
        assert [e.interfaces for e in other.events] == [e.interfaces for e in base.events]


@settings(max_examples=40, deadline=None)
@given(spec=specimens)
def test_loads_do_not_depend_on_the_hypothesis(spec):
    c = slip_sequence(spec, "clamped")
    s = slip_sequence(spec, "simply_supported")
    assert c.load_increments == pytest.approx(s.load_increments, rel=1e-12)
    assert c.deflection_increments[0] == pytest.approx(s.deflection_increments[0])
    assert c.deflection_increments[1:] == pytest.approx(s.deflection_increments[1:] / 4)


def test_single_layer_and_no_friction():
    one = slip_sequence(Specimen(n_layers=1))
    assert one.events == ()
    free = slip_sequence(Specimen(n_layers=6, friction=0.0))
    assert free.loads == pytest.approx(np.zeros(len(free.events)))
    assert free.events[0].interfaces == (1, 2, 3, 4, 5)


def test_bad_hypothesis_and_shear_force():
    with pytest.raises(ValueError, match="hypothesis"):
        slip_sequence(Specimen(), "pinned")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="shear_force"):
        interface_shear(Specimen(), -1.0)


@pytest.mark.parametrize("n", [4, 8, 20, 64])
def test_clamped_first_slip_leaves_the_stiffness_unchanged(n):
    """Finding: 192 * I/4 = 48 * I, so the clamped model's first knee is at the second slip."""
    k_cl = slip_sequence(Specimen(n_layers=n), "clamped").stiffnesses
    k_ss = slip_sequence(Specimen(n_layers=n), "simply_supported").stiffnesses
    assert k_cl[1] == pytest.approx(k_cl[0], rel=1e-12)
    assert k_ss[1] == pytest.approx(k_ss[0] / 4, rel=1e-12)
