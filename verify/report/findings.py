"""The report's findings: the paper's analytical model against itself, the FE against the
clamped "upper bound", and the checks stated as findings or known disagreements, each once."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import analytic
from analytic import Specimen
from verify.store.format import number, number_range
from verify.store.records import CaseRecord, CheckRecord

from .cantilever import TWIN_STUDY


def analytic_findings() -> list[str]:
    """Each a sentence with its numbers, computed now (tests pin the same facts).

    Returns
    -------
    list[str]
        The sentences: Eq. 14 as published against the derivation (n = 20, w in mm), the stiffness
        unchanged by the clamped model's first slip (N/mm), and w0 of Section 5.1 for n = 8 against
        Eq. 12 (mm).
    """
    spec = Specimen(n_layers=20)
    derived = analytic.slip_sequence(spec)
    published = analytic.deflection_increments_published(spec)
    w8 = analytic.first_slip_deflection(Specimen(n_layers=8))
    k = derived.stiffnesses
    return [
        "Eq. 14 as published is half the mechanics: for n = 20, w_2 = "
        f"{published[2]:.4g} mm printed vs {derived.deflection_increments[2]:.4g} mm derived "
        "(and by Eq. 15 at i = 2); Eqs. 8-13 and 15 agree with the derivation to round-off.",
        "Under the clamped hypothesis the first slip leaves the stiffness unchanged "
        f"(n = 20: {k[0]:.4g} -> {k[1]:.4g} N/mm, since 192 I/4 = 48 I): the model's first knee "
        "is at the second slip, 2 (F0 + F1).",
        f"Section 5.1 quotes w0 = 11.3 mm for n = 8; Eq. 12 with E_bar gives {w8:.4g} mm "
        f"({100 * (w8 / 11.3 - 1):+.1f}%).",
    ]


# the statuses of a check that the Findings list states, grouped across cases
STATED = ("finding", "known-disagreement")
FAILING = ("FAIL", "unexpected-pass", "error")


def check_findings(records: Sequence[CaseRecord]) -> list[str]:
    """The checks stated as findings or known disagreements, each statement once: the checks of
    one label, status and reason grouped over the cases, with the range of their values; then
    every failing check and every case that errored or is missing, one line each.

    Parameters
    ----------
    records
        The cases' records.

    Returns
    -------
    list[str]
        The lines (a failure's starts with its status in bold).
    """
    groups: dict[tuple[str, str, str], list[tuple[str, CheckRecord]]] = {}
    for r in records:
        for c in r.checks:
            if c.status in STATED:
                groups.setdefault((c.label, c.status, c.message), []).append((r.name, c))
    lines = []
    for (label, status, reason), members in groups.items():
        checks = [c for _, c in members]
        cases = ", ".join(name for name, _ in members)
        n = len(members)
        head = f"{label} ({n} case{'s' * (n != 1)}: {cases}): {measured_range(checks)}"
        if status == "finding":
            lines.append(f"{head} - a finding about the model (expect = finding), not a failure")
        else:
            lines.append(
                f"{head} - a known disagreement (expect = fail)" + (f": {reason}" if reason else "")
            )
    for r in records:
        for c in r.checks:
            if c.status in FAILING:
                lines.append(f"**{c.status}** {r.name}: {c.label}: {measured_range([c])}")
        if r.status in ("error", "missing"):
            lines.append(f"**{r.status.upper()}** {r.name}: {r.message}")
    return lines


def measured_range(checks: Sequence[CheckRecord]) -> str:
    """The numbers of checks of one label in words, each a range over the checks.

    Parameters
    ----------
    checks
        The checks (one label; at least one).

    Returns
    -------
    str
        ``FE 0.255 to 0.528, required >= 0.9`` for a minimum; ``FE .. vs model .. (rtol error
        .., tolerance ..)`` otherwise.
    """
    c = checks[0]
    fe = number_range(x.fe for x in checks)
    if c.kind == "minimum":
        return f"FE {fe}, required >= {number(c.tolerance, '.3g')}"
    model = number_range(x.model for x in checks)
    error = number_range(x.error for x in checks)
    tolerance = number_range([c.tolerance])
    return f"FE {fe} vs model {model} ({c.kind} error {error}, tolerance {tolerance})"


def upper_bound_findings(
    records: Sequence[CaseRecord], rows: Sequence[Mapping[str, Any]]
) -> list[str]:
    """The FE against the clamped model, the paper's upper bound, at w_max: per w_max the range
    of F_FE / F_clamped - 1 over the cases that slip before it (the overview's loads).

    Parameters
    ----------
    records
        The cases' records (their w_max; a cantilever and its three-point half model,
        ``cantilever.TWIN_STUDY``, are left out).
    rows
        The overview's rows (``verify.report.overview.overview_rows``).

    Returns
    -------
    list[str]
        One sentence per w_max, the largest w_max first; [] without a slipping case.
    """
    by_name = {r.name: r for r in records}
    groups: dict[float, list[tuple[str, float]]] = {}
    for row in rows:
        r = by_name.get(row["case"])
        fe, clamped = row["fe_load_N"], row["clamped_load_N"]
        slipped = math.isfinite(row["first_slip_F_ratio"])
        if r is None or not r.has_fe or r.is_cantilever or r.study == TWIN_STUDY:
            continue
        if not slipped or not (clamped > 0 and math.isfinite(fe)):
            continue
        groups.setdefault(r.w_max, []).append((r.name, fe / clamped - 1))
    lines = []
    for w_max in sorted(groups, reverse=True):
        excess = sorted(groups[w_max], key=lambda ce: ce[1])
        (low_case, low), (high_case, high) = excess[0], excess[-1]
        above = sum(e > 0 for _, e in excess)
        all_above = above == len(excess)
        below = ", below it in the others" if not all_above else ""
        lines.append(
            f'At w = {w_max:g} mm the FE is above the clamped model, the paper\'s "upper bound", '
            f"in {above} of {len(excess)} cases that slip before it{below}: "
            f"F_FE / F_clamped - 1 = {_percent(low)} ({low_case}) to {_percent(high)} ({high_case})"
            + ("; the stiffness after slip that the clamped model underestimates" * all_above)
            + " (the overview's F(w_max))."
        )
    return lines


def _percent(x: float) -> str:
    return f"{100 * x:+#.3g}%"
