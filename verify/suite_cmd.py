"""`layerjam verify`: run a suite (quick | paper), write the report, exit 1 on a failed check."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from .cases import CASES_DIR, SUITES, Case, load_suite
from .fe_store import RECORD, has_fe, load_fe, save_fe, save_slip_fields
from .findings import analytic_findings
from .overview import overview_rows, write_overview
from .provenance import provenance
from .report import ReportContent, read_records, write_report
from .studies import fe_curves, write_studies
from .suite import fe_dir, run_cases

REFERENCE_DIR = Path(__file__).resolve().parent.parent / "reference"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--suite",
        choices=SUITES,
        default="quick",
        help="quick: coarse cases, minutes (default); paper: the full reproduction",
    )
    parser.add_argument("--out", type=Path, default=Path("report"), help="report folder")
    parser.add_argument(
        "--cache",
        type=Path,
        default=Path(".cache/fe"),
        help="FE results cached by their inputs (reused, so a killed run resumes)",
    )
    parser.add_argument("--cases-dir", type=Path, default=CASES_DIR, help="folder of case TOMLs")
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
        help="write the report from the records already in --out",
    )
    parser.add_argument(
        "--use-reference",
        action="store_true",
        help=f"compare against the stored FE reference curves ({REFERENCE_DIR}) instead of solving",
    )
    parser.add_argument("--list", action="store_true", help="list the suite's cases and exit")
    parser.add_argument(
        "--store-reference",
        action="store_true",
        help=f"after the run, copy the FE results into {REFERENCE_DIR} (regenerates the stored "
        "reference curves, with provenance)",
    )


def _solver() -> Any:
    from .fe_runner import solve_case

    return solve_case


def run(args: argparse.Namespace) -> int:
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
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
    if not args.report_only:
        reference = REFERENCE_DIR if args.use_reference else None
        solve = None if reference is not None else _solver()
        progress = (
            (lambda msg: print(msg, flush=True))
            if size == 1
            else (lambda msg: print(f"[{rank}] {msg}", flush=True))
        )
        run_cases(cases, args.out, args.cache, solve, rank, size, progress, reference)  # type: ignore[arg-type]
    comm.Barrier()
    if args.store_reference and rank == 0 and not args.use_reference:
        for case in cases:
            stored = store_reference(case, args.cache, REFERENCE_DIR)
            print(
                f"reference: {case.name} -> {stored}"
                if stored
                else f"reference: {case.name} has no FE result (failed?); not stored"
            )
    if single or rank != 0:
        return 0
    records = read_records(args.out, names)
    title = f"layerjam verification: {args.suite} suite"
    curves = fe_curves(records, fe_dirs(cases, args))
    studies = write_studies(args.out, records, sweeps_of(cases), curves)
    overview = overview_rows(records, curves)
    write_overview(args.out, overview)
    content = ReportContent(records, title, analytic_findings(), studies, overview)
    ok = write_report(args.out, content)
    print(f"report: {args.out / 'index.html'} and {args.out / 'summary.md'}")
    print(
        f"verdict: {'PASS' if ok else 'FAIL'} ({sum(r.status == 'pass' for r in records)}"
        f"/{len(records)} cases pass)"
    )
    return 0 if ok else 1


def sweeps_of(cases: list[Case]) -> dict[str, str]:
    """Case name -> the Specimen field of the sweep it opens (cases with a ``sweep`` key)."""
    return {c.name: c.sweep for c in cases if c.sweep is not None}


def fe_dirs(cases: list[Case], args: argparse.Namespace) -> dict[str, Path]:
    """Where each case's FE result is: the stored reference or the run cache."""
    if args.use_reference:
        return {c.name: REFERENCE_DIR / c.name for c in cases}
    return {c.name: fe_dir(args.cache, c) for c in cases}


def store_reference(case: Case, cache: Path, reference: Path) -> Path | None:
    """Copy a case's cached FE result into the reference folder, with provenance."""
    work = fe_dir(cache, case)
    if not has_fe(work):
        return None
    fe = load_fe(work)
    record = json.loads((work / RECORD).read_text())
    recorded = record.get("provenance", {})
    # the solve's own provenance (revision, versions at solve time) when it has one
    prov = recorded if "revision" in recorded else {**provenance(case), "recorded": "at store time"}
    stored = save_fe(fe, reference / case.name, provenance=prov)
    if (work / "fe" / "run.json").is_file():
        save_slip_fields(work / "fe", stored)
    return stored
