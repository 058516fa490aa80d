"""The test configuration seam: three-point bending's dofs, load scale and span; lazy imports."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from fem.configuration import BoundaryDofs, ThreePointBending, nearest_node


def test_three_point_bending_holds_symmetry_and_support_and_drives_the_load_point(stack4):
    from fem.problem import StackProblem

    P = StackProblem(stack4)
    spec = stack4.specimen
    B = P.boundary
    x = P.coords
    held_nodes, held_comp = B.held // 2, B.held % 2
    sym = held_comp == 0
    # u_x held on the symmetry edge x = 0 of every layer, u_y at the one support node
    assert np.allclose(x[held_nodes[sym], 0], 0.0)
    assert np.unique(np.round(x[held_nodes[sym], 1] / spec.thickness, 6)).size >= spec.n_layers
    assert np.count_nonzero(~sym) == 1
    np.testing.assert_allclose(x[held_nodes[~sym][0]], (0.5 * spec.span, 0.0), atol=1e-12)
    # the driven dof is u_y of the top layer's node at the centre
    assert B.driven % 2 == 1
    np.testing.assert_allclose(x[B.driven // 2], (0.0, spec.n_layers * spec.thickness), atol=1e-12)
    assert B.all()[-1] == B.driven and B.values(-0.3)[-1] == -0.3
    assert not np.any(B.values(-0.3)[:-1])
    assert P.configuration.force_scale == 2.0 * spec.width


def test_a_second_configuration_is_a_second_class(stack4):
    """The path drives whatever dof a configuration names, and reports its force scale."""
    from fem.path import LoadPath

    base = ThreePointBending(stack4.specimen)

    class Doubled:
        name = "doubled"
        force_scale = 2.0 * base.force_scale

        def boundary_dofs(self, V, coords, facet_tags) -> BoundaryDofs:
            return base.boundary_dofs(V, coords, facet_tags)

        def span_mask(self, x: np.ndarray) -> np.ndarray:
            return base.span_mask(x)

        def fixture_contact(self, V, coords, facet_tags, degree) -> None:
            return None

        def loading_nose(self, V, coords, facet_tags, degree) -> None:
            return None

    a = LoadPath(stack4)
    b = LoadPath(stack4, configuration=Doubled())
    for path in (a, b):
        path.pressurise()
        path.advance(0.05, "load")
    assert b.F == pytest.approx(2.0 * a.F, rel=1e-12)


def test_span_mask_counts_the_pairs_between_load_point_and_support():
    from analytic.specimen import Specimen

    c = ThreePointBending(Specimen(span=100.0, overhang=40.0))
    x = np.array([0.0, 49.9, 50.0, 50.1, 90.0])
    assert c.span_mask(x).tolist() == [True, True, True, False, False]


def test_nearest_node_refuses_a_point_without_a_node():
    x = np.array([[0.0, 0.0], [1.0, 0.0]])
    assert nearest_node(x, (1.0, 0.0), 1e-9) == 1
    with pytest.raises(ValueError, match="no node at"):
        nearest_node(x, (0.5, 0.0), 1e-9)


def test_the_pure_numpy_parts_load_without_dolfinx():
    code = (
        "import sys, fem, fem.settings, fem.interface, fem.contact, fem.penalty, fem.laws, "
        "fem.configuration\n"
        "heavy = [m for m in ('dolfinx', 'petsc4py', 'ufl', 'gmsh') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
        "assert fem.SolverSettings is fem.settings.SolverSettings\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_the_package_exports_what_it_lists():
    import fem

    assert sorted(fem.__all__) == sorted(fem._EXPORTS)
    for name in fem.__all__:
        assert getattr(fem, name) is not None
    with pytest.raises(AttributeError):
        fem.no_such_thing  # noqa: B018
