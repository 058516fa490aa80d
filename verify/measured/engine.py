"""One measured load-unload curve against the model (and a stored FE curve): the comparison.

``compare_measured`` reads the curve (``verify.measured.curve.read_measured``), computes the
metrics of a case on it and on the model's curves (both hypotheses) and the FE's with the same
estimators (the fits of ``verify.measured.curve``), and optionally identifies mu (and E) from it
(``analytic.identify``) and draws the model's Monte Carlo bands from scatter in mu, E, p, h
(``analytic.uncertainty``). Writes ``metrics.csv``, ``metrics.md``, ``compare.png`` and, when
asked, ``fit.csv`` and ``bands.csv`` in the output folder, and last ``comparison.json`` (the
record the report reads). What to compare is one ``Comparison``
(``verify.measured.comparison_file``): from the options of ``layerjam compare``
(``verify.cli.compare``) or a comparison file; ``layerjam verify`` runs those of its suite
(``verify.measured.runs``). Units: mm, N, MPa.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

import analytic
from analytic import HYPOTHESES, Identification, Specimen, identify, schema
from analytic.files import atomic_write_text
from analytic.scaling import scales, shape
from analytic.uncertainty import Bands, bands
from verify.store.format import number
from verify.store.io import write_csv, write_json
from verify.store.plots import finish_load_axes, pyplot, save_figure

from .comparison_file import Comparison, check_against_curve, shown, value_names
from .curve import (
    LOCAL_WINDOW,
    PRE_SLIP_FRACTION,
    MeasuredCurve,
    knee,
    load_at,
    loop_energy,
    pre_slip_stiffness,
    read_measured,
)
from .fe_refine import FERefinement, refine_friction
from .magnitude import far_from_model
from .work import BAND_POINTS, Progress, check_work

RECORD = "comparison.json"  # written last: a folder with it holds a whole comparison
SCHEMA = 2  # the form of comparison.json and error.json (``analytic.schema``)
LABELS = {"clamped": "model, clamped (this paper)", "simply_supported": "model, simply supp. [71]"}


def compare_measured(
    c: Comparison,
    out: Path,
    plot: bool = True,
    say: Callable[[str], None] = print,
    warn: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Read the curve, compute the metrics, the fit and the bands of ``c``; write
    ``metrics.csv``, ``metrics.md``, ``fit.csv``, ``bands.csv``, ``compare.png`` and last the
    record ``RECORD`` (what the report reads) into ``out``; return the record.

    Parameters
    ----------
    c
        The comparison: measured file and units, specimen, deflections of the metrics,
        parameters to fit, scatter of the bands, FE reference.
    out
        The comparison's folder (created; its earlier record and figures removed).
    plot
        Write ``compare.png``.
    say
        Gets the lines of the console report.
    warn
        Gets each warning line (None: the standard error): a curve far off the model
        (``verify.measured.magnitude.far_from_model``: a wrong unit?), also kept in the record's
        ``warnings`` and in metrics.md.

    Returns
    -------
    dict[str, Any]
        The record written to ``RECORD``: the measured curve's summary, the metric rows
        (loads [N], deflections [mm], stiffnesses [N/mm], energies [N mm]), the fits and
        the bands.

    Raises
    ------
    ValueError
        If the curve cannot serve the comparison (``check_against_curve``: a peak past the
        span, ...) or the fit and bands would exceed the work's limit
        (``verify.measured.work.check_work``), before anything is written;
        ``MeasuredError`` for a file that cannot be read or is not a plausible curve.
    """
    spec = c.specimen
    fe = None
    if c.fe_reference is not None:
        from verify.store.fe_store import load_fe

        fe = load_fe(c.fe_reference)
    progress = Progress("reading the measured curve, lines split")  # lines not read in bulk
    try:
        meas = read_measured(c.measured, c.w_unit, c.f_unit, progress=progress)
    finally:
        progress.close()
    check_against_curve(c, meas, fe)  # before anything is written
    check_work(c, meas, value_names(c))
    at_w = list(c.at_w) if c.at_w is not None else [0.5 * meas.w_max, meas.w_max]
    out.mkdir(parents=True, exist_ok=True)
    for stale in (RECORD, "fit.csv", "bands.csv", "compare.png"):
        (out / stale).unlink(missing_ok=True)

    say(
        f"measured: {meas.source}: {meas.w.size} rows ({(~meas.unloading).sum()} loading, "
        f"{meas.unloading.sum()} unloading), columns {meas.columns[0]!r} [{meas.units[0]}], "
        f"{meas.columns[1]!r} [{meas.units[1]}], peak w = {meas.w_max:g} mm"
    )
    say(f"specimen: {spec}")
    progress = Progress("metrics, knee fits' grid points")
    rows = metrics(meas, spec, fe, at_w, progress=progress)
    progress.close()
    table = markdown(rows, fe is not None)
    say("\n" + table)
    far = far_from_model(meas, spec, rows, unit_given=c.f_unit is not None)
    warnings = [far] if far else []
    for line in warnings:
        (warn or _stderr)(f"layerjam compare: warning: {line}")
    write_csv(out / "metrics.csv", rows=rows)
    notes = "".join(f"**Warning**: {line}\n\n" for line in warnings)
    atomic_write_text(out / "metrics.md", table + "\n\n" + notes + METHODS + "\n")

    fits: dict[str, Identification] = {}
    if c.fit:
        say(f"\nidentification of {', '.join(c.fit)} (least squares on the analytic model):")
        start = time.perf_counter()
        for hyp in c.hypotheses:
            progress = Progress(f"bootstrap of the {hyp} fit")
            fits[hyp] = identify(
                spec,
                meas.w,
                meas.force,
                meas.unloading,
                parameters=c.fit,
                hypothesis=hyp,
                w_fit_max=c.fit_w_max,
                bootstrap=c.bootstrap,
                seed=c.seed,
                progress=progress,
            )
            progress.close()
            say(f"  {hyp}:\n    " + fits[hyp].summary().replace("\n", "\n    "))
        say(f"  ({time.perf_counter() - start:.2f} s)")
    fit_rows = [_fit_row(h, r, c.truth) for h, r in fits.items()]
    if c.refine_fe:
        first = fits.get("clamped", next(iter(fits.values())))
        say(f"\nmu refined on FE curves ({c.fe_element_length:g} mm elements), from the "
            f"{first.hypothesis} estimate:")  # fmt: skip
        refined = refine_friction(
            spec,
            meas.w,
            meas.force,
            meas.unloading,
            first.estimate["friction"],
            c.fe_element_length,
            c.fit_w_max,
            say=say,
        )
        lo, hi = refined.interval
        say(
            f"  friction = {refined.estimate:.5g} +- {refined.std_error:.2g} (se); "
            f"{100 * refined.level:g}% interval [{lo:.5g}, {hi:.5g}]; RMS residual "
            f"{refined.rms_residual:.3g} N; {len(refined.history)} FE solves, "
            f"{refined.seconds:.0f} s"
        )
        fit_rows.append(_refined_row(refined, c.truth))
    if fit_rows:
        write_csv(out / "fit.csv", rows=fit_rows)

    band: dict[str, Bands] = {}
    band_rows: list[dict[str, Any]] = []
    if c.scatter:
        start = time.perf_counter()
        for hyp in c.hypotheses:
            progress = Progress(f"{hyp} bands, deflections")
            band[hyp] = bands(
                spec,
                c.scatter,
                meas.w_max,
                hypothesis=hyp,
                samples=c.samples,
                points=BAND_POINTS,
                seed=c.seed,
                progress=progress,
            )
            progress.close()
        took = time.perf_counter() - start
        given = ", ".join(s.text() for s in c.scatter)
        say(f"\nbands ({c.samples} samples, {given}; {took:.2f} s):")
        columns: dict[str, Any] = {}
        for label, b in band.items():
            k = int(np.argmin(np.abs(b.w - meas.w_max)))
            lo, med, hi = b.loading[:, k]
            elo, emed, ehi = b.energy
            say(
                f"  {label}: F({b.w[k]:g} mm) median {med:.4g} N, 5-95% [{lo:.4g}, {hi:.4g}]; "
                f"loop energy median {emed:.4g} N mm, 5-95% [{elo:.4g}, {ehi:.4g}]"
            )
            band_rows.append(
                {
                    "hypothesis": label,
                    "w_mm": float(b.w[k]),
                    "F_p05_N": float(lo),
                    "F_p50_N": float(med),
                    "F_p95_N": float(hi),
                    "energy_p05_Nmm": float(elo),
                    "energy_p50_Nmm": float(emed),
                    "energy_p95_Nmm": float(ehi),
                }
            )
            columns["w_mm"] = b.w
            for name, row in zip(("p05", "p50", "p95"), b.loading, strict=True):
                columns[f"F_{label}_{name}_N"] = row
            for name, row in zip(("p05", "p50", "p95"), b.unloading[:, ::-1], strict=True):
                columns[f"F_unload_{label}_{name}_N"] = row
        write_csv(out / "bands.csv", columns=columns)
    if plot:
        png = draw(out / "compare.png", meas, spec, fe, fits, band)
        say(f"\nplot: {png}")
    say(f"tables: {out / 'metrics.csv'}, {out / 'metrics.md'}")
    record = {
        schema.KEY: SCHEMA,
        "name": c.name,
        "claim": c.claim,
        "source": shown(c.source),
        "measured": {
            "file": shown(c.measured),
            "rows": int(meas.w.size),
            "unloading_rows": int(meas.unloading.sum()),
            "peak_w_mm": float(meas.w_max),
        },
        "specimen": spec.as_dict(),
        "fe_reference": shown(c.fe_reference),
        "metrics": rows,
        "warnings": warnings,
        "fit": fit_rows,
        "fit_parameters": list(c.fit),
        "fit_w_max_mm": c.fit_w_max,
        "truth": dict(c.truth),
        "scatter": [s.text() for s in c.scatter],
        "samples": c.samples if c.scatter else 0,
        "bands": band_rows,
        "figure": "compare.png" if plot else "",
    }
    write_json(out / RECORD, record)
    return record


def _stderr(line: str) -> None:
    """A line on the standard error; a closed or full one is left alone (the record keeps it)."""
    try:
        if sys.stderr is not None:
            print(line, file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass


METHODS = (
    "Estimators (the same on every curve; `verify.measured`): knee = continuous two-segment "
    "least-squares fit over the loading branch; pre-slip stiffness = least-squares line "
    f"F = c + k w over the loading points with F <= {PRE_SLIP_FRACTION:g} x the measured knee "
    f"load; F at w = local least-squares line within +-{LOCAL_WINDOW:g} w_max (FE: "
    "interpolated); loop energy = trapezoid rule on the loop after a 5-point moving average "
    "(model: Masing's loop to the measured peak, exact; FE: trapezoid). The model curves are "
    "sampled at the measured deflections; 2F0 and w0 are Eqs. 8 and 12."
)


def _model_curve(spec: Specimen, hyp: str, meas: MeasuredCurve) -> np.ndarray:
    """The model's F at the measured points: loading, then Masing's unloading from the peak."""
    curve = shape(spec.n_layers, hyp)  # type: ignore[arg-type]
    f_s, w_s = scales(spec)
    f = np.asarray(curve.load(meas.w, f_s, w_s), dtype=float)
    unl = meas.unloading
    f[unl] = curve.unload(meas.w[unl], meas.w_max, f_s, w_s)
    return f


def metrics(
    meas: MeasuredCurve,
    spec: Specimen,
    fe: Any | None,
    at_w: list[float],
    progress: Callable[[int, int], None] = lambda done, total: None,
) -> list[dict[str, Any]]:
    """Rows: metric, unit, measured, clamped, simply_supported (, fe) and ratios to measured.

    Each curve's metric by the same estimator (``verify.measured.curve``): pre-slip
    stiffness, knee, F at the deflections ``at_w``, first slip, loop energy, curve RMS.

    Parameters
    ----------
    meas
        The measured curve [mm, N].
    spec
        The specimen of the analytical model.
    fe
        The stored FE curve (``FECurve``), or None.
    at_w
        Deflections at which the load is compared [mm].
    progress
        Called with (done, total) over the knee fits' grid points (a long curve's fits take
        a while: 1e6 rows about 20 s each).

    Returns
    -------
    list[dict[str, Any]]
        One row per metric: ``metric``, ``unit`` (N, mm, N/mm, N mm), the value per curve
        (nan where it cannot be computed) and ``<curve>/measured`` ratios.
    """
    wl, fl = meas.loading
    fits = 1 + len(HYPOTHESES) + (fe is not None)  # knee fits: measured, models, FE

    def step(k: int) -> Callable[[int, int], None]:
        return lambda done, total: progress(k * total + done, fits * total)

    k_meas = knee(wl, fl, step(0))
    f_limit = PRE_SLIP_FRACTION * k_meas.load
    window = LOCAL_WINDOW * meas.w_max
    curves: dict[str, tuple[np.ndarray, np.ndarray]] = {"measured": (wl, fl)}
    full: dict[str, np.ndarray] = {}
    for hyp in HYPOTHESES:
        full[hyp] = _model_curve(spec, hyp, meas)
        curves[hyp] = (wl, full[hyp][~meas.unloading])
    if fe is not None:
        curves["fe"] = fe.loading
    values: dict[str, dict[str, float]] = {}

    def add(name: str, key: str, fn: Any) -> None:
        try:
            values.setdefault(name, {})[key] = float(fn())
        except ValueError:
            values.setdefault(name, {})[key] = math.nan

    for k, (key, (w, f)) in enumerate(curves.items()):
        kn = k_meas if key == "measured" else knee(w, f, step(k))
        add("pre_slip_stiffness", key, lambda w=w, f=f: pre_slip_stiffness(w, f, f_limit))
        values.setdefault("knee_load", {})[key] = kn.load
        values.setdefault("knee_deflection", {})[key] = kn.w
        for x in at_w:
            if key == "fe":
                add(f"F_at_{x:g}mm", key, lambda x=x, c=fe: c.load_at(x))
            else:
                add(f"F_at_{x:g}mm", key, lambda w=w, f=f, x=x: load_at(w, f, x, window))
    for hyp in HYPOTHESES:
        values.setdefault("first_slip_load_2F0", {})[hyp] = analytic.first_slip_load(spec)
        values.setdefault("first_slip_deflection_w0", {})[hyp] = analytic.first_slip_deflection(
            spec
        )
    if fe is not None and fe.slip_onset:
        w_first = min(fe.slip_onset.values())
        values["first_slip_load_2F0"]["fe"] = fe.load_at(w_first)
        values["first_slip_deflection_w0"]["fe"] = w_first
    if meas.unloading.any():
        add("loop_energy", "measured", lambda: loop_energy(meas))
        for hyp in HYPOTHESES:
            add(
                "loop_energy",
                hyp,
                lambda hyp=hyp: analytic.dissipated_energy(spec, meas.w_max, hyp),  # type: ignore[arg-type]
            )
        if fe is not None and fe.unloading.any():
            values["loop_energy"]["fe"] = fe.loop_area()
    for hyp in HYPOTHESES:
        values.setdefault("curve_rms", {})[hyp] = float(
            np.sqrt(np.mean((full[hyp] - meas.force) ** 2))
        )
    if fe is not None:
        f_fe = np.interp(meas.w, *fe.loading)
        if fe.unloading.any():
            wu, fu = fe.unloading_branch
            f_un = np.interp(meas.w, wu, fu, left=0.0)
            f_fe = np.where(meas.unloading, f_un, f_fe)
        values["curve_rms"]["fe"] = float(np.sqrt(np.mean((f_fe - meas.force) ** 2)))
    units = {
        "pre_slip_stiffness": "N/mm",
        "knee_load": "N",
        "knee_deflection": "mm",
        "first_slip_load_2F0": "N",
        "first_slip_deflection_w0": "mm",
        "loop_energy": "N mm",
        "curve_rms": "N",
    }
    keys = ["measured", *HYPOTHESES] + (["fe"] if fe is not None else [])
    rows = []
    for name, vals in values.items():
        row: dict[str, Any] = {"metric": name, "unit": units.get(name, "N")}
        for key in keys:
            row[key] = vals.get(key, math.nan)
        ref = vals.get("measured", math.nan)
        for key in keys[1:]:
            v = vals.get(key, math.nan)
            row[f"{key}/measured"] = v / ref if ref and math.isfinite(ref) else math.nan
        rows.append(row)
    return rows


def markdown(rows: list[dict[str, Any]], with_fe: bool) -> str:
    """The metric rows as a Markdown table.

    Parameters
    ----------
    rows
        The rows of ``metrics``.
    with_fe
        Add the FE column and its ratio.

    Returns
    -------
    str
        The table, without a final newline.
    """
    keys = ["measured", *HYPOTHESES] + (["fe"] if with_fe else [])
    head = ["metric", "unit", "measured", "clamped", "simply supp."] + (["FE"] if with_fe else [])
    head += [f"{k}/meas." for k in ("clamped", "s.s.", "FE")[: len(keys) - 1]]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["metric"], r["unit"]] + [number(r[k], missing="") for k in keys]
        cells += [number(r[f"{k}/measured"], ".4f", missing="") for k in keys[1:]]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _fit_row(hyp: str, r: Identification, truth: Mapping[str, float]) -> dict[str, Any]:
    row: dict[str, Any] = {"hypothesis": hyp, "points": r.n_points, "rms_N": r.rms_residual}
    for p in r.parameters:
        row[p] = r.estimate[p]
        row[f"{p}_se"] = r.std_error[p]
        row[f"{p}_lo"], row[f"{p}_hi"] = r.interval[p]
        if p in r.bootstrap_interval:
            row[f"{p}_boot_lo"], row[f"{p}_boot_hi"] = r.bootstrap_interval[p]
        if p in truth:
            row |= _against_truth(p, r.estimate[p], r.interval[p], truth[p])
    row["level"] = r.level
    return row


def _refined_row(r: FERefinement, truth: Mapping[str, float]) -> dict[str, Any]:
    """The FE refinement as a row of fit.csv (hypothesis "fe")."""
    row: dict[str, Any] = {"hypothesis": "fe", "points": r.n_points, "rms_N": r.rms_residual}
    row |= {"friction": r.estimate, "friction_se": r.std_error}
    row["friction_lo"], row["friction_hi"] = r.interval
    if "friction" in truth:
        row |= _against_truth("friction", r.estimate, r.interval, truth["friction"])
    return row | {"level": r.level, "fe_solves": len(r.history)}


def _against_truth(
    p: str, estimate: float, interval: tuple[float, float], true: float
) -> dict[str, Any]:
    """A fit row's columns against the value that made a synthetic curve."""
    lo, hi = interval
    return {f"{p}_true": true, f"{p}_bias": estimate / true - 1.0, f"{p}_covered": lo <= true <= hi}


def draw(
    path: Path,
    meas: MeasuredCurve,
    spec: Specimen,
    fe: Any | None,
    fits: dict[str, Identification],
    band: dict[str, Bands],
) -> Path:
    """The measured curve against the models, their fits, bands and the FE, as a PNG.

    Parameters
    ----------
    path
        The PNG written.
    meas
        The measured curve [mm, N].
    spec
        The specimen of the model's curves.
    fe
        The stored FE curve, or None.
    fits
        Hypothesis -> identification (its fitted curve is drawn).
    band
        Hypothesis -> Monte Carlo bands (the 5-95% band is shaded).

    Returns
    -------
    Path
        ``path``.
    """
    fig, ax = pyplot().subplots(figsize=(7.0, 4.8), dpi=110)
    colors = {"clamped": "C0", "simply_supported": "C1"}
    for hyp, b in band.items():
        ax.fill_between(
            b.w,
            b.loading[0],
            b.loading[2],
            color=colors[hyp],
            alpha=0.18,
            lw=0,
            label=f"5-95% band, {hyp} ({b.samples} samples)",
        )
        ax.fill_between(
            b.w_unload, b.unloading[0], b.unloading[2], color=colors[hyp], alpha=0.18, lw=0
        )
    ax.plot(meas.w, meas.force, ".", ms=2.0, color="0.35", label=f"measured ({meas.w.size} pts)")
    for hyp in HYPOTHESES:
        cyc = analytic.load_unload_cycle(spec, meas.w_max, hyp)
        w, f, _ = cyc.as_table()
        ax.plot(
            w,
            f,
            "-" if hyp == "clamped" else "--",
            color=colors[hyp],
            lw=1.5,
            label=f"{LABELS[hyp]}, mu = {spec.friction:g}",
        )
    for hyp, r in fits.items():
        cyc = analytic.load_unload_cycle(r.specimen, meas.w_max, hyp)  # type: ignore[arg-type]
        w, f, _ = cyc.as_table()
        ax.plot(
            w,
            f,
            ":",
            color=colors[hyp],
            lw=1.8,
            label=f"fitted {hyp}: mu = {r.estimate['friction']:.4g}",
        )
    if fe is not None:
        ax.plot(fe.w, fe.force, "-", color="C3", lw=1.2, label="FE (stored reference)")
    title = f"{Path(meas.source).name}: n = {spec.n_layers}, p = {spec.pressure * 1e3:g} kPa"
    finish_load_axes(ax, title, legend_size=7)
    return save_figure(fig, path)
