"""A picture of a stack mesh (matplotlib): layers coloured and named, axes in mm with the
thickness exaggerated, the load point, the supports and the symmetry edge marked; for the
cantilever (``analytic.configurations``) the clamp at x = 0 and its tip or uniform load."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from analytic.configurations import CANTILEVER_LOADS, THREE_POINT, check_configuration
from layerjam import dolfinx_compat
from meshes import tags
from meshes.stack import StackMesh


def default_exaggeration(stack: StackMesh) -> float:
    """y scale that makes the stack about a quarter as tall as it is long (at least 1)."""
    length = float(np.ptp(stack.mesh.geometry.x[:, 0]))
    return max(1.0, 0.25 * length / stack.specimen.stack_thickness)


def layer_of_cells(stack: StackMesh) -> np.ndarray:
    """Each local cell's layer counted from the top, i = 1 .. n (layer 1 carries the load).

    Parameters
    ----------
    stack
        The stack mesh (cells tagged ``meshes.tags.layer(k)``, k = 0 at the bottom).

    Returns
    -------
    np.ndarray
        One int per cell of this process (0 for an untagged cell).
    """
    mesh = stack.mesh
    n = stack.specimen.n_layers
    layer = np.zeros(mesh.topology.index_map(mesh.topology.dim).size_local, dtype=np.int32)
    owned = stack.cell_tags.indices < len(layer)
    k = stack.cell_tags.values[owned] - tags.layer(0)
    layer[stack.cell_tags.indices[owned]] = n - k
    return layer


def mesh_figure(
    stack: StackMesh,
    exaggerate_y: float | None = None,
    width: float = 12.0,
    configuration: str = THREE_POINT,
) -> Any:
    """The mesh as a matplotlib figure: cells by layer (a legend, layers counted from the top),
    axes in mm with y stretched, and the boundary conditions of ``configuration``: three-point
    bending's load point, supports and, on a half model, symmetry edge; the cantilever's clamp
    at x = 0 (every layer's root held, ``fem.cantilever``) and its tip or uniform load.

    Parameters
    ----------
    stack
        The stack mesh (this process's part).
    exaggerate_y
        Factor on y (the stack is thin); None: ``default_exaggeration``.
    width
        The figure's width [inch].
    configuration
        ``analytic.configurations.CONFIGURATIONS``: ``"three-point"`` or a cantilever's
        (``ValueError`` for another name).

    Returns
    -------
    Any
        The ``matplotlib.figure.Figure``, not yet saved.
    """
    check_configuration(configuration, "configuration")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection
    from matplotlib.patches import Patch

    spec = stack.specimen
    scale = default_exaggeration(stack) if exaggerate_y is None else float(exaggerate_y)
    topology, cell_types, geometry = dolfinx_compat.vtk_mesh(stack.mesh, stack.mesh.topology.dim)
    cells = np.asarray(topology).reshape(len(cell_types), -1)[:, 1:5]  # the corners, CCW
    xy = np.asarray(geometry, dtype=float)[:, :2]
    layer = layer_of_cells(stack)[: len(cells)]
    colours = plt.get_cmap("tab20")
    fig, ax = plt.subplots(figsize=(width, max(2.5, width * 0.32)), dpi=110)
    ax.add_collection(
        PolyCollection(
            xy[cells],
            facecolors=[colours((i - 1) % 20) for i in layer],
            edgecolors="0.25",
            linewidths=0.25,
        )
    )
    ax.set_aspect(scale)
    ax.autoscale_view()
    x_min, x_max = float(xy[:, 0].min()), float(xy[:, 0].max())
    height = spec.stack_thickness
    margin = 0.05 if configuration in CANTILEVER_LOADS else 0.02  # room for the clamp
    if configuration in CANTILEVER_LOADS:
        _draw_cantilever(ax, stack, CANTILEVER_LOADS[configuration], (x_min, x_max))
    else:
        _draw_three_point(ax, stack, x_min)
    ax.set_xlim(x_min - margin * (x_max - x_min), x_max + 0.02 * (x_max - x_min))
    ax.set_ylim(-0.2 * height, 1.5 * height)
    origin = "clamp" if configuration in CANTILEVER_LOADS else "load point"
    ax.set_xlabel(f"x [mm] (0: {origin})")
    ax.set_ylabel(f"y [mm], drawn x {scale:.3g}")
    ax.set_title(
        f"{_geometry(stack, configuration)}: {len(cells)} cells, order {stack.resolution.order}",
        fontsize=9,
    )
    keys = [
        Patch(color=colours((i - 1) % 20), label=f"layer {i}") for i in range(1, spec.n_layers + 1)
    ]
    keys[0].set_label("layer 1 (top)")
    keys[-1].set_label(f"layer {spec.n_layers} (bottom)")
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(
        handles=handles + keys,
        fontsize=7,
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        ncol=1 + (spec.n_layers + 1) // 12,
    )
    fig.tight_layout()
    return fig


def _geometry(stack: StackMesh, configuration: str) -> str:
    """The title's specimen: layers, and the span and overhang or the cantilever's length."""
    spec = stack.specimen
    layers = f"{spec.n_layers} layers of {spec.thickness:g} mm"
    if configuration in CANTILEVER_LOADS:
        length = 0.5 * spec.span + spec.overhang
        return f"cantilever, {layers}, length {length:g} mm, {CANTILEVER_LOADS[configuration]} load"
    return f"{layers}, span {spec.span:g} mm, overhang {spec.overhang:g} mm"


def _draw_three_point(ax: Any, stack: StackMesh, x_min: float) -> None:
    """Three-point bending: the load point's arrow, the supports under the stack and, on a
    half model (x >= 0), the symmetry edge."""
    height = stack.specimen.stack_thickness
    lx, ly = stack.load_point
    ax.annotate(
        "load point",
        xy=(lx, ly),
        xytext=(lx, ly + 0.4 * height),
        ha="left",
        fontsize=8,
        arrowprops={"arrowstyle": "-|>", "color": "k", "lw": 1.5, "relpos": (0.0, 0.0)},
    )
    sx, sy = stack.support_point
    supports = [sx] + ([-sx] if x_min < -0.5 * sx else [])
    ax.plot(supports, [sy - 0.06 * height] * len(supports), "k^", ms=10, label="support")
    if x_min > -1e-9:
        ax.axvline(0.0, color="k", ls="--", lw=1.0, label="symmetry edge (half model)")


def _draw_cantilever(ax: Any, stack: StackMesh, load: str, x_range: tuple[float, float]) -> None:
    """The cantilever (the half model's mesh, ``fem.cantilever``): a hatched clamp left of
    x = 0 over the stack's height (every layer's root held) and the load, an arrow at the top
    layer's tip node or arrows along the top face."""
    from matplotlib.patches import Rectangle

    height = stack.specimen.stack_thickness
    x_min, x_max = x_range
    depth = 0.03 * (x_max - x_min)
    ax.add_patch(
        Rectangle(
            (-depth, -0.1 * height),
            depth,
            1.2 * height,
            facecolor="0.85",
            edgecolor="k",
            hatch="///",
            lw=1.0,
            label="clamp (u = 0, every layer)",
        )
    )
    arrow = {"arrowstyle": "-|>", "color": "k", "lw": 1.5, "relpos": (1.0, 0.0)}
    if load == "tip":
        ax.annotate(
            "tip load",
            xy=(x_max, height),
            xytext=(x_max, 1.4 * height),
            ha="right",
            fontsize=8,
            arrowprops=arrow,
        )
        return
    for x in np.linspace(0.0, x_max, 9)[1:]:
        ax.annotate("", xy=(x, height), xytext=(x, 1.4 * height), arrowprops=arrow)
    ax.text(
        0.5 * x_max,
        1.42 * height,
        "uniform load on the top face",
        ha="center",
        va="bottom",
        fontsize=8,
    )


def plot_mesh(
    stack: StackMesh,
    png_path: str | os.PathLike[str],
    exaggerate_y: float | None = None,
    window_size: tuple[int, int] = (1600, 600),
    configuration: str = THREE_POINT,
) -> None:
    """Write a PNG of this process's part of the mesh (serial: the whole mesh): ``mesh_figure``.

    Parameters
    ----------
    stack
        The stack mesh; cells coloured by their layer.
    png_path
        The PNG written (atomically).
    exaggerate_y
        Factor on y (the stack is thin); None: ``default_exaggeration``.
    window_size
        Image width in pixels (the height follows the figure's layout).
    configuration
        Three-point bending (supports, load point) or a cantilever's (clamp, load).
    """
    from analytic.files import atomic_path

    fig = mesh_figure(stack, exaggerate_y, window_size[0] / 110, configuration)
    try:
        with atomic_path(png_path) as tmp:
            fig.savefig(tmp, format="png", bbox_inches="tight")
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)


def offscreen_window() -> str:
    """VTK's render window for a machine without a display: OSMesa (Mesa's software renderer,
    ``libosmesa6``) where it is installed, else EGL (Debian unstable's Mesa has no OSMesa; EGL
    renders surfaceless with llvmpipe)."""
    import ctypes.util

    return "vtkOSOpenGLRenderWindow" if ctypes.util.find_library("OSMesa") else "vtkEGLRenderWindow"


def quiet_vtk() -> None:
    """No X server: go straight to an off-screen window (else VTK first tries X and prints
    ``bad X server connection`` in ANSI colours); and VTK's warnings only with ``--verbose``
    (``verify.cli`` sets ``LAYERJAM_VERBOSE``)."""
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", offscreen_window())
    if not os.environ.get("LAYERJAM_VERBOSE"):
        from vtkmodules.vtkCommonCore import vtkLogger

        vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_ERROR)
