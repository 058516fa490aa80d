"""Slip images from per-pair fields alone (a stored ``slip_fields_wmax.csv.gz`` or a run's
``fields_stepNNNN.csv``, ``fem.fields.read_fields_csv``), no displacement needed:

* ``slip_map_figure``: the stack in its reference configuration, thickness x ``EXAGGERATION``,
  each interface coloured by |slip| on a given scale (grey below its noise floor: no slip), and
  below it the slip along x per interface (``fem.images.draw_profiles``);
* ``slip_overlay_figure``: the paper's Fig. 5b view, s_j(x) of every interface overlaid on one
  mm axis, the interfaces a model predicts to have slipped drawn solid and named.

Interfaces are numbered j = 1 .. n-1 from the top; interface j lies (n - j) h above the bottom
face. Units mm.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fem.images import (
    EXAGGERATION,
    NO_SLIP_COLOUR,
    OVERHANG_ALPHA,
    OVERHANG_COLOUR,
    ROW_INCHES,
    SlipScale,
    colourbar_label,
    draw_profiles,
    pyplot,
    save_figure,
    shown_slip,
    slip_colours,
    slip_norm,
)

WIDTH_IN = 11.0  # every image of the stack is this wide, its axes' x range the study's
LEFT, RIGHT = 0.08, 0.88  # the axes' share of the width (right of them: the colourbar)


@dataclass(frozen=True)
class StackOutline:
    """What a slip image draws of the specimen: n layers of thickness h [mm], the span L and
    overhang L_h [mm]; ``cantilever``: x = 0 is the clamp and x = L/2 + L_h the tip."""

    n_layers: int
    thickness: float
    span: float
    overhang: float
    cantilever: bool = False

    @property
    def length(self) -> float:
        """The modelled half length L/2 + L_h [mm] (the stack's end)."""
        return self.span / 2 + self.overhang

    def interface_height(self, j: np.ndarray | int) -> Any:
        """Height of interface j (from the top) above the bottom face [mm]."""
        return (self.n_layers - np.asarray(j)) * self.thickness


def x_window(length: float) -> tuple[float, float]:
    """The x range [mm] of a stack of half length ``length``: room for the labels at its end."""
    return (-1.0, 1.06 * length + 3.0)


def slip_map_figure(
    table: Mapping[str, np.ndarray],
    stack: StackOutline,
    scale: SlipScale,
    title: str,
    xlim: tuple[float, float] | None = None,
    exaggeration: float = EXAGGERATION,
) -> Any:
    """The reference-configuration stack coloured by |slip| over the slip-along-x rows.

    Parameters
    ----------
    table
        Per-pair fields (``read_fields_csv``): ``interface_from_top``, ``x_mm``, ``slip_mm``,
        ``status``.
    stack
        The specimen's outline.
    scale
        The colour and row scale [mm], its noise floor and what it spans.
    title
        The figure's title.
    xlim
        The x range [mm] (a study's: its images at one scale); default ``x_window``.
    exaggeration
        The thickness is drawn x this (the same in every image).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (``save_figure`` writes it).
    """
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Rectangle

    plt = pyplot()
    xlim = x_window(stack.length) if xlim is None else xlim
    n, h = stack.n_layers, stack.thickness
    axes_w = WIDTH_IN * (RIGHT - LEFT)
    per_mm = axes_w / (xlim[1] - xlim[0])  # inches per mm of x
    # above and below the stack: the marks, and room for the colourbar's label
    margin_in = max(0.42, 0.5 * (2.6 - n * h * exaggeration * per_mm))
    stack_in = n * h * exaggeration * per_mm + 2 * margin_in
    j_all = np.asarray(table["interface_from_top"])
    n_rows = len(set(j_all.tolist()))
    top_in, gap_in, bottom_in = 0.55, 0.85, 0.55
    rows_in = max(1.0, ROW_INCHES * n_rows)
    total = top_in + stack_in + gap_in + rows_in + bottom_in
    fig = plt.figure(figsize=(WIDTH_IN, total), dpi=110)
    ax = fig.add_axes((LEFT, 1 - (top_in + stack_in) / total, RIGHT - LEFT, stack_in / total))
    cax = fig.add_axes((RIGHT + 0.015, 1 - (top_in + stack_in) / total, 0.012, stack_in / total))
    margin_mm = margin_in / (per_mm * exaggeration)  # in y data units (true mm)
    ax.set_xlim(*xlim)
    ax.set_ylim(-margin_mm, n * h + margin_mm)
    ax.set_aspect(exaggeration)  # 1 mm of thickness drawn as long as `exaggeration` mm of x
    for i in range(1, n + 1):  # layer i from the top spans (n - i) h .. (n - i + 1) h
        ax.add_patch(
            Rectangle(
                (0.0, (n - i) * h),
                stack.length,
                h,
                facecolor="#fbfbfb" if i % 2 else "#eeeeee",
                lw=0,
            )
        )
    cmap = slip_colours()
    shown = shown_slip(table, scale.floor)
    segments, values = [], []
    for j in sorted({int(j) for j in j_all}):
        m = np.flatnonzero(j_all == j)
        m = m[np.argsort(np.asarray(table["x_mm"])[m])]
        x = np.asarray(table["x_mm"])[m]
        y = float(stack.interface_height(j))
        segments += [[(x[k], y), (x[k + 1], y)] for k in range(len(x) - 1)]
        values.append(0.5 * (shown[m][:-1] + shown[m][1:]))  # masked if either end is
        ax.text(stack.length + 0.6, y, f"j={j}", fontsize=6, va="center", color="#333")
    spacing_pt = h * exaggeration * per_mm * 72.0  # the interfaces' distance drawn [pt]
    lc = LineCollection(segments, cmap=cmap, linewidths=min(6.0, max(1.0, 0.4 * spacing_pt)))
    lc.set_array(np.ma.concatenate(values) if values else np.ma.masked_array([]))
    lc.set_norm(slip_norm(scale))
    ax.add_collection(lc)
    open_x = np.asarray(table["x_mm"])[np.asarray(table["status"]) == 2]
    open_j = j_all[np.asarray(table["status"]) == 2]
    if open_x.size:
        ax.plot(
            open_x, stack.interface_height(open_j), "|", color="k", ms=4, label="open (status 2)"
        )
    cb = fig.colorbar(lc, cax=cax, extend="min" if scale.floor > 0 else "neither")
    cb.set_label(colourbar_label(scale), fontsize=7)
    cb.ax.tick_params(labelsize=7)
    _mark_supports(ax, stack, margin_mm)
    ax.set_xlabel("x [mm] (reference configuration)", fontsize=8)
    ax.set_ylabel(f"height [mm]\n(thickness x {exaggeration:g})", fontsize=8)
    ax.tick_params(labelsize=7)
    fig.suptitle(title, fontsize=9, x=LEFT, ha="left", y=1 - 0.08 / total, va="top")
    region = fig.add_gridspec(
        1, 1, left=LEFT, right=RIGHT, top=(rows_in + bottom_in) / total, bottom=bottom_in / total
    )[0, 0]
    draw_profiles(fig, region, table, scale, stack.span, stack.overhang, xlim, stack.cantilever)
    return fig


def _mark_supports(ax: Any, stack: StackOutline, margin_mm: float) -> None:
    """The load point and the support (a cantilever: the clamp and the tip) and the overhang,
    whose band ends at the stack's end."""
    top = stack.n_layers * stack.thickness
    if stack.cantilever:
        ax.axvspan(-1.0, 0.0, color="0.35", alpha=0.6, lw=0)
        ax.text(0.5, top + 0.45 * margin_mm, "clamp (x = 0)", fontsize=7, color="0.2")
        ax.annotate(
            "tip x = L_c",
            xy=(stack.length, top),
            xytext=(stack.length - 12.0, top + 0.55 * margin_mm),
            fontsize=7,
            color="#b00020",
            arrowprops={"arrowstyle": "-|>", "color": "#b00020"},
        )
        return
    ax.annotate(
        "load point (x = 0, symmetry plane)",
        xy=(0.0, top),
        xytext=(1.5, top + 0.55 * margin_mm),
        fontsize=7,
        color="#b00020",
        arrowprops={"arrowstyle": "-|>", "color": "#b00020"},
    )
    ax.plot([stack.span / 2], [0.0], marker="^", ms=9, color="#1d3557", clip_on=False, zorder=5)
    ax.text(stack.span / 2 + 1.5, -0.75 * margin_mm, "support x = L/2", fontsize=7, color="#1d3557")
    if stack.overhang > 0:
        ax.axvspan(stack.span / 2, stack.length, color=OVERHANG_COLOUR, alpha=OVERHANG_ALPHA, lw=0)
        ax.text(
            0.5 * (stack.span / 2 + stack.length),
            top + 0.45 * margin_mm,
            f"overhang L_h = {stack.overhang:g} mm",
            fontsize=7,
            ha="center",
            color="#1d3557",
        )


def plot_slip_map(
    table: Mapping[str, np.ndarray],
    path: str | os.PathLike[str],
    stack: StackOutline,
    scale: SlipScale,
    title: str,
    xlim: tuple[float, float] | None = None,
) -> Path:
    """``slip_map_figure`` written as a PNG."""
    return save_figure(slip_map_figure(table, stack, scale, title, xlim), path)


def slip_overlay_figure(
    table: Mapping[str, np.ndarray],
    stack: StackOutline,
    scale: SlipScale,
    title: str,
    predicted: Mapping[str, Sequence[int]],
    xlim: tuple[float, float] | None = None,
) -> Any:
    """s_j(x) of every interface overlaid on one x axis [mm] (the paper's Fig. 5b view).

    Parameters
    ----------
    table
        Per-pair fields (``read_fields_csv``).
    stack
        The specimen's outline.
    scale
        The y range +-``vmax`` [mm] (a study's), the noise floor (a grey band) and its note.
    title
        The figure's title.
    predicted
        A model's label -> the interfaces it predicts to have slipped at the fields' w; the
        first entry's are drawn solid and named, the others' listed. {}: no model.
    xlim
        The x range [mm]; default ``x_window``.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import BoundaryNorm
    from matplotlib.lines import Line2D

    plt = pyplot()
    xlim = x_window(stack.length) if xlim is None else xlim
    j_all = np.asarray(table["interface_from_top"])
    js = sorted(set(j_all.tolist()))
    n_int = max(stack.n_layers - 1, 1)
    fig = plt.figure(figsize=(WIDTH_IN, 5.6), dpi=110)
    ax = fig.add_axes((LEFT, 0.12, RIGHT - LEFT, 0.76))
    cax = fig.add_axes((RIGHT + 0.015, 0.12, 0.012, 0.76))
    from matplotlib.colors import ListedColormap

    cmap = ListedColormap(plt.get_cmap("plasma")(np.linspace(0.0, 0.85, n_int)))
    norm = BoundaryNorm(np.arange(0.5, n_int + 1.5), n_int)
    labels = list(predicted)
    main = set(predicted[labels[0]]) if labels else set()
    if not stack.cantilever and stack.overhang > 0:
        ax.axvspan(stack.span / 2, stack.length, color=OVERHANG_COLOUR, alpha=OVERHANG_ALPHA, lw=0)
    if scale.floor > 0:
        ax.fill_between([0.0, stack.length], -scale.floor, scale.floor, color=NO_SLIP_COLOUR, lw=0)
    ax.axhline(0.0, color="0.6", lw=0.5)
    ax.axvline(
        stack.length if stack.cantilever else stack.span / 2, color="#1d3557", lw=0.8, ls="--"
    )
    for j in js:
        m = np.flatnonzero(j_all == j)
        m = m[np.argsort(np.asarray(table["x_mm"])[m])]
        x, s = np.asarray(table["x_mm"])[m], np.asarray(table["slip_mm"])[m]
        slipped = j in main
        ax.plot(
            x,
            s,
            color=cmap(norm(j)),
            lw=1.6 if slipped else 0.9,
            ls="-" if slipped else ":",
            zorder=3 if slipped else 2,
        )
    ax.set_xlim(*xlim)
    ax.set_ylim(*_slip_range(np.asarray(table["slip_mm"], dtype=float), scale.vmax))
    ax.set_xlabel(
        "x [mm] (reference; "
        + (
            "0: the clamp; dashed: the tip)"
            if stack.cantilever
            else "0: load point; dashed: "
            "support x = L/2" + ("; blue: overhang)" if stack.overhang > 0 else ")")
        ),
        fontsize=8,
    )
    ax.set_ylabel("slip s_j(x) [mm]", fontsize=8)
    ax.tick_params(labelsize=7)
    cb = fig.colorbar(ScalarMappable(norm, cmap), cax=cax)
    cb.set_label("interface j (from the top)", fontsize=8)
    step = max(1, n_int // 10)
    cb.set_ticks(list(range(1, n_int + 1, step)))
    cb.ax.tick_params(labelsize=7)
    for j in main:  # the model's slipped interfaces marked on the colourbar too
        cb.ax.plot([0.5], [j], marker="o", ms=3.5, color="white", mec="k", mew=0.6)
    handles = [
        Line2D([], [], color="0.3", lw=1.6, ls="-", label=f"slipped in the {labels[0]}")
        if labels
        else Line2D([], [], color="0.3", lw=0.9, ls=":", label="no model slip sequence"),
    ]
    if labels:
        handles.append(Line2D([], [], color="0.3", lw=0.9, ls=":", label="not slipped in it"))
    if scale.floor > 0:
        handles.append(
            Line2D([], [], color=NO_SLIP_COLOUR, lw=6, label=f"|s| < {scale.floor:.2g} mm: no slip")
        )
    ax.legend(handles=handles, fontsize=7, loc="upper right", framealpha=0.9)
    lines = [f"{label}: {_interfaces(predicted[label], n_int)}" for label in labels]
    fe = sorted({int(j) for j in j_all[~np.ma.getmaskarray(shown_slip(table, scale.floor))]})
    lines.append(f"FE, |s| above the floor: {_interfaces(fe, n_int)}")
    ax.text(
        0.01,
        0.98,
        "\n".join(lines),
        transform=ax.transAxes,
        fontsize=7,
        va="top",
        bbox={"facecolor": "white", "alpha": 0.85, "lw": 0},
    )
    fig.suptitle(
        title + f"\ns_j(x) of every interface overlaid; the y range: {scale.note}",
        fontsize=9,
        x=LEFT,
        ha="left",
        y=0.985,
        va="top",
    )
    return fig


def _slip_range(s: np.ndarray, vmax: float) -> tuple[float, float]:
    """The overlay's y range [mm]: to +-1.15 ``vmax`` on the side(s) the slip takes, to
    0.25 ``vmax`` on the other (the same for every image of a study of one sign)."""
    lo = -1.15 * vmax if s.size and s.min() < -0.25 * vmax else -0.25 * vmax
    hi = 1.15 * vmax if not s.size or s.max() > 0.25 * vmax or lo > -vmax else 0.25 * vmax
    return lo, hi


def _interfaces(js: Sequence[int], n_int: int) -> str:
    """e.g. "j = 3-17 slipped (15 of 19)"; "none of 19 slipped"."""
    if not js:
        return f"none of {n_int} slipped"
    runs: list[list[int]] = []
    for j in sorted(js):
        if runs and j == runs[-1][-1] + 1:
            runs[-1].append(j)
        else:
            runs.append([j])
    text = ", ".join(f"{r[0]}-{r[-1]}" if len(r) > 2 else ", ".join(map(str, r)) for r in runs)
    return f"j = {text} slipped ({len(js)} of {n_int})"


def plot_slip_overlay(
    table: Mapping[str, np.ndarray],
    path: str | os.PathLike[str],
    stack: StackOutline,
    scale: SlipScale,
    title: str,
    predicted: Mapping[str, Sequence[int]],
    xlim: tuple[float, float] | None = None,
) -> Path:
    """``slip_overlay_figure`` written as a PNG."""
    return save_figure(slip_overlay_figure(table, stack, scale, title, predicted, xlim), path)
