"""The report's "Measured curves" section: each comparison file of the suite, as run.

Per comparison (``verify.measured.runs.read_comparisons``): what was read, the metrics of the
measured curve against both models and the FE (``verify.measured.engine.metrics``), the identified
parameters with their 95% and bootstrap intervals, and, where the file states the truth (a
synthetic curve), the bias and whether the interval covers it; the Monte Carlo bands at the
peak against the measured value; the figure. A comparison that failed or whose record is
damaged is named with the reason, never shown as if run.
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from typing import Any

from verify.measured.runs import ComparisonRecord
from verify.store.format import number

from .tables import html_table, inline_png, markdown_table

ANCHOR = "measured-curves"
TITLE = "Measured curves"
INTRO = (
    "Comparison files (cases/measured/*.toml, the options of `layerjam compare` as a file): a "
    "measured load-unload curve against both models and a stored FE curve, with the same "
    "estimators on every curve; parameters identified by least squares on the analytic model "
    "(95% interval from the Jacobian and a residual bootstrap); the model's 5-95% bands from "
    "the stated scatter. A synthetic curve states the parameters that made it ([truth])."
)
CAPTIONS = (
    "Metrics (the same estimator on every curve; the model sampled at the measured w):",
    "Identified (least squares on the analytic model, both branches unless a w_max is given):",
    "Bands at the measured peak (Monte Carlo quantiles) against the measured values:",
)
METRIC_HEADER = ("metric", "unit", "measured", "clamped", "simply supp.", "FE")
FIT_HEADER = (
    "hypothesis",
    "parameter",
    "estimate",
    "95% interval",
    "bootstrap",
    "true",
    "bias",
    "covered",
    "RMS residual [N]",
)
BAND_HEADER = (
    "hypothesis",
    "w [mm]",
    "F median [N]",
    "F 5-95% [N]",
    "measured F [N]",
    "loop energy median [N mm]",
    "5-95% [N mm]",
    "measured [N mm]",
)


def metric_rows(data: dict[str, Any]) -> list[list[str]]:
    """The metrics table's rows: metric, unit, and the measured, clamped, simply supported and FE
    values.

    Parameters
    ----------
    data
        A comparison's record (``ComparisonRecord.data``).

    Returns
    -------
    list[list[str]]
        The rows of text cells.
    """
    return [
        [
            r["metric"],
            r["unit"],
            *(number(r.get(k)) for k in ("measured", "clamped", "simply_supported", "fe")),
        ]
        for r in data["metrics"]
    ]


def fit_rows(data: dict[str, Any]) -> list[list[str]]:
    """The identification table's rows: per fit and parameter, the estimate, its 95% and
    bootstrap intervals, the truth, bias and coverage where stated, and the RMS residual [N].

    Parameters
    ----------
    data
        A comparison's record (``ComparisonRecord.data``).

    Returns
    -------
    list[list[str]]
        The rows of text cells.
    """
    rows = []
    for r in data["fit"]:
        for p in data["fit_parameters"]:
            boot = (
                f"[{number(r[p + '_boot_lo'], '.5g')}, {number(r[p + '_boot_hi'], '.5g')}]"
                if p + "_boot_lo" in r
                else "-"
            )
            covered = {True: "yes", False: "no"}.get(r.get(p + "_covered"), "-")
            bias = r.get(p + "_bias")
            rows.append(
                [
                    r["hypothesis"],
                    p,
                    number(r[p], ".5g"),
                    f"[{number(r[p + '_lo'], '.5g')}, {number(r[p + '_hi'], '.5g')}]",
                    boot,
                    number(r.get(p + "_true"), ".5g"),
                    f"{100 * bias:+.2f}%" if isinstance(bias, float) else "-",
                    covered,
                    number(r["rms_N"], ".3g"),
                ]
            )
    return rows


def _measured_value(data: dict[str, Any], metric: str) -> float:
    for r in data["metrics"]:
        if r["metric"] == metric:
            return float(r["measured"])
    return math.nan


def band_rows(data: dict[str, Any]) -> list[list[str]]:
    """The bands table's rows: per hypothesis, the median and 5-95% band of F [N] and of the loop
    energy [N mm] at the measured peak, against the measured values.

    Parameters
    ----------
    data
        A comparison's record (``ComparisonRecord.data``).

    Returns
    -------
    list[list[str]]
        The rows of text cells.
    """
    energy = _measured_value(data, "loop_energy")
    rows = []
    for b in data["bands"]:
        f_meas = _measured_value(data, f"F_at_{b['w_mm']:g}mm")
        rows.append(
            [
                b["hypothesis"],
                number(b["w_mm"]),
                number(b["F_p50_N"]),
                f"[{number(b['F_p05_N'])}, {number(b['F_p95_N'])}]",
                number(f_meas),
                number(b["energy_p50_Nmm"]),
                f"[{number(b['energy_p05_Nmm'])}, {number(b['energy_p95_Nmm'])}]",
                number(energy),
            ]
        )
    return rows


def warnings(data: dict[str, Any]) -> list[str]:
    """A comparison's warnings (``verify.measured.magnitude``: a curve far off the model; none
    in a record written before they were kept).

    Parameters
    ----------
    data
        A comparison's record (``ComparisonRecord.data``).

    Returns
    -------
    list[str]
        The warning lines.
    """
    found = data.get("warnings", [])
    return [str(w) for w in found] if isinstance(found, list) else [str(found)]


def findings(records: Sequence[ComparisonRecord]) -> list[str]:
    """One line per fitted parameter with a stated truth: estimate, bias, coverage.

    Parameters
    ----------
    records
        The comparisons, as run.

    Returns
    -------
    list[str]
        The lines; a failed comparison's line names its error.
    """
    out = []
    for rec in records:
        if rec.error:
            out.append(f"measured curve {rec.name}: {rec.error}")
            continue
        out += [f"measured curve {rec.name}: warning: {w}" for w in warnings(rec.data)]
        for r in rec.data["fit"]:
            for p in rec.data["fit_parameters"]:
                if p + "_true" not in r:
                    continue
                covered = "covers" if r[p + "_covered"] else "does not cover"
                fit = "FE-refined" if r["hypothesis"] == "fe" else r["hypothesis"]
                out.append(
                    f"measured curve {rec.name}: the {fit} fit gives {p} = "
                    f"{r[p]:.4g} [{r[p + '_lo']:.4g}, {r[p + '_hi']:.4g}] against the true "
                    f"{r[p + '_true']:g} ({100 * r[p + '_bias']:+.1f}%); the 95% interval "
                    f"{covered} it"
                )
    return out


def _describe(data: dict[str, Any]) -> str:
    m, s = data["measured"], data["specimen"]
    text = (
        f"{data['source'] or data['name']}: measured {m['file']} ({m['rows']} rows, "
        f"{m['unloading_rows']} unloading, peak w = {m['peak_w_mm']:g} mm); specimen n = "
        f"{s['n_layers']}, p = {1e3 * s['pressure']:g} kPa, mu = {s['friction']:g}, "
        f"E = {s['youngs_modulus']:g} MPa"
    )
    if data["fe_reference"]:
        text += f"; FE: {data['fe_reference']}"
    if data["scatter"]:
        text += f"; bands: {', '.join(data['scatter'])}, {data['samples']} samples"
    return text


def markdown_comparisons(records: Sequence[ComparisonRecord]) -> list[str]:
    """The section as Markdown lines ([] without comparisons).

    Parameters
    ----------
    records
        The comparisons, as run.

    Returns
    -------
    list[str]
        The anchor, heading, intro and per comparison its tables and figure (or its error).
    """
    if not records:
        return []
    out = [f'<a id="{ANCHOR}"></a>', "", f"## {TITLE}", "", INTRO, ""]
    for rec in records:
        out += [f"### {rec.name}", ""]
        if rec.error:
            out += [f"**{rec.error}**", ""]
            continue
        data = rec.data
        out += [f"Claim: {data['claim']}", "", _describe(data), ""]
        out += [line for w in warnings(data) for line in (f"**Warning**: {w}", "")]
        out += [CAPTIONS[0], ""] + markdown_table(METRIC_HEADER, metric_rows(data)) + [""]
        if data["fit"]:
            out += [CAPTIONS[1], ""] + markdown_table(FIT_HEADER, fit_rows(data)) + [""]
        if data["bands"]:
            out += [CAPTIONS[2], ""] + markdown_table(BAND_HEADER, band_rows(data)) + [""]
        if data["figure"] and (rec.folder / data["figure"]).is_file():
            out += [f"![{rec.name}](measured/{rec.name}/{data['figure']})", ""]
    return out


def html_comparisons(records: Sequence[ComparisonRecord]) -> list[str]:
    """The section as HTML elements ([] without comparisons); figures inlined.

    Parameters
    ----------
    records
        The comparisons, as run.

    Returns
    -------
    list[str]
        The heading, intro and per comparison its tables and inline figure (or its error).
    """
    if not records:
        return []
    e = html.escape
    parts = [f"<h2 id='{ANCHOR}'>{TITLE}</h2>", f"<p>{e(INTRO)}</p>"]
    for rec in records:
        parts.append(f"<h3>{e(rec.name)}</h3>")
        if rec.error:
            parts.append(f"<p class='FAIL'>{e(rec.error)}</p>")
            continue
        data = rec.data
        parts += [
            f"<p><b>Claim</b> {e(data['claim'])}</p>",
            f"<p class='stamp'>{e(_describe(data))}</p>",
        ]
        parts += [f"<p class='FAIL'><b>Warning</b> {e(w)}</p>" for w in warnings(data)]
        parts += [f"<p>{e(CAPTIONS[0])}</p>", *html_table(METRIC_HEADER, metric_rows(data))]
        if data["fit"]:
            parts += [f"<p>{e(CAPTIONS[1])}</p>", *html_table(FIT_HEADER, fit_rows(data))]
        if data["bands"]:
            parts += [f"<p>{e(CAPTIONS[2])}</p>", *html_table(BAND_HEADER, band_rows(data))]
        if data["figure"]:
            parts.append(inline_png(rec.folder / data["figure"], rec.name))
    return parts
