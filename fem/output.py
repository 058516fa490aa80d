"""Writing a run: F-w curve (CSV), JSON record, interface and support fields (CSV), ParaView
series, XDMF and slip images, each file atomically, interfaces numbered j = 1 .. n-1 from the
top; run.json last, with the sha256 of every other file and of itself (``fem.checksums``). The
files and their columns: docs/output-files.md."""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from analytic import schema
from analytic.files import (
    atomic_write_text,
    csv_text,
    remove_outputs,
)
from fem.checksums import RunRecordError, check_files, check_record, sealed
from fem.fields import (
    REACTION_COLUMNS,
    fields_table,
    interface_fields,
    n_interfaces,
    reaction_row,
    support_fields,
    write_fields_csv,
    write_support_csv,
)
from fem.images import SlipScale, plot_slip, run_noise_floor, slip_scale
from fem.paraview import stack_geometry, write_series, write_xdmf
from fem.result import FEResult
from fem.versions import software_versions
from layerjam.revision import code_revision

SCHEMA = 3  # the form of run.json (``analytic.schema``; docs/output-files.md)
RUN_RECORD = "run.json"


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
    "stack.pvd",
    "stack_load.pvd",  # the series' two collections before it was one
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
    """The run's record (``run.json``): ``schema``, the run's metadata, mesh, the steps'
    history, a summary and the software versions."""
    stack = result.stack
    record: dict[str, Any] = {schema.KEY: SCHEMA}
    record |= {k: _jsonable(v) for k, v in result.metadata.items()}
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
        "load_change": [None if not np.isfinite(x) else float(x) for x in result.load_change],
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
    record["revision"] = code_revision()  # git HEAD of the checkout, "-dirty" if modified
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
            tables = [fields_table(result.fields[s], n_int) for s in steps]
            scale = SlipScale(
                slip_scale(tables),
                max((run_noise_floor(result, t) for t in tables), default=0.0),
                # true of the run's images and of the one a stored reference keeps (w_max's)
                f"one scale for the {len(steps)} drawn steps of its run",
            )
            for step in steps:
                plot_slip(
                    result,
                    step,
                    folder / f"slip_step{step:04d}.png",
                    scale=scale,
                    geometry=geometry,
                )
    # written last: a folder with run.json holds a whole run, and its files' checksums
    write_run_record(folder, run_record(result), run_files(folder))
    return folder


def run_files(folder: Path) -> list[str]:
    """The files of a run in ``folder`` (``OUTPUT_PATTERNS`` but run.json; relative POSIX
    paths, sorted): those ``write_result`` wrote, an earlier run's having been removed."""
    return sorted(
        {
            p.relative_to(folder).as_posix()
            for pattern in OUTPUT_PATTERNS
            if pattern != RUN_RECORD
            for p in folder.glob(pattern)
            if p.is_file()
        }
    )


def write_run_record(folder: Path, record: dict[str, Any], names: list[str]) -> Path:
    """``run.json`` of ``record``, with the sha256 of each of ``names`` (files of ``folder``)
    and of its own content (``fem.checksums.sealed``)."""
    text = json.dumps(sealed(record, folder, names), indent=2) + "\n"
    return atomic_write_text(folder / RUN_RECORD, text)


def read_run(folder: str | os.PathLike[str], reads: Iterable[str] | None = ()) -> dict[str, Any]:
    """The run.json of ``folder``, of schema ``SCHEMA`` and whole (its content matches its
    ``record_sha256``), after checking the sha256 of each file of ``reads`` (paths relative to
    ``folder``; None: every file it lists); ``RunRecordError`` naming the file when run.json
    is missing, unreadable, not an object, of another schema version (or of none) or changed,
    or when a file of ``reads`` is not listed, missing or changed."""
    folder = Path(folder)
    path = folder / RUN_RECORD
    if not path.is_file():
        raise RunRecordError(
            f"{folder}: not a whole run: no {RUN_RECORD}, the run was interrupted or this is "
            "not a run folder"
        )
    try:
        record = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise RunRecordError(
            f"{path}: damaged, not used: not a readable JSON record ({err})"
        ) from None
    wrong = schema.mismatch(record, SCHEMA)
    if wrong is not None:
        raise RunRecordError(f"{path}: damaged, not used: {wrong}: solve again")
    check_record(record, path)
    check_files(folder, record, reads)
    return dict(record)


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
