"""The report's "Roller supports" section: the stored roller study against the point supports
and the analytic clamped model.

Reads ``reference/rollers/`` (``verify.studies.roller_files.read_study``; a damaged study is named
in one line and never used). Per roller run: F(w_max) on the rollers and on point supports (the same
n, mesh and path), the clamped model's F(w_max) (``analytic.curve``), the FE-over-model excess of
each (F / F_clamped - 1), the share of the point supports' excess the rollers remove ((F_point -
F_roller) / (F_point - F_clamped); negative: they add to it), the largest |F_roller / F_point - 1|
along the curve, and the roller's contact at w_max (length, and how far its pressure centre moved
inward from x = L/2).

The interface contact pressure at w_max (``pressure_profiles``) is summarised per run as the
mean of p_int / p over the interfaces in the band BAND_MARGIN from the load point and the
support (mid-span), and the peak within BAND_MARGIN of the support, against the capstan-like
estimate p_int / p = 1 + mu (l - x) kappa(x): the outer layers carry the friction accumulated
from the free end, N = mu p (l - x) (l = L/2 + L_h), and bend with the curvature of a
centrally loaded simply supported beam deflected by w, kappa = 24 w (L/2 - x) / L^3 (the
layers' shape, not their load: the friction carries most of it); both press the interfaces
(the compressed top layer down, the stretched bottom layer up).
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from layerjam.order import natural_sorted
from verify.store.integrity import Damaged, Found, StoredStudy
from verify.studies.roller_files import (
    CSV_NAME,
    FIELDS_NAME,
    FOLDER,
    JSON_NAME,
    PRESSURE_KPA,
    W_MAX,
    Point,
    Run,
    run_curve,
    run_status,
)

from .tables import html_table, markdown_table

ANCHOR = "roller-supports"
TITLE = "Roller supports"
FIGURE = "rollers.png"  # written into the report folder (``write_figure``)
BAND_MARGIN = 5.0  # mm: the mid-span band's distance from the load point and the support


@dataclass(frozen=True)
class RollerAgainstPoint:
    """One roller run against the point supports at the same n, at w_max."""

    run: Run
    w: float  # the largest deflection both reached [mm]
    f_roller: float
    f_point: float
    f_clamped: float
    curve_deviation: float  # max |F_roller / F_point - 1| over the common checkpoints
    contact_length: float  # [mm] at w
    centre_shift: float  # L/2 - the pressure centre's deformed x [mm] at w
    completed: bool
    stopped: str = ""

    @property
    def excess_point(self) -> float:
        return self.f_point / self.f_clamped - 1

    @property
    def excess_roller(self) -> float:
        return self.f_roller / self.f_clamped - 1

    @property
    def share_removed(self) -> float:
        """(F_point - F_roller) / (F_point - F_clamped): 1 = the whole excess, < 0 adds."""
        return (self.f_point - self.f_roller) / (self.f_point - self.f_clamped)


@dataclass(frozen=True)
class Profile:
    """The interface pressure of one run at w_max, as p_int / p."""

    run: Run
    band_mean: float  # mean over the interfaces and the mid-span band
    band_middle: float  # mean over the mid-span band of the middle interface j = n // 2
    support_peak: float  # largest within BAND_MARGIN of x = L/2
    band_excess: float  # int (p_int / p - 1) dx over the band [mm], mean over the interfaces
    support_excess: float  # the same within BAND_MARGIN of x = L/2 [mm]
    estimate: float  # the capstan estimate's mean over the band


def clamped_load(run: Run, w: float) -> float:
    """The analytic clamped model's load at deflection ``w`` for the run's specimen
    (``analytic.curve``).

    Parameters
    ----------
    run
        The roller-study run (its specimen).
    w
        The deflection [mm].

    Returns
    -------
    float
        F_clamped [N].
    """
    from analytic.curve import load_at, loading_curve

    return float(load_at(loading_curve(run.specimen, "clamped"), w))


def comparisons(study: StoredStudy[Point]) -> list[RollerAgainstPoint]:
    """Each roller run against the point supports of the same n (in the natural order of the
    runs' labels: n, then R, then mu_r).

    Parameters
    ----------
    study
        The stored roller study.

    Returns
    -------
    list[RollerAgainstPoint]
        One comparison per roller run that shares checkpoints with its point-support run.
    """
    out = []
    runs = natural_sorted(dict.fromkeys(p.run for p in study.points), lambda r: r.label)
    for run in (r for r in runs if r.is_roller):
        point, roller = run_curve(study, Run(run.n_layers)), run_curve(study, run)
        common = sorted(set(point) & set(roller))
        if not common:
            continue
        w = common[-1]
        ratios = [roller[x].force / point[x].force - 1 for x in common if point[x].force > 0]
        status = run_status(study, run)
        out.append(
            RollerAgainstPoint(
                run,
                w,
                roller[w].force,
                point[w].force,
                clamped_load(run, w),
                max(abs(r) for r in ratios) if ratios else float("nan"),
                roller[w].contact_length,
                run.half_span - roller[w].centre,
                bool(status.get("completed", False)),
                str(status.get("stopped", "")),
            )
        )
    return out


def capstan_estimate(run: Run, w: float, x: np.ndarray) -> np.ndarray:
    """1 + mu (l - x) kappa(x) at deflection w [mm] and reference x in [0, L/2] (the module's
    docstring).

    Parameters
    ----------
    run
        The run (its specimen: L, L_h, mu).
    w
        The deflection [mm].
    x
        Reference positions along the span [mm], 0 at the load point.

    Returns
    -------
    np.ndarray
        p_int / p at each ``x``.
    """
    s = run.specimen
    kappa = 24 * w * (0.5 * s.span - x) / s.span**3
    return 1 + s.friction * (0.5 * s.span + s.overhang - x) * kappa


def profiles(study: StoredStudy[Point]) -> list[Profile]:
    """Each run's interface pressure at w_max summarised (runs with stored fields only).

    Parameters
    ----------
    study
        The stored roller study (its ``fields``).

    Returns
    -------
    list[Profile]
        One profile per run with fields at w_max and points in both bands.
    """
    out = []
    for run in natural_sorted(dict.fromkeys(f.run for f in study.fields), lambda r: r.label):
        curve = run_curve(study, run)
        if W_MAX not in curve:
            continue
        p = run.specimen.pressure
        faces = [f for f in study.fields if f.run == run and f.face < run.n_layers]
        x = np.array([f.x for f in faces])
        ratio = np.array([f.pressure for f in faces]) / p
        half = run.half_span
        band = (x > BAND_MARGIN) & (x < half - BAND_MARGIN)
        near = np.abs(x - half) <= BAND_MARGIN
        if not band.any() or not near.any():
            continue
        xs = np.linspace(BAND_MARGIN, half - BAND_MARGIN, 50)
        estimate = float(np.mean(capstan_estimate(run, W_MAX, xs)))
        face = np.array([f.face for f in faces])
        middle = band & (face == run.n_layers // 2)
        means = (float(ratio[band].mean()), float(ratio[middle].mean()))
        excess = (_excess(x, ratio, face, band), _excess(x, ratio, face, near))
        out.append(Profile(run, *means, float(ratio[near].max()), *excess, estimate))
    return out


def _excess(x: np.ndarray, ratio: np.ndarray, face: np.ndarray, where: np.ndarray) -> float:
    """int (ratio - 1) dx over ``where`` (trapezoids between its pairs, per interface), the
    mean over the interfaces [mm]."""
    out = []
    for j in np.unique(face):
        m = where & (face == j)
        order = np.argsort(x[m])
        xs, ys = x[m][order], ratio[m][order] - 1
        out.append(float(np.sum(0.5 * (ys[1:] + ys[:-1]) * np.diff(xs))))
    return float(np.mean(out))


HEADER = (
    "n",
    "R [mm]",
    "mu_r [-]",
    "w [mm]",
    "F roller [N]",
    "F point [N]",
    "F clamped [N]",
    "excess point [%]",
    "excess roller [%]",
    "share of the excess removed [-]",
    "max |F_r/F_p - 1| on the curve [%]",
    "contact [mm]",
    "centre inward [mm]",
    "run",
)
PROFILE_HEADER = (
    "n",
    "support",
    "p_int/p mid-span (mean) [-]",
    "p_int/p mid-span, j = n/2 [-]",
    "p_int/p peak near the support [-]",
    "int (p_int/p - 1) dx mid-span [mm]",
    "int (p_int/p - 1) dx near the support [mm]",
    "capstan estimate 1 + mu (l - x) kappa (mean) [-]",
)


def intro() -> str:
    """What the section compares, in one paragraph: the specimens, the roller and point supports,
    the mesh and the measures of the table.

    Returns
    -------
    str
        The paragraph.
    """
    return (
        f"The paper's stacks (n layers, {PRESSURE_KPA:g} kPa, L = 100 mm, L_h = 40 mm) loaded "
        f"to {W_MAX:g} mm on rigid roller supports (fem.rollers: penalty contact of the bottom "
        "face with a circle of radius R, roller friction mu_r) and on point supports (the "
        "support node held), same mesh (2 mm elements, 0.5 mm at the load point and the "
        "support, 1 element per layer, order 2) and solver settings, loading only. Excess: "
        "F / F_clamped - 1 against the analytic clamped model. Share removed: (F_point - "
        "F_roller) / (F_point - F_clamped) (1: the rollers account for the whole excess; < 0: "
        "they add to it). Centre inward: L/2 minus the roller pressure's centre. Data: "
        f"reference/{FOLDER}/{CSV_NAME}, {FIELDS_NAME} (+ {JSON_NAME})."
    )


def summary(rows: Sequence[RollerAgainstPoint]) -> str:
    """Per n: the point supports' excess, and the rollers' without and with roller friction.

    Parameters
    ----------
    rows
        The comparisons (``comparisons``).

    Returns
    -------
    str
        The sentence; "No roller run to compare." without rows.
    """
    if not rows:
        return "No roller run to compare."
    parts = []
    for n in sorted({r.run.n_layers for r in rows}):
        mine = [r for r in rows if r.run.n_layers == n]
        text = f"n = {n}: point supports {100 * mine[0].excess_point:+.1f}% over the clamped model"
        for label, group in (
            ("frictionless rollers", [r for r in mine if r.run.friction == 0]),
            ("rollers with friction", [r for r in mine if r.run.friction > 0]),
        ):
            if group:
                excess = _span([100 * r.excess_roller for r in group], "{:+.1f}%")
                shares = _span([r.share_removed for r in group], "{:.2f}")
                radii = ", ".join(f"{r.run.radius:g}" for r in group)
                text += f", {label} {excess} (R = {radii} mm; share of the excess removed {shares})"
        parts.append(text)
    return "; ".join(parts) + "."


def findings(found: Found[StoredStudy[Point]]) -> list[str]:
    """The study's finding for the report's Findings list ([] without a usable study).

    Parameters
    ----------
    found
        What ``read_study`` found.

    Returns
    -------
    list[str]
        One line: the study's summary.
    """
    if not isinstance(found, StoredStudy):
        return []
    rows = comparisons(found)
    if not rows:
        return []
    return [
        f"Roller supports (reference/{FOLDER}, F at {W_MAX:g} mm against the clamped model): "
        + summary(rows)
    ]


def _span(values: Sequence[float], fmt: str) -> str:
    lo, hi = fmt.format(min(values)), fmt.format(max(values))
    return lo if lo == hi else f"{lo} to {hi}"


def _cells(r: RollerAgainstPoint) -> list[str]:
    run = "completed" if r.completed else f"stopped: {r.stopped[:60] or '?'}"
    return [
        str(r.run.n_layers),
        f"{r.run.radius:g}",
        f"{r.run.friction:g}",
        f"{r.w:g}",
        f"{r.f_roller:.4g}",
        f"{r.f_point:.4g}",
        f"{r.f_clamped:.4g}",
        f"{100 * r.excess_point:+.1f}%",
        f"{100 * r.excess_roller:+.1f}%",
        f"{r.share_removed:.2f}",
        f"{100 * r.curve_deviation:.1f}%",
        f"{r.contact_length:.2f}",
        f"{r.centre_shift:.2f}",
        run,
    ]


def _profile_cells(p: Profile) -> list[str]:
    support = f"R = {p.run.radius:g}, mu_r = {p.run.friction:g}" if p.run.is_roller else "point"
    return [
        str(p.run.n_layers),
        support,
        f"{p.band_mean:.3f}",
        f"{p.band_middle:.3f}",
        f"{p.support_peak:.2f}",
        f"{p.band_excess:.2f}",
        f"{p.support_excess:.2f}",
        f"{p.estimate:.3f}",
    ]


def _profile_intro() -> str:
    return (
        f"Interface contact pressure at {W_MAX:g} mm (FE, every interface): its mean in the "
        f"mid-span band {BAND_MARGIN:g} mm < x < L/2 - {BAND_MARGIN:g} mm, its peak within "
        f"{BAND_MARGIN:g} mm of the support, the excess over p integrated along x in both "
        "zones (mean over the interfaces; times mu p b it is the added friction force of one "
        "interface), against the capstan estimate: the outer layers' "
        "friction-borne axial force N = mu p (l - x) times the curvature of a centrally loaded "
        "simply supported beam deflected by w, kappa = 24 w (L/2 - x) / L^3 (l = L/2 + L_h)."
    )


def markdown_rollers(found: Found[StoredStudy[Point]], figure: str | None = None) -> list[str]:
    """The section as Markdown lines ([] without a stored study).

    Parameters
    ----------
    found
        What ``read_study`` found.
    figure
        The figure's path relative to the report; None for no figure.

    Returns
    -------
    list[str]
        The anchor, heading, intro, tables, summary and figure; a damaged file's line instead.
    """
    if found is None:
        return []
    out = [f'<a id="{ANCHOR}"></a>', "", f"## {TITLE}", ""]
    if isinstance(found, Damaged):
        return out + [_damaged(found), ""]
    rows = comparisons(found)
    out += [intro(), "", *markdown_table(HEADER, [_cells(r) for r in rows]), "", summary(rows), ""]
    prof = profiles(found)
    if prof:
        out += [_profile_intro(), ""]
        out += markdown_table(PROFILE_HEADER, [_profile_cells(p) for p in prof]) + [""]
    return out + ([f"![roller supports]({figure})", ""] if figure else [])


def html_rollers(found: Found[StoredStudy[Point]], figure: str = "") -> list[str]:
    """The section as HTML elements ([] without a stored study); ``figure``: an <img>.

    Parameters
    ----------
    found
        What ``read_study`` found.
    figure
        The figure's ``<img>`` element ("" for none).

    Returns
    -------
    list[str]
        The heading, intro, tables, summary and figure; a damaged file's line instead.
    """
    if found is None:
        return []
    e = html.escape
    parts = [f"<h2 id='{ANCHOR}'>{TITLE}</h2>"]
    if isinstance(found, Damaged):
        return parts + [f"<p class='FAIL'>{e(_damaged(found))}</p>"]
    rows = comparisons(found)
    parts += [f"<p>{e(intro())}</p>", *html_table(HEADER, [_cells(r) for r in rows])]
    parts.append(f"<p>{e(summary(rows))}</p>")
    prof = profiles(found)
    if prof:
        parts += [f"<p>{e(_profile_intro())}</p>"]
        parts += html_table(PROFILE_HEADER, [_profile_cells(p) for p in prof])
    return parts + [figure]


def _damaged(d: Damaged) -> str:
    return f"{d.name} (reference/{FOLDER}) is damaged and not used: {d.reason}."


# the radii's colours (dark, far apart: Okabe-Ito) and the interfaces' line styles
RADIUS_COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#000000")
INTERFACE_STYLES = ("-", "--", ":")


def rollers_figure(found: StoredStudy[Point]) -> Any:
    """The study's figure (``matplotlib.figure.Figure``), a few curves per panel: above,
    F_roller / F_point against w, one panel per n (columns) and roller friction (rows), one
    colour per radius; below, the interface pressure p_int / p along x at w_max for the largest
    n with fields, one panel per support (point, the first roller run), interfaces 1, n/2 and
    n - 1 with the capstan estimate dashed.

    Parameters
    ----------
    found
        The stored study.

    Returns
    -------
    Any
        The figure, not yet saved.
    """
    from verify.store.plots import pyplot

    rows = comparisons(found)
    ns = sorted({c.run.n_layers for c in rows})
    frictions = sorted({c.run.friction for c in rows})
    radii = sorted({c.run.radius for c in rows})
    colours = {r: RADIUS_COLOURS[k % len(RADIUS_COLOURS)] for k, r in enumerate(radii)}
    fig = pyplot().figure(figsize=(12.0, 3.0 * (len(frictions) + 1.3)), dpi=100)
    cols = max(len(ns), 1) * 2  # the ratio panels take 2 columns each, the pressure ones half
    grid = fig.add_gridspec(len(frictions) + 1, cols, height_ratios=[1] * len(frictions) + [1.3])
    first = None
    for i, mu in enumerate(frictions):
        for j, n in enumerate(ns):
            ax = fig.add_subplot(grid[i, 2 * j : 2 * j + 2], sharey=first)
            first = first or ax
            panel = [c for c in rows if c.run.n_layers == n and c.run.friction == mu]
            for c in sorted(panel, key=lambda c: c.run.radius):
                point, roller = run_curve(found, Run(n)), run_curve(found, c.run)
                ws = sorted(set(point) & set(roller))
                ratio = [roller[w].force / point[w].force for w in ws]
                colour = colours[c.run.radius]
                ax.plot(
                    ws, ratio, "-o", ms=2.5, lw=1.4, color=colour, label=f"R = {c.run.radius:g} mm"
                )
            ax.axhline(1.0, color="k", lw=0.8)
            ax.set_title(f"n = {n}, roller friction mu_r = {mu:g}", fontsize=9)
            ax.grid(alpha=0.3)
            ax.set_xlabel("w [mm]", fontsize=8)
            if j == 0:
                ax.set_ylabel("F_roller / F_point")
            ax.legend(fontsize=7)
    runs = list(dict.fromkeys(f.run for f in found.fields))
    if runs:
        n = max(r.n_layers for r in runs)
        shown = [r for r in runs if r.n_layers == n and not r.is_roller][:1]
        shown += [r for r in runs if r.n_layers == n and r.is_roller][:1]
        half = cols // 2
        for k, run in enumerate(shown):
            ax = fig.add_subplot(grid[len(frictions), k * half : (k + 1) * half])
            _pressure_panel(found, run, ax)
    fig.tight_layout()
    return fig


def write_figure(found: Found[StoredStudy[Point]], path: Path) -> Path | None:
    """``rollers_figure`` as PNG (None without a usable study).

    Parameters
    ----------
    found
        What ``read_study`` found.
    path
        The PNG file (its folder is created).

    Returns
    -------
    Path | None
        ``path``, or None.
    """
    if not isinstance(found, StoredStudy):
        return None
    from analytic.files import atomic_path
    from verify.store.plots import pyplot

    fig = rollers_figure(found)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    pyplot().close(fig)
    return path


def _pressure_panel(found: StoredStudy[Point], run: Run, ax: Any) -> None:
    """p_int / p along x at w_max for one run: interfaces 1, n/2, n - 1, the capstan estimate."""
    n, p = run.n_layers, run.specimen.pressure
    faces = [f for f in found.fields if f.run == run and f.face < n]
    for j, style in zip((1, n // 2, n - 1), INTERFACE_STYLES, strict=True):
        points = sorted((f.x, f.pressure / p) for f in faces if f.face == j)
        if points:
            ax.plot(*zip(*points, strict=True), style, color="#0072B2", lw=1.2, label=f"j = {j}")
    xs = np.linspace(0.0, run.half_span, 100)
    ax.plot(
        xs,
        capstan_estimate(run, W_MAX, xs),
        "--",
        color="#D55E00",
        lw=1.8,
        label="capstan estimate",
    )
    kind = f"rollers R = {run.radius:g} mm" if run.is_roller else "point supports"
    ax.set_ylim(0, 3)
    ax.set_xlabel("x [mm] (0: load point, L/2 = 50: support)")
    ax.set_ylabel("p_int / p")
    ax.set_title(f"n = {n}, {kind}: interface pressure at w = {W_MAX:g} mm", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
