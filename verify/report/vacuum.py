"""The report's "Vacuum load models" section: the stored study of what the vacuum model does.

Reads ``reference/vacuum_models/`` (``verify.studies.vacuum_files.read_study``: one row per
model, specimen and checkpoint deflection, with the record's provenance and per-run status). A
damaged study is never used: the section then says in one line which file is damaged and why.

Per specimen the section compares each model's load with the follower model's at the same
deflections: before the first slip (w <= W_PRE x w0, w0 = 2 F0 / K0 of Eq. 8) and after it.
The tangential part of a dead load on the rotated top and bottom faces sums to p times the
top face's rise (int p sin(theta) ds = p dy); at full slip it adds to the friction's moment
as if mu grew by dy H / (l (H - h)) (l = L/2 + L_h, H = n h), which ``estimate`` gives as a
share of the friction-borne load F_follower - K_free w.
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from analytic.specimen import Specimen, SpecimenError
from layerjam.order import natural_sorted
from verify.store.format import number, number_range
from verify.store.integrity import Damaged, Found, StoredStudy
from verify.studies.vacuum_files import (
    CSV_NAME,
    FOLDER,
    JSON_NAME,
    KNOWN,
    MODELS,
    PER_LAYER,
    Point,
    specimen_of,
)

W_PRE = 0.5  # the pre-slip comparison: checkpoints at w <= W_PRE w0
STOP_CHARS = 60  # a stopped run's reason in the table, cut to this length
ANCHOR = "vacuum-load-models"
TITLE = "Vacuum load models"
FIGURE = "vacuum_models.png"  # written into the report folder (``write_figure``)


@dataclass(frozen=True)
class ModelAgainstFollower:
    """One model against the follower model on one specimen, at their common deflections."""

    n_layers: int
    pressure_kpa: float
    model: str
    w0: float  # 2 F0 / K0 [mm]
    pre_slip: tuple[float, float] | None  # (min, max) of F / F_follower at w <= W_PRE w0
    w_last: float  # the largest common deflection [mm]
    ratio_last: float  # F / F_follower there
    estimate_last: float | None  # 1 + the tangential-load estimate there (dead_end_tension)
    completed: bool  # the model's run reached its w_max
    stopped: str = ""


def slip_deflection(s: Specimen) -> float:
    """w0 = 2 F0 / K0 [mm]: 2 F0 = 4 mu p b h n / 3 (Eq. 8), K0 = 48 E_bar b (n h)^3 / 12 / L^3.

    Parameters
    ----------
    s
        The specimen.

    Returns
    -------
    float
        w0 [mm]; infinite without friction or pressure.
    """
    two_f0 = 4 * s.friction * s.pressure * s.width * s.thickness * s.n_layers / 3
    return two_f0 / cohesive_stiffness(s) if two_f0 > 0 else math.inf


def cohesive_stiffness(s: Specimen) -> float:
    """K0 = 48 E_bar b (n h)^3 / 12 / L^3 [N/mm]: the stack bending as one beam (Eq. 8).

    Parameters
    ----------
    s
        The specimen.

    Returns
    -------
    float
        K0 [N/mm].
    """
    return 48 * s.plane_strain_modulus * s.width * s.stack_thickness**3 / 12 / s.span**3


def tangential_estimate(s: Specimen, w: float, f_follower: float, top_rise: float) -> float:
    """F_dead / F_follower - 1 at full slip from the tangential dead load: the friction-borne
    load F_follower - K_free w times (dy / (mu l)) (H / (H - h)) (the module's docstring).

    Parameters
    ----------
    s
        The specimen.
    w
        The deflection [mm].
    f_follower
        The follower model's load at ``w`` [N].
    top_rise
        The FE top face's rise dy from the load point to the free end [mm].

    Returns
    -------
    float
        F_dead / F_follower - 1 (dimensionless).
    """
    k_free = cohesive_stiffness(s) / s.n_layers**2
    lever = s.n_layers / (s.n_layers - 1)
    share = top_rise / (s.friction * (0.5 * s.span + s.overhang)) * lever
    return (f_follower - k_free * w) * share / f_follower


def comparisons(study: StoredStudy[Point]) -> list[ModelAgainstFollower]:
    """Each model against the follower model, per specimen (n, then p, in natural order).

    Parameters
    ----------
    study
        The stored vacuum-model study.

    Returns
    -------
    list[ModelAgainstFollower]
        One comparison per specimen and model other than the follower that shares deflections with
        it.
    """
    out = []
    specimens = natural_sorted(
        dict.fromkeys((p.n_layers, p.pressure_kpa) for p in study.points),
        lambda s: f"n = {s[0]}, p = {s[1]:g} kPa",
    )
    for n, kpa in specimens:
        try:
            s = specimen_of(n, kpa)
        except SpecimenError:
            continue
        w0 = slip_deflection(s)
        curve = {
            m: {
                p.w: p for p in study.points if (p.n_layers, p.pressure_kpa, p.model) == (n, kpa, m)
            }
            for m in KNOWN
        }
        follower = curve[MODELS[0]]
        for model in KNOWN[1:]:
            common = sorted(set(curve[model]) & set(follower))
            if not common:
                continue
            ratio = {w: curve[model][w].force / follower[w].force for w in common}
            pre = [ratio[w] for w in common if w <= W_PRE * w0]
            last = common[-1]
            estimate = None
            if model == "dead_end_tension" and last > w0:
                estimate = 1 + tangential_estimate(
                    s, last, follower[last].force, curve[model][last].top_rise
                )
            run = _run(study, n, kpa, model)
            out.append(
                ModelAgainstFollower(
                    n,
                    kpa,
                    model,
                    w0,
                    (min(pre), max(pre)) if pre else None,
                    last,
                    ratio[last],
                    estimate,
                    bool(run.get("completed", False)),
                    str(run.get("stopped", "")),
                )
            )
    return out


def ratio_at(study: StoredStudy[Point], n: int, kpa: float, model: str, w: float) -> float | None:
    """F_model / F_follower at the checkpoint w [mm] (None if either lacks it).

    Parameters
    ----------
    study
        The stored vacuum-model study.
    n
        The number of layers.
    kpa
        The vacuum pressure [kPa].
    model
        The vacuum model.
    w
        The checkpoint deflection [mm].

    Returns
    -------
    float | None
        F_model / F_follower, or None.
    """
    f = {p.model: p.force for p in study.points if (p.n_layers, p.pressure_kpa, p.w) == (n, kpa, w)}
    return f[model] / f[MODELS[0]] if model in f and MODELS[0] in f else None


def _run(study: StoredStudy[Point], n: int, kpa: float, model: str) -> dict[str, Any]:
    for r in study.runs:
        if (r["n_layers"], float(r["pressure_kPa"]), r["model"]) == (n, kpa, model):
            return r
    return {}


HEADER = (
    "n",
    "p [kPa]",
    "model",
    "w0 [mm]",
    f"F/F_fol before slip (w <= {W_PRE:g} w0) [-]",
    "w_last [mm]",
    "F/F_fol at w_last [-]",
    "tangential-load estimate [-]",
    "run",
)


def intro() -> str:
    """What the section compares, in one paragraph: the specimen, the vacuum models, w0 and the
    tangential-load estimate.

    Returns
    -------
    str
        The paragraph.
    """
    return (
        "The paper's specimen (L = 100 mm, L_h = 40 mm, h = 0.1 mm, mu = 0.55) with n layers at "
        "p under each vacuum model (fem.vacuum; loading only, 2 mm elements), against the "
        "follower model (the default) at the same deflections. dead_end_tension: a "
        "fixed-direction pressure on the stack's top and bottom and a fixed-direction tension p "
        "on the free ends; dead: the fixed-direction pressure on top, bottom and free ends; "
        f"{PER_LAYER} (control): the fixed-direction pressure on every layer's faces with each "
        "layer's end tension. w0 = 2 F0 / K0 (Eq. 8) is the first slip. The tangential-load "
        "estimate is 1 + (F_fol - K_free w) (dy / (mu l)) H / (H - h): the tangential part p "
        "sin(theta) of the dead load on the rotated top and bottom faces sums to p dy (dy: the "
        "FE top face's rise from the load point to the free end, l = L/2 + L_h) and at full slip "
        "adds to the friction's moment as a friction coefficient dy / l would. Data: "
        f"reference/{FOLDER}/{CSV_NAME} (+ {JSON_NAME})."
    )


def summary(rows: Sequence[ModelAgainstFollower]) -> str:
    """The findings in one sentence: dead_end_tension before and after slip, dead before slip.

    Parameters
    ----------
    rows
        The comparisons (``comparisons``).

    Returns
    -------
    str
        The sentence; "No comparison." without rows.
    """
    tension = [r for r in rows if r.model == "dead_end_tension"]
    pre = [abs(x - 1) for r in tension if r.pre_slip is not None for x in r.pre_slip]
    parts = []
    if pre:
        parts.append(f"dead_end_tension before slip: within {max(pre):.2g} of the follower load")
    slipped = [r for r in tension if r.w_last > r.w0]
    if slipped:
        worst = max(slipped, key=lambda r: r.ratio_last)
        parts.append(
            f"after slip up to {worst.ratio_last:.3g} x the follower load "
            f"(n = {worst.n_layers}, {worst.pressure_kpa:g} kPa, w = {worst.w_last:g} mm)"
        )
    dead = [r.pre_slip for r in rows if r.model == "dead" and r.pre_slip is not None]
    if dead:
        low, high = min(x[0] for x in dead), max(x[1] for x in dead)
        parts.append(
            f"dead: {low:.3g} to {high:.3g} x the follower load before slip (outside 0-1 where "
            "its compression 2 p H exceeds the stack's buckling load)"
        )
    return "; ".join(parts) + "." if parts else "No comparison."


def _cells(r: ModelAgainstFollower) -> list[str]:
    stop = r.stopped if len(r.stopped) <= STOP_CHARS else r.stopped[: STOP_CHARS - 3] + "..."
    run = "completed" if r.completed else f"stopped: {stop or '?'}"
    return [
        str(r.n_layers),
        f"{r.pressure_kpa:g}",
        r.model,
        number(r.w0, ".3g"),
        _range(r.pre_slip),
        number(r.w_last, ".3g"),
        number(r.ratio_last, ".4g"),
        number(r.estimate_last, ".4g"),
        run,
    ]


def markdown_vacuum(found: Found[StoredStudy[Point]], figure: str | None = None) -> list[str]:
    """The section as Markdown lines ([] without a stored study); ``figure``: the figure's
    path relative to the report.

    Parameters
    ----------
    found
        What ``read_study`` found.
    figure
        The figure's path relative to the report; None for no figure.

    Returns
    -------
    list[str]
        The anchor, heading, intro, table, summary and figure; a damaged file's line instead.
    """
    if found is None:
        return []
    out = [f'<a id="{ANCHOR}"></a>', "", f"## {TITLE}", ""]
    if isinstance(found, Damaged):
        return out + [_damaged(found), ""]
    rows = comparisons(found)
    out += [intro(), "", "| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    out += ["| " + " | ".join(c.replace("|", "\\|") for c in _cells(r)) + " |" for r in rows]
    out += ["", summary(rows), ""]
    return out + ([f"![vacuum models]({figure})", ""] if figure else [])


def html_vacuum(found: Found[StoredStudy[Point]], figure: str = "") -> list[str]:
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
        The heading, intro, table, summary and figure; a damaged file's line instead.
    """
    if found is None:
        return []
    e = html.escape
    parts = [f"<h2 id='{ANCHOR}'>{TITLE}</h2>"]
    if isinstance(found, Damaged):
        return parts + [f"<p class='FAIL'>{e(_damaged(found))}</p>"]
    rows = comparisons(found)
    parts += [f"<p>{e(intro())}</p>"]
    parts.append("<table><tr>" + "".join(f"<th>{e(h)}</th>" for h in HEADER) + "</tr>")
    parts += ["<tr>" + "".join(f"<td>{e(c)}</td>" for c in _cells(r)) + "</tr>" for r in rows]
    return parts + ["</table>", f"<p>{e(summary(rows))}</p>", figure]


def _range(x: tuple[float, float] | None) -> str:
    return "-" if x is None else number_range(x)


def _damaged(d: Damaged) -> str:
    return f"{d.name} (reference/{FOLDER}) is damaged and not used: {d.reason}."


def write_figure(found: Found[StoredStudy[Point]], path: Path) -> Path | None:
    """The study's figure (None without a usable study): left, F_dead_end_tension / F_follower
    against w / w0 per specimen with the tangential-load estimate dashed and the per-layer
    control dotted; right, the F-w curves of every model for the first specimen.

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

    plt = pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(11.5, 4.4), dpi=100)
    specimens = list(dict.fromkeys((p.n_layers, p.pressure_kpa) for p in found.points))
    for n, kpa in specimens:
        s = specimen_of(n, kpa)
        w0 = slip_deflection(s)
        curve = _curves(found, n, kpa)
        follower, tension = curve[MODELS[0]], curve.get("dead_end_tension", {})
        ws = sorted(set(follower) & set(tension))
        if not ws:
            continue
        x = np.array(ws) / w0
        (line,) = left.plot(
            x,
            [tension[w].force / follower[w].force for w in ws],
            "-",
            label=f"n = {n}, {kpa:g} kPa",
        )
        slipped = [w for w in ws if w > w0]  # the estimate is for a slipped stack
        estimate = [
            1 + tangential_estimate(s, w, follower[w].force, tension[w].top_rise) for w in slipped
        ]
        left.plot(np.array(slipped) / w0, estimate, "--", color=line.get_color(), lw=1)
        control = curve.get(PER_LAYER, {})
        if control:
            common = [w for w in ws if w in control]
            left.plot(
                np.array(common) / w0,
                [control[w].force / follower[w].force for w in common],
                ":",
                color=line.get_color(),
                lw=2,
            )
    left.set_xscale("log")
    left.set_xlabel("w / w0")
    left.set_ylabel("F / F_follower")
    left.set_title("dead_end_tension (dashed: tangential-load estimate, dotted: per layer)")
    left.title.set_fontsize(9)
    left.grid(alpha=0.3)
    left.legend(fontsize=8)
    n, kpa = specimens[0]
    for model, points in _curves(found, n, kpa).items():
        ws = sorted(points)
        if ws:
            right.plot(ws, [points[w].force for w in ws], label=model)
    right.set_xlabel("w [mm]")
    right.set_ylabel("F [N]")
    right.set_title(f"n = {n}, p = {kpa:g} kPa, each vacuum model (the control on the follower)")
    right.title.set_fontsize(9)
    right.grid(alpha=0.3)
    right.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return path


def _curves(study: StoredStudy[Point], n: int, kpa: float) -> dict[str, dict[float, Point]]:
    out: dict[str, dict[float, Point]] = {}
    for p in study.points:
        if (p.n_layers, p.pressure_kpa) == (n, kpa):
            out.setdefault(p.model, {})[p.w] = p
    return out
