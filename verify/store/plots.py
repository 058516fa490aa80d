"""Matplotlib figures of load-deflection curves (off-screen, PNG)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from analytic.files import atomic_path


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the Agg backend, imported on first use: half a second that
    building the ``layerjam`` parser does not need.

    Returns
    -------
    Any
        The ``matplotlib.pyplot`` module.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


@dataclass(frozen=True)
class Series:
    """One curve of a plot, optionally with marked points (slips)."""

    label: str
    w: np.ndarray
    f: np.ndarray
    marks_w: np.ndarray = field(default_factory=lambda: np.zeros(0))
    marks_f: np.ndarray = field(default_factory=lambda: np.zeros(0))
    style: str = "-"


def plot_curves(path: str | Path, series: Sequence[Series], title: str) -> Path:
    """F-w plot of several curves with their slip points; written atomically as PNG.

    Parameters
    ----------
    path
        The PNG file (its folder is created).
    series
        The curves (w [mm], F [N]) and their slip points.
    title
        The plot's title.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=110)
    marked = False
    for s in series:
        (line,) = ax.plot(s.w, s.f, s.style, label=s.label, lw=1.6)
        if s.marks_w.size:
            ax.plot(s.marks_w, s.marks_f, "o", ms=3.5, color=line.get_color())
            marked = True
    if marked:  # one legend entry for the dots of every curve
        ax.plot([], [], "o", ms=3.5, color="0.4", label="slip events of the model (dots)")
    finish_load_axes(ax, title, legend_size=8)
    return save_figure(fig, path)


def finish_load_axes(ax: Any, title: str, legend_size: float) -> None:
    """Labels with units, grid, the first quadrant and the legend of an F-w plot.

    Parameters
    ----------
    ax
        The matplotlib axes.
    title
        The title.
    legend_size
        The legend's font size [pt].
    """
    ax.set_xlabel("deflection w [mm]")
    ax.set_ylabel("load F [N]")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=legend_size)


def save_figure(fig: Any, path: str | Path, layout: bool = True) -> Path:
    """Write ``fig`` as PNG atomically (``analytic.files``) and close it.

    Parameters
    ----------
    fig
        The matplotlib figure.
    path
        The PNG file.
    layout
        Apply ``tight_layout`` first (False: the figure has its layout already).

    Returns
    -------
    Path
        ``path``.
    """
    if layout:
        fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    pyplot().close(fig)
    return Path(path)
