"""A measured curve far off the model: loads ``MODEL_FACTOR`` or more off both of the model's
hypotheses, the likely sign of a wrong unit (a units row ``(N)`` over kN values reads them
1000x too small). The check warns, it does not refuse: the comparison is still made and shows
the warning (``comparison.json``'s ``warnings``, metrics.md, the report's measured section).
Why the factor is 10: docs/case-files.md, "Measured curves".
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from analytic import HYPOTHESES, Specimen
from analytic.scaling import scales, shape

from .curve import LOCAL_WINDOW, MeasuredCurve, load_at

MODEL_FACTOR = 10.0  # measured against the model's, either way, on both hypotheses


def peak_loads(meas: MeasuredCurve, spec: Specimen) -> dict[str, float]:
    """The load at the measured peak deflection: measured (the local line of ``load_at``) and
    each hypothesis of the model (exact).

    Parameters
    ----------
    meas
        The measured curve [mm, N].
    spec
        The specimen of the model.

    Returns
    -------
    dict[str, float]
        ``measured`` and each hypothesis -> the load [N] at ``meas.w_max``.
    """
    wl, fl = meas.loading
    loads = {"measured": load_at(wl, fl, meas.w_max, LOCAL_WINDOW * meas.w_max)}
    f_s, w_s = scales(spec)
    for hyp in HYPOTHESES:
        curve = shape(spec.n_layers, hyp)  # type: ignore[arg-type]
        loads[hyp] = float(np.asarray(curve.load(np.array([meas.w_max]), f_s, w_s))[0])
    return loads


def _off(ratios: Sequence[float]) -> float | None:
    """The smallest factor by which measured is off the model on every hypothesis (model /
    measured in ``ratios``), above ``MODEL_FACTOR`` and on one side; else None."""
    if not ratios or not all(np.isfinite(r) and r > 0 for r in ratios):
        return None
    if min(ratios) > MODEL_FACTOR:
        return float(min(ratios))
    if max(ratios) < 1.0 / MODEL_FACTOR:
        return float(1.0 / max(ratios))
    return None


def far_from_model(
    meas: MeasuredCurve, spec: Specimen, rows: Sequence[Mapping[str, Any]], unit_given: bool
) -> str | None:
    """A warning naming the file, the factor and the likely cause if the measured load at its
    peak deflection, or its pre-slip stiffness (``rows``, the metrics), is more than
    ``MODEL_FACTOR`` off both hypotheses of the model, on one side; else None.

    Parameters
    ----------
    meas
        The measured curve [mm, N].
    spec
        The specimen of the model.
    rows
        The metrics' rows (``verify.measured.engine.metrics``).
    unit_given
        The force unit was given (an option or a comparison file's key), not read from the
        file.

    Returns
    -------
    str | None
        One line, or None.
    """
    loads = peak_loads(meas, spec)
    ratios = [loads[h] / loads["measured"] if loads["measured"] else np.nan for h in HYPOTHESES]
    factor, what = _off(ratios), f"load at its peak w = {meas.w_max:g} mm"
    if factor is None:
        stiff = next((r for r in rows if r.get("metric") == "pre_slip_stiffness"), {})
        ratios = [float(stiff.get(f"{h}/measured", np.nan)) for h in HYPOTHESES]
        factor, what = _off(ratios), "pre-slip stiffness"
    if factor is None:
        return None
    side = "below" if min(ratios) > 1 else "above"
    models = ", ".join(f"{h} {r:.3g}x" for h, r in zip(HYPOTHESES, ratios, strict=True))
    stated = "is given as" if unit_given else "the file states"
    return (
        f"{meas.source}: the measured {what} is {factor:.3g}x {side} the model's (model / "
        f"measured: {models}; more than {MODEL_FACTOR:g}x off both): check its force unit: "
        f"{stated} {meas.units[1]} (and its deflection unit, {meas.units[0]}, and the specimen)"
    )
