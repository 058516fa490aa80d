"""Writing a run: F-w curve (CSV), JSON record, interface fields (CSV), XDMF, pyvista images.

Files written by ``write_result(result, folder)``:

- ``curve.csv``: one row per converged step (pandas reads it): step, phase, w [mm], F [N]
  (total load, 2 x reaction x b), iterations, cuts, the relative residual the step was accepted
  at and the rule that accepted it ("rtol" or "stalled"), energies [N mm] and the share of
  each interface's pairs between the supports that slip in the step;
- ``run.json``: parameters, mesh, solver settings, per step the iterations, cuts, accepted
  residual and rule, the accepted attempt's residual history and its stick/slip/open status
  changes per iteration (a crawl is visible there), wall time, timings, software versions;
- ``fields_step{i:04d}.csv``: per-pair interface fields along x at the kept steps: slip
  (tangential gap), plastic slip, t_T / (mu p_N), p_N, normal gap, status (0 stick, 1 slip,
  2 open);
- ``displacement.xdmf``: mesh, displacement and nodal interface slip at the kept steps;
- ``slip_step{i:04d}.png`` (``images=True``): the slip on the deformed stack, thickness
  exaggerated (cf. the paper's Fig. 5b).
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from fem.result import FEResult
from fem.versions import software_versions


def write_curve_csv(result: FEResult, path: str | os.PathLike) -> None:
    n_int = result.slip_fraction.shape[1]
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
    ] + [f"slip_fraction_{k}" for k in range(n_int)]
    with open(path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(header)
        for i in range(result.n_steps):
            out.writerow(
                [
                    i,
                    result.phase[i],
                    repr(float(result.w[i])),
                    repr(float(result.F[i])),
                    int(result.iterations[i]),
                    int(result.cuts[i]),
                    repr(float(result.residual[i])),
                    result.rule[i],
                    *(
                        repr(float(a[i]))
                        for a in (
                            result.work,
                            result.pressure_work,
                            result.strain_energy,
                            result.interface_energy,
                            result.dissipation,
                        )
                    ),
                    *(repr(float(v)) for v in result.slip_fraction[i]),
                ]
            )


def write_fields_csv(fields: dict[str, np.ndarray], path: str | os.PathLike) -> None:
    keys = list(fields)
    order = np.lexsort((fields["x"], fields["interface"]))
    with open(path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(keys)
        for i in order:
            out.writerow([_cell(fields[k][i]) for k in keys])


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


def write_xdmf(result: FEResult, path: str | os.PathLike) -> None:
    """Mesh, displacement and nodal interface slip at the kept steps (time = step index)."""
    from dolfinx import fem, io

    stack = result.stack
    mesh = stack.mesh
    V = fem.VectorFunctionSpace(mesh, ("CG", stack.resolution.order))
    S = fem.FunctionSpace(mesh, ("CG", stack.resolution.order))
    u = fem.Function(V, name="displacement")
    slip = fem.Function(S, name="interface_slip")
    with io.XDMFFile(mesh.comm, str(path), "w") as xdmf:
        xdmf.write_mesh(mesh)
        for step, values in sorted(result.displacements.items()):
            u.x.array[:] = values
            slip.x.array[:] = nodal_slip(result, step, S.dofmap.index_map.size_local)
            xdmf.write_function(u, float(step))
            xdmf.write_function(slip, float(step))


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


def plot_slip(
    result: FEResult,
    step: int,
    path: str | os.PathLike,
    exaggeration: float | None = None,
    window: tuple[float, float] | None = None,
) -> None:
    """The deformed stack coloured by |slip|, thickness x ``exaggeration`` (default 2 n)."""
    import pyvista
    from dolfinx import fem, plot

    pyvista.OFF_SCREEN = True
    stack = result.stack
    spec = stack.specimen
    e = 2.0 * spec.n_layers if exaggeration is None else exaggeration
    S = fem.FunctionSpace(stack.mesh, ("CG", stack.resolution.order))
    topology, cell_types, geometry = plot.create_vtk_mesh(S)
    u = result.displacements[step].reshape(-1, 2)
    pts = np.zeros((geometry.shape[0], 3))
    pts[:, 0] = geometry[:, 0] + u[:, 0]
    pts[:, 1] = e * geometry[:, 1] + u[:, 1]
    grid = pyvista.UnstructuredGrid(topology, cell_types, pts)
    grid.point_data["|slip| [mm]"] = nodal_slip(result, step, geometry.shape[0])
    plotter = pyvista.Plotter(off_screen=True, window_size=[1600, 600])
    # no scalar bar: its label formatting aborts in the vtk wheel on this platform
    plotter.add_mesh(grid, scalars="|slip| [mm]", cmap="viridis", show_scalar_bar=False)
    plotter.add_text(
        f"step {step}, w = {result.w[step]:.3g} mm, F = {result.F[step]:.3g} N (thickness x{e:g})",
        font_size=10,
    )
    plotter.view_xy()  # type: ignore[call-arg]  # pyvista wraps it in a decorator
    plotter.camera.tight(padding=0.05)
    if window is not None:
        x0, x1 = window
        plotter.camera.focal_point = (0.5 * (x0 + x1), 0.0, 0.0)
    plotter.screenshot(str(path))
    plotter.close()


def write_result(result: FEResult, folder: str | os.PathLike, images: bool = False) -> Path:
    """Write curve, record, fields and XDMF (and images) of a run into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    write_curve_csv(result, folder / "curve.csv")
    for step, fields in sorted(result.fields.items()):
        write_fields_csv(fields, folder / f"fields_step{step:04d}.csv")
    with open(folder / "run.json", "w") as f:
        json.dump(run_record(result), f, indent=2)
    if result.stack is not None and result.displacements:
        write_xdmf(result, folder / "displacement.xdmf")
        if images:
            for step in sorted(result.displacements):
                plot_slip(result, step, folder / f"slip_step{step:04d}.png")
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
