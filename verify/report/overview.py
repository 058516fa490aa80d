"""One row per case: the FE against both models in the figures a reader looks for first.

Pre-slip stiffness and first slip (load and deflection) relative to the model (Eqs. 8, 12 and
48 E_bar I / L^3), load at w_max and loop energy of FE and both models, the FE's friction
dissipation (``ENERGY_NOTE``), the largest excess of the FE over the clamped model after the
first slip, and the cost of the FE run. Written as
``overview.csv`` (pandas-readable) and as the first table of the report.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

import analytic
from verify.compare.metrics import FECurve
from verify.store.format import number
from verify.store.io import write_csv
from verify.store.records import CaseRecord
from verify.studies.sweeps import checked, load_at_w_max, loop_energy

COLUMNS = (
    "case",
    "status",
    "pre_slip_K_ratio",
    "first_slip_F_ratio",
    "first_slip_w_ratio",
    "fe_load_N",
    "clamped_load_N",
    "simply_supported_load_N",
    "fe_energy_Nmm",
    "clamped_energy_Nmm",
    "simply_supported_energy_Nmm",
    "fe_dissipation_Nmm",
    "max_excess_over_clamped",
    "fe_seconds",
    "newton_iterations",
    "median_iterations",
)
# the two energies the overview shows, and what separates them (``fem.energy``)
ENERGY_NOTE = (
    "Loop energy: the area of the F-w loop (the load's work over the cycle); FE friction "
    "dissipation: the friction work summed over the interfaces. The loop exceeds the "
    "dissipation by the elastic energy still stored at F = 0 in the layers that friction holds "
    "bent (7% of the loop at n = 20), within the energy balance's error."
)


def ratio_of(record: CaseRecord, label: str) -> float:
    """FE / model of the record's check with this label (nan if it was not computed).

    Parameters
    ----------
    record
        The case's record.
    label
        The check's label, e.g. ``first_slip_load vs clamped``.

    Returns
    -------
    float
        FE / model, or nan.
    """
    pair = checked(record, label)
    return pair[0] / pair[1] if pair and pair[1] else float("nan")


def max_excess_over_clamped(record: CaseRecord, fe: FECurve) -> float:
    """max (F_FE / F_clamped - 1) on the loading branch past the model's first slip (of the
    three-point model: nan for a cantilever).

    Parameters
    ----------
    record
        The case's record (its specimen).
    fe
        The case's FE curve (w [mm], F [N]).

    Returns
    -------
    float
        The largest relative excess, or nan (a cantilever, or no FE point past the first slip).
    """
    if record.is_cantilever:
        return float("nan")
    spec = record.specimen
    w, F = fe.loading
    past = w > analytic.first_slip_deflection(spec)
    if not past.any():
        return float("nan")
    model = analytic.load_at(analytic.loading_curve(spec, "clamped"), w[past])
    return float(np.max(F[past] / model - 1.0))


def overview_row(record: CaseRecord, fe: FECurve | None) -> dict[str, Any]:
    """The record's row; the FE columns are nan when it has no FE curve.

    Parameters
    ----------
    record
        The case's record.
    fe
        The case's FE curve; None if it has none.

    Returns
    -------
    dict[str, Any]
        Column of ``COLUMNS`` -> value (loads in N, energies in N mm, time in s).
    """
    nan = float("nan")
    meta = record.fe_meta
    row: dict[str, Any] = {
        "case": record.name,
        "status": record.status,
        "pre_slip_K_ratio": ratio_of(record, "pre_slip_stiffness vs clamped"),
        "first_slip_F_ratio": ratio_of(record, "first_slip_load vs clamped"),
        "first_slip_w_ratio": ratio_of(record, "first_slip_deflection vs clamped"),
        "fe_dissipation_Nmm": meta.get("dissipation_N_mm", nan),
        "fe_seconds": meta.get("wall_time", nan),
        "newton_iterations": meta.get("newton_iterations", nan),
        "median_iterations": meta.get("median_iterations", nan),
    }
    load = load_at_w_max(record, fe) if fe is not None else {}
    energy = loop_energy(record, fe) if fe is not None else {}
    for source in ("fe", "clamped", "simply_supported"):
        row[f"{source}_load_N"] = load.get(source, nan)
        row[f"{source}_energy_Nmm"] = energy.get(source, nan)
    row["max_excess_over_clamped"] = max_excess_over_clamped(record, fe) if fe else nan
    return {k: row[k] for k in COLUMNS}


def overview_rows(
    records: Sequence[CaseRecord], curves: Mapping[str, FECurve]
) -> list[dict[str, Any]]:
    """The overview's rows, one per record, in their order (``overview_row``).

    Parameters
    ----------
    records
        The cases' records.
    curves
        Case name -> FE curve (a case without one gets nan FE columns).

    Returns
    -------
    list[dict[str, Any]]
        The rows.
    """
    return [overview_row(r, curves.get(r.name)) for r in records]


def write_overview(out: Path, rows: Sequence[dict[str, Any]]) -> Path:
    """``out/overview.csv``, one row per case.

    Parameters
    ----------
    out
        The report folder.
    rows
        The rows (``overview_rows``).

    Returns
    -------
    Path
        The CSV file written.
    """
    path = out / "overview.csv"
    write_csv(path, {c: [r[c] for r in rows] for c in COLUMNS})
    return path


# the format of each number column of the Markdown table
CELL_FORMATS = {
    "pre_slip_K_ratio": ".4f",
    "first_slip_F_ratio": ".3f",
    "first_slip_w_ratio": ".3f",
    "fe_dissipation_Nmm": ".2f",
    "max_excess_over_clamped": "+.3f",
    "fe_seconds": ".0f",
    "newton_iterations": ".0f",
    "median_iterations": ".1f",
}


def _joined(cells: list[str]) -> str:
    return " / ".join(cells) if any(cells) else ""


def markdown_overview(
    rows: Sequence[dict[str, Any]], link: Callable[[str], str] | None = None
) -> list[str]:
    """The overview as Markdown table lines (loads in N, energies in N mm); ``link``: the
    anchor of a case's section, to link its row to.

    Parameters
    ----------
    rows
        The rows (``overview_rows``).
    link
        Case name -> anchor of its section; None for no links.

    Returns
    -------
    list[str]
        The table's lines; none without rows.
    """
    if not rows:
        return []
    lines = [
        "| case | status | pre-slip K FE/model [-] | first slip F FE/2F0 [-] | w FE/w0 [-] "
        "| F(w_max) FE / clamped / SS [N] | loop energy FE / clamped / SS [N mm] "
        "| FE friction dissipation [N mm] "
        "| max FE/clamped - 1 [-] | FE solve [s] | Newton iterations (median per step) [-] |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    sources = ("fe", "clamped", "simply_supported")
    for r in rows:
        load = _joined([number(r[f"{s}_load_N"], ".3f", missing="") for s in sources])
        energy = _joined([number(r[f"{s}_energy_Nmm"], ".2f", missing="") for s in sources])
        case = f"[{r['case']}](#{link(r['case'])})" if link is not None else r["case"]
        c = {key: number(r[key], fmt, missing="") for key, fmt in CELL_FORMATS.items()}
        lines.append(
            f"| {case} | {r['status']} | {c['pre_slip_K_ratio']} "
            f"| {c['first_slip_F_ratio']} | {c['first_slip_w_ratio']} "
            f"| {load} | {energy} | {c['fe_dissipation_Nmm']} "
            f"| {c['max_excess_over_clamped']} "
            f"| {c['fe_seconds']} | {c['newton_iterations']} "
            f"({c['median_iterations']}) |"
        )
    return lines


def html_overview(
    rows: Sequence[dict[str, Any]], link: Callable[[str], str] | None = None
) -> list[str]:
    """The overview as an HTML table (the Markdown cells, escaped); ``link``: the anchor of a
    case's section, to link its row to.

    Parameters
    ----------
    rows
        The rows (``overview_rows``).
    link
        Case name -> anchor of its section; None for no links.

    Returns
    -------
    list[str]
        ``<table>``, its rows and ``</table>``; none without rows.
    """
    import html

    lines = markdown_overview(rows)
    if not lines:
        return []

    def cells(line: str) -> list[str]:
        return [html.escape(c.strip()) for c in line.strip().strip("|").split("|")]

    out = ["<table><tr>" + "".join(f"<th>{c}</th>" for c in cells(lines[0])) + "</tr>"]
    for line in lines[2:]:
        cs = cells(line)
        status = f"<td class='{cs[1]}'>{cs[1]}</td>"
        name = f"<a href='#{html.escape(link(cs[0]))}'>{cs[0]}</a>" if link else cs[0]
        out.append(f"<tr><td>{name}</td>{status}" + "".join(f"<td>{c}</td>" for c in cs[2:]))
    return out + ["</table>"]
