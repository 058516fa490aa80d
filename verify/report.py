"""The verification report: a Markdown summary (what CI shows) and a self-contained HTML page.

Both are built from the per-case records (``cases/<name>/case.json``) alone, so a report can be
assembled after cluster jobs wrote their records separately; the cross-case studies (written
beforehand by ``verify.studies``, which reads the FE curves too) come in as ``Study`` objects.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .io import atomic_write_text
from .overview import html_overview, markdown_overview
from .records import CaseRecord, CheckRecord
from .studies import AXIS, Study


@dataclass(frozen=True)
class ReportContent:
    """What a report says: the per-case records, findings and the cross-case sections."""

    records: Sequence[CaseRecord]
    title: str
    notes: Sequence[str] = ()  # findings stated before the per-case ones
    studies: Sequence[Study] = ()  # ``verify.studies.write_studies``
    overview: Sequence[dict[str, Any]] = ()  # ``verify.overview.overview_rows``


def read_records(out: Path, names: list[str] | None = None) -> list[CaseRecord]:
    """Records of the named cases (all found, if None); a missing one is reported as such."""
    folder = out / "cases"
    if names is None:
        return [_read(p) for p in sorted(folder.glob("*/case.json"))]
    records = []
    for name in names:
        p = folder / name / "case.json"
        records.append(_read(p) if p.is_file() else CaseRecord.missing(name))
    return records


def _read(path: Path) -> CaseRecord:
    return CaseRecord.from_json(json.loads(path.read_text()), where=str(path))


def verdict(records: Sequence[CaseRecord]) -> bool:
    """True when every case ran and no check that must pass failed."""
    return bool(records) and all(r.status == "pass" for r in records)


def _fmt(x: Any) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.4g}"
    return str(x)


def _measured(c: CheckRecord) -> str:
    """One check's numbers in words: FE vs model and the error against its tolerance."""
    if c.kind == "minimum":
        return f"{_fmt(c.fe)}, required >= {_fmt(c.tolerance)}"
    return (
        f"FE {_fmt(c.fe)} vs model {_fmt(c.model)} ({c.kind} error {_fmt(c.error)}, "
        f"tolerance {_fmt(c.tolerance)})"
    )


def _findings(records: Sequence[CaseRecord]) -> list[str]:
    lines = []
    for r in records:
        for c in r.checks:
            if c.status == "finding":
                lines.append(
                    f"{r.name}: {c.label}: {_measured(c)} - a known disagreement "
                    "(expect = finding), not a failure"
                )
            elif c.status == "FAIL":
                lines.append(f"**FAIL** {r.name}: {c.label}: {_measured(c)}")
        if r.status in ("error", "missing"):
            lines.append(f"**{r.status.upper()}** {r.name}: {r.message}")
    return lines


STUDY_COLUMNS = (
    ("F(w_max) FE", "fe_load_N"),
    ("clamped", "clamped_load_N"),
    ("simply supp.", "simply_supported_load_N"),
    ("energy FE", "fe_energy_Nmm"),
    ("clamped", "clamped_energy_Nmm"),
    ("simply supp.", "simply_supported_energy_Nmm"),
    ("curve err. clamped", "clamped_curve_error"),
    ("simply supp.", "simply_supported_curve_error"),
)
OVERVIEW_INTRO = (
    "Every case, FE against the models: pre-slip stiffness and first slip relative to the "
    "clamped model (48 E_bar I / L^3, Eqs. 8 and 12), load at w_max and loop energy of FE, "
    "clamped and simply supported (SS) model, the largest excess of the FE over the clamped "
    "model past the first slip, and the FE cost (table: overview.csv)."
)

STUDIES_INTRO = (
    "Cases that differ in one specimen parameter only: load at w_max [N], hysteresis energy of "
    "the load-unload loop [N mm] and RMS curve error (relative to the model's peak), FE against "
    "the clamped and the simply supported model (Fig. 4b-f, 5a, 6)."
)


def _study_cells(study: Study) -> tuple[list[str], list[list[str]]]:
    """Header and rows of a study's table (the parameter in the plotted unit)."""
    field = study.sweep.field
    axis = AXIS[field]
    header = ["case", axis.label] + [name for name, _ in STUDY_COLUMNS]
    rows = [
        [row["case"], axis.show(row[field])] + [_fmt(row[col]) for _, col in STUDY_COLUMNS]
        for row in study.rows
    ]
    return header, rows


def _rel(path: Path, out: Path) -> str:
    return path.relative_to(out).as_posix() if path.is_relative_to(out) else str(path)


def markdown_studies(studies: Sequence[Study], out: Path) -> list[str]:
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


def markdown(content: ReportContent, out_dir: Path) -> str:
    records, title, notes = content.records, content.title, list(content.notes)
    studies, overview = content.studies, content.overview
    ok = verdict(records)
    n_pass = sum(r.status == "pass" for r in records)
    out = [
        f"# {title}",
        "",
        f"**Verdict: {'PASS' if ok else 'FAIL'}** - {n_pass}/{len(records)} cases pass.",
        "",
    ]
    findings = _findings(records)
    if findings or notes:
        out += ["## Findings", ""] + [f"- {f}" for f in notes + findings] + [""]
    if overview:
        out += ["## Overview", "", OVERVIEW_INTRO, ""] + markdown_overview(overview) + [""]
    out += markdown_studies(studies, out_dir)
    out += ["## Cases", "", "| case | study | status | time [s] |", "|---|---|---|---|"]
    for r in records:
        out.append(f"| {r.name} | {r.study} | {r.status} | {_fmt(r.seconds)} |")
    out.append("")
    for r in records:
        out += [f"### {r.name} ({r.status})", "", f"Claim: {r.claim}", ""]
        if r.message:
            out += [f"Message: `{r.message}`", ""]
        if r.checks:
            out += [
                "| check | FE | model | error | tolerance | status |",
                "|---|---|---|---|---|---|",
            ]
            for c in r.checks:
                out.append(
                    f"| {c.label} | {_fmt(c.fe)} | {_fmt(c.model)} | {_fmt(c.error)} "
                    f"({c.kind}) | {_fmt(c.tolerance)} | {c.status} |"
                )
            out.append("")
        for png in sorted((out_dir / "cases" / r.name).glob("*.png")):
            out += [f"![{png.stem}](cases/{r.name}/{png.name})", ""]
    return "\n".join(out) + "\n"


def _img(path: Path) -> str:
    if not path.is_file():
        return ""
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<img alt="{html.escape(path.name)}" src="data:image/png;base64,{data}">'


def html_studies(studies: Sequence[Study]) -> list[str]:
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
        parts += [_img(png) for png in study.images]
    return parts


def html_page(content: ReportContent, out: Path) -> str:
    records, title, notes = content.records, content.title, list(content.notes)
    studies, overview = content.studies, content.overview
    ok = verdict(records)
    e = html.escape
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>{e(title)}</title><style>",
        "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}",
        "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:3px 8px}",
        ".pass,.finding-ok{color:#176317}.FAIL,.error,.missing{color:#b00020;font-weight:bold}",
        ".finding{color:#a55a00}img{max-width:100%;margin:.3em 0}",
        "</style></head><body>",
        f"<h1>{e(title)}</h1>",
        f"<p class='{'pass' if ok else 'FAIL'}'>Verdict: {'PASS' if ok else 'FAIL'}</p>",
    ]
    findings = notes + _findings(records)
    if findings:
        parts.append("<h2>Findings</h2><ul>")
        parts += [f"<li>{e(f.replace('**', ''))}</li>" for f in findings]
        parts.append("</ul>")
    if overview:
        parts += ["<h2>Overview</h2>", f"<p>{e(OVERVIEW_INTRO)}</p>"] + html_overview(overview)
    parts += html_studies(studies)
    for r in records:
        parts.append(f"<h2>{e(r.name)} <span class='{e(r.status)}'>{e(r.status)}</span></h2>")
        parts.append(f"<p><b>{e(r.study)}</b> {e(r.claim)}</p>")
        if r.message:
            parts.append(f"<pre>{e(r.message)}</pre>")
        if r.checks:
            parts.append(
                "<table><tr><th>check</th><th>FE</th><th>model</th><th>error</th>"
                "<th>tolerance</th><th>status</th></tr>"
            )
            for c in r.checks:
                parts.append(
                    f"<tr><td>{e(c.label)}</td><td>{_fmt(c.fe)}</td><td>{_fmt(c.model)}</td>"
                    f"<td>{_fmt(c.error)} ({c.kind})</td><td>{_fmt(c.tolerance)}</td>"
                    f"<td class='{e(c.status)}'>{e(c.status)}</td></tr>"
                )
            parts.append("</table>")
        folder = out / "cases" / r.name
        for png in sorted(folder.glob("*.png")):
            parts.append(_img(png))
    parts.append("</body></html>")
    return "\n".join(parts)


def write_report(out: Path, content: ReportContent) -> bool:
    """Write summary.md and index.html into ``out``; return the verdict."""
    atomic_write_text(out / "summary.md", markdown(content, out))
    atomic_write_text(out / "index.html", html_page(content, out))
    return verdict(content.records)
