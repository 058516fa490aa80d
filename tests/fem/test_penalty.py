"""The dissipated energy converges under mesh and penalty refinement (slow)."""

import pytest

from analytic.specimen import Specimen
from fem.path import solve_cycle
from fem.settings import SolverSettings
from meshes import Resolution, build_stack


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["mesh", "penalty"])
def test_dissipated_energy_converges(kind):
    """Cycle 0 -> 0.6 mm -> unload (n = 4): D under mesh or penalty refinement."""
    s = Specimen(n_layers=4, span=40.0, overhang=10.0, pressure=0.0068, friction=0.55)
    settings = SolverSettings.from_flat(initial_increment=0.03, max_increment=0.03)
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
