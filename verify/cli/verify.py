"""`layerjam verify`: run a suite (quick | paper), write the report, exit 1 on a failed check.

Exit codes: 0 every case passed (known disagreements, ``expect = "fail"``, included); 1 a case
failed (a check failed, passed unexpectedly or could not be computed; a case errored or is
missing; under MPI: a rank failed); 2 a bad option or case file (before any work).

Under MPI every rank reports whether its share ran through (an ``allgather`` before the
report), so a Python-level failure on one rank ends the job on every rank with exit 1 instead
of leaving the others waiting; anything escaping after that calls ``MPI.Abort``.
"""

from __future__ import annotations

import argparse
import sys
import traceback
from pathlib import Path
from typing import Any

from analytic.files import check_output_dir, path_argument
from verify.cases.case_file import CASES_DIR, REFERENCE_DIR, SUITES, Case, load_suite, not_installed
from verify.measured.comparison_file import load_comparisons
from verify.measured.runs import read_comparisons, run_comparisons
from verify.report.cantilever import read_study as cantilever_study
from verify.report.findings import analytic_findings
from verify.report.mesh_pictures import write_mesh_pictures
from verify.report.overview import overview_rows, write_overview
from verify.report.overview_figure import FIGURE as OVERVIEW_FIGURE
from verify.report.overview_figure import write_overview_figure
from verify.report.page import ReportContent, read_records, write_report
from verify.report.report_manifest import seal_report
from verify.report.slip_images import write_slip_images
from verify.report.verdict import tally
from verify.store.fe_store import (
    DamagedResult,
    has_fe,
    load_fe,
    read_record,
    save_fe,
    save_slip_fields,
)
from verify.store.manifest import MANIFEST, specimen_hash
from verify.store.reference_index import update_index
from verify.studies.sweeps import fe_curves, write_studies
from verify.suite.run import fe_dir, run_cases


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--suite",
        choices=SUITES,
        default="quick",
        help="quick: coarse cases, minutes (default); paper: the full reproduction",
    )
    parser.add_argument("--out", type=path_argument, default=Path("report"), help="report folder")
    parser.add_argument(
        "--cache",
        type=path_argument,
        default=Path(".cache/fe"),
        help="FE results cached by their inputs (reused, so a killed run resumes)",
    )
    parser.add_argument(
        "--cases-dir", type=path_argument, default=CASES_DIR, help="folder of case TOMLs"
    )
    parser.add_argument(
        "--case",
        action="append",
        default=[],
        metavar="NAME",
        help="run only this case (repeatable)",
    )
    parser.add_argument(
        "--case-index",
        type=int,
        default=None,
        metavar="I",
        help="run only the I-th case of the suite (0-based; e.g. a SLURM array "
        "task id) and write no report; assemble it later with --report-only",
    )
    parser.add_argument(
        "--report-only",
        action="store_true",
        help="write the report from the records already in --out (the measured-curve "
        "comparisons, seconds, run with it)",
    )
    parser.add_argument(
        "--use-reference",
        action="store_true",
        help=f"compare against the stored FE reference curves ({REFERENCE_DIR}) instead of solving",
    )
    parser.add_argument(
        "--reference-dir",
        type=path_argument,
        default=None,
        metavar="DIR",
        help="stored FE reference curves for --use-reference and the comparison files' "
        f"fe_reference, with its index.json (default {REFERENCE_DIR})",
    )
    parser.add_argument("--list", action="store_true", help="list the suite's cases and exit")
    parser.add_argument(
        "--verbose",
        action="store_true",
        help="also print the solver's lines (mesh, every step); default: one line per case",
    )
    parser.add_argument(
        "--store-reference",
        action="store_true",
        help="after the run, copy the FE results into --reference-dir (default "
        f"{REFERENCE_DIR}; regenerates the stored reference curves, with provenance); not with "
        "--use-reference",
    )


def _solver() -> Any:
    from verify.suite.fe_runner import solve_case

    return solve_case


def run(args: argparse.Namespace) -> int:
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    if comm.size > 1:
        # PETSc's initialisation is collective: on every rank now, not on rank 0 alone when
        # its report asks for the PETSc version (that hung when no rank solved: stored or
        # cached FE curves)
        from petsc4py import PETSc  # noqa: F401
    try:
        return _run(args, comm)
    except ValueError:  # a bad option or case file: the same on every rank, exit 2 on each
        raise
    except Exception:
        if comm.size == 1:
            raise
        # a failure of one rank outside the collective steps: end the job, not hang in them
        traceback.print_exc()
        print(f"layerjam verify: rank {comm.rank} failed; aborting the job", file=sys.stderr)
        sys.stderr.flush()
        comm.Abort(1)
        return 1  # not reached


def _run(args: argparse.Namespace, comm: Any) -> int:
    rank, size = comm.rank, comm.size
    cases = load_suite(args.suite, args.cases_dir)
    if args.case:
        unknown = set(args.case) - {c.name for c in cases}
        if unknown:
            raise ValueError(f"--case: not in suite {args.suite}: {sorted(unknown)}")
        cases = [c for c in cases if c.name in args.case]
    if args.list:
        if rank == 0:
            for i, c in enumerate(cases):
                print(f"{i:3d}  {c.name:<28} {c.study:<12} {c.claim}")
        return 0
    names = [c.name for c in cases]
    single = args.case_index is not None
    if single:
        if not 0 <= args.case_index < len(cases):
            raise ValueError(f"--case-index must be in [0, {len(cases)}), got {args.case_index}")
        cases = [cases[args.case_index]]
    if args.store_reference and args.use_reference:
        raise ValueError(
            "--store-reference: not with --use-reference (it stores the FE results a run solved)"
        )
    check_output_dir(args.out, "--out")
    reference_dir = args.reference_dir if args.reference_dir is not None else REFERENCE_DIR
    if args.store_reference:
        check_output_dir(reference_dir, "--reference-dir")
    if args.use_reference and not reference_dir.is_dir():
        raise ValueError(not_installed("--reference-dir", reference_dir, REFERENCE_DIR))
    # the measured-curve comparisons of the suite (cases/measured/), checked now, run with the
    # report on rank 0 (not by --case-index jobs); a comparison's fe_reference (a case's name) is
    # the entry of --reference-dir, as the cases' are
    comparisons = (
        []
        if args.case or single
        else load_comparisons(args.suite, args.cases_dir / "measured", reference_dir)
    )
    if not args.use_reference and not args.report_only:
        check_output_dir(args.cache, "--cache")
    failure = None
    if not args.report_only:
        try:
            reference = reference_dir if args.use_reference else None
            solve = None if reference is not None else _solver()
            tag = "" if size == 1 else f"[{rank}] "

            def progress(msg: str) -> None:
                print(tag + msg, flush=True)

            steps = progress if args.verbose else None
            run_cases(cases, args.out, args.cache, solve, rank, size, progress, reference, steps)  # type: ignore[arg-type]
        except Exception as err:  # reported to every rank below, so that none waits for it
            if size == 1:
                raise
            traceback.print_exc()
            failure = f"{type(err).__name__}: {err}"
    failures = comm.allgather(failure) if size > 1 else [failure]
    if any(failures):
        if rank == 0:
            for r, f in enumerate(failures):
                if f:
                    print(f"layerjam verify: rank {r} failed: {f}", file=sys.stderr)
        return 1
    if args.store_reference and rank == 0:
        for case in cases:
            try:
                stored = store_reference(case, args.cache, reference_dir)
            except DamagedResult as err:
                print(f"reference: {case.name} not stored: {err}")
                continue
            print(
                f"reference: {case.name} -> {stored}"
                if stored
                else f"reference: {case.name} has no FE result (failed?); not stored"
            )
    if single or rank != 0:
        return 0
    inputs = {c.name: specimen_hash(c.inputs()) for c in cases}  # the records must be of them
    records = read_records(args.out, names, inputs)
    if comparisons:  # seconds (analytic): run with the report, also from --report-only
        run_comparisons(comparisons, args.out)
    compared = read_comparisons(args.out, [c.name for c in comparisons])
    title = f"layerjam verification: {args.suite} suite"
    curves = fe_curves(records, fe_dirs(cases, args))
    studies = write_studies(args.out, records, sweeps_of(cases), curves)
    overview = overview_rows(records, curves)
    write_overview(args.out, overview)
    figure = args.out / OVERVIEW_FIGURE
    if write_overview_figure(figure, records, studies, curves) is None:
        figure.unlink(missing_ok=True)  # no stale figure of an earlier run
    content = ReportContent(
        records,
        title,
        analytic_findings(),
        studies,
        overview,
        reference_dir=reference_dir,
        comparisons=compared,
        suite=args.suite,
        cantilever=cantilever_study(records, fe_dirs(cases, args)),
        meshes=write_mesh_pictures(args.out, cases),  # the smallest case of each configuration
    )
    write_slip_images(args.out, cases, fe_dirs(cases, args))  # one scale per study
    ok = write_report(args.out, content)
    seal_report(args.out, args.suite, inputs)  # last: the report's tables read back
    print(f"report: {args.out / 'index.html'} and {args.out / 'summary.md'}")
    print(
        f"verdict: {tally(records, compared).sentence()}"
        + "".join(f"; comparison {c.name}: {c.error}" for c in compared if c.error)
    )
    return 0 if ok else 1


def sweeps_of(cases: list[Case]) -> dict[str, str]:
    """Case name -> the Specimen field of the sweep it opens (cases with a ``sweep`` key)."""
    return {c.name: c.sweep for c in cases if c.sweep is not None}


def fe_dirs(cases: list[Case], args: argparse.Namespace) -> dict[str, Path]:
    """Where each case's FE result is: the stored reference or the run cache."""
    if args.use_reference:
        reference = args.reference_dir if args.reference_dir is not None else REFERENCE_DIR
        return {c.name: reference / c.name for c in cases}
    return {c.name: fe_dir(args.cache, c) for c in cases}


def store_reference(case: Case, cache: Path, reference: Path) -> Path | None:
    """Copy a case's cached FE result into the reference folder, with provenance."""
    work = fe_dir(cache, case)
    if not has_fe(work):
        return None
    fe = load_fe(work, case.name, specimen_hash(case.inputs()))  # DamagedResult if not whole
    prov = read_record(work)["provenance"]  # the solve's (revision, versions at solve time)
    folder = reference / case.name
    if (work / "fe" / "run.json").is_file():
        # before the record, which holds their checksums; the uniform load's fields at its
        # field_pressures too (the slip front against the load)
        save_slip_fields(work / "fe", folder, loading=bool(case.configuration.field_pressures))
    save_fe(fe, folder, provenance=prov, w_max=case.peak_deflection)
    update_index(reference, [f"{case.name}/{MANIFEST}"])  # its line, under the index's lock
    return folder
