"""A run's ParaView series seen with pyvista: the deformed layers, the interfaces coloured by a
field on one scale for all steps, the load point and the support, the case in the title.

``read_series`` reads what a folder holds: a run of ``layerjam solve`` (``stack.pvd`` and
``run.json``, ``fem.paraview``; every file checked against run.json's sha256s first,
``fem.checksums``), a ``verify`` case (the report's ``cases/<name>/case.json``
names the FE folder; a solved case's files are in its ``fe/``) or a stored reference
(``reference/<case>/``: the interface fields at w_max and the record, no displacement: its
frame is the undeformed stack, rebuilt from the specimen, under the fields at w_max).
``show`` opens a window with a slider over the steps (the whole cycle, in step order);
``write_png`` and ``write_movie`` (GIF) render off-screen (OSMesa without a display,
``meshes.plot.quiet_vtk``). pyvista (extra "viz") is imported inside the functions.
"""

from __future__ import annotations

import csv
import json
import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fem.checksums import FILES, RunRecordError, check_files
from fem.fields import STATUS, read_fields_csv
from fem.output import RUN_RECORD, read_run
from fem.paraview import PHASE_CODES, SERIES, VTK_LINE

# field -> (scalar-bar title with its unit, colour map)
FIELDS = {
    "slip_mm": ("slip (upper - lower side) [mm]", "coolwarm"),
    "traction_ratio": ("traction ratio t_T / (mu p_N) [-]", "coolwarm"),
    "status": ("status (0 stick, 1 slip, 2 open)", "viridis"),
    "pressure_MPa": ("contact pressure [MPa]", "viridis"),
}
PHASES = {code: name for name, code in PHASE_CODES.items()}
WINDOW = (1400, 700)  # [px]
# the scalar bar's place in the window (fractions from the lower left): the tests look there
SCALAR_BAR = {"position_x": 0.25, "position_y": 0.05, "width": 0.5, "height": 0.08}
REFERENCE_FIELDS = "slip_fields_wmax.csv.gz"


class ViewError(ValueError):
    """What a folder lacks for a view, or a step it does not hold (one line, naming it)."""


@dataclass(frozen=True)
class Frame:
    """One step to show: the layers' cells and the interface lines (pyvista grids on the
    reference points, with ``displacement_mm`` where the step has one, and the fields)."""

    step: int
    phase: str
    w: float  # [mm]
    F: float  # [N]
    layers: (
        Any  # pyvista.UnstructuredGrid, point data "displacement_mm" (or none), "layer_from_top"
    )
    interfaces: Any  # pyvista.UnstructuredGrid of line cells with the interface fields


@dataclass(frozen=True)
class Series:
    """The steps of one run to show, in step order, and what the title says of the case."""

    source: Path
    case: str
    specimen: dict[str, Any]
    frames: tuple[Frame, ...]
    deformed: bool  # False: a reference's undeformed stack (it keeps no displacement)

    @property
    def steps(self) -> list[int]:
        return [f.step for f in self.frames]


# --- reading ---------------------------------------------------------------------------


def read_series(folder: str | os.PathLike[str]) -> Series:
    """The series of a run folder, a verify case folder or a reference folder; ``ViewError``
    naming what is missing otherwise."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ViewError(f"RUN_OR_REFERENCE_DIR: {folder} is not a folder")
    case_json = folder / "case.json"
    if not (folder / SERIES).exists() and case_json.exists():  # a report's case folder
        fe_output = json.loads(case_json.read_text()).get("fe_output")
        # relative to the case folder (an absolute path of an older record stays as it is)
        run = (folder.resolve() / fe_output).resolve() if fe_output else None
        if run is None or not run.is_dir():
            raise ViewError(f"{case_json}: its FE folder (fe_output) {fe_output} is missing")
        return read_series(run)
    if _is_run(folder / "fe"):  # a verify cache entry: the run is in fe/
        return _with_case(read_run_series(folder / "fe"), folder)
    if _is_run(folder):
        return read_run_series(folder)
    if (folder / "fe_record.json").exists() and (folder / REFERENCE_FIELDS).exists():
        return read_reference_series(folder)
    if list(folder.glob("stack_*.pvd")):
        raise ViewError(
            f"{folder}: the series is stack_load.pvd/stack_unload.pvd (by w, written before "
            f"{SERIES}); solve it again to view it"
        )
    raise ViewError(
        f"{folder} holds no {SERIES} (a run of layerjam solve), fe/{SERIES} (a verify case), "
        f"case.json (a report's case) or fe_record.json + {REFERENCE_FIELDS} (a reference)"
    )


def _is_run(folder: Path) -> bool:
    """Whether ``folder`` holds (what is left of) a run: its series or its record."""
    return (folder / SERIES).exists() or (folder / RUN_RECORD).exists()


def _with_case(series: Series, folder: Path) -> Series:
    record = folder / "fe_record.json"
    case = folder.name
    if record.exists():
        case = json.loads(record.read_text()).get("provenance", {}).get("case", case)
    return Series(series.source, case, series.specimen, series.frames, series.deformed)


def read_run_series(folder: str | os.PathLike[str]) -> Series:
    """``stack.pvd`` and its VTUs (step, phase, w and F from each VTU's field data) and the
    specimen from ``run.json``, once ``run.json`` vouches for the folder: its own content and
    the sha256 of every file it lists (``fem.checksums``); ``ViewError`` naming the file that
    is missing, not listed or changed."""
    import pyvista

    folder = Path(folder)
    try:
        record = read_run(folder, reads=None)  # every file the run wrote, checked
        files = record[FILES]
        if SERIES not in files:
            raise ViewError(f"{folder}: the run kept no displacement: it wrote no {SERIES}")
        names = [str(e.get("file")) for e in ET.parse(folder / SERIES).getroot().iter("DataSet")]
        check_files(folder, record, names)  # each VTU the series names: listed, checked
    except (RunRecordError, ET.ParseError) as err:
        raise ViewError(str(err)) from None
    frames = []
    for name in names:
        path = folder / name
        grid = pyvista.read(path)
        fd = grid.field_data
        if "w_mm" not in fd:
            raise ViewError(f"{path} has no field data w_mm, F_N (written before they were)")
        lines = np.asarray(grid.celltypes) == VTK_LINE
        frames.append(
            Frame(
                step=int(fd["step"][0]),
                phase=PHASES[int(fd["phase"][0])],
                w=float(fd["w_mm"][0]),
                F=float(fd["F_N"][0]),
                layers=grid.extract_cells(~lines),
                interfaces=grid.extract_cells(lines),
            )
        )
    if not frames:
        raise ViewError(f"{folder / SERIES} lists no step")
    return Series(folder, folder.name, record["specimen"], tuple(frames), deformed=True)


def read_reference_series(folder: str | os.PathLike[str]) -> Series:
    """A stored reference: its interface fields at w_max on the **undeformed** stack, rebuilt
    from the specimen (layers of thickness h on the half model, 0 <= x <= L/2 + overhang;
    interface j at y = (n - j) h, its pairs at their reference x). The reference keeps no
    displacement, so nothing is deformed; step, w and F are the curve's row at w_max."""
    import pyvista

    folder = Path(folder)
    record = json.loads((folder / "fe_record.json").read_text())
    spec = record["provenance"]["specimen"]
    n, h = int(spec["n_layers"]), float(spec["thickness"])
    length = 0.5 * float(spec["span"]) + float(spec["overhang"])
    with open(folder / "fe_curve.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    w = np.array([float(r["w_mm"]) for r in rows])
    step = int(np.argmax(w))
    table = read_fields_csv(folder / REFERENCE_FIELDS)
    x = np.unique(np.round(table["x_mm"], 9))
    x = x[(x >= 0) & (x <= length)] if x.size > 1 else np.array([0.0, length])
    # the layers: one row of quads per layer on the pairs' abscissas
    X, Y = np.meshgrid(x, h * np.arange(n + 1))
    points = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    m = x.size
    quads = [
        [r * m + i, r * m + i + 1, (r + 1) * m + i + 1, (r + 1) * m + i]
        for r in range(n)
        for i in range(m - 1)
    ]
    layer = np.repeat(n - np.arange(n), m - 1).astype(np.int32)  # from the top
    layers = pyvista.UnstructuredGrid(
        np.column_stack([np.full(len(quads), 4), quads]).ravel(),
        np.full(len(quads), pyvista.CellType.QUAD, dtype=np.uint8),
        points,
    )
    layers.cell_data["layer_from_top"] = layer
    # the interfaces: the pairs in x order per j, joined
    j_all = table["interface_from_top"].astype(int)
    pts: list[np.ndarray] = []
    segs: list[list[int]] = []
    values: dict[str, list[np.ndarray]] = {name: [] for name in FIELDS}
    for j in sorted(set(j_all.tolist())):
        idx = np.flatnonzero(j_all == j)
        idx = idx[np.argsort(table["x_mm"][idx])]
        start = int(sum(p.shape[0] for p in pts))
        pts.append(np.column_stack([table["x_mm"][idx], np.full(idx.size, (n - j) * h)]))
        segs += [[2, start + i, start + i + 1] for i in range(idx.size - 1)]
        for name in FIELDS:
            values[name].append(table[name][idx])
    line_points = np.column_stack([np.concatenate(pts), np.zeros(sum(len(p) for p in pts))])
    interfaces = pyvista.UnstructuredGrid(
        np.asarray(segs).ravel(), np.full(len(segs), VTK_LINE, dtype=np.uint8), line_points
    )
    for name in FIELDS:
        interfaces.point_data[name] = np.concatenate(values[name])
    frame = Frame(step, "load", float(w[step]), float(rows[step]["F_N"]), layers, interfaces)
    case = record["provenance"].get("case", folder.name)
    return Series(folder, case, spec, (frame,), deformed=False)


# --- choosing and scaling --------------------------------------------------------------


def frame_index(series: Series, step: int | None = None, w: float | None = None) -> int:
    """The frame of ``step``, or the one whose w is nearest ``w`` [mm] (the first of equally
    near ones), or the last; ``ViewError`` naming --step and the steps held otherwise."""
    if step is not None:
        if step not in series.steps:
            raise ViewError(f"--step {step}: {series.source} holds steps {_ranges(series.steps)}")
        return series.steps.index(step)
    if w is not None:
        return int(np.argmin([abs(f.w - w) for f in series.frames]))
    return len(series.frames) - 1


def field_range(series: Series, field: str) -> tuple[float, float]:
    """The colour scale of ``field`` shared by all frames: +-max|.| for the signed fields,
    [-1, 1] for the traction ratio, the three states for status, [0, max] for the pressure."""
    if field == "status":
        return (0.0, float(max(STATUS)))
    if field == "traction_ratio":
        return (-1.0, 1.0)
    peak = max(_peak(f.interfaces, field) for f in series.frames)
    peak = peak if peak > 0 else 1e-12
    return (-peak, peak) if field == "slip_mm" else (0.0, peak)


def _peak(grid: Any, field: str) -> float:
    if field not in grid.point_data or grid.n_points == 0:
        return 0.0
    v = np.abs(np.asarray(grid.point_data[field], dtype=float))
    v = v[np.isfinite(v)]
    return float(v.max()) if v.size else 0.0


def thickness_scale(series: Series) -> float:
    """How much thicker the layers are drawn: the stack a quarter as tall as it is long."""
    s = series.specimen
    length = 0.5 * float(s["span"]) + float(s["overhang"])
    return max(1.0, 0.25 * length / (int(s["n_layers"]) * float(s["thickness"])))


# --- drawing ---------------------------------------------------------------------------


def title(series: Series, frame: Frame, exaggeration: float) -> str:
    s = series.specimen
    shape = (
        f"displacement x {exaggeration:g}"
        if series.deformed
        else "undeformed (the reference keeps no displacement)"
    )
    return (
        f"{series.case}: n = {s['n_layers']}, p = {float(s['pressure']):g} MPa, "
        f"mu = {float(s['friction']):g}\n"
        f"step {frame.step} ({frame.phase}): w = {frame.w:.4g} mm, F = {frame.F:.4g} N\n"
        f"layers drawn {thickness_scale(series):.3g} x thicker, {shape}"
    )


def _drawn(grid: Any, thick: float, exaggeration: float) -> Any:
    """A copy of ``grid`` at its drawn position: (x + X u_x, s y + X u_y)."""
    out = grid.copy()
    pts = np.array(out.points, dtype=float)
    if "displacement_mm" in out.point_data:
        u = np.asarray(out.point_data["displacement_mm"], dtype=float)
        pts[:, 1] = thick * pts[:, 1] + exaggeration * u[:, 1]
        pts[:, 0] += exaggeration * u[:, 0]
    else:
        pts[:, 1] *= thick
    out.points = pts
    return out


def draw(plotter: Any, series: Series, index: int, field: str, exaggeration: float = 1.0) -> None:
    """Draw frame ``index`` into ``plotter`` (named actors: drawing again replaces them)."""
    import pyvista

    frame = series.frames[index]
    thick = thickness_scale(series)
    layers = _drawn(frame.layers, thick, exaggeration)
    shade = (np.asarray(layers.cell_data["layer_from_top"]) % 2).astype(float)
    layers.cell_data["shade"] = shade
    plotter.add_mesh(
        layers,
        scalars="shade",
        cmap=["#c8c8c8", "#ececec"],
        clim=(0, 1),
        show_scalar_bar=False,
        name="layers",
        lighting=False,
    )
    lines = frame.interfaces
    if lines.n_cells and field in lines.point_data:
        lines = _drawn(lines, thick, exaggeration)
        lines.points[:, 2] = 0.01  # above the layers
        values = np.asarray(lines.point_data[field], dtype=float)
        lines.point_data[field] = values
        bar = {"title": FIELDS[field][0], "n_labels": 5, "fmt": "%.3g", **SCALAR_BAR}
        annotations = {}
        if field == "status":
            bar |= {"n_labels": 0}
            annotations = {float(k): v for k, v in STATUS.items()}
        plotter.add_mesh(
            lines,
            scalars=field,
            cmap=FIELDS[field][1],
            clim=field_range(series, field),
            line_width=4,
            scalar_bar_args=bar,
            n_colors=3 if field == "status" else 256,
            annotations=annotations,
            name="interfaces",
            lighting=False,
        )
    # the load point (x = 0, on top) and the support (x = L/2, at the bottom)
    s = series.specimen
    top = layers.points[
        np.argmax(np.where(np.abs(frame.layers.points[:, 0]) < 1e-9, layers.points[:, 1], -np.inf))
    ]
    support = np.array([0.5 * float(s["span"]), 0.0, 0.02])
    near = np.argmin(np.linalg.norm(frame.layers.points[:, :2] - support[:2], axis=1))
    support[:2] = layers.points[near, :2]
    marks = pyvista.PolyData(np.array([[top[0], top[1], 0.02], support]))
    plotter.add_point_labels(
        marks,
        ["load point F", "support"],
        point_color="#b00020",
        point_size=14,
        render_points_as_spheres=True,
        font_size=14,
        text_color="#b00020",
        shape_opacity=0.0,
        always_visible=True,
        name="marks",
    )
    plotter.add_text(
        title(series, frame, exaggeration),
        font_size=11,
        name="title",
        position="upper_left",
        color="black",
    )


def vtk_after_dolfinx(loaded: Sequence[str]) -> bool:
    """Whether pyvista would load (or was loaded) after DOLFINx, ``loaded`` the modules in the
    order of their import (``sys.modules``'s): VTK 9.7's wheel after Debian 12's DOLFINx 0.5
    libraries aborts the process on any scalar bar (std::bad_alloc in vtkScalarBarActor);
    loaded before them, it renders."""
    if "dolfinx" not in loaded:
        return False
    return "pyvista" not in loaded or loaded.index("dolfinx") < loaded.index("pyvista")


def _plotter(off_screen: bool) -> Any:
    import sys

    from meshes.plot import quiet_vtk

    if vtk_after_dolfinx(list(sys.modules)):
        raise RuntimeError("import pyvista before DOLFINx to render in the same process")
    quiet_vtk()
    import pyvista

    plotter = pyvista.Plotter(off_screen=off_screen, window_size=list(WINDOW))
    plotter.set_background("white")
    return plotter


def _camera_on_the_largest_deflection(
    plotter: Any, series: Series, field: str, exaggeration: float
) -> None:
    """The camera framing the frame of largest |w| (drawn, then the camera set): every
    frame of a movie or of the slider stays in view."""
    widest = int(np.argmax([abs(f.w) for f in series.frames]))
    draw(plotter, series, widest, field, exaggeration)
    _frame_camera(plotter)


def _frame_camera(plotter: Any) -> None:
    # pyvista 0.49 types view_xy through a decorator that mypy reads as needing ``self``
    plotter.view_xy()  # type: ignore[call-arg]
    plotter.enable_parallel_projection()
    plotter.camera.tight(padding=0.05, adjust_render_window=False)
    # room for the title above and the scalar bar below the stack
    camera = plotter.camera
    camera.parallel_scale = 1.5 * camera.parallel_scale
    dy = 0.12 * camera.parallel_scale
    fx, fy, fz = camera.focal_point
    px, py, pz = camera.position
    camera.focal_point, camera.position = (fx, fy - dy, fz), (px, py - dy, pz)


def write_png(
    series: Series,
    png: str | os.PathLike[str],
    field: str = "slip_mm",
    index: int = -1,
    exaggeration: float = 1.0,
) -> Path:
    """Frame ``index`` rendered off-screen into ``png``."""
    plotter = _plotter(off_screen=True)
    draw(plotter, series, index % len(series.frames), field, exaggeration)
    _frame_camera(plotter)
    plotter.screenshot(str(png))
    plotter.close()
    return Path(png)


def write_movie(
    series: Series,
    gif: str | os.PathLike[str],
    field: str = "slip_mm",
    exaggeration: float = 1.0,
    seconds_per_frame: float = 0.25,
) -> Path:
    """Every frame in step order, off-screen, as an animated GIF (Pillow, matplotlib's)."""
    from PIL import Image

    plotter = _plotter(off_screen=True)
    images = []
    _camera_on_the_largest_deflection(plotter, series, field, exaggeration)
    for i in range(len(series.frames)):
        draw(plotter, series, i, field, exaggeration)
        images.append(Image.fromarray(plotter.screenshot(return_img=True)))
    plotter.close()
    images[0].save(
        str(gif),
        save_all=True,
        append_images=images[1:],
        duration=int(1000 * seconds_per_frame),
        loop=0,
    )
    return Path(gif)


def show(
    series: Series, field: str = "slip_mm", index: int = -1, exaggeration: float = 1.0
) -> None:
    """A window with the frame ``index`` and a slider over all steps (the cycle in order)."""
    plotter = _plotter(off_screen=False)
    start = index % len(series.frames)
    _camera_on_the_largest_deflection(plotter, series, field, exaggeration)
    draw(plotter, series, start, field, exaggeration)
    if len(series.frames) > 1:
        plotter.add_slider_widget(
            lambda value: draw(plotter, series, int(round(value)), field, exaggeration),
            rng=[0, len(series.frames) - 1],
            value=start,
            title="frame (loading, then unloading)",
            fmt="%.0f",
            pointa=(0.1, 0.92),
            pointb=(0.6, 0.92),
        )
    plotter.show()


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _ranges(steps: Sequence[int]) -> str:
    if len(steps) > 8:
        return f"{', '.join(map(str, steps[:4]))}, ..., {', '.join(map(str, steps[-3:]))}"
    return ", ".join(map(str, steps))
