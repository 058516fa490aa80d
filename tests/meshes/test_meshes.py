"""Tests of meshes/: bodies, interface node pairs, tag measures, grading, cache, CLI, MPI."""

from __future__ import annotations

import dataclasses
import functools
import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import dolfinx.cpp.mesh
import numpy as np
import pytest
import scipy.sparse
import ufl
from dolfinx import fem
from dolfinx.io import XDMFFile
from mpi4py import MPI
from scipy.sparse.csgraph import connected_components

from analytic.specimen import Specimen
from layerjam import dolfinx_compat
from meshes import MeshError, Resolution, StackMesh, build_stack, tags
from meshes.cli import main as mesh_cli
from meshes.grading import graded_division, x_nodes, x_segments
from meshes.interfaces import facet_nodes, interface_dof_pairs, interface_pairs, tagged_nodes
from meshes.io import cache_key, cached_stack, read_stack, write_mesh
from meshes.summary import mesh_summary

REPO = Path(__file__).resolve().parents[2]
PYTHON = sys.executable
SPAN = 8.0
COARSE = Resolution(element_length=1.0, refinement_radius=1.5)


def _r(**changes: object) -> Resolution:
    return dataclasses.replace(COARSE, **changes)


# (n_layers, overhang, resolution): several n and L_h, both orders, half and full models.
CASES = {
    "n1-Lh2": (1, 2.0, COARSE),
    "n2-Lh0": (2, 0.0, COARSE),
    "n3-Lh0.5-q1-2perlayer": (3, 0.5, _r(order=1, elements_per_layer=2)),
    "n4-Lh3-full": (4, 3.0, _r(full_model=True)),
}


def specimen(n: int, overhang: float) -> Specimen:
    return Specimen(n_layers=n, thickness=0.1, span=SPAN, overhang=overhang)


@functools.cache
def built(case: str) -> StackMesh:
    n, overhang, resolution = CASES[case]
    return build_stack(specimen(n, overhang), resolution, MPI.COMM_WORLD)


@pytest.fixture(params=sorted(CASES))
def stack(request: pytest.FixtureRequest) -> StackMesh:
    return built(request.param)


def x_extent(stack: StackMesh) -> tuple[float, float]:
    end = 0.5 * stack.specimen.span + stack.specimen.overhang
    return (-end if stack.resolution.full_model else 0.0), end


def global_sum(comm: MPI.Comm, value: float) -> float:
    return comm.allreduce(value, op=MPI.SUM)


def measure(stack: StackMesh, kind: str, tag: int) -> float:
    mesh = stack.mesh
    if kind == "dx":
        m = ufl.Measure("dx", domain=mesh, subdomain_data=stack.cell_tags)
    else:
        m = ufl.Measure("ds", domain=mesh, subdomain_data=stack.facet_tags)
    one = fem.Constant(mesh, 1.0)
    return global_sum(mesh.comm, fem.assemble_scalar(fem.form(one * m(tag))))


# --- bodies and interfaces ---------------------------------------------------------------


def test_number_of_bodies_equals_number_of_layers(stack: StackMesh) -> None:
    """Cells connected through shared nodes form exactly n bodies, one per layer tag."""
    n_cells = stack.mesh.topology.index_map(2).size_local
    dofmap = dolfinx_compat.geometry_dofmap(stack.mesh)[:n_cells]
    rows = np.repeat(np.arange(n_cells), dofmap.shape[1])
    cols = dofmap.ravel()
    incidence = scipy.sparse.csr_matrix((np.ones(len(rows)), (rows, cols)))
    count, body = connected_components(incidence @ incidence.T, directed=False)
    assert count == stack.specimen.n_layers
    layer_of_cell = np.empty(n_cells, dtype=np.int32)
    layer_of_cell[stack.cell_tags.indices] = stack.cell_tags.values
    for b in range(count):
        assert len(np.unique(layer_of_cell[body == b])) == 1
    assert len(stack.cell_tags.indices) == n_cells  # every cell has a layer tag


def test_every_interface_node_has_exactly_one_coincident_partner(stack: StackMesh) -> None:
    """Coincident nodes exist only across interfaces, and there in pairs (no merging)."""
    x = stack.mesh.geometry.x
    _, inverse, counts = np.unique(
        np.round(x / stack.specimen.thickness, 9), axis=0, return_inverse=True, return_counts=True
    )
    multiplicity = counts[inverse.ravel()]
    assert set(np.unique(multiplicity)) <= {1, 2}
    on_interface = np.zeros(len(x), dtype=bool)
    for k in range(stack.specimen.n_layers - 1):
        for tag in (tags.interface_lower(k), tags.interface_upper(k)):
            on_interface[tagged_nodes(stack, tag)] = True
    np.testing.assert_array_equal(multiplicity == 2, on_interface)


def test_interface_sides_match_one_to_one(stack: StackMesh) -> None:
    """Per interface: same node coordinates on both sides, disjoint node sets, all nodes."""
    mesh = stack.mesh
    n_x = len(x_nodes(stack.specimen, stack.resolution)) - 1
    per_side = n_x * stack.resolution.order + 1
    for k in range(stack.specimen.n_layers - 1):
        sides = []
        for tag in (tags.interface_lower(k), tags.interface_upper(k)):
            facets = stack.facet_tags.find(tag)
            assert len(facets) == n_x
            vertices = dolfinx_compat.incident_entities(mesh, facets, 1, 0)
            vertex_nodes = dolfinx_compat.entities_to_geometry(mesh, 0, vertices)
            all_nodes = np.unique(facet_nodes(mesh, facets))
            assert set(vertex_nodes.ravel()) <= set(all_nodes)
            assert len(all_nodes) == per_side
            sides.append(all_nodes)
        lower, upper = sides
        assert not set(lower) & set(upper)
        pair_lower, pair_upper = interface_pairs(stack, k)
        assert set(pair_lower) == set(lower) and set(pair_upper) == set(upper)
        np.testing.assert_array_equal(mesh.geometry.x[pair_lower], mesh.geometry.x[pair_upper])
        assert np.all(mesh.geometry.x[lower, 1] == (k + 1) * stack.specimen.thickness)


@pytest.mark.parametrize("degree", [1, 2])
def test_interface_dof_pairs_of_a_vector_space(stack: StackMesh, degree: int) -> None:
    space = dolfinx_compat.vector_space(stack.mesh, degree)
    coordinates = space.tabulate_dof_coordinates()
    n_x = len(x_nodes(stack.specimen, stack.resolution)) - 1
    for k in range(stack.specimen.n_layers - 1):
        lower, upper = interface_dof_pairs(space, stack, k)
        assert len(lower) == len(upper) == degree * n_x + 1
        assert not set(lower) & set(upper)
        # dof coordinates are pushed forward through each cell: equal up to round-off
        np.testing.assert_allclose(coordinates[lower], coordinates[upper], rtol=0, atol=1e-13)
        assert np.all(np.diff(coordinates[lower, 0]) > 0)


# --- measures of the tags ----------------------------------------------------------------


def test_tag_areas_and_lengths_equal_the_geometry(stack: StackMesh) -> None:
    sp = stack.specimen
    x0, x1 = x_extent(stack)
    length, n, h = x1 - x0, sp.n_layers, sp.thickness
    for k in range(n):
        assert measure(stack, "dx", tags.layer(k)) == pytest.approx(h * length, rel=1e-12)
    for k in range(n - 1):
        assert measure(stack, "ds", tags.interface_lower(k)) == pytest.approx(length, rel=1e-12)
        assert measure(stack, "ds", tags.interface_upper(k)) == pytest.approx(length, rel=1e-12)
    assert measure(stack, "ds", tags.TOP) == pytest.approx(length, rel=1e-12)
    assert measure(stack, "ds", tags.BOTTOM) == pytest.approx(length, rel=1e-12)
    ends = 2 if stack.resolution.full_model else 1
    assert measure(stack, "ds", tags.FREE_END) == pytest.approx(ends * n * h, rel=1e-12)
    symmetry = 0.0 if stack.resolution.full_model else n * h
    assert measure(stack, "ds", tags.SYMMETRY) == pytest.approx(symmetry, abs=1e-14)
    total_area = global_sum(
        stack.mesh.comm, fem.assemble_scalar(fem.form(1.0 * ufl.dx(stack.mesh)))
    )
    assert total_area == pytest.approx(n * h * length, rel=1e-12)


def test_exactly_the_boundary_facets_are_tagged(stack: StackMesh) -> None:
    mesh = stack.mesh
    mesh.topology.create_connectivity(1, 2)
    boundary = dolfinx.mesh.exterior_facet_indices(mesh.topology)
    np.testing.assert_array_equal(np.sort(stack.facet_tags.indices), np.sort(boundary))
    n = stack.specimen.n_layers
    perimeter = global_sum(mesh.comm, fem.assemble_scalar(fem.form(1.0 * ufl.ds(mesh))))
    x0, x1 = x_extent(stack)
    assert perimeter == pytest.approx(n * 2 * ((x1 - x0) + stack.specimen.thickness), rel=1e-12)


# --- nodes: support, load point, grading -------------------------------------------------


def test_support_and_load_point_are_nodes_of_the_right_layers(stack: StackMesh) -> None:
    sp = stack.specimen
    assert stack.support_point == (0.5 * sp.span, 0.0)
    assert stack.load_point == (0.0, sp.n_layers * sp.thickness)
    x = stack.mesh.geometry.x[:, :2]
    points = [(stack.support_point, tags.BOTTOM), (stack.load_point, tags.TOP)]
    if stack.resolution.full_model:
        points.append(((-0.5 * sp.span, 0.0), tags.BOTTOM))
    for point, tag in points:
        matches = np.flatnonzero(np.all(x == np.array(point), axis=1))
        assert len(matches) == 1, point
        assert matches[0] in tagged_nodes(stack, tag)


def test_x_divisions_are_the_grading_in_every_layer(stack: StackMesh) -> None:
    sp, res = stack.specimen, stack.resolution
    expected = x_nodes(sp, res)
    x = stack.mesh.geometry.x
    n_vertices = stack.mesh.topology.index_map(0).size_local
    vertices = np.arange(n_vertices, dtype=np.int32)
    vertex_nodes = dolfinx_compat.entities_to_geometry(stack.mesh, 0, vertices)
    on_bottom = vertex_nodes.ravel()[x[vertex_nodes.ravel(), 1] == 0.0]
    vertex_x = np.unique(x[on_bottom, 0])  # (inside a layer x can differ by round-off)
    # gmsh integrates the progression numerically: its nodes match the formula to ~1e-9.
    np.testing.assert_allclose(vertex_x, expected, rtol=0, atol=1e-7 * sp.span)
    h = sp.thickness
    reference = np.unique(x[x[:, 1] == 0.0, 0])  # bottom row of layer 0
    assert len(reference) == res.order * (len(expected) - 1) + 1
    for k in range(1, sp.n_layers + 1):  # rows at y = k h: top of layer k-1, bottom of layer k
        row = x[np.abs(x[:, 1] - k * h) < 1e-9 * h]
        assert len(row) == len(reference) * (1 if k == sp.n_layers else 2)
        np.testing.assert_array_equal(np.unique(row[:, 0]), reference)
    sizes = np.diff(expected)
    assert sizes.max() <= res.element_length * (1 + 1e-9)
    for centre in (0.0, 0.5 * sp.span):
        i = int(np.argmin(np.abs(expected - centre)))
        assert expected[i] == centre
        neighbours = sizes[max(i - 1, 0) : i + 1]
        assert neighbours.max() <= res.fine_length * (1 + 1e-9)


@pytest.mark.parametrize(
    "overhang, radius, full",
    [
        (0.0, 1.5, False),
        (1e-3, 1.5, False),
        (40.0, 5.0, False),
        (0.5, 3.0, True),
        (2.0, 0.0, False),
        (2.0, 100.0, True),
        (0.0, 2.0, True),
    ],
)
def test_grading_is_robust(overhang: float, radius: float, full: bool) -> None:
    """Small or zero overhang, overlapping zones, no zones: contiguous, bounded, exact centres."""
    sp = Specimen(n_layers=2, span=SPAN, overhang=overhang)
    res = Resolution(element_length=1.0, refinement_radius=radius, full_model=full)
    segments = x_segments(sp, res)
    for a, b in zip(segments, segments[1:], strict=False):
        assert a.x1 == pytest.approx(b.x0, abs=1e-15)
    nodes = x_nodes(sp, res)
    assert np.all(np.diff(nodes) > 0)
    assert nodes[-1] == 0.5 * SPAN + overhang
    assert nodes[0] == (-(0.5 * SPAN + overhang) if full else 0.0)
    assert np.diff(nodes).max() <= 1.0 + 1e-9
    for centre in (0.0, 0.5 * SPAN):
        assert centre in nodes
        if radius > 0:
            i = int(np.flatnonzero(nodes == centre)[0])
            sizes = np.diff(nodes)[max(i - 1, 0) : i + 1]
            assert sizes.max() <= 0.25 * (1 + 1e-9)


try:
    from hypothesis import given, settings
    from hypothesis import strategies as st
except ImportError:  # pragma: no cover - hypothesis is a dev dependency
    given = None

if given is not None:

    @settings(max_examples=150, deadline=None)
    @given(
        span=st.floats(0.5, 200.0),
        overhang=st.one_of(st.just(0.0), st.floats(1e-6, 100.0)),  # the specimen's range
        coarse_fraction=st.floats(0.01, 1.0),
        fine_fraction=st.floats(0.05, 1.0),
        radius=st.floats(0.0, 50.0),
        full=st.booleans(),
    )
    def test_grading_invariants(
        span: float,
        overhang: float,
        coarse_fraction: float,
        fine_fraction: float,
        radius: float,
        full: bool,
    ) -> None:
        """Any geometry: exact ends and centres, sizes <= element_length, fine at centres."""
        end = 0.5 * span + overhang
        coarse = coarse_fraction * end
        fine = fine_fraction * coarse
        sp = Specimen(n_layers=1, span=span, overhang=overhang)
        res = Resolution(
            element_length=coarse, refined_length=fine, refinement_radius=radius, full_model=full
        )
        nodes = x_nodes(sp, res)
        sizes = np.diff(nodes)
        assert nodes[0] == (-end if full else 0.0) and nodes[-1] == end
        assert sizes.min() > 0 and sizes.max() <= coarse * (1 + 1e-6)
        assert len(nodes) < 100 + 10 * (nodes[-1] - nodes[0]) / fine
        for centre in (0.0, 0.5 * span):
            i = int(np.flatnonzero(nodes == centre)[0])
            if radius > 0:
                assert sizes[max(i - 1, 0) : i + 1].max() <= fine * (1 + 1e-6)


def test_graded_division_grows_from_fine_to_at_most_coarse() -> None:
    n, q = graded_division(5.0, 0.25, 1.0)
    sizes = 0.25 * q ** np.arange(n)
    assert sizes.sum() == pytest.approx(5.0)
    assert sizes[-1] <= 1.0 + 1e-9 and q > 1
    assert graded_division(0.3, 0.25, 1.0) == (2, 1.0)  # short piece: uniform, <= fine
    assert graded_division(3.0, 1.0, 1.0) == (3, 1.0)


# --- element type, determinism, summary --------------------------------------------------


def test_cells_are_quadrilaterals_of_the_requested_order(stack: StackMesh) -> None:
    mesh = stack.mesh
    assert mesh.topology.cell_type == dolfinx.mesh.CellType.quadrilateral
    assert dolfinx_compat.coordinate_element(mesh).degree == stack.resolution.order
    assert dolfinx_compat.geometry_dofmap(mesh).shape[1] == (stack.resolution.order + 1) ** 2


def test_building_is_deterministic() -> None:
    a = build_stack(specimen(3, 1.0), COARSE)
    b = build_stack(specimen(3, 1.0), COARSE)
    np.testing.assert_array_equal(a.mesh.geometry.x, b.mesh.geometry.x)
    np.testing.assert_array_equal(
        dolfinx_compat.geometry_dofmap(a.mesh), dolfinx_compat.geometry_dofmap(b.mesh)
    )
    for ta, tb in ((a.cell_tags, b.cell_tags), (a.facet_tags, b.facet_tags)):
        np.testing.assert_array_equal(ta.indices, tb.indices)
        np.testing.assert_array_equal(ta.values, tb.values)


def test_summary_counts(stack: StackMesh) -> None:
    sp, res = stack.specimen, stack.resolution
    n_x = len(x_nodes(sp, res)) - 1
    n, t, p = sp.n_layers, res.elements_per_layer, res.order
    summary = mesh_summary(stack)
    assert summary["cells"] == n * n_x * t
    assert summary["nodes"] == n * (p * n_x + 1) * (p * t + 1)
    assert summary["dofs_vector_q2"] == 2 * n * (2 * n_x + 1) * (2 * t + 1)
    assert summary["cells_per_tag"] == {f"layer_{k}": n_x * t for k in range(n)}
    assert summary["elements_along_x"] == n_x
    assert summary["element_length_max"] <= res.element_length * (1 + 1e-9)
    facets = summary["facets_per_tag"]
    assert facets["top"] == facets["bottom"] == n_x
    assert facets["free_end"] == n * t * (2 if res.full_model else 1)
    assert facets.get("symmetry", 0) == (0 if res.full_model else n * t)
    assert all(facets[f"interface_upper_{k}"] == n_x for k in range(n - 1))


# --- files: cache, XDMF, msh groups, PNG -------------------------------------------------


def test_cache_builds_once_and_reuses(tmp_path: Path) -> None:
    sp, res = specimen(2, 1.0), COARSE
    first = cached_stack(sp, res, tmp_path, MPI.COMM_WORLD)
    folder = tmp_path / cache_key(sp, res)
    files = sorted(p.name for p in folder.iterdir())
    assert files == ["meta.json", "stack.h5", "stack.msh", "stack.xdmf"]
    mtimes = {p.name: p.stat().st_mtime_ns for p in folder.iterdir()}
    second = cached_stack(sp, res, tmp_path, MPI.COMM_WORLD)
    assert {p.name: p.stat().st_mtime_ns for p in folder.iterdir()} == mtimes
    assert sorted(p.name for p in tmp_path.iterdir()) == [folder.name]  # no temp left over
    np.testing.assert_array_equal(first.mesh.geometry.x, second.mesh.geometry.x)
    np.testing.assert_array_equal(first.facet_tags.values, second.facet_tags.values)
    assert second.specimen == sp and second.resolution == res
    # The key follows the mesh's parameters only.
    assert cache_key(sp.with_(friction=0.2, pressure=0.01), res) == cache_key(sp, res)
    assert cache_key(sp.with_(overhang=1.5), res) != cache_key(sp, res)
    assert cache_key(sp, _r(order=1)) != cache_key(sp, res)
    assert cache_key(sp, _r(refined_length=0.25)) == cache_key(sp, res)  # the default, explicit


def test_a_cached_mesh_of_another_schema_is_meshed_again(tmp_path: Path, capsys) -> None:
    """meta.json of another schema version (or of none): ``read_stack`` refuses it naming the
    file and both versions, ``cached_stack`` says so and builds the mesh again."""
    from meshes.io import META, SCHEMA
    from meshes.resolution import MeshError

    sp, res = specimen(2, 1.0), COARSE
    cached_stack(sp, res, tmp_path, MPI.COMM_WORLD)
    meta = tmp_path / cache_key(sp, res) / META
    data = json.loads(meta.read_text())
    assert data["schema"] == SCHEMA
    for record, shown in (({**data, "schema": SCHEMA + 1}, SCHEMA + 1), ({}, "none")):
        meta.write_text(json.dumps(record))
        with pytest.raises(MeshError, match=f"{meta}: damaged, not used: schema {shown}"):
            read_stack(meta.parent)
        capsys.readouterr()
        again = cached_stack(sp, res, tmp_path, MPI.COMM_WORLD)
        said = capsys.readouterr().err
        if MPI.COMM_WORLD.rank == 0:
            assert f"{meta}: damaged, not used: schema {shown}, expected {SCHEMA}" in said
        assert json.loads(meta.read_text()) == data and again.specimen == sp


def test_written_files_read_back(tmp_path: Path) -> None:
    stack = built("n2-Lh0")
    write_mesh(stack, tmp_path / "out")
    again = read_stack(tmp_path / "out")
    assert again.specimen.n_layers == 2
    assert cache_key(again.specimen, again.resolution) == cache_key(
        stack.specimen, stack.resolution
    )
    np.testing.assert_array_equal(again.mesh.geometry.x, stack.mesh.geometry.x)
    with XDMFFile(MPI.COMM_WORLD, str(tmp_path / "out" / "stack.xdmf"), "r") as xdmf:
        mesh = xdmf.read_mesh(name="stack")
        mesh.topology.create_connectivity(1, 2)
        cell_tags = xdmf.read_meshtags(mesh, name="cell_tags")
        facet_tags = xdmf.read_meshtags(mesh, name="facet_tags")
    assert mesh.topology.index_map(2).size_global == stack.mesh.topology.index_map(2).size_global
    assert sorted(np.unique(cell_tags.values)) == [tags.layer(0), tags.layer(1)]
    assert len(facet_tags.values) == len(stack.facet_tags.values)


def test_msh_has_named_physical_groups_including_points(tmp_path: Path) -> None:
    import gmsh

    from meshes.gmsh_model import gmsh_context

    write_mesh(specimen(2, 1.0), tmp_path, _r(full_model=True))
    with gmsh_context("check"):
        gmsh.merge(str(tmp_path / "stack.msh"))
        groups = {
            (d, t): gmsh.model.getPhysicalName(d, t) for d, t in gmsh.model.getPhysicalGroups()
        }
        support_nodes = gmsh.model.mesh.getNodesForPhysicalGroup(0, tags.SUPPORT)[1]
        load_nodes = gmsh.model.mesh.getNodesForPhysicalGroup(0, tags.LOAD)[1]
    assert groups[(0, tags.SUPPORT)] == "support" and groups[(0, tags.LOAD)] == "load"
    assert groups[(2, tags.layer(1))] == "layer_1"
    assert groups[(1, tags.interface_upper(0))] == "interface_upper_0"
    assert (1, tags.SYMMETRY) not in groups
    np.testing.assert_array_equal(
        np.sort(support_nodes.reshape(-1, 3)[:, 0]), [-0.5 * SPAN, 0.5 * SPAN]
    )
    np.testing.assert_array_equal(load_nodes.reshape(-1, 3)[0], [0.0, 0.2, 0.0])


def test_png_is_written(tmp_path: Path) -> None:
    from meshes.plot import plot_mesh

    png = tmp_path / "stack.png"
    plot_mesh(built("n4-Lh3-full"), png)
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_the_mesh_picture_has_axes_in_mm_supports_load_point_and_layers() -> None:
    """Axes in mm (y stretched, said so), both supports of a full model at x = -+L/2 under the
    stack, the load point at its node, a legend naming every layer from the top."""
    import matplotlib.pyplot as plt

    from meshes.plot import mesh_figure

    stack = built("n4-Lh3-full")
    fig = mesh_figure(stack, exaggerate_y=10.0)
    try:
        (ax,) = fig.axes
        assert ax.get_xlabel().startswith("x [mm]") and ax.get_ylabel() == "y [mm], drawn x 10"
        (supports,) = [ln for ln in ax.get_lines() if ln.get_label() == "support"]
        np.testing.assert_allclose(sorted(supports.get_xdata()), [-0.5 * SPAN, 0.5 * SPAN])
        assert all(y < 0 for y in supports.get_ydata())
        (load,) = [t for t in ax.texts if t.get_text() == "load point"]
        assert load.xy == stack.load_point
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        n = stack.specimen.n_layers
        assert labels[1:] == ["layer 1 (top)"] + [f"layer {i}" for i in range(2, n)] + [
            f"layer {n} (bottom)"
        ]
        assert "symmetry edge (half model)" not in labels  # a full model has none
        (cells,) = ax.collections
        assert len(cells.get_paths()) == stack.mesh.topology.index_map(2).size_local
    finally:
        plt.close(fig)


@pytest.mark.parametrize("configuration", ["cantilever-tip", "cantilever-uniform"])
def test_the_cantilever_picture_draws_its_clamp_and_load(configuration: str) -> None:
    """A cantilever's mesh (the half model, its symmetry edge the clamp): a hatched clamp at
    x = 0 over the whole stack, no support or symmetry edge, and its load: an arrow at the top
    layer's tip node, or arrows along the whole top face."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    from meshes.plot import mesh_figure

    stack = built("n2-Lh0")
    height = stack.specimen.stack_thickness
    tip = 0.5 * SPAN
    fig = mesh_figure(stack, exaggerate_y=10.0, configuration=configuration)
    try:
        (ax,) = fig.axes
        assert ax.get_xlabel() == "x [mm] (0: clamp)"
        (clamp,) = [p for p in ax.patches if isinstance(p, Rectangle)]
        assert clamp.get_label().startswith("clamp") and clamp.get_hatch()
        assert clamp.get_x() + clamp.get_width() == pytest.approx(0.0)
        assert clamp.get_y() < 0.0 and clamp.get_y() + clamp.get_height() > height
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert labels[0].startswith("clamp") and "support" not in labels
        assert "symmetry edge (half model)" not in labels and not ax.get_lines()
        arrows = [t for t in ax.texts if getattr(t, "arrow_patch", None) is not None]
        heads = sorted(t.xy for t in arrows)
        if configuration == "cantilever-tip":
            assert heads == [(tip, height)] and arrows[0].get_text() == "tip load"
        else:
            assert len(heads) > 3 and heads[-1] == pytest.approx((tip, height))
            assert all(y == pytest.approx(height) for _, y in heads)
        assert "cantilever" in ax.get_title() and f"length {tip:g} mm" in ax.get_title()
    finally:
        plt.close(fig)


def test_the_mesh_picture_refuses_an_unknown_configuration() -> None:
    from meshes.plot import mesh_figure

    with pytest.raises(ValueError, match="configuration"):
        mesh_figure(built("n2-Lh0"), configuration="four-point")


# --- errors ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"elements_per_layer": 0}, "elements_per_layer"),
        ({"elements_per_layer": 1.5}, "elements_per_layer"),
        ({"element_length": 0.0}, "element_length"),
        ({"element_length": float("nan")}, "element_length"),
        ({"refined_length": -1.0}, "refined_length"),
        ({"refined_length": 2.0}, "refined_length"),
        ({"order": 3}, "order"),
        ({"refinement_radius": -0.1}, "refinement_radius"),
        ({"full_model": "yes"}, "full_model"),
    ],
)
def test_bad_resolution_names_the_parameter(kwargs: dict, name: str) -> None:
    with pytest.raises(MeshError, match=name):
        Resolution(**kwargs)


def test_resolution_takes_numpy_scalars_and_normalises() -> None:
    res = Resolution(
        elements_per_layer=np.int64(2), element_length=1, refinement_radius=np.float32(1.5)
    )
    assert type(res.elements_per_layer) is int and type(res.element_length) is float
    assert res == _r(elements_per_layer=2)
    assert cache_key(specimen(1, 0.0), res) == cache_key(specimen(1, 0.0), _r(elements_per_layer=2))


def test_impossible_geometry_names_the_parameter() -> None:
    with pytest.raises(MeshError, match="element_length"):
        build_stack(specimen(2, 0.0), Resolution(element_length=SPAN))  # half model is L/2 long
    with pytest.raises(MeshError, match="n_layers"):
        build_stack(Specimen(n_layers=tags.MAX_LAYERS + 1), COARSE)
    assert isinstance(MeshError("x"), ValueError)


def test_a_failing_gmsh_model_raises_and_leaves_gmsh_usable() -> None:
    from meshes.stack import mesh_from_rank0

    def broken() -> None:
        raise RuntimeError("no geometry")

    with pytest.raises(RuntimeError, match="no geometry"):
        mesh_from_rank0(MPI.COMM_WORLD, broken)
    assert build_stack(specimen(1, 0.0), COARSE).mesh.topology.index_map(2).size_global > 0


# --- CLI ---------------------------------------------------------------------------------


def test_cli_writes_mesh_and_prints_size(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "mesh"
    argv = ["--preset", "paper-n8", "--n-layers", "2", "--span", "8", "--overhang", "1"]
    argv += ["--element-length", "1", "--refinement-radius", "1.5", "--out", str(out)]
    assert mesh_cli(argv) == 0
    printed = capsys.readouterr().out
    expected = mesh_summary(build_stack(specimen(2, 1.0), COARSE))
    assert f"{expected['dofs_vector_q2']} DOFs (vector Q2)" in printed
    assert f"along x: {expected['elements_along_x']} elements" in printed
    assert "interface_upper (each of 1) " in printed
    assert (out / "stack.msh").stat().st_size > 0 and (out / "stack.xdmf").exists()
    assert mesh_cli(argv + ["--elements-per-layer", "0"]) == 2
    assert "elements_per_layer" in capsys.readouterr().err


# --- MPI ---------------------------------------------------------------------------------

MPI_SCRIPT = textwrap.dedent(
    """
    import json, sys
    import numpy as np, ufl
    from dolfinx import fem
    from mpi4py import MPI
    from analytic.specimen import Specimen
    from meshes import build_stack, Resolution, tags
    from meshes.interfaces import tagged_nodes
    from meshes.io import cached_stack
    from meshes.summary import mesh_summary

    comm = MPI.COMM_WORLD
    sp = Specimen(n_layers=3, thickness=0.1, span=8.0, overhang=1.0)
    res = Resolution(element_length=1.0, refinement_radius=1.5)
    out = {}
    for how in ("build", "cache-write", "cache-read"):
        if how == "build":
            s = build_stack(sp, res, comm)
        else:
            s = cached_stack(sp, res, sys.argv[1], comm)
        dx = ufl.Measure("dx", domain=s.mesh, subdomain_data=s.cell_tags)
        ds = ufl.Measure("ds", domain=s.mesh, subdomain_data=s.facet_tags)
        one = fem.Constant(s.mesh, 1.0)
        def total(form):
            return comm.allreduce(fem.assemble_scalar(fem.form(form)), op=MPI.SUM)
        # Interface nodes, gathered by global geometry index: the two sides must match.
        imap = s.mesh.geometry.index_map()
        glob = imap.local_to_global(np.arange(imap.size_local + imap.num_ghosts, dtype=np.int32))
        sides = []
        for tag in (tags.interface_lower(1), tags.interface_upper(1)):
            nodes = tagged_nodes(s, tag)
            parts = comm.gather((glob[nodes], s.mesh.geometry.x[nodes]), root=0)
            if comm.rank == 0:
                ids = np.concatenate([p[0] for p in parts])
                xs = np.concatenate([p[1] for p in parts])
                _, first = np.unique(ids, return_index=True)
                sides.append((set(ids.tolist()), xs[first]))
        pairs_ok = None
        if comm.rank == 0:
            (ids_lo, x_lo), (ids_up, x_up) = sides
            key = lambda x: x[np.lexsort((x[:, 1], x[:, 0]))]
            pairs_ok = (not ids_lo & ids_up and len(ids_lo) == len(ids_up)
                        and bool(np.array_equal(key(x_lo), key(x_up))))
        summary = mesh_summary(s)
        out[how] = {
            "layer": [total(one * dx(tags.layer(k))) for k in range(3)],
            "interface": [total(one * ds(tags.interface_upper(k))) for k in range(2)],
            "free_end": total(one * ds(tags.FREE_END)),
            "cells": summary["cells"], "nodes": summary["nodes"],
            "dofs": summary["dofs_vector_q2"], "pairs_ok": pairs_ok,
            "local_cells": comm.allgather(s.mesh.topology.index_map(2).size_local),
        }
    if comm.rank == 0:
        print("RESULT " + json.dumps(out))
    """
)


@pytest.mark.mpi
def test_dolfinx_reads_the_mesh_on_two_ranks(tmp_path: Path) -> None:
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        pytest.skip("mpirun not found")
    script = tmp_path / "two_ranks.py"
    script.write_text(MPI_SCRIPT)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    command = [mpirun, "-n", "2", "--oversubscribe", PYTHON, str(script), str(tmp_path / "cache")]
    done = subprocess.run(command, capture_output=True, text=True, env=env, timeout=120, cwd=REPO)
    assert done.returncode == 0, done.stderr[-3000:]
    line = next(x for x in done.stdout.splitlines() if x.startswith("RESULT "))
    results = json.loads(line[len("RESULT ") :])
    serial = mesh_summary(build_stack(specimen(3, 1.0), COARSE, MPI.COMM_SELF))
    length = 0.5 * SPAN + 1.0
    for how, r in results.items():
        assert r["layer"] == pytest.approx([0.1 * length] * 3, rel=1e-12), how
        assert r["interface"] == pytest.approx([length] * 2, rel=1e-12), how
        assert r["free_end"] == pytest.approx(0.3, rel=1e-12), how
        assert (r["cells"], r["nodes"], r["dofs"]) == (
            serial["cells"],
            serial["nodes"],
            serial["dofs_vector_q2"],
        ), how
        assert r["pairs_ok"], how
        assert len(r["local_cells"]) == 2 and min(r["local_cells"]) > 0, how


def test_a_failed_hdf5_write_is_one_line_not_a_crash(tmp_path):
    """DOLFINx 0.5 closes a failed HDF5 file again when the object goes, which crashed the
    process at exit: the write is an ``HDF5WriteError`` naming the file and the command ends
    at once, exit 1, after one line (HDF5 prints its own diagnostics before it)."""
    import subprocess
    import sys
    from pathlib import Path

    script = (
        "import sys; from pathlib import Path; from mpi4py import MPI\n"
        "from analytic.specimen import Specimen\n"
        "from meshes.io import xdmf_file\n"
        "from meshes.resolution import Resolution\n"
        "from meshes.stack import build_stack\n"
        "from verify.cli.guards import guarded\n"
        "def work():\n"
        "    stack = build_stack(Specimen(n_layers=4), Resolution(element_length=1.0),"
        " comm=MPI.COMM_SELF)\n"
        "    with xdmf_file(stack.mesh.comm, Path(sys.argv[1]) / 'x.xdmf') as xdmf:\n"
        "        xdmf.write_mesh(stack.mesh)\n"
        "    return 0\n"
        "sys.exit(guarded('test', work))\n"
    )

    def limit() -> None:
        import resource
        import signal

        resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)

    import os

    repo = Path(__file__).resolve().parents[2]
    # the limit is for the HDF5 file: PMIx and Open MPI 5 keep their shared memory out of it
    env = {**os.environ, "PYTHONPATH": str(repo), "PMIX_MCA_gds": "hash", "OMPI_MCA_btl": "self"}
    run = subprocess.run(
        [sys.executable, "-c", script, str(tmp_path)],
        preexec_fn=limit,
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    lines = run.stderr.splitlines()
    assert run.returncode == 1, run.stderr[-2000:]
    # one line: HDF5's own error stack (printed by some builds) is held back; DOLFINx's words
    # in the parentheses differ by release ("... HDF5 dataset." in 0.5, "... file." in 0.11)
    assert len(lines) == 1, run.stderr[-2000:]
    assert lines[0].startswith(
        f"layerjam test: error: cannot write {tmp_path / 'x.h5'}: Input/output error: HDF5 "
        "could not write it (Failed to close HDF5 "
    ), lines[0]
