"""Writing a run: F-w curve (CSV), JSON record, interface fields (CSV), ParaView series, images.

One numbering in every file: interfaces **j = 1 .. n-1 counted from the top** (interface j lies
between layers j and j+1, layers i = 1 .. n from the top: layer 1 carries the load), as in the
analytical model's tables. The mesh numbers them k = 0 .. n-2 from the bottom (``meshes.tags``);
j = n - 1 - k.

Files written by ``write_result(result, folder)`` (each atomically, ``analytic.files``; the files of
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
- with roller supports (``fem.rollers``), at the same kept steps ``support_step{i:04d}.csv``:
  the support's contact along the bottom face, per node by reference x (``SUPPORT_COLUMNS``:
  ``X_mm, x_mm, pressure_MPa, friction_MPa, tributary_length_mm, force_x_N, force_y_N``;
  x deformed, friction the tangential traction on the roller, forces of the roller on the
  stack over the whole width b), and ``support_reaction.csv``, one row per kept step
  (``REACTION_COLUMNS``: step, phase, w, F, the reaction of one support (x, y) [N], the
  length in contact [mm], the largest pressure [MPa], the pressure's centre x [mm]);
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

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from analytic.files import (
    atomic_write_text,
    remove_outputs,
)
from fem.fields import (
    REACTION_COLUMNS,
    csv_text,
    fields_table,
    interface_fields,
    n_interfaces,
    reaction_row,
    support_fields,
    write_fields_csv,
    write_support_csv,
)
from fem.images import plot_slip, slip_scale
from fem.paraview import stack_geometry, write_series, write_xdmf
from fem.result import FEResult
from fem.versions import software_versions

# what a run writes into its folder; removed before a run writes into a reused folder
OUTPUT_PATTERNS = (
    "curve.csv",
    "run.json",
    "fields_step*.csv",
    "support_step*.csv",
    "support_reaction.csv",
    "slip_step*.png",
    "displacement.xdmf",
    "displacement.h5",
    "stack_load.pvd",
    "stack_unload.pvd",
    "vtu/step*.vtu",
)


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
    atomic_write_text(path, csv_text(header, rows))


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
        write_fields_csv(interface_fields(fields), folder / f"fields_step{step:04d}.csv", n_int)
    write_support(result, folder)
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


def write_support(result: FEResult, folder: Path) -> None:
    """The support's fields at the kept steps and its reaction per kept step (roller
    supports only: the steps' fields hold a fixture's, ``fem.fields.SUPPORT_PREFIX``)."""
    kept = {s: support_fields(f) for s, f in sorted(result.fields.items())}
    kept = {s: f for s, f in kept.items() if f}
    if not kept:
        return
    width = float(result.metadata["specimen"]["width"])
    rows = []
    for step, support in kept.items():
        write_support_csv(support, folder / f"support_step{step:04d}.csv", width)
        w, F = float(result.w[step]), float(result.F[step])
        rows.append(reaction_row(step, str(result.phase[step]), w, F, support, width))
    atomic_write_text(folder / "support_reaction.csv", csv_text(REACTION_COLUMNS, rows))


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
