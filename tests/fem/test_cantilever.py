"""The cantilever behind the configuration seam: clamp, tip load, distributed load.

A 4-layer stack, L_c = 20 mm (the half model's mesh of L = 40 mm, L_h = 0), at 6.8 kPa: the
tip load first slips at w = 8 mu p L_c^3 / (3 E_bar n^2 h^2) = 0.286 mm (w / L_c = 0.014).
The beam-theory references are computed here from the formulas (E_bar = E / (1 - nu^2),
I = b (n h)^3 / 12 of the jammed stack).
"""

from __future__ import annotations

import numpy as np
import pytest

from analytic.specimen import Specimen
from fem.cantilever import Cantilever, solve_cantilever_cycle
from fem.settings import SolverSettings

SPEC = Specimen(n_layers=4, span=40.0, overhang=0.0, pressure=0.0068, friction=0.55)
L_C = 20.0
STEPS = SolverSettings.from_flat(initial_increment=0.02, max_increment=0.02)


def _jammed_ei(s: Specimen) -> float:
    return s.plane_strain_modulus * s.width * (s.n_layers * s.thickness) ** 3 / 12.0


def _tip_slip_load(s: Specimen) -> float:
    """P_slip = F_slip,3pt(L = 2 L_c) / 2 = 2 mu p b h n / 3 (even n): the shear force at which
    the middle interface reaches mu p by Jourawski's formula."""
    return 2.0 * s.friction * s.pressure * s.width * s.thickness * s.n_layers / 3.0


def _distributed_slip_pressure(s: Specimen, length: float) -> float:
    """q_slip: the root's shear force q b L_c at the tip load's P_slip [MPa]."""
    return _tip_slip_load(s) / (s.width * length)


@pytest.fixture(scope="module")
def stack():
    from meshes import Resolution, build_stack

    return build_stack(SPEC, Resolution(element_length=1.0))


@pytest.fixture(scope="module")
def tip_cycle(stack):
    """Tip load to 0.6 mm (about 2 w_slip) and back to zero load, fields at every step."""
    return solve_cantilever_cycle(stack, "tip", w_max=0.6, settings=STEPS, keep_every=1)


@pytest.fixture(scope="module")
def distributed_cycle(stack):
    """Pressure on the top face to 3 q_slip in steps of 0.1 q_slip and back to 0."""
    q = _distributed_slip_pressure(SPEC, L_C)
    return solve_cantilever_cycle(
        stack, "distributed", q_max=3.0 * q, increment=0.1 * q, keep_every=1
    )


def test_the_clamp_holds_every_layer_root_and_the_tip_node_is_driven(stack):
    from fem.problem import StackProblem

    P = StackProblem(stack, configuration=Cantilever(SPEC))
    B, x = P.boundary, P.coords
    held_nodes = B.held // 2
    assert np.allclose(x[held_nodes, 0], 0.0)  # all on the clamp
    # u_x and u_y of every node of x = 0, every layer's root (through its thickness)
    root = np.flatnonzero(np.abs(x[:, 0]) < 1e-12)
    assert sorted(B.held.tolist()) == sorted([2 * i for i in root] + [2 * i + 1 for i in root])
    assert np.unique(np.round(x[root, 1] / SPEC.thickness, 6)).size >= 2 * SPEC.n_layers + 1
    assert B.driven is not None and B.driven % 2 == 1
    np.testing.assert_allclose(x[B.driven // 2], (L_C, SPEC.n_layers * SPEC.thickness))
    assert P.configuration.force_scale == SPEC.width  # no symmetry factor
    distributed = Cantilever(SPEC, "distributed")
    assert distributed.boundary_dofs(P.V, x, stack.facet_tags).driven is None
    assert distributed.surface_load is not None and Cantilever(SPEC).surface_load is None
    with pytest.raises(ValueError, match="cantilever load"):
        Cantilever(SPEC, "rigid_tip")


def test_slip_fractions_count_every_pair_but_the_clamps():
    c = Cantilever(SPEC)
    assert c.span_mask(np.array([0.0, 1e-3, 10.0, L_C, L_C + 0.5])).tolist() == [
        False,
        True,
        True,
        True,
        False,
    ]


def test_tip_stiffness_before_slip_is_beam_theory(tip_cycle):
    """K = 3 E_bar I / L_c^3 of the jammed stack, within 1%, at small rotation."""
    K = 3.0 * _jammed_ei(SPEC) / L_C**3
    w, F = tip_cycle.loading()
    pre = (w > 0) & (w < 0.8 * _tip_slip_load(SPEC) / K)
    assert np.count_nonzero(pre) >= 5
    assert np.max(w[pre]) / L_C < 0.05
    secant = F[pre] / w[pre]
    assert np.max(np.abs(secant / K - 1.0)) < 0.01


def test_tip_loaded_cantilever_is_the_three_point_half_model(stack, tip_cycle):
    """Before slip, F_cantilever(w) = F_3pt(w) / 2 on the same mesh (L = 2 L_c): the half
    model, seen from its support, is a cantilever of length L/2 under F/2."""
    from fem.path import LoadPath

    path = LoadPath(stack, STEPS)  # three-point bending of the same mesh
    path.pressurise()
    path.advance(0.2, "load")
    w3 = np.array([r.w for r in path.records])
    F3 = np.array([r.F for r in path.records])
    w, F = tip_cycle.loading()
    m = (w > 0) & (w <= 0.2 + 1e-12)
    half = np.interp(w[m], w3, F3) / 2.0
    assert np.max(np.abs(F[m] / half - 1.0)) < 0.01


def test_first_slip_of_the_tip_load_is_the_mapped_three_point_one(tip_cycle):
    """The knee (tangent below 0.9 of the first) within 5% of P_slip = F_slip,3pt(2 L_c) / 2."""
    w, F = tip_cycle.loading()
    tangent = np.diff(F) / np.diff(w)
    knee = int(np.argmax(tangent < 0.9 * tangent[0]))
    assert knee > 0
    assert F[knee] / _tip_slip_load(SPEC) == pytest.approx(1.0, abs=0.05)
    # after it, the two-layer blocks: a quarter of the jammed stiffness
    assert tangent[knee + 2] / tangent[0] == pytest.approx(0.25, abs=0.02)


@pytest.mark.parametrize("cycle", ["tip_cycle", "distributed_cycle"])
def test_energy_balance_and_unloading_to_zero_load(cycle, request):
    r = request.getfixturevalue(cycle)
    assert r.phase[0] == "vacuum" and r.phase[-1] == "unload"
    assert np.max(np.abs(r.energy_balance_error())) <= 5e-3 * r.work.max()
    assert abs(r.F[-1]) <= 1e-4 * r.F.max()
    assert 0.1 * r.w.max() < r.w[-1] < r.w.max()  # friction locks in a deflection
    assert r.dissipation[-1] > 0
    assert r.metadata["configuration"] == f"cantilever_{r.metadata['load']}"


def test_distributed_stiffness_before_slip_is_beam_theory(distributed_cycle):
    """w = q b L_c^4 / (8 E_bar I) at the tip: F = q b L_c = (8 E_bar I / L_c^3) w, within 1%."""
    r = distributed_cycle
    K = 8.0 * _jammed_ei(SPEC) / L_C**3
    q = np.asarray(r.metadata["load_pressure"])
    q_slip = _distributed_slip_pressure(SPEC, L_C)
    pre = (r.phase == "load") & (q > 0) & (q <= 0.5 * q_slip * (1 + 1e-9))
    assert np.count_nonzero(pre) == 5
    assert r.metadata["loaded_length"] == pytest.approx(L_C, rel=1e-12)
    np.testing.assert_allclose(r.F[pre], q[pre] * SPEC.width * L_C, rtol=1e-12)
    assert np.max(np.abs(r.F[pre] / r.w[pre] / K - 1.0)) < 0.01
    assert r.w[pre].max() / L_C < 0.05


def _slipping_x(fields, interface=None):
    m = (fields["status"] == 1) & (fields["x"] > 1e-9)  # not the clamp's pairs
    if interface is not None:
        m &= fields["interface"] == interface
    return fields["x"][m]


def test_distributed_load_slips_first_at_the_root_and_the_front_moves_out(distributed_cycle):
    """The shear force q b (L_c - x) is largest at the root: the first pairs to slip are there,
    the middle interface slips over a tenth of its length near q_slip (beam theory: the root
    reaches mu p at q_slip), and the slipped zone grows with the load."""
    r = distributed_cycle
    q = np.asarray(r.metadata["load_pressure"]) / _distributed_slip_pressure(SPEC, L_C)
    loading = [i for i in sorted(r.fields) if r.phase[i] == "load"]
    first = next(i for i in loading if _slipping_x(r.fields[i]).size)
    assert _slipping_x(r.fields[first]).max() < 0.05 * L_C
    middle = (SPEC.n_layers - 2) // 2  # interface k = 1 from the bottom: j = 2 from the top
    onset = next(
        i for i in loading if _slipping_x(r.fields[i], middle).size > 0.1 * _pairs(r, middle)
    )
    assert 0.85 <= q[onset] <= 1.1
    slipped = [r.slip_fraction[i].sum() for i in loading]
    assert np.all(np.diff(slipped) >= -1e-12)
    # the front (the farthest slipping pair) at q = 1, 1.5, 2, 3 q_slip: moving out
    at = [next(i for i in loading if abs(q[i] - level) < 1e-6) for level in (1, 1.5, 2, 3)]
    fronts = [_slipping_x(r.fields[i]).max() for i in at]
    assert np.all(np.diff(fronts) > 0.05 * L_C)
    assert fronts[-1] > 0.9 * L_C


def _pairs(r, interface):
    return int(np.count_nonzero(r.fields[0]["interface"] == interface))


def test_the_run_writes_fields_and_slip_images(stack, tmp_path):
    from fem.output import write_result

    r = solve_cantilever_cycle(stack, "tip", w_max=0.4, settings=STEPS, fields_at=(0.3,))
    write_result(r, tmp_path, images=True)
    steps = sorted(r.fields)
    assert len(steps) == 3  # 0.3 mm, w_max, the end of unloading
    for step in steps:
        assert (tmp_path / f"fields_step{step:04d}.csv").is_file()
        assert (tmp_path / f"slip_step{step:04d}.png").stat().st_size > 10_000
    assert (tmp_path / "curve.csv").is_file() and (tmp_path / "run.json").is_file()


def test_a_cantilever_needs_its_peak():
    with pytest.raises(ValueError, match="w_max"):
        solve_cantilever_cycle(_FakeStack(), "tip")
    with pytest.raises(ValueError, match="q_max"):
        solve_cantilever_cycle(_FakeStack(), "distributed")


class _FakeStack:
    specimen = SPEC


def test_the_distributed_load_reports_each_step_with_its_pressure(stack, capsys):
    """The load-controlled path hands each accepted step to ``progress`` with its q and the
    tip's deflection as recorded; the console bar follows q to 100% and shows q and w."""
    from fem import cli

    q_slip = _distributed_slip_pressure(SPEC, L_C)
    steps = []
    r = solve_cantilever_cycle(
        stack, "distributed", q_max=q_slip, increment=0.25 * q_slip, progress=steps.append
    )
    assert [s.index for s in steps] == list(range(1, r.n_steps))
    pressures = r.metadata["load_pressure"]
    assert [s.q for s in steps] == pressures[1:] and max(pressures) == pytest.approx(q_slip)
    assert [s.w for s in steps] == r.w[1:].tolist() and [s.F for s in steps] == r.F[1:].tolist()
    bar = cli._ProgressBar(w_max=float("inf"), t0=0.0, q_max=q_slip)
    for s in steps:
        bar(s)
    bar.finish()
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == len(steps)
    done = [int(line.split("]")[1].split("%")[0]) for line in lines]
    assert done == sorted(done) and done[-1] == 100 and 50 in done  # q_max: half way
    for line, s in zip(lines, steps, strict=True):
        assert f"q = {s.q:9.4g} MPa" in line and f"w = {s.w:8.4f} mm" in line
