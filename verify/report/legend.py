"""What each compared metric is, in the words of the report's legend (one entry per metric of
``verify.compare.metrics.METRICS``; the legend lists those that appear in the report)."""

from __future__ import annotations

from collections.abc import Sequence

from verify.compare.metrics import METRICS
from verify.store.records import CaseRecord

METRIC_DEFINITIONS = {
    "pre_slip_stiffness": "slope of the FE loading curve for w <= w0/2 (least squares through "
    "0) against the cohesive stack's 48 E_bar I / L^3 [N/mm]",
    "first_slip_deflection": "deflection of the FE's first interface slip against the model's "
    "w0 (Eq. 12) [mm]",
    "first_slip_load": "load at the FE's first interface slip against the model's 2 F0 (Eq. 8) [N]",
    "load_at": "load on the loading branch at the given deflection, FE against the model [N]",
    "curve_error": "RMS of F_FE - F_model over the FE's loading points, relative to the model's "
    "peak load [-]; 0 = the curves coincide",
    "energy": "area of the FE's load-unload loop against the model's dissipated energy "
    "(Masing loop) [N mm]",
    "slip_order": "share of the FE's interface slips that come in the model's order (centre "
    "first, then outward, symmetric pairs together) [-]; 1 = all in order",
    "between_bounds": "share of the deflections past the first slip, (1.05 w0, w_max] on 400 "
    "even steps, at which the FE lies between the simply supported model (the paper's lower "
    "bound) and the clamped one (its upper bound), with 1% slack [-]; 1 = always between",
    "upper_bound_excess": "how far the FE rises above the model meant as its upper bound: "
    "max(F_FE / F_model - 1, 0) over the FE's loading points past the model's first slip [-]; "
    "0 = never above",
}


def metrics_in(records: Sequence[CaseRecord]) -> dict[str, str]:
    """The definitions of the metrics the records check, in the order of ``METRICS``.

    Parameters
    ----------
    records
        The cases' records.

    Returns
    -------
    dict[str, str]
        Metric -> its definition (a metric without one: its ``METRICS`` doc).
    """
    used = {c.metric for r in records for c in r.checks}
    return {m: METRIC_DEFINITIONS.get(m, METRICS[m].doc) for m in METRICS if m in used} | {
        m: m for m in sorted(used - set(METRICS))
    }
