"""The report's overview figure: the FE loading curves of the cases against both hypotheses of
the model, the FE's slip onsets and the model's slip events marked, one panel per study.

Built from what the report already has: each case's FE curve (with its interfaces' slip onsets)
and the analytic model of its specimen. One panel per sweep study (the cases that differ in one
parameter); without studies one panel of the three-point cases (at most ``MAX_CURVES``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

import analytic
from verify.compare.metrics import FECurve
from verify.store.plots import pyplot, save_figure
from verify.store.records import CaseRecord
from verify.studies.sweeps import AXIS, SweepStudy

FIGURE = "overview.png"
MAX_CURVES = 5  # per panel
COLOURS = ("#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00")  # Okabe-Ito
HYPOTHESES = (("clamped", "--", "s"), ("simply_supported", ":", "^"))


def panels(
    records: Sequence[CaseRecord], studies: Sequence[SweepStudy], curves: Mapping[str, FECurve]
) -> list[tuple[str, list[tuple[str, CaseRecord]]]]:
    """The figure's panels: title and (label, record) of each curve.

    Parameters
    ----------
    records
        The cases' records.
    studies
        The sweep studies (a panel each, its members labelled by the swept value).
    curves
        Case name -> FE curve (a case without one is left out).

    Returns
    -------
    list[tuple[str, list[tuple[str, CaseRecord]]]]
        The panels with at least one curve.
    """
    out = []
    for study in studies:
        axis = AXIS[study.sweep.field]
        members = [
            (f"{axis.symbol} = {axis.show(_value(r, study.sweep.field))}{_unit(axis.unit)}", r)
            for r in study.sweep.members
            if r.name in curves and not r.is_cantilever
        ]
        if members:
            out.append((f"{study.sweep.name} sweep", members[:MAX_CURVES]))
    if not out:
        cases = [(r.name, r) for r in records if r.name in curves and not r.is_cantilever]
        if cases:
            out.append(("cases", cases[:MAX_CURVES]))
    return out


def _value(record: CaseRecord, field: str) -> float:
    return float(getattr(record.specimen, field))


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""


def write_overview_figure(
    path: Path,
    records: Sequence[CaseRecord],
    studies: Sequence[SweepStudy],
    curves: Mapping[str, FECurve],
) -> Path | None:
    """Write the figure (``panels``) as PNG; None (and nothing written) without a panel.

    Parameters
    ----------
    path
        The PNG file.
    records
        The cases' records.
    studies
        The sweep studies.
    curves
        Case name -> FE curve.

    Returns
    -------
    Path | None
        ``path``, or None.
    """
    found = panels(records, studies, curves)
    if not found:
        return None
    plt = pyplot()
    cols = min(2, len(found))
    rows = -(-len(found) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.2 * cols, 3.8 * rows), dpi=100, squeeze=False)
    for ax, (title, members) in zip(axes.flat, found, strict=False):
        _panel(ax, title, members, curves)
    for ax in list(axes.flat)[len(found) :]:
        ax.axis("off")
    fig.suptitle(
        "FE (solid) against the clamped (dashed) and simply supported (dotted) model, loading; "
        "filled dots: FE slip onsets, open marks: the models' slip events",
        fontsize=10,
    )
    return save_figure(fig, path)


def _panel(
    ax: object, title: str, members: list[tuple[str, CaseRecord]], curves: Mapping[str, FECurve]
) -> None:
    from matplotlib.lines import Line2D

    drawn: list[np.ndarray] = []  # model curves already drawn (identical ones once, in grey)
    for i, (label, r) in enumerate(members):
        colour = COLOURS[i % len(COLOURS)]
        fe, spec = curves[r.name], r.specimen
        w, f = fe.loading
        ax.plot(w, f, "-", color=colour, lw=1.8, label=label)  # type: ignore[attr-defined]
        onset = np.array(sorted(fe.slip_onset.values()))
        onset = onset[onset <= w.max()]
        if onset.size:
            ax.plot(onset, np.interp(onset, w, f), "o", ms=4, color=colour)  # type: ignore[attr-defined]
        grid = np.linspace(0.0, float(w.max()), 200)
        for hyp, style, mark in HYPOTHESES:
            model = analytic.load_at(analytic.loading_curve(spec, hyp), grid)  # type: ignore[arg-type]
            shared = any(m.shape == model.shape and np.allclose(m, model) for m in drawn)
            if shared:
                continue
            drawn.append(model)
            same = all(
                np.allclose(
                    model,
                    analytic.load_at(analytic.loading_curve(o.specimen, hyp), grid),  # type: ignore[arg-type]
                )
                for _, o in members
            )
            c = "0.35" if same and len(members) > 1 else colour
            ax.plot(grid, model, style, color=c, lw=1.2)  # type: ignore[attr-defined]
            seq = analytic.slip_sequence(spec, hyp)  # type: ignore[arg-type]
            keep = seq.deflections <= grid[-1]
            ax.plot(  # type: ignore[attr-defined]
                seq.deflections[keep], seq.loads[keep], mark, ms=4.5, mfc="none", color=c
            )
    ax.set_title(title, fontsize=10)  # type: ignore[attr-defined]
    ax.set_xlabel("deflection w [mm]")  # type: ignore[attr-defined]
    ax.set_ylabel("load F [N]")  # type: ignore[attr-defined]
    ax.grid(alpha=0.3)  # type: ignore[attr-defined]
    ax.set_xlim(left=0)  # type: ignore[attr-defined]
    ax.set_ylim(bottom=0)  # type: ignore[attr-defined]
    key = [
        Line2D([], [], color="k", ls="--", marker="s", mfc="none", ms=4, label="clamped model"),
        Line2D([], [], color="k", ls=":", marker="^", mfc="none", ms=4, label="simply supported"),
        Line2D([], [], color="k", ls="", marker="o", ms=4, label="FE slip onset"),
    ]
    handles, _ = ax.get_legend_handles_labels()  # type: ignore[attr-defined]
    ax.legend(handles=handles + key, fontsize=7.5, loc="best", ncol=2)  # type: ignore[attr-defined]
