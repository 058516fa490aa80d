"""Cross-case studies: one specimen parameter varied over several cases (Fig. 4b-f, 5a, 6).

A sweep groups the cases whose specimens and loading paths (w_max, unloading) are equal in
everything but the swept field. A case file's ``sweep`` key names the field of the sweep it
opens; the members are found from the specimens, so a case declared for one sweep can belong to
another: fig4b-n20 (n = 20, 68 kPa, mu = 0.55) is the 68 kPa point of the pressure sweep, but not
a point of the friction sweep (mu 0.2-0.5 at 70 kPa: it differs in two fields). The overhang cases
stop at 4 mm, so fig4b-n20 (8 mm) is not their L_h = 40 mm point either.

Per sweep: a table (CSV, every column's unit in its name) of the parameter against FE and both
models - load at w_max, hysteresis energy of the loop, RMS curve error - and two PNGs: the
overlaid load-unload curves, one panel per model and one colour per member named in a legend,
and the quantities against the parameter.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import analytic
from analytic.files import atomic_path
from verify.compare.metrics import METRICS, Check, FECurve
from verify.store.fe_store import has_fe, load_fe
from verify.store.io import write_csv
from verify.store.plots import pyplot
from verify.store.records import CaseRecord

HYPOTHESES = ("clamped", "simply_supported")


@dataclass(frozen=True)
class Axis:
    """How a swept field is shown: symbol, unit and the factor from the Specimen unit to it."""

    symbol: str
    unit: str = ""
    scale: float = 1.0

    @property
    def label(self) -> str:
        return f"{self.symbol} [{self.unit}]" if self.unit else self.symbol

    def column(self, field: str) -> str:
        """The CSV column of the field, its unit in the name (``pressure_kPa``, ``overhang_mm``;
        a count or a ratio as the field: ``n_layers``, ``friction``).

        Parameters
        ----------
        field
            The Specimen field.

        Returns
        -------
        str
            The column name.
        """
        return f"{field}_{self.unit}" if self.unit else field

    def show(self, value: float) -> str:
        """A value of the field in the shown unit (``%g``).

        Parameters
        ----------
        value
            The value in the Specimen's unit (e.g. MPa for the pressure).

        Returns
        -------
        str
            The text, e.g. ``68`` for 0.068 MPa in kPa.
        """
        return f"{value * self.scale:g}"


AXIS = {
    "n_layers": Axis("n"),
    "pressure": Axis("p", "kPa", 1e3),
    "friction": Axis("mu"),
    "overhang": Axis("L_h", "mm"),
}


@dataclass(frozen=True)
class Sweep:
    """Records of the cases that differ only in ``field``, by increasing value."""

    name: str
    field: str
    members: tuple[CaseRecord, ...]


@dataclass(frozen=True)
class SweepStudy:
    """A sweep's outputs: table rows (with FE only), files, and notes on skipped members."""

    sweep: Sweep
    title: str
    rows: tuple[dict[str, Any], ...]
    table: Path | None
    images: tuple[Path, ...]
    notes: tuple[str, ...]


def sweep_value(record: CaseRecord, field: str) -> float:
    """The swept field's value of the record's specimen (in the Specimen's unit: MPa, mm).

    Parameters
    ----------
    record
        The case's record.
    field
        The Specimen field, e.g. ``pressure``.

    Returns
    -------
    float
        The value.
    """
    return float(getattr(record.specimen, field))


def fixed_inputs(record: CaseRecord, field: str) -> str:
    """What a sweep over ``field`` keeps equal: the specimen without it and the path.

    Parameters
    ----------
    record
        The case's record.
    field
        The swept Specimen field.

    Returns
    -------
    str
        The rest of the specimen and the path (w_max, unload) as sorted JSON: equal for every member
        of the sweep.
    """
    spec = {k: v for k, v in record.specimen.as_dict().items() if k != field}
    path = {"w_max": record.path.w_max, "unload": record.path.unload}
    return json.dumps({"specimen": spec, "path": path}, sort_keys=True)


def sweep_groups(records: Sequence[CaseRecord], sweeps: Mapping[str, str]) -> list[Sweep]:
    """The sweeps the records open (``sweeps``: case name -> field), each with all its members.

    Members with the same value as another are dropped, a case declaring the sweep kept first.

    Parameters
    ----------
    records
        The cases' records (those without inputs are ignored).
    sweeps
        Case name -> the field of the sweep its case file opens.

    Returns
    -------
    list[Sweep]
        One sweep per opener and field (a second one of the same field named ``<field>-2``), members
        by increasing value; ``ValueError`` for an unknown field.
    """
    known = [r for r in records if r.inputs is not None]
    groups: dict[tuple[str, str], Sweep] = {}
    for opener in known:
        field = sweeps.get(opener.name)
        if field is None or (field, fixed_inputs(opener, field)) in groups:
            continue
        if field not in AXIS:
            raise ValueError(f"{opener.name}: unknown sweep field {field!r}")
        key = fixed_inputs(opener, field)
        same = [r for r in known if fixed_inputs(r, field) == key]
        same.sort(key=lambda r: sweeps.get(r.name) != field)  # declarers first (stable)
        by_value: dict[float, CaseRecord] = {}
        for r in same:
            by_value.setdefault(sweep_value(r, field), r)
        count = sum(f == field for f, _ in groups)
        name = field if count == 0 else f"{field}-{count + 1}"
        groups[(field, key)] = Sweep(name, field, tuple(by_value[v] for v in sorted(by_value)))
    return list(groups.values())


def fe_curves(records: Sequence[CaseRecord], fe_dirs: Mapping[str, Path]) -> dict[str, FECurve]:
    """The FE curves of the records whose case has one (stored in ``fe_dirs[name]``).

    Parameters
    ----------
    records
        The cases' records.
    fe_dirs
        Case name -> its FE folder.

    Returns
    -------
    dict[str, FECurve]
        Case name -> FE curve.
    """
    curves = {}
    for r in records:
        folder = fe_dirs.get(r.name)
        if r.has_fe and folder is not None and has_fe(folder):
            curves[r.name] = load_fe(folder, r.name)  # DamagedResult naming a damaged file
    return curves


def checked(record: CaseRecord, label: str) -> tuple[float, float] | None:
    """(FE, model) of the record's check with this label, if it was computed.

    Parameters
    ----------
    record
        The case's record.
    label
        The check's label, e.g. ``load_at @ 4 mm vs clamped``.

    Returns
    -------
    tuple[float, float] | None
        (FE, model), or None.
    """
    check = record.check(label)
    return check.values if check is not None else None


def load_at_w_max(record: CaseRecord, fe: FECurve) -> dict[str, float]:
    """Load at the case's w_max [N]: FE and both models (Fig. 6).

    Parameters
    ----------
    record
        The case's record (its specimen and w_max [mm]).
    fe
        The case's FE curve.

    Returns
    -------
    dict[str, float]
        ``fe``, ``clamped``, ``simply_supported`` -> F [N] (nan where not computed: the FE short of
        w_max, a cantilever's models without a check).
    """
    spec, w = record.specimen, record.w_max
    try:
        out = {"fe": fe.load_at(w)}
    except ValueError:  # the FE curve stops short of w_max
        out = {"fe": float("nan")}
    for hyp in HYPOTHESES:
        known = checked(record, Check("load_at", against=hyp, w=w).label)
        if known or record.is_cantilever:  # the three-point model is not a cantilever's
            out[hyp] = known[1] if known else float("nan")
            continue
        curve = analytic.loading_curve(spec, hyp)  # type: ignore[arg-type]
        out[hyp] = float(analytic.load_at(curve, w))
    return out


def loop_energy(record: CaseRecord, fe: FECurve) -> dict[str, float]:
    """Hysteresis energy of the load-unload loop [N mm]: FE and both models (Fig. 4d-f).

    The models unload from the deflection the FE reached, as the ``energy`` check does.

    Parameters
    ----------
    record
        The case's record (its specimen).
    fe
        The case's FE curve.

    Returns
    -------
    dict[str, float]
        ``fe``, ``clamped``, ``simply_supported`` -> energy [N mm] (nan for an FE curve without
        unloading, a cantilever's models without a check).
    """
    spec = record.specimen
    w_peak = float(fe.loading[0].max())
    out = {"fe": fe.loop_area() if fe.unloading.any() else float("nan")}
    for hyp in HYPOTHESES:
        known = checked(record, Check("energy", against=hyp).label)
        if known or record.is_cantilever:  # the three-point model is not a cantilever's
            out[hyp] = known[1] if known else float("nan")
            continue
        out[hyp] = analytic.dissipated_energy(spec, w_peak, hyp)  # type: ignore[arg-type]
    return out


def curve_error(record: CaseRecord, fe: FECurve) -> dict[str, float]:
    """RMS(F_FE - F_model) / max F_model on the loading branch, per model (Fig. 6).

    Parameters
    ----------
    record
        The case's record (its specimen).
    fe
        The case's FE curve.

    Returns
    -------
    dict[str, float]
        ``clamped``, ``simply_supported`` -> the relative RMS error.
    """
    spec, metric = record.specimen, METRICS["curve_error"]
    return {
        hyp: metric.compute(fe, spec, hyp, Check("curve_error", against=hyp))[0]
        for hyp in HYPOTHESES
    }


def study_row(record: CaseRecord, field: str, fe: FECurve) -> dict[str, Any]:
    """One table row: the parameter, then FE and both models of each quantity.

    Parameters
    ----------
    record
        The case's record.
    field
        The swept Specimen field.
    fe
        The case's FE curve.

    Returns
    -------
    dict[str, Any]
        ``case``, the field, ``w_max_mm``, then ``<source>_load_N``, ``<source>_energy_Nmm`` and
        ``<model>_curve_error``.
    """
    row: dict[str, Any] = {
        "case": record.name,
        field: getattr(record.specimen, field),
        "w_max_mm": record.w_max,
    }
    for quantity, unit, values in (
        ("load", "N", load_at_w_max(record, fe)),
        ("energy", "Nmm", loop_energy(record, fe)),
    ):
        for source in ("fe", *HYPOTHESES):
            row[f"{source}_{quantity}_{unit}"] = values[source]
    for hyp, err in curve_error(record, fe).items():
        row[f"{hyp}_curve_error"] = err
    return row


def table_row(row: Mapping[str, Any], field: str) -> dict[str, Any]:
    """A study row as ``table.csv`` holds it: the swept field in its shown unit, named with it
    (``Axis.column``: 68 in ``pressure_kPa`` for 0.068 MPa); the other columns as they are.

    Parameters
    ----------
    row
        The row (``study_row``).
    field
        The swept Specimen field.

    Returns
    -------
    dict[str, Any]
        The CSV row, in the same column order.
    """
    axis = AXIS[field]
    return {
        (axis.column(field) if k == field else k): (v * axis.scale if k == field else v)
        for k, v in row.items()
    }


def study_title(sweep: Sweep) -> str:
    """E.g. "n = 8, 12, 16, 20 at p = 68 kPa, mu = 0.55, L_h = 40 mm, to w = 8 mm".

    Parameters
    ----------
    sweep
        The sweep.

    Returns
    -------
    str
        The title.
    """
    spec = sweep.members[0].specimen
    axis = AXIS[sweep.field]
    values = ", ".join(axis.show(sweep_value(r, sweep.field)) for r in sweep.members)
    unit = f" {axis.unit}" if axis.unit else ""
    fixed = {
        "n_layers": f"n = {spec.n_layers}",
        "pressure": f"p = {spec.pressure * 1e3:g} kPa",
        "friction": f"mu = {spec.friction:g}",
        "overhang": f"L_h = {spec.overhang:g} mm",
    }
    rest = ", ".join(v for k, v in fixed.items() if k != sweep.field)
    return f"{axis.symbol} = {values}{unit} at {rest}, to w = {sweep.members[0].w_max:g} mm"


def _save(fig: Any, png: Path) -> Path:
    """Write ``fig`` atomically under a temporary name of its own (two runs may write one
    --out at once) and close it."""
    try:
        with atomic_path(png) as tmp:
            fig.savefig(tmp, format="png")
    finally:
        pyplot().close(fig)
    return png


# one colour per member, by increasing value: dark enough on white and far apart (Okabe-Ito)
SWEEP_COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#000000", "#E69F00", "#56B4E9")
# FE curves closer than this (max |dF| / max F on the loading branch) are drawn as one
SAME_CURVE = 1e-3
PAD = 1.15  # the value axes reach this factor above the largest value shown


def coinciding(curves: Sequence[FECurve], rtol: float = SAME_CURVE) -> list[list[int]]:
    """The curves grouped by coincidence: each group's loading branches agree within ``rtol``
    of the first member's peak load (on the first member's deflections).

    Parameters
    ----------
    curves
        The FE curves, in the sweep's order.
    rtol
        The largest difference of load, relative to the peak load.

    Returns
    -------
    list[list[int]]
        Indices of ``curves`` per group, groups in the order of their first member.
    """
    groups: list[list[int]] = []
    for i, fe in enumerate(curves):
        for group in groups:
            first = curves[group[0]]
            wl, fl = first.loading
            w, f = fe.loading
            if abs(w.max() - wl.max()) > 1e-9 * wl.max():
                continue
            if np.max(np.abs(np.interp(wl, w, f) - fl)) <= rtol * np.max(np.abs(fl)):
                group.append(i)
                break
        else:
            groups.append([i])
    return groups


def _same_polyline(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray]) -> bool:
    return a[0].shape == b[0].shape and bool(np.allclose(a[0], b[0]) and np.allclose(a[1], b[1]))


def sweep_curves_figure(sweep: Sweep, curves: Mapping[str, FECurve], title: str) -> Any:
    """Overlaid load-unload curves (``matplotlib.figure.Figure``), one panel per model: FE
    solid and the model dashed, loading and unloading alike, one colour per member (a legend
    names them; members whose FE curves coincide share one entry and one curve).

    Parameters
    ----------
    sweep
        The sweep.
    curves
        Case name -> FE curve (members without one are left out).
    title
        The figure's title.

    Returns
    -------
    Any
        The figure, not yet saved.
    """
    axis = AXIS[sweep.field]
    members = [m for m in sweep.members if m.name in curves]
    groups = coinciding([curves[m.name] for m in members])
    fig, panels = pyplot().subplots(1, 2, figsize=(11.0, 4.6), dpi=110, sharey=True)
    names = {"clamped": "clamped model", "simply_supported": "simply supported model"}
    colours = [SWEEP_COLOURS[k % len(SWEEP_COLOURS)] for k in range(len(groups))]
    unit = f" {axis.unit}" if axis.unit else ""
    for ax, hyp in zip(panels, HYPOTHESES, strict=True):
        for group, colour in zip(groups, colours, strict=True):
            values = ", ".join(axis.show(sweep_value(members[i], sweep.field)) for i in group)
            fe = curves[members[group[0]].name]
            ax.plot(
                fe.w, fe.force, "-", color=colour, lw=1.8, label=f"{axis.symbol} = {values}{unit}"
            )
        cycles = [
            analytic.load_unload_cycle(
                r.specimen,
                float(curves[r.name].loading[0].max()),
                hyp,  # type: ignore[arg-type]
            ).as_table()[:2]
            for r in members
        ]
        if all(_same_polyline(c, cycles[0]) for c in cycles):  # e.g. the overhang's: no L_h in it
            ax.plot(*cycles[0], "--", color="k", lw=1.2, label=f"{names[hyp]}, every {axis.symbol}")
        else:
            ax.plot([], [], "--", color="0.3", lw=1.2, label=names[hyp])
            for group, colour in zip(groups, colours, strict=True):
                for i in group:  # the models may differ where the FE curves coincide
                    ax.plot(*cycles[i], "--", color=colour, lw=1.2)
        ax.plot([], [], "-", color="0.3", lw=1.8, label="FE")
        ax.set(xlabel="deflection w [mm]", xlim=(0, None), ylim=(0, None))
        ax.set_title(f"FE (solid) and the {names[hyp]} (dashed)", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
    panels[0].set_ylabel("load F [N]")
    top = max(
        float(np.nanmax(ln.get_ydata()))
        for ax in panels
        for ln in ax.get_lines()
        if len(ln.get_ydata())
    )
    panels[0].set_ylim(0, PAD * top)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def plot_sweep_curves(png: Path, sweep: Sweep, curves: Mapping[str, FECurve], title: str) -> Path:
    """``sweep_curves_figure`` written atomically as PNG.

    Parameters
    ----------
    png
        The PNG file.
    sweep
        The sweep.
    curves
        Case name -> FE curve (members without one are left out).
    title
        The plot's title.

    Returns
    -------
    Path
        ``png``.
    """
    return _save(sweep_curves_figure(sweep, curves, title), png)


def sweep_parameters_figure(field: str, rows: Sequence[dict[str, Any]], title: str) -> Any:
    """Load at w_max, loop energy and curve error against the parameter, FE and both models
    (``matplotlib.figure.Figure``), each value axis padded above its largest value.

    Parameters
    ----------
    field
        The swept Specimen field.
    rows
        The table's rows (``study_row``).
    title
        The figure's title.

    Returns
    -------
    Any
        The figure, not yet saved.
    """
    axis = AXIS[field]
    x = np.array([r[field] for r in rows]) * axis.scale
    fig, axes = pyplot().subplots(1, 3, figsize=(12.0, 3.8), dpi=110)
    styles = {
        "fe": ("o-", "k", "FE"),
        "clamped": ("s--", SWEEP_COLOURS[0], "model, clamped"),
        "simply_supported": ("^:", SWEEP_COLOURS[1], "model, simply supported"),
    }
    panels = (
        ("load at w_max [N]", "load_N", ("fe", *HYPOTHESES)),
        ("loop energy [N mm]", "energy_Nmm", ("fe", *HYPOTHESES)),
        ("RMS curve error / max F_model", "curve_error", HYPOTHESES),
    )
    for ax, (ylabel, column, sources) in zip(axes, panels, strict=True):
        top = 0.0
        for source in sources:
            style, colour, name = styles[source]
            y = np.array([r[f"{source}_{column}"] for r in rows], dtype=float)
            ax.plot(x, y, style, color=colour, ms=4, label=name)
            if np.isfinite(y).any():
                top = max(top, float(np.nanmax(y)))
        ax.set(xlabel=axis.label, ylabel=ylabel)
        ax.set_ylim(0, PAD * top if top > 0 else 1.0)
        ax.margins(x=0.06)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def plot_sweep_parameters(
    png: Path, field: str, rows: Sequence[dict[str, Any]], title: str
) -> Path:
    """``sweep_parameters_figure`` written atomically as PNG.

    Parameters
    ----------
    png
        The PNG file.
    field
        The swept Specimen field.
    rows
        The table's rows (``study_row``).
    title
        The figure's title.

    Returns
    -------
    Path
        ``png``.
    """
    return _save(sweep_parameters_figure(field, rows, title), png)


def write_study(folder: Path, sweep: Sweep, curves: Mapping[str, FECurve]) -> SweepStudy:
    """Table and plots of one sweep into ``folder``; skipped below two cases with FE data.

    Parameters
    ----------
    folder
        The study's folder (``table.csv``, ``curves.png``, ``parameters.png``).
    sweep
        The sweep.
    curves
        Case name -> FE curve.

    Returns
    -------
    SweepStudy
        The study: its rows and files, and notes on the members left out (or why it was skipped).
    """
    title = study_title(sweep)
    with_fe = [r for r in sweep.members if r.name in curves]
    notes = [
        f"{r.name}: no FE data ({r.status}), left out"
        for r in sweep.members
        if r.name not in curves
    ]
    if len(with_fe) < 2:
        notes = [f"skipped: {len(with_fe)} of {len(sweep.members)} cases have FE data"]
        return SweepStudy(sweep, title, (), None, (), tuple(notes))
    rows = tuple(study_row(r, sweep.field, curves[r.name]) for r in with_fe)
    table = write_csv(folder / "table.csv", rows=[table_row(r, sweep.field) for r in rows])
    images = (
        plot_sweep_curves(folder / "curves.png", sweep, curves, title),
        plot_sweep_parameters(folder / "parameters.png", sweep.field, rows, title),
    )
    return SweepStudy(sweep, title, rows, table, images, tuple(notes))


def write_studies(
    out: Path,
    records: Sequence[CaseRecord],
    sweeps: Mapping[str, str],
    curves: Mapping[str, FECurve],
) -> list[SweepStudy]:
    """Every sweep of the records, written into ``out/studies/<sweep name>/``.

    ``curves``: the cases' FE curves (``fe_curves``); a member without one is left out.

    Parameters
    ----------
    out
        The report folder.
    records
        The cases' records.
    sweeps
        Case name -> the field of the sweep its case file opens.
    curves
        Case name -> FE curve.

    Returns
    -------
    list[SweepStudy]
        The studies, one per sweep (``sweep_groups``).
    """
    return [
        write_study(out / "studies" / sweep.name, sweep, curves)
        for sweep in sweep_groups(records, sweeps)
    ]
