"""The figure of one case: the FE load-unload loop against the models, and the residual.

Top panel: F against w, the FE's loop shaded (its area is the loop energy), the FE's slip onsets
(one cross per interface, from ``fe_record.json``) next to the models' slip events (dots),
unloading drawn as boldly as loading. Bottom panel: F_FE - F_model against w on both branches,
for each model. Below both: the FE's loop energy and friction dissipation, and what separates
them (``energy_note``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from verify.compare.metrics import FECurve, unloading_branch

from .plots import pyplot, save_figure

FE_COLOUR = "k"
# the models' colours: dark, far from white and from each other (Okabe-Ito blue, vermillion)
MODEL_COLOURS = ("#0072B2", "#D55E00")
LINE_WIDTH = 1.6  # every branch, loading or unloading
ONSET_MARKER = "x"
LOOP_ALPHA = 0.18


@dataclass(frozen=True)
class ModelCycle:
    """A model's load-unload cycle (vertices, w [mm], F [N], unloading flags) and its slip
    events (w [mm], F [N]) on the loading branch."""

    label: str
    w: np.ndarray
    f: np.ndarray
    unloading: np.ndarray
    events_w: np.ndarray = field(default_factory=lambda: np.zeros(0))
    events_f: np.ndarray = field(default_factory=lambda: np.zeros(0))
    style: str = "-"

    @property
    def loading(self) -> tuple[np.ndarray, np.ndarray]:
        keep = ~self.unloading.astype(bool)
        return self.w[keep], self.f[keep]

    @property
    def unloading_branch(self) -> tuple[np.ndarray, np.ndarray]:
        """(w, F) of the unloading branch from its reversal, by increasing w."""
        return unloading_branch(self.w, self.f, self.unloading.astype(bool))


@dataclass(frozen=True)
class Residual:
    """F_FE - F_model [N] at the FE's deflections w [mm] on one branch."""

    w: np.ndarray
    df: np.ndarray


def residual(
    fe_w: np.ndarray, fe_f: np.ndarray, model_w: np.ndarray, model_f: np.ndarray
) -> Residual:
    """FE minus model on one branch, at the FE's points within the model's range of w.

    Parameters
    ----------
    fe_w, fe_f
        The FE branch, w [mm] increasing, F [N].
    model_w, model_f
        The model's branch (vertices), w [mm] increasing, F [N].

    Returns
    -------
    Residual
        F_FE - F_model [N] at the FE's w inside [min model_w, max model_w].
    """
    inside = (fe_w >= model_w.min() - 1e-12) & (fe_w <= model_w.max() + 1e-12)
    w = fe_w[inside]
    return Residual(w, fe_f[inside] - np.interp(w, model_w, model_f))


def fe_onset_points(fe: FECurve) -> tuple[np.ndarray, np.ndarray]:
    """The FE's slip onsets on its loading branch: (w [mm], F [N]) per interface.

    Parameters
    ----------
    fe
        The FE curve with ``slip_onset`` (interface -> w at its first slip).

    Returns
    -------
    tuple[np.ndarray, np.ndarray]
        The onsets' w, sorted, and the FE load there (interpolated on the loading branch).
    """
    w = np.sort(np.array(list(fe.slip_onset.values()), dtype=float))
    wl, fl = fe.loading
    return w, np.interp(w, wl, fl)


def energy_note(fe: FECurve) -> str:
    """The FE's two energies and what separates them, in two lines.

    The loop energy is the area of the F-w loop (the load's work over the cycle); the
    dissipation is the friction work summed over the interfaces' pairs (``fem.energy``). Their
    difference is the energy still stored when the load is back at zero - the layers held bent
    by friction at the residual deflection (bulk and penalty springs), less the vacuum's work -
    plus the energy balance's error, stated.

    Parameters
    ----------
    fe
        The FE curve (its meta holds ``dissipation_N_mm`` and
        ``max_energy_balance_error_N_mm``).

    Returns
    -------
    str
        The note; the loop energy alone for a curve without the dissipation.
    """
    dissipation = fe.meta.get("dissipation_N_mm")
    friction = (
        f"FE friction dissipation (summed over the interfaces) {dissipation:.4g} N mm"
        if dissipation is not None
        else ""
    )
    if not fe.unloading.any():
        return "FE: loading only, no loop" + (f"; {friction}" if friction else "")
    loop = fe.loop_area()
    head = f"FE loop energy (shaded area) {loop:.4g} N mm"
    if dissipation is None:
        return head
    error = fe.meta.get("max_energy_balance_error_N_mm")
    bound = f", energy balance error <= {error:.2g} N mm" if error is not None else ""
    return (
        f"{head}; {friction}.\nThe difference, {loop - dissipation:.3g} N mm, is the elastic "
        f"energy left at F = 0 in the layers that friction holds bent (bulk and penalty "
        f"springs){bound}."
    )


def case_figure(
    fe: FECurve,
    models: Sequence[ModelCycle],
    title: str,
    model_colours: Sequence[str] = MODEL_COLOURS,
) -> Any:
    """The case's figure (``matplotlib.figure.Figure``): curves above, residuals below.

    Parameters
    ----------
    fe
        The FE curve (w [mm], F [N]), its slip onsets and meta (the dissipation).
    models
        The models' cycles to the FE's peak deflection (none: the residual panel says so).
    title
        The figure's title.
    model_colours
        One colour per model.

    Returns
    -------
    Any
        The figure, not yet saved.
    """
    plt = pyplot()
    fig, (top, bottom) = plt.subplots(
        2,
        1,
        figsize=(6.6, 6.6),
        dpi=110,
        sharex=True,
        gridspec_kw={"height_ratios": (3.0, 1.4)},
    )
    if fe.unloading.any():
        top.fill(fe.w, fe.force, color="0.55", alpha=LOOP_ALPHA, lw=0, label="FE loop (area)")
    top.plot(fe.w, fe.force, "-", color=FE_COLOUR, lw=LINE_WIDTH, label="FE")
    colours = dict(zip((m.label for m in models), model_colours, strict=False))
    for m in models:
        colour = colours[m.label]
        top.plot(m.w, m.f, m.style, color=colour, lw=LINE_WIDTH, label=m.label)
        if m.events_w.size:
            top.plot(m.events_w, m.events_f, "o", ms=4, color=colour)
    if any(m.events_w.size for m in models):
        top.plot([], [], "o", ms=4, color="0.35", label="slip events of the model")
    onset_w, onset_f = fe_onset_points(fe)
    if onset_w.size:
        top.plot(
            onset_w,
            onset_f,
            ONSET_MARKER,
            ms=6,
            mew=1.3,
            color=FE_COLOUR,
            label=f"FE slip onsets ({onset_w.size} interfaces)",
            zorder=5,
        )
    top.set_ylabel("load F [N]")
    top.set_title(title, fontsize=10)
    top.grid(alpha=0.3)
    top.set_xlim(left=0)
    peak = max([float(np.nanmax(fe.force))] + [float(np.nanmax(m.f)) for m in models])
    top.set_ylim(bottom=0, top=1.08 * peak)
    top.legend(fontsize=7.5, loc="upper left")
    _residual_panel(bottom, fe, models, colours)
    fig.text(0.01, 0.005, energy_note(fe), fontsize=7.5, va="bottom", ha="left", wrap=True)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return fig


def _residual_panel(
    ax: Any, fe: FECurve, models: Sequence[ModelCycle], colours: Mapping[str, str]
) -> None:
    """F_FE - F_model against w: loading solid, unloading dotted, one colour per model."""
    wl, fl = fe.loading
    wu, fu = fe.unloading_branch if fe.unloading.any() else (np.zeros(0), np.zeros(0))
    for m in models:
        colour = colours[m.label]
        load = residual(wl, fl, *m.loading)
        ax.plot(load.w, load.df, "-", color=colour, lw=LINE_WIDTH, label=f"{m.label}, loading")
        mw, mf = m.unloading_branch
        if wu.size and mw.size > 1:
            back = residual(wu, fu, mw, mf)
            label = f"{m.label}, unloading"
            ax.plot(back.w, back.df, ":", color=colour, lw=LINE_WIDTH, label=label)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("deflection w [mm]")
    ax.set_ylabel("F_FE - F_model [N]")
    ax.grid(alpha=0.3)
    if models:
        ax.legend(fontsize=7, ncol=2, loc="best")
    else:
        ax.text(0.5, 0.5, "no model for this load", transform=ax.transAxes, ha="center")


def plot_case_figure(
    path: str | Path, fe: FECurve, models: Sequence[ModelCycle], title: str
) -> Path:
    """``case_figure`` written atomically as PNG.

    Parameters
    ----------
    path
        The PNG file (its folder is created).
    fe
        The FE curve.
    models
        The models' cycles.
    title
        The title.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig = case_figure(fe, models, title)
    return save_figure(fig, path, layout=False)
