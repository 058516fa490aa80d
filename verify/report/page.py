"""The verification report: a Markdown summary (what CI shows) and a self-contained HTML page.

Both are built from the per-case records (``cases/<name>/case.json``) alone, so a report can be
assembled after cluster jobs wrote their records separately; the cross-case studies (written
beforehand by ``verify.studies.sweeps``, which reads the FE curves too) come in as ``SweepStudy``
objects.
"""

from __future__ import annotations

import datetime
import html
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from analytic.files import atomic_write_text
from layerjam.order import natural_sorted
from verify.cases.case_file import REFERENCE_DIR
from verify.compare.metrics import METRICS
from verify.measured.runs import ComparisonRecord
from verify.store.format import number
from verify.store.integrity import DamagedFile, Found, why
from verify.store.io import read_json
from verify.store.manifest import check_manifest
from verify.store.records import CaseRecord, CheckRecord
from verify.store.reference_index import read_indexed, read_study_indexed
from verify.studies import roller_files, vacuum_files
from verify.studies.sweeps import AXIS, SweepStudy

from . import cantilever as cantilever_section
from . import measured as comparison_section
from . import rollers as roller_section
from .findings import check_findings, upper_bound_findings
from .first_screen import html_flagged, html_verdict, markdown_verdict, what_checked
from .legend import metrics_in
from .mesh_pictures import MeshPicture, html_meshes, markdown_meshes
from .overview import ENERGY_NOTE, html_overview, markdown_overview
from .overview_figure import FIGURE as OVERVIEW_FIGURE
from .revisions import Revisions, read_revisions, revision_lines
from .strategies import (
    ANCHOR,
    MANIFEST_NAME,
    TITLE,
    html_strategies,
    markdown_strategies,
    read_strategies,
)
from .tables import inline_png, shown_path
from .vacuum import ANCHOR as VACUUM_ANCHOR
from .vacuum import FIGURE as VACUUM_FIGURE
from .vacuum import TITLE as VACUUM_TITLE
from .vacuum import html_vacuum, markdown_vacuum, write_figure
from .verdict import tally


@dataclass(frozen=True)
class ReportContent:
    """What a report says: the per-case records, findings and the cross-case sections."""

    records: Sequence[CaseRecord]
    title: str
    notes: Sequence[str] = ()  # findings stated before the per-case ones
    studies: Sequence[SweepStudy] = ()  # ``verify.studies.sweeps.write_studies``
    overview: Sequence[dict[str, Any]] = ()  # ``verify.report.overview.overview_rows``
    # where each case's FE result is (``verify.cli.verify.fe_dirs``): source and files of the
    # records that do not say so themselves (``CaseRecord.fe_source``/``fe_output``)
    fe_dirs: Mapping[str, Path] = field(default_factory=dict)
    stamp: Mapping[str, str] | None = None  # date, revision, software (default: ``stamp()``)
    # its strategy_agreement.csv (``verify.report.strategies``), vacuum_models/
    # (``verify.report.vacuum``) and rollers/ (``verify.studies.roller_files``)
    reference_dir: Path = REFERENCE_DIR
    # the suite's measured-curve comparisons (``verify.measured.runs.read_comparisons``)
    comparisons: Sequence[ComparisonRecord] = ()
    suite: str = ""  # the suite's name, for "what was checked"
    # the report's, the checkout's and the FE results' revisions (default: read when written,
    # ``verify.report.revisions.read_revisions``)
    revisions: Revisions | None = None
    cantilever: cantilever_section.CantileverStudy | None = None  # ``read_study``
    # the mesh pictures in the report folder (``verify.report.mesh_pictures``)
    meshes: Sequence[MeshPicture] = ()


# every status of a case or a check, in one legend
CASE_STATUS = {
    "pass": "every check that must hold held (known disagreements and findings do not count)",
    "FAIL": "a check that must hold did not, or a declared disagreement passed",
    "error": "the case could not be run or compared (message and traceback in its record)",
    "missing": "no record: the case was not run",
}
CHECK_STATUS = {
    "pass": "held (expect = pass)",
    "FAIL": "violated (expect = pass): fails the case",
    "finding": "violated, stated as a finding about the model (expect = finding): never fails",
    "finding-ok": "a finding check that held (expect = finding): never fails",
    "known-disagreement": "violated as the case file declares (expect = fail, with a reason): "
    "reported with its numbers, does not fail",
    "unexpected-pass": "held although declared to disagree (expect = fail): fails the case, "
    "like a strict xfail - the disagreement is gone, update the case file",
    "error": "the metric could not be computed: fails the case",
}
CHECK_KIND = {
    "rtol": "error = |FE - model| / |model|, must be <= tolerance",
    "atol": "error = |FE - model| in the metric's unit, must be <= tolerance",
    "minimum": "the FE value itself must be >= the required value (the model column is its "
    "largest possible value); e.g. slip_order: the fraction of FE slip events in the model's "
    "order (centre first, then outward), 1 = all in order, required >= 1",
}
FE_SOURCE = {
    "solved": "solved in this run",
    "cached": "read from the run cache (solved earlier with the same inputs and FE code)",
    "reference": "read from the stored FE references (reference/<case>)",
}


PATHS = (
    "Paths are relative to the report folder, or to the checkout where they lie in it "
    "(reference/<case>: the stored FE references; .cache/fe: the run cache)."
)

# what a slip-field image's stippled band at a stick/slip front is (docs/findings.md)
FRONT_BANDS = (
    "In the slip-field images a band at a stick/slip front where slip and stick alternate node "
    "by node (vertex pairs slipping, mid-edge pairs sticking) is a property of the "
    "discretisation (one Q2 element per layer), not partial slip at the band's scale "
    "(docs/findings.md)."
)


def stamp() -> dict[str, str]:
    """When, from which revision and with which software the report is written.

    Returns
    -------
    dict[str, str]
        ``date`` (UTC, to the minute), ``revision`` and ``software`` (name and version, comma
        separated).
    """
    from fem.versions import software_versions
    from verify.store.provenance import code_revision

    versions = software_versions()
    return {
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "revision": code_revision(),
        "software": ", ".join(f"{k} {v}" for k, v in versions.items()),
    }


def fe_source(
    record: CaseRecord, fe_dirs: Mapping[str, Path], reference_dir: Path = REFERENCE_DIR
) -> str:
    """solved | cached | reference | "" (no FE result): the record's own, else from where its
    FE folder is (in the reference folder or not).

    Parameters
    ----------
    record
        The case's record.
    fe_dirs
        Case name -> its FE folder, for records that do not say where their FE came from.
    reference_dir
        The report's reference folder (``--reference-dir``).

    Returns
    -------
    str
        The source ("cached or reference" for a cached record of unknown folder).
    """
    if not record.has_fe:
        return ""
    if record.fe_source:
        return record.fe_source
    if not record.cached:
        return "solved"
    folder = fe_dirs.get(record.name)
    if folder is None:
        return "cached or reference"
    inside = Path(folder).resolve().is_relative_to(Path(reference_dir).resolve())
    return "reference" if inside else "cached"


def source_of(record: CaseRecord, content: ReportContent) -> str:
    """The record's FE source (``fe_source``) in the report ``content``.

    Parameters
    ----------
    record
        The case's record.
    content
        The report (its FE folders and reference folder).

    Returns
    -------
    str
        solved | cached | reference | "".
    """
    return fe_source(record, content.fe_dirs, content.reference_dir)


def stored_strategies(reference_dir: Path) -> Found[Any]:
    """The strategy comparison of the reference folder (``read_strategies``), once the
    folder's index lists its manifest; ``Damaged`` naming the file otherwise.

    Parameters
    ----------
    reference_dir
        The reference folder.

    Returns
    -------
    Found[Any]
        The comparison, ``Damaged`` or None (none stored).
    """
    return read_indexed(read_strategies, reference_dir, "", MANIFEST_NAME)


def fe_files(record: CaseRecord, fe_dirs: Mapping[str, Path], out: Path) -> str:
    """The folder of the case's FE files ("" if unknown), relative to the report folder or
    the checkout (``shown_path``).

    Parameters
    ----------
    record
        The case's record (its ``fe_output`` relative to ``out/cases/<name>``).
    fe_dirs
        Case name -> its FE folder, for records that do not name it.
    out
        The report folder.

    Returns
    -------
    str
        The folder (a cache entry's ``fe`` subfolder if it has one).
    """
    stored = record.fe_folder(out / "cases" / record.name)
    if stored is not None:
        return shown_path(stored, out)
    folder = fe_dirs.get(record.name)
    if folder is None or not record.has_fe:
        return ""
    run = Path(folder) / "fe"  # a cache entry keeps the run's own folder inside
    return shown_path(run if run.is_dir() else folder, out)


def anchor(name: str) -> str:
    """The HTML id of a case's section.

    Parameters
    ----------
    name
        The case's name.

    Returns
    -------
    str
        ``case-<name>``, characters other than letters, digits, ``-``, ``_`` and ``.`` as ``-``.
    """
    return "case-" + "".join(c if c.isalnum() or c in "-_." else "-" for c in name)


def unit_of(c: CheckRecord) -> str:
    """The unit of a check's metric ("" for a metric without one or of another name).

    Parameters
    ----------
    c
        The check.

    Returns
    -------
    str
        The unit, e.g. ``N`` or ``mm``.
    """
    metric = METRICS.get(c.metric)
    return metric.unit if metric is not None else ""


def read_records(
    out: Path, names: list[str] | None = None, specimens: Mapping[str, str] | None = None
) -> list[CaseRecord]:
    """Records of the named cases (all found, if None); a missing one is reported as such.

    A record is used only with its folder's manifest (``verify.suite.run.seal_case_dir``):
    of its case (and of ``specimens[name]``, the inputs hash, if given), every file with its
    bytes and none unlisted; otherwise ``DamagedFile`` naming the file.

    Parameters
    ----------
    out
        The run's output folder (its ``cases/<name>/case.json``).
    names
        The cases, in this order; None for every record found, in natural order of the names.
    specimens
        Case name -> the hash of its inputs (``verify.store.manifest.specimen_hash``) the
        record must be of; None (or a name it lacks): not checked.

    Returns
    -------
    list[CaseRecord]
        The records (``CaseRecord.missing`` for a named case without one); ``DamagedFile`` or
        ``CaseError`` naming a damaged one.
    """
    folder = out / "cases"
    specimens = specimens or {}
    if names is None:
        return [
            _read(p, specimens)
            for p in natural_sorted(folder.glob("*/case.json"), lambda p: p.parent.name)
        ]
    records = []
    for name in names:
        p = folder / name / "case.json"
        records.append(_read(p, specimens) if p.is_file() else CaseRecord.missing(name))
    return records


def _read(path: Path, specimens: Mapping[str, str]) -> CaseRecord:
    data = read_json(path)  # DamagedFile naming the file when it is not JSON
    try:
        record = CaseRecord.from_json(data, where=str(path))
    # JSON but not a record (a bad value is a CaseError, which names the file itself)
    except (AttributeError, KeyError, TypeError) as err:
        raise DamagedFile(f"{path}: damaged: not a case record ({why(err)})") from None
    name = path.parent.name  # of the whole folder: the report shows each of its images
    check_manifest(path.parent, name, specimens.get(name), whole=True)  # DamagedFile naming it
    if record.name != name:
        raise DamagedFile(f"{path}: damaged, not used: the record of case {record.name!r}")
    return record


def verdict(records: Sequence[CaseRecord], comparisons: Sequence[ComparisonRecord] = ()) -> bool:
    """True when every case ran, no check that must pass failed and every comparison ran.

    Parameters
    ----------
    records
        The cases' records.
    comparisons
        The suite's measured-curve comparisons.

    Returns
    -------
    bool
        Whether the report passes (False without records).
    """
    return tally(records, comparisons).ok


def _measured(c: CheckRecord) -> str:
    """One check's numbers in words: FE vs model and the error against its tolerance."""
    if c.kind == "minimum":
        return f"{number(c.fe)}, required >= {number(c.tolerance)}"
    return (
        f"FE {number(c.fe)} vs model {number(c.model)} ({c.kind} error {number(c.error)}, "
        f"tolerance {number(c.tolerance)})"
    )


CHECK_HEADER = ("check", "unit", "FE", "model", "error (kind)", "tolerance", "status")


def check_cells(c: CheckRecord) -> list[str]:
    """A check's row: the values in the metric's unit; a minimum shows its bound as ">= x".

    Parameters
    ----------
    c
        The check.

    Returns
    -------
    list[str]
        check, unit, FE, model, error (kind), tolerance, status (``CHECK_HEADER``).
    """
    unit = unit_of(c) or "-"
    if c.kind == "minimum":
        error, tolerance = "- (minimum)", f">= {number(c.tolerance)}"
    elif c.kind == "rtol":
        error, tolerance = f"{number(c.error)} (relative)", number(c.tolerance)
    else:
        shown = "" if unit == "-" else f" {unit}"
        error, tolerance = f"{number(c.error)}{shown} (absolute)", f"{number(c.tolerance)}{shown}"
    return [c.label, unit, number(c.fe), number(c.model), error, tolerance, c.status]


def legend_lines(records: Sequence[CaseRecord] = ()) -> list[str]:
    """The legend as Markdown bullet lines.

    Parameters
    ----------
    records
        The cases' records: the metrics they check are defined.

    Returns
    -------
    list[str]
        The metrics, the case and check statuses, the check kinds, the FE sources, the paths and
        the interface numbering.
    """
    metrics = metrics_in(records)
    out = ["Metrics (the checks' first word):"] if metrics else []
    out += [f"- **{k}**: {v}" for k, v in metrics.items()] + ([""] if metrics else [])
    out += ["Case status:"]
    out += [f"- **{k}**: {v}" for k, v in CASE_STATUS.items()]
    out += ["", "Check status:"]
    out += [f"- **{k}**: {v}" for k, v in CHECK_STATUS.items()]
    out += ["", "Check kinds (the error and tolerance columns):"]
    out += [f"- **{k}**: {v}" for k, v in CHECK_KIND.items()]
    out += ["", "FE curve:"]
    out += [f"- **{k}**: {v}" for k, v in FE_SOURCE.items()]
    out += [
        "",
        PATHS,
        "",
        "Interfaces are numbered j = 1 .. n-1 from the top (as in the analytical tables), in "
        "every table, field file and image.",
        "",
        FRONT_BANDS,
    ]
    return out


STUDY_COLUMNS = (
    ("F(w_max) FE [N]", "fe_load_N"),
    ("clamped [N]", "clamped_load_N"),
    ("simply supp. [N]", "simply_supported_load_N"),
    ("energy FE [N mm]", "fe_energy_Nmm"),
    ("clamped [N mm]", "clamped_energy_Nmm"),
    ("simply supp. [N mm]", "simply_supported_energy_Nmm"),
    ("curve err. clamped [-]", "clamped_curve_error"),
    ("simply supp. [-]", "simply_supported_curve_error"),
)
OVERVIEW_INTRO = (
    "Every case, FE against the models: pre-slip stiffness and first slip relative to the "
    "clamped model (48 E_bar I / L^3, Eqs. 8 and 12), load at w_max and loop energy of FE, "
    "clamped and simply supported (SS) model, the largest excess of the FE over the clamped "
    "model past the first slip, and the FE cost (table: overview.csv)."
) + (" " + ENERGY_NOTE)

STUDIES_INTRO = (
    "Cases that differ in one specimen parameter only: load at w_max [N], hysteresis energy of "
    "the load-unload loop [N mm] and RMS curve error (relative to the model's peak), FE against "
    "the clamped and the simply supported model (Fig. 4b-f, 5a, 6)."
)


def _study_cells(study: SweepStudy) -> tuple[list[str], list[list[str]]]:
    """Header and rows of a study's table (the parameter in the plotted unit)."""
    field = study.sweep.field
    axis = AXIS[field]
    unit = axis.label if axis.unit or field == "n_layers" else f"{axis.symbol} [-]"
    header = ["case", unit] + [name for name, _ in STUDY_COLUMNS]
    rows = [
        [row["case"], axis.show(row[field])] + [number(row[col]) for _, col in STUDY_COLUMNS]
        for row in study.rows
    ]
    return header, rows


def _rel(path: Path, out: Path) -> str:
    return shown_path(path, out)


def markdown_studies(studies: Sequence[SweepStudy], out: Path) -> list[str]:
    """The "Studies" section as Markdown lines ([] without studies): per sweep its notes, table,
    CSV link and images.

    Parameters
    ----------
    studies
        The sweep studies (``verify.studies.sweeps.write_studies``).
    out
        The report folder the links are relative to.

    Returns
    -------
    list[str]
        The lines.
    """
    if not studies:
        return []
    lines = ["## Studies", "", STUDIES_INTRO, ""]
    for study in studies:
        lines += [f"### {study.sweep.name} sweep: {study.title}", ""]
        lines += [f"- {n}" for n in study.notes] + ([""] if study.notes else [])
        if not study.rows:
            continue
        header, rows = _study_cells(study)
        lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
        lines.append("")
        if study.table is not None:
            lines += [f"Table: [{study.table.name}]({_rel(study.table, out)})", ""]
        lines += [f"![{png.stem}]({_rel(png, out)})" for png in study.images] + [""]
    return lines


def _stamp(content: ReportContent) -> Mapping[str, str]:
    return content.stamp if content.stamp is not None else stamp()


def _source_counts(content: ReportContent) -> str:
    counts: dict[str, int] = {}
    for r in content.records:
        key = source_of(r, content) or "no FE result"
        counts[key] = counts.get(key, 0) + 1
    return ", ".join(f"{v} {k}" for k, v in counts.items())


CASES_HEADER = (
    "case",
    "study",
    "status",
    "FE solve [s]",
    "comparison [s]",
    "FE curve",
    "FE files",
)


def case_cells(record: CaseRecord, source: str, files: str) -> list[str]:
    """A case's row of the Cases table (``CASES_HEADER``): the FE solve's wall time (its run's
    meta data, also for a stored or cached result) beside this run's comparison time.

    Parameters
    ----------
    record
        The case's record.
    source
        Where its FE curve came from ("" for none).
    files
        Its FE folder as shown ("" for none).

    Returns
    -------
    list[str]
        The cells.
    """
    solve = record.fe_meta.get("wall_time")
    return [
        record.name,
        record.study,
        shown_status(record),
        number(solve, ".3g"),
        number(record.seconds, ".2g"),
        source or "-",
        files or "-",
    ]


def shown_status(record: CaseRecord) -> str:
    """The case's status as the report shows it: a pass with a known disagreement says so.

    Parameters
    ----------
    record
        The case's record.

    Returns
    -------
    str
        e.g. ``pass`` or ``pass, with a known disagreement``.
    """
    known = sum(c.status == "known-disagreement" for c in record.checks)
    if record.status == "pass" and known:
        return f"pass, with {known} known disagreement{'s' * (known != 1)}"
    return record.status


def declared(record: CaseRecord) -> list[str]:
    """What the case's checks declare and found, beside its claim: each known disagreement
    with its reason and numbers, each finding, each unexpected pass.

    Parameters
    ----------
    record
        The case's record.

    Returns
    -------
    list[str]
        One sentence per such check.
    """
    out = []
    for c in record.checks:
        if c.status == "known-disagreement":
            reason = f": {c.message}" if c.message else ""
            out.append(f"Known disagreement, {c.label}: {_measured(c)}{reason}")
        elif c.status == "finding":
            out.append(f"Finding, {c.label}: {_measured(c)} (stated, not a failure)")
        elif c.status == "unexpected-pass":
            out.append(
                f"Unexpected pass, {c.label}: {_measured(c)}: the declared disagreement is gone"
            )
    return out


def report_findings(content: ReportContent, rollers: Any = None) -> list[str]:
    """The Findings list, each statement once: the FE against the clamped upper bound, the
    notes (the paper against itself), the checks grouped over the cases, the studies'.

    Parameters
    ----------
    content
        What the report says.
    rollers
        The stored roller study (``roller_files.read_study``; None: read it).

    Returns
    -------
    list[str]
        The statements.
    """
    if rollers is None:
        rollers = read_study_indexed(roller_files, content.reference_dir)
    records = content.records
    return (
        upper_bound_findings(records, content.overview)
        + list(content.notes)
        + check_findings(records)
        + roller_section.findings(rollers)
        + cantilever_section.findings(content.cantilever)
        + comparison_section.findings(content.comparisons)
    )


def _revision_lines(content: ReportContent, out: Path) -> list[str]:
    rev = content.revisions
    if rev is None:
        rev = read_revisions(_stamp(content)["revision"], content.records, out)
    return revision_lines(rev)


def markdown(content: ReportContent, out_dir: Path) -> str:
    """The report as Markdown (``summary.md``): verdict, contents, legend, findings, overview,
    studies, the stored studies' sections, the measured curves and every case.

    Parameters
    ----------
    content
        What the report says.
    out_dir
        The report folder (the figures and case images it links to).

    Returns
    -------
    str
        The page's text, ending in a newline.
    """
    records, title = content.records, content.title
    studies, overview = content.studies, content.overview
    st = _stamp(content)
    strategies = stored_strategies(content.reference_dir)
    vacuum = read_study_indexed(vacuum_files, content.reference_dir)
    rollers = read_study_indexed(roller_files, content.reference_dir)
    figure = out_dir / OVERVIEW_FIGURE
    mesh_lines = markdown_meshes(content.meshes, out_dir)
    out = [
        f"# {title}",
        "",
        what_checked(content.suite, len(records), len(content.comparisons)),
        "",
        markdown_verdict(tally(records, content.comparisons)),
        "",
        *[f"- {line}" for line in _revision_lines(content, out_dir)],
        "",
        f"Written {st['date']}; software: {st['software']}. FE curves: {_source_counts(content)}.",
        "",
        *([f"![overview]({OVERVIEW_FIGURE})", ""] if figure.is_file() else []),
        '<a id="findings"></a>',
        "",
        "## Findings",
        "",
        *[f"- {f}" for f in report_findings(content, rollers)],
        "",
        "Contents: "
        + " · ".join(
            f"[{t}](#{t.lower().replace(' ', '-')})"
            for t, shown in (
                ("Findings", True),
                ("Legend", True),
                ("Overview", bool(overview or mesh_lines)),
                ("Studies", bool(studies)),
                (TITLE, strategies is not None),
                (VACUUM_TITLE, vacuum is not None),
                (roller_section.TITLE, rollers is not None),
                (cantilever_section.TITLE, content.cantilever is not None),
                (comparison_section.TITLE, bool(content.comparisons)),
                ("Cases", True),
            )
            if shown
        ),
        "",
        '<a id="legend"></a>',
        "",
        "## Legend",
        "",
        *legend_lines(records),
        "",
    ]
    if overview or mesh_lines:
        out += ['<a id="overview"></a>', "", "## Overview", ""]
        out += mesh_lines
    if overview:
        out += [OVERVIEW_INTRO, ""]
        out += markdown_overview(overview, link=anchor) + [""]
    if studies:
        out += ['<a id="studies"></a>', ""]
    out += markdown_studies(studies, out_dir) + markdown_strategies(strategies)
    out += markdown_vacuum(vacuum, VACUUM_FIGURE if (out_dir / VACUUM_FIGURE).is_file() else None)
    roller_figure = roller_section.FIGURE if (out_dir / roller_section.FIGURE).is_file() else None
    out += roller_section.markdown_rollers(rollers, roller_figure)
    shown = cantilever_section.FIGURE if (out_dir / cantilever_section.FIGURE).is_file() else None
    out += cantilever_section.markdown_cantilever(content.cantilever, shown)
    out += comparison_section.markdown_comparisons(content.comparisons)
    out += [
        '<a id="cases"></a>',
        "",
        "## Cases",
        "",
        "| " + " | ".join(CASES_HEADER) + " |",
        "|" + "---|" * len(CASES_HEADER),
    ]
    for r in records:
        files = fe_files(r, content.fe_dirs, out_dir)
        cells = case_cells(r, source_of(r, content), files)
        cells[0] = f"[{r.name}](#{anchor(r.name)})"
        cells[-1] = f"`{files}`" if files else "-"
        out.append("| " + " | ".join(cells) + " |")
    out.append("")
    for r in records:
        out += [f'<a id="{anchor(r.name)}"></a>', "", f"### {r.name} ({shown_status(r)})", ""]
        out += [f"Claim: {r.claim}", ""]
        out += [f"- {line}" for line in declared(r)] + ([""] if declared(r) else [])
        source, files = (
            source_of(r, content),
            fe_files(r, content.fe_dirs, out_dir),
        )
        if source:
            out += [
                f"FE curve: {FE_SOURCE.get(source, source)}"
                + (f"; files: `{files}`" if files else ""),
                "",
            ]
        if r.message:
            out += [f"Message: `{r.message}`", ""]
        if r.checks:
            out += ["| " + " | ".join(CHECK_HEADER) + " |", "|" + "---|" * len(CHECK_HEADER)]
            out += ["| " + " | ".join(check_cells(c)) + " |" for c in r.checks]
            out.append("")
        for png in sorted((out_dir / "cases" / r.name).glob("*.png")):
            out += [f"![{png.stem}](cases/{r.name}/{png.name})", ""]
    return "\n".join(out) + "\n"


def html_studies(studies: Sequence[SweepStudy]) -> list[str]:
    """The "Studies" section as HTML elements ([] without studies), the images inlined.

    Parameters
    ----------
    studies
        The sweep studies (``verify.studies.sweeps.write_studies``).

    Returns
    -------
    list[str]
        The elements.
    """
    if not studies:
        return []
    e = html.escape
    parts = ["<h2>Studies</h2>", f"<p>{e(STUDIES_INTRO)}</p>"]
    for study in studies:
        parts.append(f"<h3>{e(study.sweep.name)} sweep: {e(study.title)}</h3>")
        if study.notes:
            parts.append("<ul>" + "".join(f"<li>{e(n)}</li>" for n in study.notes) + "</ul>")
        if not study.rows:
            continue
        header, rows = _study_cells(study)
        parts.append("<table><tr>" + "".join(f"<th>{e(h)}</th>" for h in header) + "</tr>")
        parts += ["<tr>" + "".join(f"<td>{e(c)}</td>" for c in r) + "</tr>" for r in rows]
        parts.append("</table>")
        parts += [inline_png(png) for png in study.images]
    return parts


CSS = (
    "body{font-family:sans-serif;max-width:1150px;margin:2em auto;padding:0 1em;color:#222}"
    "table{border-collapse:collapse;margin:.5em 0;font-size:14px}"
    "td,th{border:1px solid #ccc;padding:3px 8px;vertical-align:top}th{background:#f3f3f3}"
    ".pass,.finding-ok{color:#176317}"
    ".FAIL,.error,.missing,.unexpected-pass{color:#b00020;font-weight:bold}"
    ".finding,.known-disagreement{color:#a55a00}"
    "img{max-width:100%;margin:.3em 0}code{font-size:13px}figure{margin:.5em 0}"
    "figcaption{color:#555;font-size:14px}"
    ".verdict{font-size:20px;border:2px solid;padding:.4em .7em;margin:.6em 0;font-weight:normal}"
    ".verdict .word{font-size:26px;font-weight:bold}.verdict.pass{background:#eef7ee}"
    ".verdict.FAIL{background:#fdeef0}ul.revisions{font-size:14px}"
    "li.flag{color:#a55a00;font-weight:bold}.checked{font-size:15px}"
    ".stamp{color:#555;font-size:14px}.toc{columns:3;font-size:14px}"
    "dl.legend dt{font-weight:bold;float:left;clear:left;width:13em}"
    "dl.legend dd{margin:0 0 .25em 13.5em}td:first-child{white-space:nowrap}"
)


def _dl(items: Mapping[str, str], classes: bool = True) -> str:
    e = html.escape
    rows = "".join(
        f"<dt class='{e(k) if classes else ''}'>{e(k)}</dt><dd>{e(v)}</dd>"
        for k, v in items.items()
    )
    return f"<dl class='legend'>{rows}</dl>"


def html_legend(records: Sequence[CaseRecord] = ()) -> list[str]:
    """The legend as HTML elements: heading, the metrics, statuses, kinds and FE sources as
    definition lists.

    Parameters
    ----------
    records
        The cases' records: the metrics they check are defined.

    Returns
    -------
    list[str]
        The elements.
    """
    metrics = metrics_in(records)
    return [
        "<h2 id='legend'>Legend</h2>",
        *(
            ["<h3>Metrics (the checks' first word)</h3>", _dl(metrics, classes=False)]
            if metrics
            else []
        ),
        "<h3>Case status</h3>",
        _dl(CASE_STATUS),
        "<h3>Check status</h3>",
        _dl(CHECK_STATUS),
        "<h3>Check kinds (error and tolerance columns)</h3>",
        _dl(CHECK_KIND, classes=False),
        "<h3>FE curve</h3>",
        _dl(FE_SOURCE, classes=False),
        "<p>Interfaces are numbered j = 1 .. n-1 from the top (as in the analytical tables), in "
        "every table, field file and image.</p>",
        f"<p>{html.escape(PATHS)}</p>",
        f"<p>{html.escape(FRONT_BANDS)}</p>",
    ]


def html_page(content: ReportContent, out: Path) -> str:
    """The report as a self-contained HTML page (``index.html``; the images inlined), with the
    sections of ``markdown``.

    Parameters
    ----------
    content
        What the report says.
    out
        The report folder (the figures and case images inlined).

    Returns
    -------
    str
        The page.
    """
    records, title = content.records, content.title
    studies, overview = content.studies, content.overview
    e = html.escape
    st = _stamp(content)
    checked = what_checked(content.suite, len(records), len(content.comparisons))
    strategies = stored_strategies(content.reference_dir)
    vacuum = read_study_indexed(vacuum_files, content.reference_dir)
    rollers = read_study_indexed(roller_files, content.reference_dir)
    toc = [("findings", "Findings"), ("legend", "Legend")]
    mesh_parts = html_meshes(content.meshes, out)
    toc += [("overview", "Overview")] if overview or mesh_parts else []
    toc += [("studies", "Studies")] if studies else []
    toc += [(ANCHOR, TITLE)] if strategies is not None else []
    toc += [(VACUUM_ANCHOR, VACUUM_TITLE)] if vacuum is not None else []
    toc += [(roller_section.ANCHOR, roller_section.TITLE)] if rollers is not None else []
    if content.cantilever is not None:
        toc += [(cantilever_section.ANCHOR, cantilever_section.TITLE)]
    if content.comparisons:
        toc += [(comparison_section.ANCHOR, comparison_section.TITLE)]
    toc += [("cases", "Cases")] + [(anchor(r.name), r.name) for r in records]
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>{e(title)}</title><style>{CSS}</style></head><body>",
        f"<h1>{e(title)}</h1>",
        f"<p class='checked'>{e(checked)}</p>",
        html_verdict(tally(records, content.comparisons)),
        html_flagged(_revision_lines(content, out)),
        f"<p class='stamp'>Written {e(st['date'])}; software: {e(st['software'])}<br>"
        f"FE curves: {e(_source_counts(content))}</p>",
        inline_png(out / OVERVIEW_FIGURE, "the FE curves against both models"),
        "<h2 id='findings'>Findings</h2><ul>",
        *[f"<li>{e(f.replace('**', ''))}</li>" for f in report_findings(content, rollers)],
        "</ul>",
        "<h2>Contents</h2><ul class='toc'>"
        + "".join(f"<li><a href='#{e(a)}'>{e(t)}</a></li>" for a, t in toc)
        + "</ul>",
    ]
    parts += html_legend(records)
    if overview or mesh_parts:
        parts += ["<h2 id='overview'>Overview</h2>", *mesh_parts]
    if overview:
        parts += [f"<p>{e(OVERVIEW_INTRO)}</p>", *html_overview(overview, link=anchor)]
    if studies:
        parts += ["<div id='studies'></div>"] + html_studies(studies)
    parts += html_strategies(strategies) + html_vacuum(vacuum, inline_png(out / VACUUM_FIGURE))
    parts += roller_section.html_rollers(rollers, inline_png(out / roller_section.FIGURE))
    image = inline_png(out / cantilever_section.FIGURE)
    parts += cantilever_section.html_cantilever(content.cantilever, image)
    parts += comparison_section.html_comparisons(content.comparisons)
    parts.append("<h2 id='cases'>Cases</h2>")
    parts.append("<table><tr>" + "".join(f"<th>{e(h)}</th>" for h in CASES_HEADER) + "</tr>")
    for r in records:
        files = fe_files(r, content.fe_dirs, out)
        row = [e(x) for x in case_cells(r, source_of(r, content), files)]
        parts.append(
            f"<tr><td><a href='#{anchor(r.name)}'>{row[0]}</a></td><td>{row[1]}</td>"
            f"<td class='{e(r.status)}'>{row[2]}</td>"
            + "".join(f"<td>{x}</td>" for x in row[3:-1])
            + f"<td><code>{row[-1]}</code></td></tr>"
        )
    parts.append("</table>")
    for r in records:
        parts.append(
            f"<h2 id='{anchor(r.name)}'>{e(r.name)} <span class='{e(r.status)}'>"
            f"{e(shown_status(r))}</span></h2>"
        )
        parts.append(f"<p><b>{e(r.study)}</b> Claim: {e(r.claim)}</p>")
        if declared(r):
            parts.append(
                "<ul class='declared'>"
                + "".join(f"<li>{e(line)}</li>" for line in declared(r))
                + "</ul>"
            )
        source, files = (
            source_of(r, content),
            fe_files(r, content.fe_dirs, out),
        )
        if source:
            where = f"; files: <code>{e(files)}</code>" if files else ""
            parts.append(
                f"<p class='stamp'>FE curve: {e(FE_SOURCE.get(source, source))}{where}</p>"
            )
        if r.message:
            parts.append(f"<pre>{e(r.message)}</pre>")
        if r.checks:
            parts.append("<table><tr>" + "".join(f"<th>{h}</th>" for h in CHECK_HEADER) + "</tr>")
            for c in r.checks:
                cells = check_cells(c)
                parts.append(
                    "<tr>"
                    + "".join(f"<td>{e(x)}</td>" for x in cells[:-1])
                    + f"<td class='{e(c.status)}'>{e(c.status)}</td></tr>"
                )
            parts.append("</table>")
        folder = out / "cases" / r.name
        for png in sorted(folder.glob("*.png")):
            parts.append(inline_png(png))
        parts.append("<p><a href='#legend'>legend</a> · <a href='#cases'>cases</a></p>")
    parts.append("</body></html>")
    return "\n".join(parts)


def write_report(out: Path, content: ReportContent) -> bool:
    """Write summary.md and index.html into ``out``; return the verdict.

    Parameters
    ----------
    out
        The report folder.
    content
        What the report says.

    Returns
    -------
    bool
        The verdict (``verdict``).
    """
    figure = write_figure(
        read_study_indexed(vacuum_files, content.reference_dir), out / VACUUM_FIGURE
    )
    if figure is None:  # no stale figure of an earlier study
        (out / VACUUM_FIGURE).unlink(missing_ok=True)
    rollers = read_study_indexed(roller_files, content.reference_dir)
    if roller_section.write_figure(rollers, out / roller_section.FIGURE) is None:
        (out / roller_section.FIGURE).unlink(missing_ok=True)
    cantilever_section.figure_of(out, content.cantilever)
    atomic_write_text(out / "summary.md", markdown(content, out))
    atomic_write_text(out / "index.html", html_page(content, out))
    return verdict(content.records, content.comparisons)
