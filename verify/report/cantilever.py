"""The cantilever study: FE against ``analytic.cantilever`` for n = 2, 4, 8, 20, tip and uniform.

Built from the records of the cases of ``STUDY`` and their FE results (the stored references or
the run cache): per case the pre-slip stiffness, the first slip and the curve against the model;
for the tip load the slip sequence (each FE interface's onset against the model's event); for
the uniform load the slip front against the load (the FE's farthest slipping pair, at the
case's ``field_pressures`` and the peak, against x_s = 1.5 L_c (1 - P_0/P) and the static
estimate L_c (1 - P_0/P)); each tip-loaded cantilever against the FE three-point half model of
the same mesh (``THREE_POINT_TWIN``: span 2 L_c, no overhang, loaded to the same w; beam theory
makes its F(w)/2 the cantilever's P(w)).
"""

from __future__ import annotations

import csv
import gzip
import html
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from analytic import cantilever as model
from analytic.configurations import CANTILEVER_LOADS, cantilever_of, is_cantilever
from verify.compare.metrics import FECurve
from verify.store.fe_store import LOADING_FIELDS, SLIP_FIELDS, DamagedResult, has_fe, load_fe
from verify.store.records import CaseRecord

from .tables import html_table, markdown_table

STUDY = "Cantilever"  # the [case] study of the paper suite's cantilever cases
# the [case] study of their three-point half models (``THREE_POINT_TWIN``): companions of the
# cantilever, left out of the three-point headline (``findings.upper_bound_findings``)
TWIN_STUDY = "Cantilever: three-point half model"
TITLE = "Cantilever study"
ANCHOR = "cantilever-study"
FIGURE = "cantilever_study.png"
# per n the three-point case whose FE half model is the tip-loaded cantilever's mesh (span 2 L_c,
# no overhang, the same sheets, pressure, increments and w_max)
THREE_POINT_TWIN = {
    2: "three-point-n2-Lc5",
    4: "three-point-n4-Lc10",
    8: "three-point-n8-Lc20",
    20: "three-point-n20-Lc50",
}
TWIN_AT = (0.5, 1.5)  # the deflections w / w_0 of the load ratio, besides the largest common w
SLIP, STICK_TOL = 1, 1e-9  # fields' status of a slipping pair; the clamp's pairs (x = 0) left out


@dataclass(frozen=True)
class FrontPoint:
    """The uniform load's slip front at one load: P [N], the FE's farthest slipping pair of the
    mid-interface and of any interface [mm], the model's x_s and the static estimate [mm]
    (``within``: P inside the model's range, ``distributed_limit_load``)."""

    load: float
    fe_mid: float
    fe_any: float
    kinematic: float
    static: float
    within: bool


@dataclass(frozen=True)
class StudyCase:
    """One case of the study: its record, model (``analytic.Cantilever``), FE curve and, for
    the uniform load, the front against the load."""

    record: CaseRecord
    cantilever: model.Cantilever
    curve: FECurve
    fronts: tuple[FrontPoint, ...] = ()

    @property
    def n(self) -> int:
        return self.cantilever.specimen.n_layers

    @property
    def tip(self) -> bool:
        return self.cantilever.load == "tip"


@dataclass(frozen=True)
class CantileverStudy:
    """The study's cases, by n then load, and the three-point twins' FE curves by n."""

    cases: tuple[StudyCase, ...]
    twins: Mapping[int, FECurve]


def read_study(
    records: Sequence[CaseRecord], fe_dirs: Mapping[str, Path]
) -> CantileverStudy | None:
    """The study from the records of ``STUDY`` whose FE result can be read.

    Parameters
    ----------
    records
        The run's case records (those of other studies are ignored).
    fe_dirs
        Case name -> the folder of its FE result (stored reference or cache entry).

    Returns
    -------
    CantileverStudy | None
        None if no cantilever case of the study has an FE result.
    """
    cases = []
    for r in records:
        folder = fe_dirs.get(r.name)
        if r.study != STUDY or r.inputs is None or folder is None or not has_fe(folder):
            continue
        kind = r.inputs.configuration_type
        if not is_cantilever(kind):
            continue
        try:
            curve = load_fe(folder)
        except DamagedResult:
            continue
        cant = cantilever_of(r.inputs.specimen, kind)
        fronts = () if CANTILEVER_LOADS[kind] == "tip" else front_points(cant, curve, folder)
        cases.append(StudyCase(r, cant, curve, fronts))
    if not cases:
        return None
    cases.sort(key=lambda c: (c.n, not c.tip))
    twins = {}
    for n, name in THREE_POINT_TWIN.items():
        folder = fe_dirs.get(name)
        if folder is not None and has_fe(folder) and any(c.n == n and c.tip for c in cases):
            try:
                twins[n] = load_fe(folder)
            except DamagedResult:
                pass
    return CantileverStudy(tuple(cases), twins)


# --- the uniform load's front ------------------------------------------------------------------
def _read_rows(path: Path) -> list[dict[str, str]]:
    opener = gzip.open if path.suffix == ".gz" else open
    with opener(path, "rt", newline="") as f:  # type: ignore[operator]
        return list(csv.DictReader(f))


def farthest_slipping(rows: Sequence[Mapping[str, str]], interface: int | None) -> float:
    """The largest x of a slipping pair (the clamp's pairs left out), 0 if none slips.

    Parameters
    ----------
    rows
        The interface fields of one step (columns ``interface_from_top``, ``x_mm``,
        ``status``).
    interface
        Only this interface (from the top); None: any.

    Returns
    -------
    float
        x [mm].
    """
    xs = [
        float(r["x_mm"])
        for r in rows
        if int(float(r["status"])) == SLIP
        and float(r["x_mm"]) > STICK_TOL
        and (interface is None or int(float(r["interface_from_top"])) == interface)
    ]
    return max(xs, default=0.0)


def _steps_fields(folder: Path, curve: FECurve) -> list[tuple[float, list[dict[str, str]]]]:
    """(load P [N], fields) at the kept loading steps and the peak: from the stored files
    (``LOADING_FIELDS``, ``SLIP_FIELDS``) or a cache entry's FE run (``fe/``)."""
    from fem.output import read_run
    from verify.store.fe_store import loading_rows, peak_step

    out: list[tuple[float, list[dict[str, str]]]] = []
    peak_load = float(curve.loading[1].max())
    if (folder / LOADING_FIELDS).is_file():
        by_step: dict[str, list[dict[str, str]]] = {}
        for row in _read_rows(folder / LOADING_FIELDS):
            by_step.setdefault(row["step"], []).append(row)
        out = [(float(rows[0]["F_N"]), rows) for rows in by_step.values()]
        if (folder / SLIP_FIELDS).is_file():
            out.append((peak_load, _read_rows(folder / SLIP_FIELDS)))
    elif (folder / "fe" / "run.json").is_file():
        run = read_run(folder / "fe")
        peak = peak_step(run)
        table = loading_rows(folder / "fe", run, peak + 1)
        by_step = {}
        for values in table[1:]:
            by_step.setdefault(values[0], []).append(dict(zip(table[0], values, strict=True)))
        out = [(float(rows[0]["F_N"]), rows) for rows in by_step.values()]
    return sorted(out, key=lambda t: t[0])


def front_points(cant: model.Cantilever, curve: FECurve, folder: Path) -> tuple[FrontPoint, ...]:
    """The FE's slip front at every kept loading step past P_0, against the model's.

    Parameters
    ----------
    cant
        The uniformly loaded cantilever (even n).
    curve
        Its FE curve (the peak load).
    folder
        Its FE result's folder.

    Returns
    -------
    tuple of FrontPoint
        By increasing load.
    """
    p0 = model.first_slip_load(cant)
    limit = model.distributed_limit_load(cant)
    mid = cant.specimen.n_layers // 2
    points = []
    for load, rows in _steps_fields(folder, curve):
        if load <= p0:
            continue
        kinematic = min(1.5 * cant.length * (1.0 - p0 / load), cant.length)
        points.append(
            FrontPoint(
                load,
                farthest_slipping(rows, mid),
                farthest_slipping(rows, None),
                kinematic,
                model.composite_limit_point(cant, load),
                load <= limit * (1 + 1e-12),
            )
        )
    return tuple(points)


# --- the numbers -------------------------------------------------------------------------------
def _check(c: StudyCase, metric: str, against: str = "clamped") -> float:
    """FE / model of a check of the case's record (nan if it has none)."""
    for k in c.record.checks:
        if k.metric == metric and k.against == against and k.fe is not None and k.model:
            return float(k.fe / k.model)
    return float("nan")


def _w_ratio(c: StudyCase) -> tuple[float, float]:
    """The uniform load's FE tip deflection / the model's at the largest load the model covers
    (up to the FE's peak), and that load / P_0."""
    cant, p0 = c.cantilever, model.first_slip_load(c.cantilever)
    wl, fl = c.curve.loading
    load = min(model.distributed_limit_load(cant), float(fl.max()))
    w_fe = float(np.interp(load, fl, wl))
    return w_fe / model.tip_deflection(cant, load), load / p0


def curve_rows(study: CantileverStudy) -> list[list[str]]:
    """One row per case: FE / model of stiffness, first slip and curve, and the largest
    rotation w / L_c.

    Parameters
    ----------
    study
        The study.

    Returns
    -------
    list of list of str
        Cells: case, n, L_c, load, K, P_slip, w_slip, curve ratio, where, w_max / L_c.
    """
    rows = []
    for c in study.cases:
        wl, _ = c.curve.loading
        if c.tip:
            ratio = _check(c, "load_at", "simply_supported")
            held = _check(c, "load_at", "clamped")
            curve = f"F {ratio:.3f} free tip, {held:.3f} tip rotation held"
            where = f"w = {float(wl.max()):.3g} mm"
        else:
            w_ratio, at = _w_ratio(c)
            curve, where = f"w {w_ratio:.3f}", f"P = {at:.3g} P_0 (model's range)"
        rows.append(
            [
                c.record.name,
                str(c.n),
                f"{c.cantilever.length:g}",
                "tip" if c.tip else "uniform",
                f"{_check(c, 'pre_slip_stiffness'):.4f}",
                f"{_check(c, 'first_slip_load'):.3f}",
                f"{_check(c, 'first_slip_deflection'):.3f}",
                curve,
                where,
                f"{float(wl.max()) / c.cantilever.length:.3f}",
            ]
        )
    return rows


CURVE_HEADER = [
    "case",
    "n",
    "L_c [mm]",
    "load",
    "K FE/model",
    "P_slip FE/model",
    "w_slip FE/model",
    "curve FE/model",
    "at",
    "w_max / L_c",
]


def sequence_rows(study: CantileverStudy) -> list[list[str]]:
    """The tip load's slip sequence: each model event within the FE's range, its interfaces,
    the model's w_k and the FE's onsets of those interfaces (onset_fraction of their length).

    Parameters
    ----------
    study
        The study.

    Returns
    -------
    list of list of str
        Cells: case, event, interfaces, model w_k [mm], FE onsets [mm], FE / model.
    """
    rows = []
    for c in study.cases:
        if not c.tip:
            continue
        w_top = float(c.curve.loading[0].max())
        for e in model.tip_slip_sequence(c.cantilever).events:
            if e.deflection > w_top:
                break
            onsets = [c.curve.slip_onset.get(j) for j in e.interfaces]
            found = [w for w in onsets if w is not None]
            mean = float(np.mean(found)) if found else float("nan")
            rows.append(
                [
                    c.record.name,
                    str(e.index),
                    ", ".join(map(str, e.interfaces)),
                    f"{e.deflection:.4g}",
                    ", ".join("-" if w is None else f"{w:.4g}" for w in onsets),
                    f"{mean / e.deflection:.3f}" if found else "-",
                ]
            )
    return rows


SEQUENCE_HEADER = ["case", "event", "interfaces", "model w_k [mm]", "FE onsets [mm]", "FE/model"]


def front_rows(study: CantileverStudy) -> list[list[str]]:
    """The uniform load's front against the load, FE and both estimates, in mm.

    Parameters
    ----------
    study
        The study.

    Returns
    -------
    list of list of str
        Cells: case, P / P_0, FE mid-interface, FE any interface, 1.5 L_c (1 - P_0/P),
        L_c (1 - P_0/P), whether the model covers the load.
    """
    rows = []
    for c in study.cases:
        p0 = model.first_slip_load(c.cantilever)
        for f in c.fronts:
            rows.append(
                [
                    c.record.name,
                    f"{f.load / p0:.3f}",
                    f"{f.fe_mid:.3g}",
                    f"{f.fe_any:.3g}",
                    f"{f.kinematic:.3g}",
                    f"{f.static:.3g}",
                    "yes" if f.within else "no: other interfaces slip at the root",
                ]
            )
    return rows


FRONT_HEADER = [
    "case",
    "P / P_0",
    "FE front, mid-interface [mm]",
    "FE front, any interface [mm]",
    "x_s = 1.5 L_c (1 - P_0/P) [mm]",
    "L_c (1 - P_0/P) [mm]",
    "within the model's range",
]


@dataclass(frozen=True)
class TwinComparison:
    """The tip-loaded cantilever's FE curve P(w) against half its three-point half model's F(w)
    (the same mesh): ratios cantilever / (three-point / 2), or cantilever / three-point for the
    first slip's deflection and the onsets.

    ``stiffness``: the pre-slip stiffness (least squares through 0 on w <= w_0 / 2, as the
    ``pre_slip_stiffness`` check); ``slip_load`` and ``slip_deflection``: at the first FE slip
    of each; ``loads``: (w [mm], ratio) at ``TWIN_AT`` w_0 and the largest common w; ``energy``:
    the loop energy; ``onsets``: the smallest and largest ratio of the onsets of the interfaces
    both slip (nan, nan if none)."""

    n: int
    twin: str
    stiffness: float
    slip_load: float
    slip_deflection: float
    loads: tuple[tuple[float, float], ...]
    energy: float
    onsets: tuple[float, float]


def _secant_stiffness(curve: FECurve, w_top: float) -> float:
    """The least-squares slope through 0 of the loading branch on 0 < w <= w_top [N/mm]."""
    wl, fl = curve.loading
    sel = (wl > 0) & (wl <= w_top)
    return float(np.sum(wl[sel] * fl[sel]) / np.sum(wl[sel] ** 2))


def compare_twin(c: StudyCase, twin: FECurve) -> TwinComparison:
    """The tip-loaded cantilever against its three-point half model's FE curve.

    Parameters
    ----------
    c
        A tip-loaded case of the study.
    twin
        The FE curve of its ``THREE_POINT_TWIN`` (total load F of the whole three-point test).

    Returns
    -------
    TwinComparison
        The ratios.
    """
    w0 = model.first_slip_deflection(c.cantilever)
    cant = c.curve
    first_c, first_t = min(cant.slip_onset.values()), min(twin.slip_onset.values())
    w_end = min(float(cant.loading[0].max()), float(twin.loading[0].max()))
    at = [f * w0 for f in TWIN_AT if f * w0 < w_end] + [w_end]
    common = sorted(set(cant.slip_onset) & set(twin.slip_onset))
    onsets = [cant.slip_onset[j] / twin.slip_onset[j] for j in common]
    return TwinComparison(
        c.n,
        THREE_POINT_TWIN[c.n],
        _secant_stiffness(cant, 0.5 * w0) / (0.5 * _secant_stiffness(twin, 0.5 * w0)),
        cant.load_at(first_c) / (0.5 * twin.load_at(first_t)),
        first_c / first_t,
        tuple((w, cant.load_at(w) / (0.5 * twin.load_at(w))) for w in at),
        cant.loop_area() / (0.5 * twin.loop_area()),
        (min(onsets), max(onsets)) if onsets else (float("nan"), float("nan")),
    )


def twin_comparisons(study: CantileverStudy) -> list[TwinComparison]:
    """Each tip-loaded case with a three-point twin against it, by n.

    Parameters
    ----------
    study
        The study.

    Returns
    -------
    list of TwinComparison
        One per n with a twin.
    """
    return [compare_twin(c, study.twins[c.n]) for c in study.cases if c.tip and c.n in study.twins]


def twin_rows(study: CantileverStudy) -> list[list[str]]:
    """The table of ``twin_comparisons``, ratios to 3 significant digits past 1 (4 decimals).

    Parameters
    ----------
    study
        The study.

    Returns
    -------
    list of list of str
        Cells: n, twin, K, P_slip, w_slip, P at each w, loop energy, later onsets.
    """
    rows = []
    for t in twin_comparisons(study):
        low, high = t.onsets
        rows.append(
            [
                str(t.n),
                t.twin,
                f"{t.stiffness:.4f}",
                f"{t.slip_load:.4f}",
                f"{t.slip_deflection:.4f}",
                "; ".join(f"{r:.4f} at {w:.3g} mm" for w, r in t.loads),
                f"{t.energy:.4f}",
                "-" if np.isnan(low) else _span((low, high), ".3f"),
            ]
        )
    return rows


TWIN_HEADER = [
    "n",
    "three-point half model",
    "K cantilever / (3-pt / 2)",
    "P_slip cantilever / (F_slip / 2)",
    "w_slip cantilever / 3-pt",
    f"P / (F / 2) at w = {', '.join(f'{f:g}' for f in TWIN_AT)} w_0, w_max",
    "loop energy cantilever / (3-pt / 2)",
    "slip onsets cantilever / 3-pt",
]


def findings(study: CantileverStudy | None) -> list[str]:
    """The study's findings, one sentence each, with their numbers ([] without a study).

    Parameters
    ----------
    study
        The study, or None.

    Returns
    -------
    list of str
        Lines for the report's findings.
    """
    if study is None:
        return []
    tips = [c for c in study.cases if c.tip]
    out = []
    if tips:
        free = [_check(c, "load_at", "simply_supported") for c in tips]
        held = [_check(c, "load_at", "clamped") for c in tips]
        out.append(
            "Cantilever, tip load: the FE follows the free-tip model (F at w_max "
            f"{min(free):.3f}-{max(free):.3f} of it for n = "
            f"{', '.join(str(c.n) for c in tips)}), not the blocks' tip rotation held "
            f"({min(held):.3f}-{max(held):.3f})."
        )
    twins = twin_comparisons(study)
    if twins:
        loads = [r for t in twins for _, r in t.loads]
        slips = [t.slip_load for t in twins]
        onsets = [x for t in twins for x in t.onsets if not np.isnan(x)]
        out.append(
            "Cantilever, tip load against the FE three-point half model (span 2 L_c, no "
            "overhang, the same mesh; F/2), n = "
            f"{', '.join(str(t.n) for t in twins)}: pre-slip stiffness "
            f"{_span(t.stiffness for t in twins)}, load {_span(loads)} at w = 0.5 w_0 to "
            f"w_max, loop energy {_span(t.energy for t in twins)}; the first slip "
            f"{_span(slips)} of the load ({', '.join(f'{x:.4f}' for x in slips)}), the "
            f"interfaces' onsets {_span(onsets, '.3f')} of the half model's."
        )
    for c in study.cases:
        # fronts past a tenth of the length: a few pairs from the clamp are the mesh's
        far = [f for f in c.fronts if f.static > 0.1 * c.cantilever.length]
        if c.tip or not far:
            continue
        p0 = model.first_slip_load(c.cantilever)
        kin = [f.fe_mid / f.kinematic for f in far]
        sta = [f.fe_mid / f.static for f in far]
        out.append(
            f"Cantilever n = {c.n}, uniform load: the FE's mid-interface front lies at "
            f"{min(kin):.3f}-{max(kin):.3f} of x_s = 1.5 L_c (1 - P_0/P) and "
            f"{min(sta):.3f}-{max(sta):.3f} of the static L_c (1 - P_0/P) at P = "
            f"{far[0].load / p0:.3g}-{far[-1].load / p0:.3g} P_0"
            f" ({sum(f.within for f in far)} of {len(far)} within the model's range)."
        )
    return out


# --- the figure ----------------------------------------------------------------------------------
def write_figure(study: CantileverStudy | None, path: Path) -> Path | None:
    """Top left: P / P_0 against w / w_0 of the tip-loaded cases, FE and the free-tip model; top
    right: the same for the uniform load, the model within its range; bottom left: the uniform
    load's front x / L_c against P / P_0, FE (mid-interface: filled, any interface: open) with
    x_s and the static estimate; bottom right: the tip load's FE P against half its three-point
    half model's FE F, P / (F / 2) - 1 in % against w / w_0.

    Parameters
    ----------
    study
        The study, or None.
    path
        The PNG written (its folder created).

    Returns
    -------
    Path | None
        ``path``, or None without a study.
    """
    if study is None:
        return None
    from analytic.files import atomic_path
    from verify.store.plots import pyplot

    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(12, 9), dpi=100)
    (tip_ax, uni_ax), (front_ax, twin_ax) = axes
    colours = {n: f"C{i}" for i, n in enumerate(sorted({c.n for c in study.cases}))}
    for c in study.cases:
        cant, colour = c.cantilever, colours[c.n]
        p0, w0 = model.first_slip_load(cant), model.first_slip_deflection(cant)
        w, force = c.curve.w, c.curve.force
        ax = tip_ax if c.tip else uni_ax
        ax.plot(w / w0, force / p0, "-", color=colour, lw=1.4, label=f"FE n = {c.n}")
        if c.tip:
            cyc = model.tip_load_cycle(cant, float(c.curve.loading[0].max()))
            wm, fm, _ = cyc.as_table()
            ax.plot(wm / w0, fm / p0, "--", color=colour, lw=1.0)
        else:
            top = min(model.distributed_limit_load(cant), float(c.curve.loading[1].max()))
            dc = model.distributed_loading_curve(cant, top, samples=60)
            ax.plot(dc.tip_deflection / w0, dc.load / p0, "--", color=colour, lw=1.6)
            fl = np.array([f.load / p0 for f in c.fronts])
            front_ax.plot(fl, [f.fe_mid / cant.length for f in c.fronts], "o-", color=colour, ms=5)
            front_ax.plot(
                fl, [f.fe_any / cant.length for f in c.fronts], "o", color=colour, mfc="none"
            )
            front_ax.plot([], [], "o-", color=colour, label=f"FE n = {c.n}")
    for ax, what in ((tip_ax, "tip load"), (uni_ax, "uniform load")):
        ax.plot([], [], "k--", label="model (free tip)" if ax is tip_ax else "model, its range")
        ax.set_xlabel("tip deflection w / w_0")
        ax.set_ylabel("load P / P_0")
        ax.set_title(f"{what}: FE (solid) and model (dashed)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    ratio = np.linspace(1.0, 3.2, 200)
    front_ax.plot(ratio, np.minimum(1.5 * (1 - 1 / ratio), 1.0), "k-", label="1.5 (1 - P_0/P)")
    front_ax.plot(ratio, 1 - 1 / ratio, "k:", label="static: 1 - P_0/P")
    front_ax.set_xlabel("load P / P_0")
    front_ax.set_ylabel("slip front x / L_c")
    front_ax.set_title("uniform load: slip front\n(filled: mid-interface, open: any interface)")
    front_ax.set_ylim(0, 1.05)
    front_ax.grid(alpha=0.3)
    front_ax.legend(fontsize=8)
    _twin_panel(twin_ax, study, colours)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return path


def _twin_panel(ax: Any, study: CantileverStudy, colours: Mapping[int, str]) -> None:
    """P / (F_3pt / 2) - 1 [%] of the tip-loaded cases against w / w_0, loading branch."""
    for c in study.cases:
        twin = study.twins.get(c.n)
        if not c.tip or twin is None:
            continue
        w0 = model.first_slip_deflection(c.cantilever)
        wc, fc = c.curve.loading
        w3, f3 = twin.loading
        keep = (wc > 0) & (wc <= float(w3.max()))
        half = 0.5 * np.interp(wc[keep], w3, f3)
        ax.plot(
            wc[keep] / w0,
            100.0 * (fc[keep] / half - 1.0),
            "-",
            color=colours[c.n],
            lw=1.2,
            label=f"n = {c.n} ({THREE_POINT_TWIN[c.n]})",
        )
    ax.axhline(0.0, color="k", lw=0.6)
    ax.axvline(1.0, color="k", lw=0.6, ls=":")
    ax.set_xlabel("tip deflection w / w_0")
    ax.set_ylabel("P_cantilever / (F_3pt / 2) - 1 [%]")
    ax.set_title(
        "tip load against the FE three-point half model\n(span 2 L_c, no overhang, same mesh)"
    )
    ax.grid(alpha=0.3)
    if study.twins:
        ax.legend(fontsize=8)


# --- the section ---------------------------------------------------------------------------------
INTRO = (
    "The paper's sheets at 68 kPa as cantilevers, L_c = 25 n h (analytic.cantilever presets: "
    "the first slip at w_0 / L_c = 0.036 under the tip load, 0.013 under the uniform load), "
    "every layer's root clamped (fem.cantilever). Ratios are FE / model (the model: "
    "analytic.cantilever, free tip for the tip load's curve). The uniform load's model covers "
    "the mid-interface only, up to the load at which the next interfaces slip at the root "
    "(1.25, 1.08, 1.03 P_0 for n = 4, 8, 20; n = 2: any load): beyond, the fronts of the other "
    "interfaces and their effect on the stiffness are not modelled, and the FE's fronts there "
    "are shown against the formula's extrapolation."
)


TWIN_INTRO = (
    "Tip load against the FE three-point half model of the same mesh (span 2 L_c, no overhang, "
    "the same sheets, pressure, increments and w_max; beam theory: the cantilever's P(w) is "
    "the half model's F(w)/2). What differs: the clamp holds every node of x = 0, where the "
    "half model's symmetry edge lets them slide vertically (its layers' ends are held in x "
    "only); the load enters at the top layer's node at the free tip, where the half model "
    "loads the top node of the symmetry edge and holds a bottom node at the support; neither "
    "has an overhang. Ratios cantilever / (three-point / 2), w_0 the model's first slip:"
)


def _span(values: Iterable[float], fmt: str = ".4f") -> str:
    """``a-b`` of the smallest and largest value (``a`` if they print the same)."""
    v = list(values)
    low, high = format(min(v), fmt), format(max(v), fmt)
    return low if low == high else f"{low}-{high}"


def markdown_cantilever(study: CantileverStudy | None, figure: str | None) -> list[str]:
    """The section as Markdown lines ([] without a study).

    Parameters
    ----------
    study
        The study, or None.
    figure
        The figure's path relative to the report ("" or None: no figure).

    Returns
    -------
    list of str
        The lines.
    """
    if study is None:
        return []
    out = [f'<a id="{ANCHOR}"></a>', "", f"## {TITLE}", "", INTRO, ""]
    if figure:
        out += [f"![cantilever study]({figure})", ""]
    out += markdown_table(CURVE_HEADER, curve_rows(study)) + [""]
    out += ["Tip load, slip sequence:", ""]
    out += markdown_table(SEQUENCE_HEADER, sequence_rows(study)) + [""]
    out += ["Uniform load, slip front against the load:", ""]
    out += markdown_table(FRONT_HEADER, front_rows(study)) + [""]
    if study.twins:
        out += [TWIN_INTRO, ""] + markdown_table(TWIN_HEADER, twin_rows(study)) + [""]
    return out


def html_cantilever(study: CantileverStudy | None, image: str) -> list[str]:
    """The section as HTML elements ([] without a study).

    Parameters
    ----------
    study
        The study, or None.
    image
        The figure's ``<img>`` element ("" for none; ``tables.inline_png``).

    Returns
    -------
    list of str
        The elements.
    """
    if study is None:
        return []
    e = html.escape
    out = [f"<h2 id='{ANCHOR}'>{TITLE}</h2>", f"<p>{e(INTRO)}</p>", image]
    out += html_table(CURVE_HEADER, curve_rows(study))
    out += ["<p>Tip load, slip sequence:</p>"] + html_table(SEQUENCE_HEADER, sequence_rows(study))
    out += ["<p>Uniform load, slip front against the load:</p>"]
    out += html_table(FRONT_HEADER, front_rows(study))
    if study.twins:
        out += [f"<p>{e(TWIN_INTRO)}</p>"] + html_table(TWIN_HEADER, twin_rows(study))
    return out


def figure_of(out: Path, study: CantileverStudy | None) -> Path | None:
    """Write the study's figure into the report folder (or remove a stale one).

    Parameters
    ----------
    out
        The report folder.
    study
        The study, or None.

    Returns
    -------
    Path | None
        The figure, or None.
    """
    written = write_figure(study, out / FIGURE)
    if written is None:
        (out / FIGURE).unlink(missing_ok=True)
    return written
