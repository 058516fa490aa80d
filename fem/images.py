"""Slip images of a run: the deformed stack coloured by |slip| and slip along x per interface."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from analytic.files import atomic_path
from fem.fields import fields_table, interface_from_top, n_interfaces
from fem.paraview import interface_segments, stack_geometry
from fem.result import FEResult

SLIP_CMAP = "viridis"
# the thickness is drawn x EXAGGERATION in every slip image (x, the length, at scale): stacks of
# different n, and a run's images and the report's, compare by eye
EXAGGERATION = 20.0
# slip shown as "no slip" (|s| below the noise floor, ``noise_floor``); pairs slipping (status 1)
# and open (status 2) in the rows' opaque status strip, which no band underneath tints
NO_SLIP_COLOUR = "#9e9e9e"
SLIPPING_COLOUR = "#d62828"
OPEN_COLOUR = "#111111"
OVERHANG_COLOUR, OVERHANG_ALPHA = "#a8c5e6", 0.25
STRIP = 0.16  # the status strip's share of a row's height, at its bottom
ROW_INCHES = 0.42  # the height of a row of the slip-along-x panel


@dataclass(frozen=True)
class SlipScale:
    """The scale a slip image is drawn on: |slip| 0 .. ``vmax`` [mm] (colour and rows),
    below ``floor`` [mm] "no slip", and ``note``, what the scale spans (on the colourbar)."""

    vmax: float
    floor: float = 0.0
    note: str = "scale of this image"


def pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def slip_scale(tables: Sequence[Mapping[str, np.ndarray]]) -> float:
    """The largest |slip| [mm] over the tables (one shared scale); a tiny floor for none."""
    peaks = [float(np.max(np.abs(t["slip_mm"]))) for t in tables if len(t["slip_mm"])]
    return max(max(peaks, default=0.0), 1e-12)


def noise_floor(table: Mapping[str, np.ndarray], friction: float, k_tangent: float) -> float:
    """mu p_max / k_T [mm]: a sticking pair of the penalty law carries |t_T| <= mu p_N with
    g_T = t_T / k_T, so a tangential gap below this (p_max the fields' largest contact
    pressure [MPa], k_T [N/mm^3]) is the penalty spring's elastic stretch, not slip."""
    p = np.asarray(table["pressure_MPa"], dtype=float)
    return float(friction * p.max(initial=0.0) / k_tangent)


def shown_slip(table: Mapping[str, np.ndarray], floor: float) -> np.ma.MaskedArray:
    """|slip| [mm] per pair, masked ("no slip") where it is below ``floor``."""
    s = np.abs(np.asarray(table["slip_mm"], dtype=float))
    return np.ma.masked_less(s, floor) if floor > 0 else np.ma.masked_array(s)


def slip_colours() -> Any:
    """The colour map of |slip|, grey for the masked pairs ("no slip", ``shown_slip``)."""
    import matplotlib

    return matplotlib.colormaps[SLIP_CMAP].with_extremes(bad=NO_SLIP_COLOUR, under=NO_SLIP_COLOUR)


def nice_tick(v: float) -> float:
    """The largest 1, 2 or 5 x 10^k not above ``v`` (> 0): the rows' labelled tick."""
    k = 10.0 ** np.floor(np.log10(v))
    return float(max(m * k for m in (1.0, 2.0, 5.0) if m * k <= v * (1 + 1e-9)))


def colourbar_label(scale: SlipScale) -> str:
    """The colourbar's label: the quantity, its unit, what the scale spans (wrapped), and the
    floor (its grey extension, ``slip_norm``)."""
    import textwrap

    lines = ["|slip| at the interfaces [mm]", *textwrap.wrap(f"({scale.note})", 38)]
    if scale.floor > 0:
        lines.append(f"grey: no slip, < {scale.floor:.2g} mm")
    return "\n".join(lines)


def slip_norm(scale: SlipScale) -> Any:
    """|slip| floor .. vmax onto the colours (below the floor: the map's grey "under")."""
    from matplotlib.colors import Normalize

    return Normalize(min(scale.floor, 0.5 * scale.vmax), scale.vmax)


def draw_profiles(
    fig: Any,
    region: Any,
    table: Mapping[str, np.ndarray],
    scale: SlipScale,
    span: float,
    overhang: float,
    xlim: tuple[float, float] | None = None,
    cantilever: bool = False,
) -> list[Any]:
    """Slip along x, one row per interface j (from the top, top row j = 1), every row on the
    scale +-``scale.vmax`` [mm] with its value axis; the band |s| < ``scale.floor`` grey (no
    slip); an opaque strip at each row's bottom marks the pairs slipping (red) and open
    (black); the load point (x = 0), the support (x = L/2) and the overhang marked
    (``cantilever``: the clamp x = 0 and the tip x = L/2 + L_h)."""
    j_all = np.asarray(table["interface_from_top"])
    js = sorted(set(j_all.tolist()))
    grid = region.subgridspec(max(len(js), 1), 1, hspace=0.12)
    axes: list[Any] = []
    x_end = span / 2 + overhang
    vmax = scale.vmax
    lim = 1.3 * vmax
    tick = nice_tick(vmax)
    for row, j in enumerate(js):
        ax = fig.add_subplot(grid[row, 0], sharex=axes[0] if axes else None)
        m = j_all == j
        order = np.argsort(table["x_mm"][m])
        x = table["x_mm"][m][order]
        s = table["slip_mm"][m][order]
        status = table["status"][m][order] if "status" in table else np.zeros_like(x)
        if not cantilever and overhang > 0:
            ax.axvspan(span / 2, x_end, color=OVERHANG_COLOUR, alpha=OVERHANG_ALPHA, lw=0)
        if scale.floor > 0:
            ax.fill_between([0.0, x_end], -scale.floor, scale.floor, color=NO_SLIP_COLOUR, lw=0)
        strip = ax.get_xaxis_transform()  # x in data, y in the row's height
        for code, colour, label in (
            (1, SLIPPING_COLOUR, "slipping (status 1)"),
            (2, OPEN_COLOUR, "open (status 2)"),
        ):
            ax.fill_between(
                x,
                0.0,
                STRIP,
                where=status == code,
                color=colour,
                lw=0,
                step="mid",
                transform=strip,
                label=label,
            )
        ax.axhline(0.0, color="0.7", lw=0.5)
        ax.axvline(x_end if cantilever else span / 2, color="#1d3557", lw=0.8, ls="--")
        ax.plot(x, s, "k-", lw=0.9)
        ax.set_ylim(-lim, lim)
        ax.set_xlim(*(xlim if xlim is not None else (0.0, x_end)))
        ax.set_yticks([-tick, 0.0, tick])
        ax.set_yticklabels(["", "0", f"{tick:g} mm"])
        ax.tick_params(axis="y", labelsize=6, length=2, pad=1)
        ax.set_ylabel(f"j={j}", rotation=0, ha="right", va="center", fontsize=7, labelpad=2)
        if row < len(js) - 1:
            ax.tick_params(axis="x", labelbottom=False, length=0)
        axes.append(ax)
    if axes:
        top, bottom = axes[0], axes[-1]
        floor = f"; grey band: |s| < {scale.floor:.2g} mm, no slip" if scale.floor > 0 else ""
        top.set_title(
            f"slip s_j(x) [mm] along each interface j (from the top), every row on one scale "
            f"+-{vmax:.3g} mm ({scale.note})\nstrip at the rows' bottom: red slipping "
            f"(status 1), black open (status 2){floor}",
            fontsize=8,
            loc="left",
        )
        bottom.set_xlabel(
            f"x [mm] (reference; 0: the clamp); dashed: the tip x = L_c = {x_end:g} mm"
            if cantilever
            else "x [mm] (reference; 0: load point, half model); dashed: support x = L/2"
            + (f"; blue: overhang L_h = {overhang:g} mm" if overhang > 0 else ""),
            fontsize=8,
        )
    return axes


def plot_slip_profiles(
    table: Mapping[str, np.ndarray],
    path: str | os.PathLike[str],
    span: float,
    overhang: float,
    scale: SlipScale | None = None,
    title: str = "",
) -> Path:
    """The stacked slip-along-x plot alone, from per-pair fields (``read_fields_csv``), e.g. of
    a stored ``slip_fields_wmax.csv.gz``; ``scale`` the shared one (default: its own, no floor)."""
    plt = pyplot()
    scale = SlipScale(slip_scale([table])) if scale is None else scale
    n_int = len(set(np.asarray(table["interface_from_top"]).tolist()))
    height = 1.3 + ROW_INCHES * n_int
    fig = plt.figure(figsize=(10.0, height), dpi=110)
    region = fig.add_gridspec(
        1, 1, left=0.1, right=0.98, top=1 - 0.75 / height, bottom=0.55 / height
    )[0, 0]
    draw_profiles(fig, region, table, scale, span, overhang)
    if title:
        fig.suptitle(title, fontsize=9, x=0.1, ha="left", y=0.995, va="top")
    return save_figure(fig, path)


def save_figure(fig: Any, path: str | os.PathLike[str]) -> Path:
    """Write ``fig`` as a PNG atomically and close it."""
    plt = pyplot()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return Path(path)


def run_noise_floor(result: FEResult, table: Mapping[str, np.ndarray]) -> float:
    """``noise_floor`` of a run's fields with its friction and k_T (metadata
    ``k_tangent_N_mm3``); 0 (no floor) if the run does not record k_T."""
    k_t = result.metadata.get("k_tangent_N_mm3")
    if not k_t:
        return 0.0
    return noise_floor(table, result.stack.specimen.friction, float(k_t))


def plot_slip(
    result: FEResult,
    step: int,
    path: str | os.PathLike[str],
    exaggeration: float = EXAGGERATION,
    window: tuple[float, float] | None = None,
    scale: SlipScale | None = None,
    geometry: Mapping[str, np.ndarray] | None = None,
) -> Path:
    """The deformed stack, thickness x ``exaggeration``, each interface coloured by |slip| on
    ``scale`` (default: this step's largest, its noise floor), and below it the slip along x
    per interface (``draw_profiles``)."""
    from matplotlib.collections import LineCollection, PolyCollection

    plt = pyplot()
    spec = result.stack.specimen
    n = spec.n_layers
    e = exaggeration
    geometry = stack_geometry(result) if geometry is None else geometry
    n_int = n_interfaces(result)
    fields = result.fields.get(step)
    table = fields_table(fields, n_int) if fields is not None else None
    if scale is None:
        scale = SlipScale(
            slip_scale([table]) if table is not None else 1e-12,
            run_noise_floor(result, table) if table is not None else 0.0,
        )
    ref = geometry["points"]
    u = np.asarray(result.displacements[step]).reshape(-1, 2)
    shown = np.column_stack([ref[:, 0] + u[:, 0], e * ref[:, 1] + u[:, 1]])

    # heights in inches: title, the stack, the gap, the rows of the profiles, the x label
    top_in, stack_in, gap_in, bottom_in = 0.45, 3.8, 0.75, 0.55
    rows_in = max(1.2, ROW_INCHES * n_int)
    total = top_in + stack_in + gap_in + rows_in + bottom_in
    fig = plt.figure(figsize=(11.0, total), dpi=110)
    upper = fig.add_gridspec(
        1,
        2,
        width_ratios=[1.0, 0.018],
        left=0.08,
        right=0.9,
        top=1 - top_in / total,
        bottom=1 - (top_in + stack_in) / total,
        wspace=0.02,
    )
    lower_region = fig.add_gridspec(  # the same columns: the x axes line up
        1,
        2,
        width_ratios=[1.0, 0.018],
        left=0.08,
        right=0.9,
        top=(rows_in + bottom_in) / total,
        bottom=bottom_in / total,
        wspace=0.02,
    )[0, 0]
    ax = fig.add_subplot(upper[0, 0])
    cax = fig.add_subplot(upper[0, 1])
    quads = geometry["quads"]
    shade = np.where(geometry["layer_from_top"] % 2 == 0, "#d9d9d9", "#efefef")
    ax.add_collection(
        PolyCollection(shown[quads], facecolors=shade, edgecolors=shade, linewidths=0.3)
    )
    cmap = slip_colours()
    if fields is not None and table is not None and geometry["lower"].size:
        j = interface_from_top(np.asarray(fields["interface"]), n_int)
        a, b, seg_j = interface_segments(geometry, j, np.asarray(fields["x"]))
        lower = geometry["lower"]
        segs = np.stack([shown[lower[a]], shown[lower[b]]], axis=1)
        s = np.abs(np.asarray(fields["slip"]))
        lc = LineCollection(list(segs), cmap=cmap, linewidths=max(0.8, 3.0 - 0.1 * n))
        mean = 0.5 * (s[a] + s[b])
        lc.set_array(np.ma.masked_less(mean, scale.floor) if scale.floor > 0 else mean)
        lc.set_norm(slip_norm(scale))
        ax.add_collection(lc)
        for value in np.unique(seg_j):  # interface labels at the free end
            last = lower[b[seg_j == value]][np.argmax(ref[lower[b[seg_j == value]], 0])]
            ax.text(
                shown[last, 0] + 0.6,
                shown[last, 1],
                f"j={value}",
                fontsize=6,
                va="center",
                ha="left",
                color="#333",
            )
        cb = fig.colorbar(lc, cax=cax, extend="min" if scale.floor > 0 else "neither")
    else:
        from matplotlib.cm import ScalarMappable

        cb = fig.colorbar(ScalarMappable(slip_norm(scale), cmap), cax=cax)
    cb.set_label(colourbar_label(scale), fontsize=8)
    cb.ax.tick_params(labelsize=7)
    # the load point, the support and the overhang (a cantilever: the clamp and the tip)
    cantilever = is_cantilever(result)
    top_y = shown[:, 1][np.abs(ref[:, 0]) < 1e-9].max()
    y_lo, y_hi = shown[:, 1].min(), shown[:, 1].max()
    pad = 0.08 * (y_hi - y_lo)
    if cantilever:
        _mark_cantilever(ax, result, shown, ref, y_hi, pad)
    else:
        _mark_three_point(ax, spec, top_y, y_lo, y_hi, pad, float(shown[:, 0].max()))
    x_end = spec.span / 2 + spec.overhang
    xlim = window if window is not None else (-0.5, 1.08 * x_end + 1.0)
    ax.set_xlim(*xlim)
    ax.set_ylim(y_lo - 2.5 * pad, y_hi + 2.5 * pad)
    ax.set_xlabel("x [mm] (deformed)", fontsize=8)
    ax.set_ylabel(f"thickness x {e:g} + u_y [mm]", fontsize=8)
    ax.tick_params(labelsize=7)
    fig.suptitle(
        f"n = {n}, p = {spec.pressure * 1e3:g} kPa, mu = {spec.friction:g}: step {step} "
        f"({result.phase[step]}), w = {result.w[step]:.4g} mm, F = {result.F[step]:.4g} N; "
        f"|slip| at the interfaces (j = 1 .. {n_int} from the top)",
        fontsize=9,
        x=0.08,
        ha="left",
        y=0.985,
        va="top",
    )
    if table is not None:
        draw_profiles(fig, lower_region, table, scale, spec.span, spec.overhang, xlim, cantilever)
    return save_figure(fig, path)


def is_cantilever(result: FEResult) -> bool:
    """The run is a cantilever's (``fem.cantilever``: its metadata's ``configuration``)."""
    return str(result.metadata.get("configuration", "")).startswith("cantilever")


def _mark_three_point(
    ax: Any, spec: Any, top_y: float, y_lo: float, y_hi: float, pad: float, x_end: float
) -> None:
    """The load point, the support and the overhang (to the stack's end ``x_end``, deformed)
    on the deformed stack."""
    ax.annotate(
        "load point (x = 0,\nsymmetry plane)",
        xy=(0.0, top_y),
        xytext=(3.0, y_hi + 1.6 * pad),
        fontsize=7,
        arrowprops={"arrowstyle": "-|>", "color": "#b00020"},
        color="#b00020",
    )
    ax.plot(
        [spec.span / 2],
        [0.0],
        marker="^",
        ms=10,
        color="#1d3557",
        clip_on=False,
        transform=ax.transData,
        zorder=5,
    )
    ax.annotate(
        "support x = L/2",
        xy=(spec.span / 2, 0.0),
        xytext=(spec.span / 2, y_lo - 1.8 * pad),
        fontsize=7,
        ha="center",
        color="#1d3557",
    )
    if spec.overhang > 0:
        ax.axvspan(spec.span / 2, x_end, color=OVERHANG_COLOUR, alpha=OVERHANG_ALPHA, lw=0)
        ax.text(
            0.5 * (spec.span / 2 + x_end),
            y_hi + pad,
            f"overhang L_h = {spec.overhang:g} mm",
            fontsize=7,
            ha="center",
            color="#1d3557",
        )


def _mark_cantilever(
    ax: Any, result: FEResult, shown: np.ndarray, ref: np.ndarray, y_hi: float, pad: float
) -> None:
    """The clamp at x = 0 and the tip (its load, if a tip load) on the deformed stack."""
    spec = result.stack.specimen
    x_end = spec.span / 2 + spec.overhang
    root = np.abs(ref[:, 0]) < 1e-9
    ax.axvspan(-0.5, 0.0, color="0.35", alpha=0.6, lw=0)
    ax.annotate(
        "clamp (x = 0)",
        xy=(0.0, shown[root, 1].max()),
        xytext=(1.0, y_hi + 1.6 * pad),
        fontsize=7,
        color="0.2",
    )
    tip = np.abs(ref[:, 0] - x_end) < 1e-9
    i = np.flatnonzero(tip)[np.argmax(ref[tip, 1])]
    load = str(result.metadata.get("load", "tip"))
    ax.annotate(
        "tip load (x = L_c)" if load == "tip" else "tip x = L_c (w; pressure on the top face)",
        xy=(shown[i, 0], shown[i, 1]),
        xytext=(shown[i, 0] - 0.25 * x_end, y_hi + 1.6 * pad),
        fontsize=7,
        arrowprops={"arrowstyle": "-|>", "color": "#b00020"},
        color="#b00020",
    )
