"""The roller study: the paper's stacks on point supports and on rigid rollers, solved and stored.

``python -m verify.studies.roller_study --out reference/rollers`` solves each run of ``RUNS`` (n
layers at 68 kPa on point supports or on rollers of radius R with roller friction mu; loading only,
to 8 mm, 2 mm elements, one process), one after the other in the order given, and after each run
rewrites ``verify.studies.roller_files.CSV_NAME`` (one row per checkpoint deflection: the load, the
support's reaction, contact length and pressure centre), ``FIELDS_NAME`` (at w_max the interface
contact pressure along x per interface, and the roller's pressure along the bottom face) and the
record ``JSON_NAME`` (provenance, per-run status and cost, the CSVs' sha256), so that a study
stopped part way is stored up to its last run. A run that stops (no convergence, or over
``--run-seconds``) is stored up to where it got, with the reason; no run starts once
``--budget-seconds`` of solving are spent (the runs left are recorded as not run). The report reads
the files: ``verify.studies.roller_files``.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from verify.store.reference_index import index_if_reference

from .roller_files import (
    ELEMENT_LENGTH,
    PRESSURE_KPA,
    W_MAX,
    Run,
    specimen_of,
    write_study,
)

# the order is the priority: n = 12 and 20 with R = 5 and 2.5 mm first, then friction, R = 10
# and n = 16
RUNS = tuple(
    Run(n, r, mu)
    for group in (
        [(12, 0.0, 0.0), (12, 5.0, 0.0), (20, 0.0, 0.0), (20, 5.0, 0.0)],
        [(12, 2.5, 0.0), (20, 2.5, 0.0), (12, 5.0, 0.3), (20, 5.0, 0.3)],
        [(12, 10.0, 0.0), (20, 10.0, 0.0), (16, 0.0, 0.0), (16, 5.0, 0.0)],
        [(16, 2.5, 0.0), (16, 10.0, 0.0), (16, 5.0, 0.3)],
        [(12, 2.5, 0.3), (20, 2.5, 0.3), (12, 10.0, 0.3), (20, 10.0, 0.3)],
        [(16, 2.5, 0.3), (16, 10.0, 0.3)],
    )
    for n, r, mu in group
)
FIELD_DIGITS = 6  # significant digits of the stored fields


class _OutOfTime(Exception):
    pass


def checkpoints() -> list[float]:
    """0.25, 0.5, then every 0.5 mm to W_MAX.

    Returns
    -------
    list[float]
        The checkpoint deflections [mm].
    """
    return [0.25, *(float(w) for w in np.arange(0.5, W_MAX + 1e-9, 0.5))]


def support_state(path: Any, run: Run) -> dict[str, float]:
    """The support's reaction (one support, whole width) [N], contact length [mm] and
    pressure centre (deformed x) [mm] at the path's current step; point supports: F / 2, 0
    and L / 2.

    Parameters
    ----------
    path
        The run's ``fem.path.LoadPath``, at the step.
    run
        The run.

    Returns
    -------
    dict[str, float]
        ``reaction_y_N``, ``contact_length_mm`` and ``centre_mm``.
    """
    if not run.is_roller:
        return {"reaction_y_N": 0.5 * path.F, "contact_length_mm": 0.0, "centre_mm": run.half_span}
    from fem.fields import reaction_row, support_fields

    fields = support_fields(path.problem.law.fields(path.u, path.state))
    width = run.specimen.width
    row = reaction_row(0, "load", path.w, path.F, fields, width)
    return {
        "reaction_y_N": float(row[5]),
        "contact_length_mm": float(row[6]),
        "centre_mm": float(row[8]),
    }


def fields_rows(path: Any, run: Run) -> list[dict[str, Any]]:
    """At the current step: each interface's contact pressure along x (j from the top) and,
    on rollers, the roller's pressure along the bottom face (interface_from_top = n, the
    bottom face), by reference x.

    Parameters
    ----------
    path
        The run's ``fem.path.LoadPath``, at the step.
    run
        The run.

    Returns
    -------
    list[dict[str, Any]]
        One row per node: the run's labels, ``face_from_top``, ``x_mm`` and ``pressure_MPa``
        (rounded to ``FIELD_DIGITS`` significant digits).
    """
    from fem.fields import fields_table, support_fields

    fields = path.problem.law.fields(path.u, path.state)
    n_int = run.n_layers - 1
    table = fields_table(fields, n_int)
    rows = [
        {**run.labels(), "face_from_top": int(j), "x_mm": x, "pressure_MPa": p}
        for j, x, p in zip(
            table["interface_from_top"], table["x_mm"], table["pressure_MPa"], strict=True
        )
    ]
    support = support_fields(fields)
    if support:
        rows += [
            {**run.labels(), "face_from_top": run.n_layers, "x_mm": x, "pressure_MPa": p}
            for x, p in zip(support["X"], support["pressure"], strict=True)
            if p > 0
        ]
    return [_rounded(r) for r in rows]


def _rounded(row: dict[str, Any]) -> dict[str, Any]:
    digits = FIELD_DIGITS
    return {k: float(f"{v:.{digits}g}") if isinstance(v, float) else v for k, v in row.items()}


def study_path(run: Run, configuration: Any = None, progress: Any = None) -> Any:
    """The ``fem.path.LoadPath`` of a run on the study's mesh and settings, not yet pressurised;
    ``configuration``: another fixture for the run's specimen (default: the run's support).

    Parameters
    ----------
    run
        The run.
    configuration
        Another fixture for the run's specimen (as ``Support.configuration`` gives, e.g. a
        ``fem.rollers.RollerBending``); None for the run's support.
    progress
        Called with each accepted step (``LoadPath``'s ``progress``); None for none.

    Returns
    -------
    Any
        The load path.
    """
    from fem.path import LoadPath
    from fem.settings import SolverSettings
    from meshes import Resolution, build_stack

    spec = run.specimen
    stack = build_stack(spec, Resolution(element_length=ELEMENT_LENGTH))
    config = run.support.configuration(spec) if configuration is None else configuration
    return LoadPath(stack, SolverSettings(), progress=progress, configuration=config)


def solve_run(run: Run, limit: float) -> tuple[list[dict], list[dict], dict[str, Any]]:
    """The checkpoint rows, the fields at w_max and the status of one run.

    Parameters
    ----------
    run
        The run.
    limit
        Seconds after which the run stops (stored up to where it got).

    Returns
    -------
    tuple[list[dict], list[dict], dict[str, Any]]
        The rows at the checkpoints reached, the fields at w_max (none if it stopped) and the
        status: completed, stopped (the reason), seconds, steps, Newton iterations, points.
    """
    from fem.settings import ConvergenceError

    t0 = time.perf_counter()

    def watch(step: Any) -> None:
        if time.perf_counter() - t0 > limit:
            raise _OutOfTime(f"over {limit:g} s at w = {step.w:.4g} mm")

    path = study_path(run, progress=watch)
    rows: list[dict[str, Any]] = []
    fields: list[dict[str, Any]] = []
    status: dict[str, Any] = {"completed": True, "stopped": ""}
    try:
        path.pressurise()
        for w in checkpoints():
            path.advance(w, "load")
            rows.append({**run.labels(), "w_mm": w, "F_N": path.F, **support_state(path, run)})
        fields = fields_rows(path, run)
    except (ConvergenceError, _OutOfTime) as err:
        status = {"completed": False, "stopped": str(err).splitlines()[0][:200]}
    status |= {
        "seconds": round(time.perf_counter() - t0, 1),
        "steps": len(path.records),
        "newton_iterations": int(sum(r.iterations for r in path.records)),
        "points": len(rows),
    }
    return rows, fields, status


def provenance(runs: Sequence[Run]) -> dict[str, Any]:
    """The study's record: what it solves, w_max [mm], p [kPa], the specimen, mesh, solver
    settings, the rollers' normal penalty [N/mm^3], the planned runs, software, revision and
    time.

    Parameters
    ----------
    runs
        The planned runs.

    Returns
    -------
    dict[str, Any]
        The record's provenance fields.
    """
    from fem.rollers import K_NORMAL
    from fem.settings import SolverSettings
    from fem.versions import software_versions
    from verify.store.provenance import code_revision, provenance_time

    return {
        "what": "the paper's stacks (paper-n12/16/20, 68 kPa) on point supports and on rigid "
        "rollers (fem.rollers.RollerBending), loading only to w_max, at common checkpoints",
        "w_max_mm": W_MAX,
        "pressure_kPa": PRESSURE_KPA,
        "specimen": specimen_of(20).as_dict(),
        "mesh": {"element_length": ELEMENT_LENGTH, "elements_per_layer": 1, "order": 2},
        "settings": SolverSettings().as_dict(),
        "roller_k_normal_N_per_mm3": K_NORMAL,
        "planned": [r.labels() for r in runs],
        "software": software_versions(),
        "revision": code_revision(),
        "created": provenance_time(),
    }


def stored_runs(out: Path) -> tuple[list[dict], list[dict], list[dict], list[str]]:
    """The completed runs of a study in ``out`` (``--resume``): their rows, fields, statuses,
    and the code revisions they were run at; a damaged study is an error, never resumed.

    Parameters
    ----------
    out
        The study's folder.

    Returns
    -------
    tuple[list[dict], list[dict], list[dict], list[str]]
        Rows, fields and statuses of the completed runs, and the revisions; all empty without a
        stored study (``SystemExit`` for a damaged one).
    """
    from verify.store.integrity import StoredStudy

    from .roller_files import read_study

    found = read_study(out)
    if found is None:
        return [], [], [], []
    if not isinstance(found, StoredStudy):
        raise SystemExit(f"roller_study: error: {found.name} in {out} is damaged: {found.reason}")
    done = {_run_of_status(r) for r in found.runs if r["completed"]}
    rows = [
        {**p.run.labels(), "w_mm": p.w, "F_N": p.force, "reaction_y_N": p.reaction,
         "contact_length_mm": p.contact_length, "centre_mm": p.centre}
        for p in found.points if p.run in done
    ]  # fmt: skip
    fields = [
        {**f.run.labels(), "face_from_top": f.face, "x_mm": f.x, "pressure_MPa": f.pressure}
        for f in found.fields
        if f.run in done
    ]
    statuses = [r for r in found.runs if r["completed"]]
    return rows, fields, statuses, list(found.revisions)


def _run_of_status(r: dict[str, Any]) -> Run:
    return Run(int(r["n_layers"]), float(r["radius_mm"]), float(r["roller_friction"]))


def run_study(
    out: Path,
    runs: Sequence[Run],
    limit: float,
    budget: float,
    echo: Any = print,
    resume: bool = False,
) -> None:
    """Solve ``runs`` into ``out`` one by one; ``resume``: keep the completed runs stored
    there (and the revisions they ran at, under ``revisions``) and solve the others.

    Parameters
    ----------
    out
        The study's folder.
    runs
        The runs, in order.
    limit
        Seconds after which a run stops.
    budget
        Seconds of solving after which no run starts (those left are recorded as not run).
    echo
        Prints each run's status (``print``'s signature).
    resume
        Whether to keep the completed runs stored in ``out``.
    """
    rows, fields, statuses, revisions = stored_runs(out) if resume else ([], [], [], [])
    spent = 0.0
    record = provenance(runs)
    record["revisions"] = list(dict.fromkeys([*revisions, record["revision"]]))
    done = {_run_of_status(r) for r in statuses}
    for run in runs:
        if run in done:
            continue
        if spent > budget:
            statuses.append({**run.labels(), "completed": False, "stopped": "not run (budget)"})
            continue
        got, at_max, status = solve_run(run, limit)
        spent += status["seconds"]
        rows += got
        fields += at_max
        statuses.append({**run.labels(), **status, "revision": record["revision"]})
        echo(f"{run.label}: {status}", flush=True)
        write_study(out, rows, fields, statuses, record)
    write_study(out, rows, fields, statuses, record)
    index_if_reference(out)  # in a reference folder: the index lists its new manifest


def main(argv: Sequence[str] | None = None) -> int:
    """The command line: solve the roller study into ``--out``.

    Parameters
    ----------
    argv
        The command-line arguments; None for ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: 0, or 2 for a limit that is not > 0.
    """
    parser = argparse.ArgumentParser(
        prog="python -m verify.studies.roller_study", description=__doc__
    )
    parser.add_argument("--out", required=True, type=Path, help="output folder")
    parser.add_argument(
        "--run-seconds",
        type=float,
        default=300.0,
        help="stop a run after this many seconds (default %(default)g)",
    )
    parser.add_argument(
        "--budget-seconds",
        type=float,
        default=2100.0,
        help="start no run after this many seconds of solving (default %(default)g)",
    )
    parser.add_argument("--only", type=int, nargs="*", help="indices into RUNS (default all)")
    parser.add_argument(
        "--resume",
        action="store_true",
        help="keep the completed runs stored in --out and solve the others",
    )
    args = parser.parse_args(argv)
    for name in ("run_seconds", "budget_seconds"):
        if not getattr(args, name) > 0:
            print(f"roller_study: error: --{name.replace('_', '-')} must be > 0", file=sys.stderr)
            return 2
    chosen = RUNS if not args.only else tuple(RUNS[i] for i in args.only)
    run_study(args.out, chosen, args.run_seconds, args.budget_seconds, resume=args.resume)
    return 0


if __name__ == "__main__":
    sys.exit(main())
