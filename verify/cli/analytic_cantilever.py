"""`layerjam analytic --configuration cantilever-tip|cantilever-uniform`: the cantilever's model.

The output has the three-point command's shape: a slip table per hypothesis (tip load) or the
sampled curve with its slip front (uniform load), the curves as CSV and a PNG.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from analytic import HYPOTHESES, Cantilever, TipSequence, cantilever_preset
from analytic import cantilever as model
from analytic.cantilever import HYPOTHESIS_LABELS
from analytic.configurations import (
    ConfigurationError,
    cantilever_of,
    cantilever_specimen,
)
from analytic.domain import MODEL, check_domain, cli_names, warning_line
from analytic.files import check_output_dir
from analytic.specimen import SpecimenError
from analytic.specimen_options import BY_FIELD, DEFAULT_PRESET, OPTIONS, specimen_from_args
from verify.store.io import write_csv
from verify.store.plots import Series, plot_curves

LABELS = HYPOTHESIS_LABELS
TABLE_ROWS = 10  # loads of the uniform load's printed table (the CSV holds every sample)
TIP_W_MAX_FACTOR = 3.0  # the tip load's default peak: 3 w_0


def cantilever_from_args(args: argparse.Namespace) -> Cantilever:
    """The cantilever of ``--configuration`` and ``--cantilever-preset`` (or ``--preset``),
    with the specimen options and ``--length`` over it (default: the cantilever preset's L_c,
    else the specimen's L/2 + L_h)."""
    if args.cantilever_preset is None:
        spec = cantilever_specimen(specimen_from_args(args), args.length)
        return cantilever_of(spec, args.configuration)
    if args.preset not in (None, DEFAULT_PRESET):  # (`analytic`'s --preset has a default)
        raise ConfigurationError("--cantilever-preset: not with --preset (both give the sheets)")
    base = cantilever_preset(args.cantilever_preset)
    spec = base.specimen
    for o in OPTIONS:  # the options given override the preset's sheets, each named
        value = getattr(args, o.field, None)
        if value is not None:
            try:
                spec = spec.with_(**{o.field: value})
            except SpecimenError as err:
                raise SpecimenError(f"{BY_FIELD[o.field].flag}: {err}") from None
    length = args.length if args.length is not None else base.length
    return cantilever_of(cantilever_specimen(spec, length), args.configuration)


def check_three_point_options(args: argparse.Namespace) -> None:
    """``--length``, ``--cantilever-preset`` and ``--q-max`` are the cantilever's: refused
    with three-point bending."""
    for option in ("--length", "--cantilever-preset", "--q-max"):
        if getattr(args, option[2:].replace("-", "_"), None) is not None:
            raise ConfigurationError(f"{option}: only with a cantilever --configuration")


def check_cantilever_domain(
    cant: Cantilever, args: argparse.Namespace, w_max: float | None
) -> tuple[str, ...]:
    """``analytic.domain.check_domain`` of the cantilever as the beam of span 2 L_c it is half
    of (its root rotation 3 w / 2 L_c and strain are the three-point beam's at L = 2 L_c)."""
    names = cli_names()
    names["span"] = "--length" if args.length is not None else "--span / --overhang"
    beam = cantilever_specimen(cant.specimen, cant.length)
    return check_domain(beam, w_max, whose=MODEL, names=names)


def _warn(line: str | None) -> None:
    if line is not None:
        print(line, file=sys.stderr, flush=True)


def tip_events_table(seq: TipSequence) -> str:
    """The slips of the tip-loaded cantilever under one hypothesis as a text table."""
    lines = [
        f"  {'i':>3}  {'interfaces (from top)':<22} {'P_k [N]':>11} {'w_k [mm]':>11} "
        f"{'K phase [N/mm]':>15}"
    ]
    for e in seq.events:
        lines.append(
            f"  {e.index:>3}  {' '.join(map(str, e.interfaces)):<22} {e.load:>11.5g} "
            f"{e.deflection:>11.5g} {e.stiffness:>15.5g}"
        )
    lines.append(f"  full slip: K = {seq.full_slip_stiffness:.5g} N/mm")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """The cantilever's slip table (tip) or curve (uniform), CSV files and a PNG in --out."""
    cant = cantilever_from_args(args)
    if cant.load == "tip":
        if args.q_max is not None:
            raise ConfigurationError(
                "--q-max: the uniform load's (--configuration "
                "cantilever-uniform), not the tip load's"
            )
        return _run_tip(cant, args)
    if args.w_max is not None:
        raise ConfigurationError("--w-max: the tip load's; the uniform load's peak is --q-max")
    return _run_uniform(cant, args)


def _header(cant: Cantilever) -> None:
    s = cant.specimen
    print(f"cantilever: L_c = {cant.length:g} mm, {cant.load} load; sheets: {s}")
    print(
        f"pre-slip stiffness {model.pre_slip_stiffness(cant):.5g} N/mm; first slip at "
        f"P_0 = {model.first_slip_load(cant):.5g} N, w_0 = {model.first_slip_deflection(cant):.5g}"
        f" mm (w_0 / L_c = {model.first_slip_deflection(cant) / cant.length:.3g})"
    )


def _run_tip(cant: Cantilever, args: argparse.Namespace) -> int:
    w0 = model.first_slip_deflection(cant)
    w_max = TIP_W_MAX_FACTOR * w0 if args.w_max is None else args.w_max
    if not (math.isfinite(w_max) and 0 < w_max <= cant.length):
        raise ConfigurationError(
            f"--w-max must be a finite tip deflection in (0, L_c = {cant.length:g}] mm, got {w_max}"
        )
    warnings = check_cantilever_domain(cant, args, w_max)
    out: Path = check_output_dir(args.out, "--out")
    _warn(warning_line("analytic", warnings))
    _header(cant)
    grid = np.linspace(0.0, w_max, 401)
    columns: dict[str, np.ndarray] = {"w_mm": grid}
    series = []
    for hyp in HYPOTHESES:
        seq = model.tip_slip_sequence(cant, hyp)
        cyc = model.tip_load_cycle(cant, w_max, hyp)
        energy = model.tip_dissipated_energy(cant, w_max, hyp)
        print(f"\n{LABELS[hyp]} ({hyp}):")
        print(tip_events_table(seq))
        print(
            f"  cycle to {w_max:g} mm: peak {cyc.peak_load:.4g} N, residual deflection "
            f"{cyc.residual_deflection:.4g} mm, hysteresis energy {energy:.4g} N mm"
        )
        columns[f"P_{hyp}_N"] = model.tip_loading_curve(cant, hyp)(grid)
        rows = [
            {
                "index": e.index,
                "interfaces": e.interfaces,
                "load_N": e.load,
                "deflection_mm": e.deflection,
                "phase_stiffness_N_per_mm": e.stiffness,
            }
            for e in seq.events
        ]
        write_csv(out / f"events_{hyp}.csv", rows=rows)
        w, f, branch = cyc.as_table()
        write_csv(
            out / f"cycle_{hyp}.csv", columns={"w_mm": w, "P_N": f, "unloading": branch.astype(int)}
        )
        inside = seq.deflections <= w_max
        style = "--" if hyp == "clamped" else "-"
        series.append(Series(LABELS[hyp], w, f, seq.deflections[inside], seq.loads[inside], style))
    write_csv(out / "curve.csv", columns=columns)
    _plot(args, out, series, cant, f"tip load-unload to {w_max:.3g} mm")
    print(f"curves: {out / 'curve.csv'}, events_*.csv, cycle_*.csv")
    return 0


def _run_uniform(cant: Cantilever, args: argparse.Namespace) -> int:
    area = cant.specimen.width * cant.length  # P = q b L_c
    p0 = model.first_slip_load(cant)
    limit = model.distributed_limit_load(cant)  # CantileverError for odd n
    p_limit = 3.0 * p0 if math.isinf(limit) else limit
    q_max = p_limit / area if args.q_max is None else args.q_max
    if not (math.isfinite(q_max) and 0 < q_max * area <= p_limit * (1 + 1e-12)):
        raise ConfigurationError(
            f"--q-max must be a pressure in (0, {p_limit / area:.4g}] MPa (the model's range: "
            f"P <= {p_limit:.4g} N), got {q_max}"
        )
    check_cantilever_domain(cant, args, None)
    out: Path = check_output_dir(args.out, "--out")
    load_max = min(q_max * area, p_limit)
    curve = model.distributed_loading_curve(cant, load_max)
    down = np.linspace(load_max, 0.0, 101)
    tip_down, mean_down = model.distributed_unloading(cant, load_max, down)
    energy = model.distributed_dissipated_energy(cant, load_max)
    _header(cant)
    print(
        f"model's range: P <= {p_limit:.5g} N (q <= {p_limit / area:.5g} MPa); the whole "
        f"mid-interface slipped at 3 P_0 = {3 * p0:.5g} N"
    )
    print(
        f"\n  {'P [N]':>11} {'q [MPa]':>11} {'w(L_c) [mm]':>12} {'w_bar [mm]':>11} {'x_s [mm]':>9}"
    )
    for i in np.unique(
        np.r_[1, np.linspace(0, curve.load.size - 1, TABLE_ROWS).round()].astype(int)
    ):
        print(
            f"  {curve.load[i]:>11.5g} {curve.load[i] / area:>11.5g} "
            f"{curve.tip_deflection[i]:>12.5g} {curve.mean_deflection[i]:>11.5g} "
            f"{curve.front[i]:>9.4g}"
        )
    print(
        f"  cycle to q = {q_max:g} MPa: residual tip deflection {tip_down[-1]:.4g} mm, "
        f"hysteresis energy (P-w_bar) {energy:.4g} N mm"
    )
    write_csv(
        out / "curve.csv",
        columns={
            "P_N": curve.load,
            "q_MPa": curve.load / area,
            "w_tip_mm": curve.tip_deflection,
            "w_mean_mm": curve.mean_deflection,
            "front_mm": curve.front,
        },
    )
    write_csv(
        out / "cycle.csv",
        columns={
            "P_N": np.concatenate([curve.load, down]),
            "w_tip_mm": np.concatenate([curve.tip_deflection, tip_down]),
            "w_mean_mm": np.concatenate([curve.mean_deflection, mean_down]),
            "unloading": np.r_[np.zeros(curve.load.size, int), np.ones(down.size, int)],
        },
    )
    w = np.concatenate([curve.tip_deflection, tip_down])
    f = np.concatenate([curve.load, down])
    first = np.array([model.first_slip_deflection(cant)]), np.array([p0])
    series = [Series("model, tip deflection", w, f, *first, "-")]
    _plot(args, out, series, cant, f"uniform load-unload to q = {q_max:.3g} MPa")
    print(f"curves: {out / 'curve.csv'}, cycle.csv")
    return 0


def _plot(
    args: argparse.Namespace, out: Path, series: list[Series], cant: Cantilever, what: str
) -> None:
    if args.no_plot:
        return
    s = cant.specimen
    title = (
        f"cantilever L_c = {cant.length:g} mm, n = {s.n_layers}, p = {s.pressure * 1e3:g} kPa, "
        f"mu = {s.friction:g}\n{what}"
    )
    print(f"plot: {plot_curves(out / 'curve.png', series, title)}")
