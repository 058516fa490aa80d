"""Writing a run: F-w curve (CSV), JSON record, interface fields (CSV), ParaView series, images.

One numbering in every file: interfaces **j = 1 .. n-1 counted from the top** (interface j lies
between layers j and j+1, layers i = 1 .. n from the top: layer 1 carries the load), as in the
analytical model's tables. The mesh numbers them k = 0 .. n-2 from the bottom (``meshes.tags``);
j = n - 1 - k.

Files written by ``write_result(result, folder)`` (each atomically, ``fem.files``; the files of
an earlier run in a reused folder are removed first, ``OUTPUT_PATTERNS``):

- ``curve.csv``: one row per converged step (pandas reads it): step, phase, w [mm], F [N]
  (total load, 2 x reaction x b), iterations, cuts, the relative residual the step was accepted
  at and the rule that accepted it ("rtol" or "stalled"), energies [N mm] and, per interface j,
  the share of its pairs between the supports that slip in the step (``slip_fraction_j{j}``);
- ``run.json``: parameters, mesh, solver settings, per step the iterations, cuts, accepted
  residual and rule, the accepted attempt's residual history and its stick/slip/open status
  changes per iteration (a crawl is visible there), wall time, timings, software versions;
- ``fields_step{i:04d}.csv``: per-pair interface fields along x at the kept steps
  (``FIELD_COLUMNS``): ``interface_from_top, x_mm, slip_mm, plastic_slip_mm, traction_ratio,
  pressure_MPa, gap_n_mm, status``; x is the pair's reference abscissa (x = 0 the load point,
  the half model), slip the tangential gap (upper minus lower side), traction_ratio
  t_T / (mu p_N) (|.| <= 1), status ``STATUS``: 0 stick, 1 slip, 2 open;
- ``stack_load.pvd``, ``stack_unload.pvd`` + ``vtu/step{i:04d}.vtu``: the ParaView series
  (pyvista and meshio read them), time = the deflection w [mm], one VTU per step the result
  holds a displacement for; per point ``displacement_mm``, and on interface nodes
  ``slip_mm``, ``plastic_slip_mm``, ``traction_ratio``, ``pressure_MPa``, ``status`` (NaN / -1
  elsewhere); per cell ``layer_from_top`` (quads, 0 on lines) and ``interface_from_top`` (one
  line cell per pair segment along each interface, 0 on quads). Loading and unloading are two
  series because both pass the same w;
- ``displacement.xdmf`` (+ ``.h5``): mesh and displacement at the same steps for DOLFINx users,
  time = w [mm] (meshio reads only one grid of it; use the PVD series);
- ``slip_step{i:04d}.png`` (``images=True``): the deformed stack with each interface coloured by
  |slip| on one colour scale for all steps of the run (stated in the colorbar), load point,
  support and overhang marked, and below it slip along x per interface (cf. the paper's Fig. 5b).
"""

from __future__ import annotations

import csv
import gzip
import io
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fem.files import (
    atomic_files,
    atomic_path,
    atomic_write_text,
    remove_outputs,
)
from fem.result import FEResult
from fem.versions import software_versions

# per-pair field (``ContactLaw.fields``) -> column of the field CSVs, with its unit
FIELD_COLUMNS = {
    "interface": "interface_from_top",
    "x": "x_mm",
    "slip": "slip_mm",
    "plastic_slip": "plastic_slip_mm",
    "traction_ratio": "traction_ratio",
    "pressure": "pressure_MPa",
    "gap_n": "gap_n_mm",
    "status": "status",
}
STATUS = {0: "stick", 1: "slip", 2: "open"}
# what a run writes into its folder; removed before a run writes into a reused folder
OUTPUT_PATTERNS = (
    "curve.csv",
    "run.json",
    "fields_step*.csv",
    "slip_step*.png",
    "displacement.xdmf",
    "displacement.h5",
    "stack_load.pvd",
    "stack_unload.pvd",
    "vtu/step*.vtu",
)


def interface_from_top(k: np.ndarray | int, n_interfaces: int) -> Any:
    """Interface j from the top (1 .. n-1) of the mesh's interface k from the bottom (0 .. n-2)."""
    return n_interfaces - np.asarray(k) if not isinstance(k, int) else n_interfaces - k


def n_interfaces(result: FEResult) -> int:
    return int(result.slip_fraction.shape[1])


def _csv_text(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    buf = io.StringIO()
    out = csv.writer(buf, lineterminator="\n")
    out.writerow(header)
    out.writerows(rows)
    return buf.getvalue()


def write_curve_csv(result: FEResult, path: str | os.PathLike[str]) -> None:
    n_int = n_interfaces(result)
    header = [
        "step",
        "phase",
        "w_mm",
        "F_N",
        "iterations",
        "cuts",
        "residual",
        "rule",
        "work_Nmm",
        "pressure_work_Nmm",
        "strain_energy_Nmm",
        "interface_energy_Nmm",
        "dissipation_Nmm",
    ] + [f"slip_fraction_j{j}" for j in range(1, n_int + 1)]
    energies = (
        result.work,
        result.pressure_work,
        result.strain_energy,
        result.interface_energy,
        result.dissipation,
    )
    rows = [
        [
            i,
            result.phase[i],
            repr(float(result.w[i])),
            repr(float(result.F[i])),
            int(result.iterations[i]),
            int(result.cuts[i]),
            repr(float(result.residual[i])),
            result.rule[i],
            *(repr(float(a[i])) for a in energies),
            # column j is the mesh's interface k = n_int - j
            *(repr(float(result.slip_fraction[i, n_int - j])) for j in range(1, n_int + 1)),
        ]
        for i in range(result.n_steps)
    ]
    atomic_write_text(path, _csv_text(header, rows))


def fields_table(fields: Mapping[str, np.ndarray], n_int: int) -> dict[str, np.ndarray]:
    """The per-pair fields under their CSV column names, interfaces from the top, sorted by
    interface (from the top) and x."""
    table = {FIELD_COLUMNS.get(k, k): np.asarray(v) for k, v in fields.items()}
    table["interface_from_top"] = interface_from_top(np.asarray(fields["interface"]), n_int)
    order = np.lexsort((table["x_mm"], table["interface_from_top"]))
    return {k: v[order] for k, v in table.items()}


def write_fields_csv(
    fields: Mapping[str, np.ndarray], path: str | os.PathLike[str], n_int: int | None = None
) -> None:
    """The per-pair fields of one step (``FIELD_COLUMNS``); ``n_int``: the number of
    interfaces (default: from the fields' largest interface index)."""
    n = int(np.max(fields["interface"])) + 1 if n_int is None else n_int
    table = fields_table(fields, n)
    keys = list(table)
    rows = [[_cell(table[k][i]) for k in keys] for i in range(len(table["x_mm"]))]
    atomic_write_text(path, _csv_text(keys, rows))


def read_fields_csv(path: str | os.PathLike[str]) -> dict[str, np.ndarray]:
    """A field CSV (``.csv`` or ``.csv.gz``) under the ``FIELD_COLUMNS`` names.

    Also reads the files written before the columns had units (``interface, x, slip, ...``
    with interfaces k from the bottom, e.g. the stored ``reference/*/slip_fields_wmax.csv.gz``):
    renamed, and ``interface_from_top`` computed from k (every interface is in such a file).
    """
    path = Path(path)
    opener: Any = gzip.open if path.suffix == ".gz" else open
    with opener(path, "rt", newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    columns = {name: np.array([float(r[c]) for r in data]) for c, name in enumerate(header)}
    if "interface_from_top" not in columns:  # the old names
        k = columns.pop("interface").astype(int)
        columns = {FIELD_COLUMNS.get(c, c): v for c, v in columns.items()}
        columns["interface_from_top"] = interface_from_top(k, int(k.max()) + 1 if k.size else 0)
    for name in ("interface_from_top", "status"):
        if name in columns:
            columns[name] = columns[name].astype(int)
    return columns


def run_record(result: FEResult) -> dict[str, Any]:
    stack = result.stack
    record: dict[str, Any] = {k: _jsonable(v) for k, v in result.metadata.items()}
    if stack is not None:
        record.setdefault("specimen", stack.specimen.as_dict())
        record["mesh"] = {
            "resolution": _jsonable(stack.resolution.__dict__),
            "cells": int(stack.mesh.topology.index_map(2).size_local),
            "nodes": int(stack.mesh.geometry.x.shape[0]),
        }
    record["numbering"] = (
        "interfaces j = 1 .. n-1 from the top (between layers j and j+1, layers from the top)"
    )
    record["steps"] = {
        "n": result.n_steps,
        "phase": list(map(str, result.phase)),
        "w_mm": result.w.tolist(),
        "F_N": result.F.tolist(),
        "iterations": result.iterations.tolist(),
        "cuts": result.cuts.tolist(),
        "residual": result.residual.tolist(),
        "rule": list(map(str, result.rule)),
        "residual_history": [list(h) for h in result.residual_history],
        "status_changes": [list(c) for c in result.status_changes],
    }
    it = result.iterations[1:]
    record["summary"] = {
        "F_max_N": float(result.F.max()),
        "w_residual_mm": float(result.w[-1]),
        "dissipation_Nmm": float(result.dissipation[-1]),
        "work_Nmm": float(result.work[-1]),
        "energy_balance_error_Nmm": float(np.abs(result.energy_balance_error()).max()),
        "newton_iterations_total": int(result.iterations.sum()),
        "newton_iterations_median": float(np.median(it)) if it.size else 0.0,
        "cuts_total": int(result.cuts.sum()),
    }
    record["software"] = software_versions()
    return record


def write_xdmf(result: FEResult, path: str | os.PathLike[str]) -> None:
    """Mesh and displacement at the steps the result holds one for (time = w [mm])."""
    from dolfinx import fem, io

    stack = result.stack
    mesh = stack.mesh
    V = fem.VectorFunctionSpace(mesh, ("CG", stack.resolution.order))
    u = fem.Function(V, name="displacement_mm")
    path = Path(path)
    with atomic_files(path.parent) as tmp:
        with io.XDMFFile(mesh.comm, str(tmp / path.name), "w") as xdmf:
            xdmf.write_mesh(mesh)
            for step, values in sorted(result.displacements.items()):
                u.x.array[:] = values
                xdmf.write_function(u, float(result.w[step]))


def nodal_slip(result: FEResult, step: int, n_nodes: int) -> np.ndarray:
    """|relative slip| of each interface node (both sides of a pair), 0 elsewhere."""
    out = np.zeros(n_nodes)
    if result.pair_nodes is None or step not in result.fields:
        return out
    lower, upper = result.pair_nodes
    s = np.abs(result.fields[step]["slip"])
    np.maximum.at(out, lower, s)
    np.maximum.at(out, upper, s)
    return out


# --- the stack's geometry for the series and the images --------------------------------


def stack_geometry(result: FEResult) -> dict[str, np.ndarray]:
    """Points (the displacement's dof coordinates), linear quads (the cells' corners, counter-
    clockwise), each cell's layer from the top, and per pair its lower/upper point."""
    from dolfinx import fem, plot

    stack = result.stack
    S = fem.FunctionSpace(stack.mesh, ("CG", stack.resolution.order))
    topology, cell_types, geometry = plot.create_vtk_mesh(S)
    n_cells = len(cell_types)
    cells = np.asarray(topology).reshape(n_cells, -1)[:, 1:5]
    n = stack.specimen.n_layers
    layer = np.zeros(n_cells, dtype=np.int32)
    tags = stack.cell_tags
    owned = tags.indices < n_cells
    layer[tags.indices[owned]] = n - (tags.values[owned] - 100)  # meshes.tags.layer(k) = 100 + k
    lower, upper = result.pair_nodes if result.pair_nodes is not None else (np.zeros(0, int),) * 2
    return {
        "points": np.asarray(geometry, dtype=float)[:, :2],
        "quads": cells.astype(np.int64),
        "layer_from_top": layer,
        "lower": np.asarray(lower, dtype=np.int64),
        "upper": np.asarray(upper, dtype=np.int64),
    }


def interface_segments(
    geometry: Mapping[str, np.ndarray], interface: np.ndarray, x: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per interface, consecutive pairs along x joined: (pair a, pair b, interface from top)."""
    a, b, j = [], [], []
    for value in np.unique(interface):
        idx = np.flatnonzero(interface == value)
        idx = idx[np.argsort(x[idx])]
        a.append(idx[:-1])
        b.append(idx[1:])
        j.append(np.full(idx.size - 1, value))
    if not a:
        return (np.zeros(0, int),) * 3
    return np.concatenate(a), np.concatenate(b), np.concatenate(j)


# --- ParaView series: one VTU per step, a PVD collection per phase --------------------------


def _data_array(name: str, values: np.ndarray, components: int = 1) -> str:
    kind = "Int32" if np.issubdtype(values.dtype, np.integer) else "Float64"
    if kind == "Int32":
        text = " ".join(map(str, values.astype(np.int64).ravel().tolist()))
    else:
        text = " ".join(format(v, ".10g") for v in values.astype(float).ravel().tolist())
    comps = f' NumberOfComponents="{components}"' if components > 1 else ""
    return f'<DataArray type="{kind}" Name="{name}"{comps} format="ascii">\n{text}\n</DataArray>\n'


def vtu_text(result: FEResult, step: int, geometry: Mapping[str, np.ndarray], n_int: int) -> str:
    """One step as a VTK XML unstructured grid (ASCII): reference points, displacement and
    interface fields at points, quads with their layer and one line per interface segment."""
    points = geometry["points"]
    n_pts = points.shape[0]
    u = np.asarray(result.displacements[step]).reshape(n_pts, 2)
    quads = geometry["quads"]
    fields = result.fields.get(step)
    point_data = [_data_array("displacement_mm", np.column_stack([u, np.zeros(n_pts)]), 3)]
    lines = np.zeros((0, 2), dtype=np.int64)
    line_j = np.zeros(0, dtype=np.int32)
    if fields is not None and geometry["lower"].size:
        table = {FIELD_COLUMNS[k]: np.asarray(v) for k, v in fields.items() if k in FIELD_COLUMNS}
        j = interface_from_top(np.asarray(fields["interface"]), n_int)
        for name in ("slip_mm", "plastic_slip_mm", "traction_ratio", "pressure_MPa", "status"):
            values = table[name]
            integer = name == "status"
            out = np.full(n_pts, -1 if integer else np.nan)
            out[geometry["lower"]] = values
            out[geometry["upper"]] = values
            point_data.append(_data_array(name, out.astype(np.int32) if integer else out))
        a, b, seg_j = interface_segments(geometry, j, np.asarray(fields["x"]))
        lines = np.column_stack([geometry["lower"][a], geometry["lower"][b]])
        line_j = seg_j.astype(np.int32)
    n_q, n_l = quads.shape[0], lines.shape[0]
    connectivity = np.concatenate([quads.ravel(), lines.ravel()])
    offsets = np.concatenate([4 * np.arange(1, n_q + 1), 4 * n_q + 2 * np.arange(1, n_l + 1)])
    types = np.concatenate([np.full(n_q, 9), np.full(n_l, 3)]).astype(np.int32)  # QUAD, LINE
    layer = np.concatenate([geometry["layer_from_top"], np.zeros(n_l, dtype=np.int32)])
    interface = np.concatenate([np.zeros(n_q, dtype=np.int32), line_j])
    pts3 = np.column_stack([points, np.zeros(n_pts)])
    return (
        '<?xml version="1.0"?>\n'
        '<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">\n'
        "<UnstructuredGrid>\n"
        f'<Piece NumberOfPoints="{n_pts}" NumberOfCells="{n_q + n_l}">\n'
        "<PointData>\n" + "".join(point_data) + "</PointData>\n"
        "<CellData>\n"
        + _data_array("layer_from_top", layer.astype(np.int32))
        + _data_array("interface_from_top", interface.astype(np.int32))
        + "</CellData>\n"
        "<Points>\n" + _data_array("reference_position_mm", pts3, 3) + "</Points>\n"
        "<Cells>\n"
        + _data_array("connectivity", connectivity.astype(np.int32))
        + _data_array("offsets", offsets.astype(np.int32))
        + _data_array("types", types)
        + "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n"
    )


def pvd_text(entries: Sequence[tuple[float, str]]) -> str:
    """A ParaView collection: (time, file relative to the PVD) per dataset."""
    rows = "".join(
        f'<DataSet timestep="{t!r}" group="" part="0" file="{name}"/>\n' for t, name in entries
    )
    return (
        '<?xml version="1.0"?>\n'
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
        f"<Collection>\n{rows}</Collection>\n</VTKFile>\n"
    )


def write_series(result: FEResult, folder: str | os.PathLike[str]) -> list[Path]:
    """``vtu/step{i:04d}.vtu`` for every step with a displacement and the two collections
    ``stack_load.pvd`` (vacuum and loading, and the peak) and ``stack_unload.pvd`` (the peak
    and unloading), time = w [mm]."""
    folder = Path(folder)
    geometry = stack_geometry(result)
    n_int = n_interfaces(result)
    steps = sorted(result.displacements)
    written = []
    for step in steps:
        vtu = folder / "vtu" / f"step{step:04d}.vtu"
        written.append(atomic_write_text(vtu, vtu_text(result, step, geometry, n_int)))
    phase = np.asarray(result.phase)
    load = [s for s in steps if phase[s] != "unload"]
    unload = [s for s in steps if phase[s] == "unload"]
    if unload and load:
        unload = [load[-1], *unload]
    for name, chosen in (("stack_load.pvd", load), ("stack_unload.pvd", unload)):
        if chosen:
            entries = [(float(result.w[s]), f"vtu/step{s:04d}.vtu") for s in chosen]
            written.append(atomic_write_text(folder / name, pvd_text(entries)))
    return written


# --- images ------------------------------------------------------------------------------

SLIP_CMAP = "viridis"


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def slip_scale(tables: Sequence[Mapping[str, np.ndarray]]) -> float:
    """The largest |slip| [mm] over the tables (one shared scale); a tiny floor for none."""
    peaks = [float(np.max(np.abs(t["slip_mm"]))) for t in tables if len(t["slip_mm"])]
    return max(max(peaks, default=0.0), 1e-12)


def draw_profiles(
    fig: Any,
    region: Any,
    table: Mapping[str, np.ndarray],
    vmax: float,
    span: float,
    overhang: float,
    xlim: tuple[float, float] | None = None,
) -> list[Any]:
    """Slip along x, one row per interface j (from the top, top row j = 1), rows on one
    scale +-``vmax`` [mm]; slipping pairs shaded orange, open ones grey; the load point
    (x = 0), the support (x = L/2) and the overhang marked."""
    j_all = np.asarray(table["interface_from_top"])
    js = sorted(set(j_all.tolist()))
    grid = region.subgridspec(max(len(js), 1), 1, hspace=0.0)
    axes: list[Any] = []
    x_end = span / 2 + overhang
    for row, j in enumerate(js):
        ax = fig.add_subplot(grid[row, 0], sharex=axes[0] if axes else None)
        m = j_all == j
        order = np.argsort(table["x_mm"][m])
        x = table["x_mm"][m][order]
        s = table["slip_mm"][m][order]
        status = table["status"][m][order] if "status" in table else np.zeros_like(x)
        lim = 1.15 * vmax
        ax.fill_between(
            x,
            -lim,
            lim,
            where=status == 1,
            color="#f4a261",
            alpha=0.45,
            lw=0,
            step="mid",
            label="slipping (status 1)",
        )
        ax.fill_between(
            x,
            -lim,
            lim,
            where=status == 2,
            color="0.6",
            alpha=0.5,
            lw=0,
            step="mid",
            label="open (status 2)",
        )
        ax.axvspan(span / 2, x_end, color="#a8c5e6", alpha=0.25, lw=0)
        ax.axhline(0.0, color="0.7", lw=0.5)
        ax.axvline(span / 2, color="#1d3557", lw=0.8, ls="--")
        ax.plot(x, s, "k-", lw=0.9)
        ax.set_ylim(-lim, lim)
        ax.set_xlim(*(xlim if xlim is not None else (0.0, x_end)))
        ax.set_yticks([])
        ax.set_ylabel(f"{j}", rotation=0, ha="right", va="center", fontsize=7, labelpad=4)
        if row < len(js) - 1:
            ax.tick_params(axis="x", labelbottom=False, length=0)
        axes.append(ax)
    if axes:
        top, bottom = axes[0], axes[-1]
        top.set_title(
            f"slip s_j(x) [mm] along each interface j (from the top), every row on one scale "
            f"-{vmax:.3g} .. +{vmax:.3g} mm; orange: slipping (status 1), grey: open (status 2)",
            fontsize=8,
            loc="left",
        )
        bottom.set_xlabel(
            "x [mm] (reference; 0: load point, half model); dashed: support x = L/2; "
            f"blue: overhang L_h = {overhang:g} mm",
            fontsize=8,
        )
        fig.text(
            0.012,
            0.5 * (region.get_position(fig).y0 + region.get_position(fig).y1),
            "interface j",
            rotation=90,
            va="center",
            fontsize=8,
        )
    return axes


def plot_slip_profiles(
    table: Mapping[str, np.ndarray],
    path: str | os.PathLike[str],
    span: float,
    overhang: float,
    vmax: float | None = None,
    title: str = "",
    scale_note: str = "",
) -> Path:
    """The stacked slip-along-x plot alone, from per-pair fields (``read_fields_csv``), e.g. of
    a stored ``slip_fields_wmax.csv.gz``; ``vmax`` [mm] the shared scale (default its own)."""
    plt = _pyplot()
    vmax = slip_scale([table]) if vmax is None else vmax
    n_int = len(set(np.asarray(table["interface_from_top"]).tolist()))
    fig = plt.figure(figsize=(10.0, 1.4 + 0.26 * n_int), dpi=110)
    region = fig.add_gridspec(
        1,
        1,
        left=0.06,
        right=0.98,
        top=1 - 0.75 / (1.4 + 0.26 * n_int),
        bottom=0.55 / (1.4 + 0.26 * n_int),
    )[0, 0]
    draw_profiles(fig, region, table, vmax, span, overhang)
    heading = title + (f"\n{scale_note}" if scale_note else "")
    if heading:
        fig.suptitle(heading, fontsize=9, x=0.06, ha="left", y=0.995, va="top")
    return _save_figure(fig, path)


def _save_figure(fig: Any, path: str | os.PathLike[str]) -> Path:
    plt = _pyplot()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return Path(path)


def plot_slip(
    result: FEResult,
    step: int,
    path: str | os.PathLike[str],
    exaggeration: float | None = None,
    window: tuple[float, float] | None = None,
    vmax: float | None = None,
    scale_note: str = "scale of this image",
    geometry: Mapping[str, np.ndarray] | None = None,
) -> Path:
    """The deformed stack, thickness x ``exaggeration`` (default 2 n), each interface coloured
    by |slip| on the scale 0 .. ``vmax`` [mm] (default: this step's largest), and below it the
    slip along x per interface (``draw_profiles``)."""
    from matplotlib.collections import LineCollection, PolyCollection

    plt = _pyplot()
    spec = result.stack.specimen
    n = spec.n_layers
    e = 2.0 * n if exaggeration is None else exaggeration
    geometry = stack_geometry(result) if geometry is None else geometry
    n_int = n_interfaces(result)
    fields = result.fields.get(step)
    table = fields_table(fields, n_int) if fields is not None else None
    vmax = (slip_scale([table]) if table is not None else 1e-12) if vmax is None else vmax
    ref = geometry["points"]
    u = np.asarray(result.displacements[step]).reshape(-1, 2)
    shown = np.column_stack([ref[:, 0] + u[:, 0], e * ref[:, 1] + u[:, 1]])

    # heights in inches: title, the stack, the gap, the rows of the profiles, the x label
    top_in, stack_in, gap_in, bottom_in = 0.45, 3.8, 0.75, 0.55
    rows_in = max(1.2, 0.3 * n_int)
    total = top_in + stack_in + gap_in + rows_in + bottom_in
    fig = plt.figure(figsize=(11.0, total), dpi=110)
    upper = fig.add_gridspec(
        1,
        2,
        width_ratios=[1.0, 0.018],
        left=0.06,
        right=0.92,
        top=1 - top_in / total,
        bottom=1 - (top_in + stack_in) / total,
        wspace=0.02,
    )
    lower_region = fig.add_gridspec(  # the same columns: the x axes line up
        1,
        2,
        width_ratios=[1.0, 0.018],
        left=0.06,
        right=0.92,
        top=(rows_in + bottom_in) / total,
        bottom=bottom_in / total,
        wspace=0.02,
    )[0, 0]
    ax = fig.add_subplot(upper[0, 0])
    cax = fig.add_subplot(upper[0, 1])
    quads = geometry["quads"]
    shade = np.where(geometry["layer_from_top"] % 2 == 0, "#d9d9d9", "#efefef")
    ax.add_collection(
        PolyCollection(shown[quads], facecolors=shade, edgecolors=shade, linewidths=0.3)
    )
    if fields is not None and geometry["lower"].size:
        j = interface_from_top(np.asarray(fields["interface"]), n_int)
        a, b, seg_j = interface_segments(geometry, j, np.asarray(fields["x"]))
        lower = geometry["lower"]
        segs = np.stack([shown[lower[a]], shown[lower[b]]], axis=1)
        s = np.abs(np.asarray(fields["slip"]))
        lc = LineCollection(segs, cmap=SLIP_CMAP, linewidths=max(0.8, 3.0 - 0.1 * n))
        lc.set_array(0.5 * (s[a] + s[b]))
        lc.set_clim(0.0, vmax)
        ax.add_collection(lc)
        for value in np.unique(seg_j):  # interface labels at the free end
            last = lower[b[seg_j == value]][np.argmax(ref[lower[b[seg_j == value]], 0])]
            ax.text(
                shown[last, 0] + 0.6,
                shown[last, 1],
                f"j={value}",
                fontsize=6,
                va="center",
                ha="left",
                color="#333",
            )
        cb = fig.colorbar(lc, cax=cax)
    else:
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize

        cb = fig.colorbar(ScalarMappable(Normalize(0.0, vmax), SLIP_CMAP), cax=cax)
    cb.set_label(f"|slip| at the interfaces [mm]\n({scale_note})", fontsize=8)
    cb.ax.tick_params(labelsize=7)
    # the load point, the support and the overhang
    top_y = shown[:, 1][np.abs(ref[:, 0]) < 1e-9].max()
    y_lo, y_hi = shown[:, 1].min(), shown[:, 1].max()
    pad = 0.08 * (y_hi - y_lo)
    ax.annotate(
        "load point (x = 0,\nsymmetry plane)",
        xy=(0.0, top_y),
        xytext=(3.0, y_hi + 1.6 * pad),
        fontsize=7,
        arrowprops={"arrowstyle": "-|>", "color": "#b00020"},
        color="#b00020",
    )
    ax.plot(
        [spec.span / 2],
        [0.0],
        marker="^",
        ms=10,
        color="#1d3557",
        clip_on=False,
        transform=ax.transData,
        zorder=5,
    )
    ax.annotate(
        "support x = L/2",
        xy=(spec.span / 2, 0.0),
        xytext=(spec.span / 2, y_lo - 1.8 * pad),
        fontsize=7,
        ha="center",
        color="#1d3557",
    )
    x_end = spec.span / 2 + spec.overhang
    if spec.overhang > 0:
        ax.axvspan(spec.span / 2, x_end + 0.5, color="#a8c5e6", alpha=0.25, lw=0)
        ax.text(
            0.5 * (spec.span / 2 + x_end),
            y_hi + pad,
            f"overhang L_h = {spec.overhang:g} mm",
            fontsize=7,
            ha="center",
            color="#1d3557",
        )
    xlim = window if window is not None else (-0.5, 1.08 * x_end + 1.0)
    ax.set_xlim(*xlim)
    ax.set_ylim(y_lo - 2.5 * pad, y_hi + 2.5 * pad)
    ax.set_xlabel("x [mm] (deformed)", fontsize=8)
    ax.set_ylabel(f"thickness x {e:g} + u_y [mm]", fontsize=8)
    ax.tick_params(labelsize=7)
    fig.suptitle(
        f"{n} layers, step {step} ({result.phase[step]}), w = {result.w[step]:.4g} mm, "
        f"F = {result.F[step]:.4g} N: |slip| at the interfaces (j = 1 .. {n_int} from the top)",
        fontsize=9,
        x=0.06,
        ha="left",
        y=0.985,
        va="top",
    )
    if table is not None:
        draw_profiles(fig, lower_region, table, vmax, spec.span, spec.overhang, xlim)
    return _save_figure(fig, path)


def write_result(result: FEResult, folder: str | os.PathLike[str], images: bool = False) -> Path:
    """Write curve, record, fields, ParaView series and XDMF (and images) into ``folder``.

    The files of an earlier run (``OUTPUT_PATTERNS``) are removed first, so the folder holds
    only this run's; other files are left alone."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    remove_outputs(folder, OUTPUT_PATTERNS)
    n_int = n_interfaces(result)
    write_curve_csv(result, folder / "curve.csv")
    for step, fields in sorted(result.fields.items()):
        write_fields_csv(fields, folder / f"fields_step{step:04d}.csv", n_int)
    if result.stack is not None and result.displacements:
        write_series(result, folder)
        write_xdmf(result, folder / "displacement.xdmf")
        if images:
            geometry = stack_geometry(result)
            steps = [s for s in sorted(result.displacements) if s in result.fields]
            vmax = slip_scale([fields_table(result.fields[s], n_int) for s in steps])
            note = f"one scale for the {len(steps)} images of this run"
            for step in steps:
                plot_slip(
                    result,
                    step,
                    folder / f"slip_step{step:04d}.png",
                    vmax=vmax,
                    scale_note=note,
                    geometry=geometry,
                )
    # written last: a folder with run.json holds a whole run
    atomic_write_text(folder / "run.json", json.dumps(run_record(result), indent=2) + "\n")
    return folder


def _cell(v: Any) -> Any:
    if isinstance(v, np.integer | int):
        return int(v)
    return repr(float(v))


def _jsonable(v: Any) -> Any:
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.floating):
        return float(v)
    return v
