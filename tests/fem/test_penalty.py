"""Penalty independence: the augmented-Lagrangian curve does not depend on k_N, k_T.

Measured (n = 4, L = 40 mm, p = 6.8 kPa, F at w = 0.2 ... 0.6 mm, across the knee at 0.29):
AL with (k_N, k_T) = (1e6, 1e4), (1e6, 3e3), (1e5, 1e4) N/mm^3 agree to 3e-6; plain penalty
with the same values differs by up to 7e-4 (elastic slip k_T^-1 softens the stuck stack).
"""

import numpy as np
import pytest

from analytic.specimen import Specimen
from fem.path import LoadPath, solve_cycle
from fem.settings import SolverSettings
from meshes import Resolution, build_stack

WS = (0.2, 0.35)


@pytest.fixture(scope="module")
def stack4():
    s = Specimen(n_layers=4, span=40.0, overhang=10.0, pressure=0.0068, friction=0.55)
    return build_stack(s, Resolution(element_length=1.0))


def _loads(stack, **settings):
    path = LoadPath(stack, SolverSettings(max_increment=0.05, initial_increment=0.05, **settings))
    path.pressurise()
    out = []
    for w in WS:
        path.advance(w, "load")
        out.append(path.F)
    return np.array(out)


def test_augmented_lagrangian_removes_the_penalty_dependence(stack4):
    al_a = _loads(stack4, k_normal=1e6, k_tangent=1e4, augmented_lagrangian=True, al_tolerance=1e-4)
    al_b = _loads(stack4, k_normal=1e5, k_tangent=3e3, augmented_lagrangian=True, al_tolerance=1e-4)
    pen_a = _loads(stack4, k_normal=1e6, k_tangent=1e4)
    pen_b = _loads(stack4, k_normal=1e5, k_tangent=3e3)
    spread_al = np.max(np.abs(al_a - al_b) / al_a)
    spread_pen = np.max(np.abs(pen_a - pen_b) / pen_a)
    assert spread_al < 2e-5, spread_al
    assert spread_pen > 10 * spread_al  # the plain penalty curve does move
    # and the AL curve is the stiff-penalty limit: the penalty error shrinks towards it
    assert np.max(np.abs(pen_a - al_a) / al_a) < np.max(np.abs(pen_b - al_a) / al_a)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["mesh", "penalty"])
def test_dissipated_energy_converges(kind):
    """Cycle 0 -> 0.6 mm -> unload (n = 4): D under mesh or penalty refinement."""
    s = Specimen(n_layers=4, span=40.0, overhang=10.0, pressure=0.0068, friction=0.55)
    settings = SolverSettings(initial_increment=0.03, max_increment=0.03)
    D = []
    if kind == "mesh":
        for h in (2.0, 1.0, 0.5):
            r = solve_cycle(build_stack(s, Resolution(element_length=h)), settings, 0.6)
            D.append(r.dissipation[-1])
    else:
        stack = build_stack(s, Resolution(element_length=1.0))
        for kt in (1e3, 1e4, 1e5):
            r = solve_cycle(stack, settings.with_(k_tangent=kt, k_normal=100 * kt), 0.6)
            D.append(r.dissipation[-1])
    d1, d2 = abs(D[1] - D[0]), abs(D[2] - D[1])
    print(kind, D, d1, d2)
    assert d2 < d1  # the differences shrink
    assert d2 < 0.01 * D[2]
