"""Run the cases of a suite: FE (cached by its inputs), comparison, per-case record and plot.

A run survives being killed: every finished FE result sits in the cache under the hash of its
inputs (``Case.key``) and of the FE code, and is reused; a case that fails (no convergence, bad
input) is recorded as an error and the others go on. Under MPI every rank takes every size-th
case and solves it on its own communicator; rank 0 writes the report once all are done. A
cluster job can run a single case (``case_index``) and a last job assemble the report.
"""

from __future__ import annotations

import functools
import time
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

import analytic
from analytic.cantilever import HYPOTHESIS_LABELS
from layerjam.revision import code_revision
from verify.cases.case_file import Case
from verify.compare.metrics import CheckResult, FECurve, compare_case
from verify.store.case_figure import ModelCycle, plot_case_figure
from verify.store.fe_store import RECORD as FE_RECORD
from verify.store.fe_store import DamagedResult, has_fe, load_fe, read_record, save_fe
from verify.store.io import write_json
from verify.store.manifest import MANIFEST, Identity, specimen_hash, write_manifest
from verify.store.provenance import fe_code_fingerprint, provenance, provenance_time
from verify.store.records import CaseInputs, CaseRecord, CheckRecord, stored_path

Solve = Callable[[Case, Path, Callable[[str], None]], FECurve]
RECORD = "case.json"  # a CaseRecord (verify.store.records)
LOCK = ".lock"  # in a cache entry: flock-ed while a run looks at the entry or solves it


@dataclass(frozen=True)
class CaseOutcome:
    case: Case
    status: str  # "pass", "FAIL", "error"
    checks: tuple[CheckResult, ...]
    message: str
    seconds: float
    cached: bool
    source: str = ""  # where the FE curve came from: solved | cached | reference ("" if none)
    fe_output: str = ""  # the folder of the FE result (and of the FE run's files)


def case_dir(out: Path, case: Case) -> Path:
    """The case's report folder, ``<out>/cases/<name>``.

    Parameters
    ----------
    out
        The report folder.
    case
        The case.

    Returns
    -------
    Path
        The folder (not created).
    """
    return out / "cases" / case.name


@functools.cache
def checkout_fe_code() -> str:
    """The FE code fingerprint of this checkout (``fe_code_fingerprint``), computed once per
    process: it parses every FE module (0.28 s), and the code a process runs does not change."""
    return fe_code_fingerprint()


def fe_dir(cache: Path, case: Case) -> Path:
    """Where a case's FE result is cached: by its inputs and the FE code that solved them.

    Equal inputs share a solve; a change of ``fem`` or ``meshes`` (their defaults included)
    starts a new one instead of reusing a result the current code would not give.

    Parameters
    ----------
    cache
        The FE cache folder.
    case
        The case (its ``key()`` names its inputs).

    Returns
    -------
    Path
        ``<cache>/<case key>-<FE code fingerprint>`` (not created).
    """
    return cache / f"{case.key()}-{checkout_fe_code()}"


def run_case(
    case: Case,
    out: Path,
    cache: Path,
    solve: Solve,
    progress: Callable[[str], None] = print,
    reference: Path | None = None,
    steps: Callable[[str], None] | None = None,
) -> CaseOutcome:
    """FE result (from ``reference``, the cache, or a new solve), checks, record and plot.

    ``progress`` gets one line per case (its verdict and, for a failure, the failing checks);
    ``steps`` (default: nothing) gets the solver's own lines (mesh, steps). A cached entry that
    fails its checksums is reported as damaged and solved again; a damaged reference entry is
    an error of the case naming the file. The cache entry is locked while it is looked at and
    solved, so that two runs on one cache solve a case once (the second waits, then reads it).

    Parameters
    ----------
    case
        The case.
    out
        The report folder; the record and plot go to ``<out>/cases/<name>``.
    cache
        The FE cache folder (``fe_dir``).
    solve
        Solves a case into a folder (``verify.suite.fe_runner.solve_case``).
    progress
        Gets the case's verdict line.
    reference
        Read the FE curves from this stored reference folder instead of cache or solve.
    steps
        Gets the solver's lines (None: dropped).

    Returns
    -------
    CaseOutcome
        Status (``pass``, ``FAIL``, ``error``), check results, message, time [s], and where
        the FE curve came from; an exception of the case is its ``error`` outcome.
    """
    t0 = time.perf_counter()
    work = fe_dir(cache, case)
    cached = True
    source = "reference" if reference is not None else "cached"
    try:
        if reference is not None:
            if not has_fe(reference / case.name):
                raise FileNotFoundError(f"no reference data for {case.name} in {reference}")
            fe = load_fe(
                reference / case.name, case.name, specimen_hash(case.inputs()), reference=True
            )
        else:
            with entry_lock(work, lambda msg: progress(f"[{case.name}] {msg}")):
                fe_or_none = _cached(case, work, progress)
                if fe_or_none is None:
                    cached, source = False, "solved"
                    progress(solving_line(case, verbose=steps is not None))
                    prov = provenance(case)  # the revision that solves, read before it does
                    prov["fe_code"] = checkout_fe_code()  # the FE code its key names
                    fe = solve(case, work, steps or (lambda msg: None))
                    prov["created"] = provenance_time()
                    save_fe(fe, work, provenance=prov, w_max=case.peak_deflection)
                else:
                    fe = fe_or_none
    except Exception as err:  # a failed case is reported; the others go on
        msg = f"{type(err).__name__}: {err}"
        progress(f"[{case.name}] error ({time.perf_counter() - t0:.1f} s): {msg}")
        outcome = CaseOutcome(case, "error", (), msg, time.perf_counter() - t0, False)
        _write_record(outcome, out, None, traceback.format_exc())
        seal_case_dir(case, out)
        return outcome
    results = tuple(compare_case(case, fe))
    status = "FAIL" if any(r.failed for r in results) else "pass"
    folder = reference / case.name if reference is not None else work
    seconds = time.perf_counter() - t0
    outcome = CaseOutcome(case, status, results, "", seconds, cached, source, str(folder))
    _write_record(outcome, out, fe, "")
    plot_case(case, fe, case_dir(out, case) / "curve.png")  # its slip images: at report time
    seal_case_dir(case, out)
    progress(console_line(outcome, source))
    return outcome


def seal_case_dir(case: Case, out: Path) -> Path:
    """The manifest of the case's report folder (``case.json`` and its images), written last:
    ``--report-only`` and the report read nothing of the folder that it does not vouch for.

    Parameters
    ----------
    case
        The case (its name and inputs hash name the folder's entry).
    out
        The report folder.

    Returns
    -------
    Path
        The manifest written.
    """
    identity = Identity(case.name, specimen_hash(case.inputs()), code_revision())
    return write_manifest(case_dir(out, case), identity)


def _cached(case: Case, work: Path, progress: Callable[[str], None]) -> FECurve | None:
    """The cached result of ``case`` if whole and solved by the FE code its key names (the
    record's ``provenance.fe_code``: an entry copied under another key is not); a damaged one
    is reported and removed."""
    if not has_fe(work):
        return None
    try:
        fe = load_fe(work, case.name, specimen_hash(case.inputs()))
        code, keyed = read_record(work)["provenance"].get("fe_code"), checkout_fe_code()
        if code != keyed:
            raise DamagedResult(
                f"{work / FE_RECORD}: damaged, not used: solved by FE code "
                f"{'(not stated)' if code is None else repr(code)}, not the {keyed!r} of its key"
            )
        return fe
    except DamagedResult as err:
        progress(f"[{case.name}] damaged cache entry, solving again: {err}")
        (work / MANIFEST).unlink(missing_ok=True)
        (work / FE_RECORD).unlink(missing_ok=True)
        return None


@contextmanager
def entry_lock(folder: Path, waiting: Callable[[str], None] = print) -> Iterator[None]:
    """An exclusive lock on a cache entry (``fcntl.flock`` of ``<folder>/.lock``), held while a
    run looks at the entry and solves it; another run waits for it (and says so).

    Parameters
    ----------
    folder
        The cache entry (created if absent).
    waiting
        Gets a line if another run holds the lock.

    Yields
    ------
    None
        With the lock held.
    """
    import fcntl

    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / LOCK, "a") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            waiting(f"waiting for another run that is solving it ({folder / LOCK})")
            fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def solving_line(case: Case, verbose: bool = False) -> str:
    """The line a case's solve starts with: the fewest loading steps the stepping can take
    (``fem.bounds.fewest_steps``; a case beyond ``fem.bounds.MAX_STEPS`` was refused when it
    was loaded), so that a long case is seen to run.

    Parameters
    ----------
    case
        The case about to be solved.
    verbose
        Whether each step is shown (``--verbose``).

    Returns
    -------
    str
        ``[name] solving: at least N load increments ...``.
    """
    from fem.bounds import fewest_steps

    c, path = case.configuration, case.settings.path
    if c.q_max is not None:  # load control: at most the first increment each
        dq = c.q_max / 20.0 if c.increment is None else c.increment
        n = fewest_steps(c.q_max, dq, dq, 1.0)
    else:
        n = fewest_steps(case.w_max, path.initial_increment, path.max_increment, path.grow_factor)
    unload = " and the unloading" if case.unload else ""
    shown = "shown below" if verbose else "--verbose shows them"
    return f"[{case.name}] solving: at least {n} load increments{unload} ({shown})"


def console_line(outcome: CaseOutcome, source: str = "") -> str:
    """One line per case: its verdict, time, where the FE came from and the checks that failed
    (value, reference and tolerance) or disagree as declared.

    Parameters
    ----------
    outcome
        The case's outcome.
    source
        Where its FE came from (solved, cached, reference; "" to leave it out).

    Returns
    -------
    str
        The line, without a newline.
    """
    head = f"[{outcome.case.name}] {outcome.status} ({outcome.seconds:.1f} s"
    head += f", {source})" if source else ")"
    notes = [describe(r) for r in outcome.checks if r.failed]
    known = [r for r in outcome.checks if r.status == "known-disagreement"]
    if known:
        notes.append("known disagreement: " + "; ".join(describe(r, status=False) for r in known))
    return head + (": " + "; ".join(notes) if notes else "")


def describe(r: CheckResult, status: bool = True) -> str:
    """A check's numbers in one phrase: FE value, model value, error against tolerance.

    Parameters
    ----------
    r
        The check's result.
    status
        Start with its status.

    Returns
    -------
    str
        e.g. ``FAIL load_at @ 4 mm vs clamped: FE ... vs model ... (rtol error ..., tolerance
        ...)``, in the metric's unit.
    """
    c = r.check
    tag = f"{r.status} " if status else ""
    if r.status == "error":
        return f"{tag}{c.label}: {r.message}"
    if c.minimum is not None:
        return f"{tag}{c.label}: {r.fe:.4g}, required >= {r.tolerance:.4g}"
    kind = "rtol" if c.rtol is not None else "atol"
    return (
        f"{tag}{c.label}: FE {r.fe:.4g} vs model {r.model:.4g} "
        f"({kind} error {r.error:.3g}, tolerance {r.tolerance:.3g})"
    )


def _write_record(outcome: CaseOutcome, out: Path, fe: FECurve | None, trace: str) -> None:
    folder = case_dir(out, outcome.case)
    record = case_record(outcome, fe, trace)
    if record.fe_output:  # relative to the record, so that it resolves from any working folder
        record = replace(record, fe_output=stored_path(record.fe_output, folder))
    write_json(folder / RECORD, record.to_json())


def case_record(outcome: CaseOutcome, fe: FECurve | None, trace: str = "") -> CaseRecord:
    """The record of an outcome (with the FE run's meta data, if it has an FE result).

    Parameters
    ----------
    outcome
        The case's outcome.
    fe
        Its FE curve (None: the case failed before it had one).
    trace
        The traceback of an error ("" if none).

    Returns
    -------
    CaseRecord
        What ``cases/<name>/case.json`` holds.
    """
    c = outcome.case
    return CaseRecord(
        name=c.name,
        study=c.study,
        claim=c.claim,
        status=outcome.status,
        message=outcome.message,
        traceback=trace,
        seconds=outcome.seconds,
        cached=outcome.cached,
        inputs=CaseInputs.of(c),
        checks=tuple(CheckRecord.of(r) for r in outcome.checks),
        fe_meta=dict(fe.meta) if fe is not None else {},
        fe_source=outcome.source,
        fe_output=outcome.fe_output,
    )


def model_cycles(case: Case, fe: FECurve) -> list[ModelCycle]:
    """Both hypotheses' load-unload cycles to the FE's peak deflection, with their slip events
    (a cantilever under a uniform load: none, its model is not a tip-load curve).

    Parameters
    ----------
    case
        The case (its specimen and model).
    fe
        Its FE curve (the peak deflection of its loading branch).

    Returns
    -------
    list[ModelCycle]
        The clamped model's (solid) and the simply supported one's (dashed).
    """
    spec, model = case.specimen, case.model
    w_peak = float(fe.loading[0].max())
    cycles = []
    for hyp, style in (("clamped", "-"), ("simply_supported", "--")):
        seq: analytic.SlipSequence | analytic.TipSequence
        if isinstance(model, analytic.Cantilever):  # the tip load's (the uniform one: FE only)
            if model.load != "tip":
                break
            cyc = analytic.tip_load_cycle(model, w_peak, hyp)  # type: ignore[arg-type]
            seq = analytic.tip_slip_sequence(model, hyp)  # type: ignore[arg-type]
            label = f"model, {HYPOTHESIS_LABELS[hyp]}"
        else:
            cyc = analytic.load_unload_cycle(spec, w_peak, hyp)  # type: ignore[arg-type]
            seq = analytic.slip_sequence(spec, hyp)  # type: ignore[arg-type]
            label = "model, clamped" if hyp == "clamped" else "model, simply supported"
        w, f, branch = cyc.as_table()
        keep = seq.deflections <= cyc.w_max
        cycles.append(
            ModelCycle(label, w, f, branch > 0, seq.deflections[keep], seq.loads[keep], style=style)
        )
    return cycles


def plot_case(case: Case, fe: FECurve, png: Path) -> Path:
    """The case's FE load-unload curve against both hypotheses of the model, with the FE's
    slip onsets and the models' slip events, the residuals and the energies, as a PNG
    (``verify.store.case_figure``).

    Parameters
    ----------
    case
        The case (its specimen for the model).
    fe
        Its FE curve; the model's cycles go to the same peak deflection.
    png
        The file written.

    Returns
    -------
    Path
        ``png``.
    """
    return plot_case_figure(png, fe, model_cycles(case, fe), case_title(case))


def case_title(case: Case) -> str:
    """E.g. ``fig4b-n20: n = 20, p = 68 kPa, mu = 0.55``.

    Parameters
    ----------
    case
        The case.

    Returns
    -------
    str
        Its name and specimen in one line.
    """
    spec = case.specimen
    return (
        f"{case.name}: n = {spec.n_layers}, p = {spec.pressure * 1e3:g} kPa, mu = {spec.friction:g}"
    )


def assigned(cases: list[Case], rank: int, size: int) -> list[Case]:
    """Round-robin share of the cases for one MPI rank (same order on every rank).

    Parameters
    ----------
    cases
        All cases of the run.
    rank
        This rank, 0 .. size - 1.
    size
        Number of ranks.

    Returns
    -------
    list[Case]
        Cases i with i % size == rank.
    """
    return [c for i, c in enumerate(cases) if i % size == rank]


def run_cases(
    cases: list[Case],
    out: Path,
    cache: Path,
    solve: Solve,
    rank: int = 0,
    size: int = 1,
    progress: Callable[[str], None] = print,
    reference: Path | None = None,
    steps: Callable[[str], None] | None = None,
) -> list[CaseOutcome]:
    """This rank's share of ``cases``; ``progress`` gets one line per case, ``steps`` (if
    given, e.g. with ``--verbose``) the solver's lines too.

    Parameters
    ----------
    cases
        All cases of the run (each rank takes its ``assigned`` share).
    out
        The report folder.
    cache
        The FE cache folder.
    solve
        Solves a case into a folder (``verify.suite.fe_runner.solve_case``).
    rank
        This MPI rank.
    size
        Number of ranks.
    progress
        Gets one line per case.
    reference
        Read the FE curves from this stored reference folder instead of cache or solve.
    steps
        Gets the solver's lines (None: dropped).

    Returns
    -------
    list[CaseOutcome]
        One per case of this rank, in order.
    """
    mine = assigned(cases, rank, size)
    outcomes = []
    for i, case in enumerate(mine, 1):
        if steps is not None:
            steps(f"[rank {rank}] case {i}/{len(mine)}: {case.name} ({case.study})")
        outcomes.append(run_case(case, out, cache, solve, progress, reference, steps))
    return outcomes
