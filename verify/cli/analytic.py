"""`layerjam analytic`: the slip table of both hypotheses, the curves as CSV and a plot."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from analytic import (
    HYPOTHESES,
    ClosedFormError,
    SlipSequence,
    Specimen,
    critical_loads,
    deflection_increments,
    deflection_increments_published,
    design_for_thickness,
    dissipated_energy,
    load_unload_cycle,
    loading_curve,
    parameter_study,
    slip_sequence,
    stiffness_ratio,
)
from analytic.cantilever import CANTILEVER_PRESETS
from analytic.configurations import CONFIGURATIONS, THREE_POINT
from analytic.design import STUDY_PARAMETERS
from analytic.domain import MODEL, check_domain, domain_text, warning_line
from analytic.files import check_output_dir, path_argument
from analytic.specimen import DEFAULT_W_MAX
from analytic.specimen_options import add_specimen_arguments, check_deflection, specimen_from_args
from verify.store.io import write_csv
from verify.store.plots import Series, plot_curves

MAX_STUDY_VALUES = 200  # values of one --study (each a whole slip sequence)
LABELS = {
    "clamped": "clamped after first slip (this paper)",
    "simply_supported": "simply supported [71]",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = domain_text()
    add_specimen_arguments(parser)
    parser.add_argument(
        "--w-max",
        type=float,
        default=None,
        metavar="MM",
        help=f"deflection of the cycle [mm] (default {DEFAULT_W_MAX:g}; the tip-loaded "
        "cantilever: 3 w_0)",
    )
    c = parser.add_argument_group("configuration")
    c.add_argument(
        "--configuration",
        default=THREE_POINT,
        choices=CONFIGURATIONS,
        metavar="NAME",
        help=f"{', '.join(CONFIGURATIONS)} (default %(default)s): the cantilever clamped at "
        "one end under a tip load or a uniform load (analytic.cantilever)",
    )
    c.add_argument(
        "--length",
        type=float,
        default=None,
        metavar="MM",
        help="the cantilever's length L_c [mm] (default: its preset's, else L/2 + L_h)",
    )
    c.add_argument(
        "--cantilever-preset",
        default=None,
        choices=sorted(CANTILEVER_PRESETS),
        metavar="NAME",
        help=f"a cantilever: {', '.join(CANTILEVER_PRESETS)} (the paper's sheets at 68 kPa, "
        "L_c = 25 n h); the specimen options override its sheets",
    )
    c.add_argument(
        "--q-max",
        type=float,
        default=None,
        metavar="MPA",
        help="the uniform load's peak pressure [MPa] (cantilever-uniform; default: the end of "
        "the model's range)",
    )
    parser.add_argument(
        "--out", type=path_argument, default=Path("analytic-out"), help="output folder"
    )
    parser.add_argument("--no-plot", action="store_true", help="skip the PNG")
    parser.add_argument(
        "--study",
        metavar="PARAM=V1,V2,...",
        help="parameter study around the specimen (Figs. 4, 6), e.g. n_layers=8,12,16,20 or "
        f"pressure=0.024,0.048,0.068 [MPa]; PARAM one of {', '.join(STUDY_PARAMETERS)}; "
        "writes study.csv",
    )
    parser.add_argument(
        "--thickness-budget",
        type=float,
        metavar="T",
        help="design (Section 5.5): how many layers of the specimen's h fit T [mm], and what "
        "stiffness ratio and first-slip load they give",
    )


def events_table(seq: SlipSequence) -> str:
    """The slip events of one hypothesis as a text table."""
    lines = [
        f"  {'i':>3}  {'interfaces (from top)':<22} {'F_i [N]':>11} {'w_i [mm]':>11} "
        f"{'load [N]':>11} {'defl. [mm]':>11} {'K phase [N/mm]':>15}"
    ]
    for e in seq.events:
        lines.append(
            f"  {e.index:>3}  {' '.join(map(str, e.interfaces)):<22} {e.load_increment:>11.5g} "
            f"{e.deflection_increment:>11.5g} {e.load:>11.5g} {e.deflection:>11.5g} "
            f"{e.stiffness:>15.5g}"
        )
    lines.append(f"  full slip: K = {seq.full_slip_stiffness:.5g} N/mm")
    return "\n".join(lines)


def closed_form_check(spec: Specimen) -> str:
    """How Eqs. 8-15 compare with the derivation for this specimen (even n only)."""
    if spec.slip_stress == 0:
        return "closed forms: not applicable (mu p = 0: every interface slips at w = 0)"
    try:
        f = critical_loads(spec)
    except ClosedFormError as err:
        return f"closed forms: not applicable ({err})"
    seq = slip_sequence(spec)
    if len(seq.events) != f.size:
        return (
            f"closed forms: Eqs. 8-15 give {f.size} slips, the derivation {len(seq.events)} "
            "(symmetric pairs split by rounding)"
        )
    lines = [
        "closed forms (Eqs. 8-15) vs derivation: max rel. difference "
        f"F: {np.max(np.abs(f / seq.load_increments - 1)):.1e}, "
        f"w (Eq. 14 corrected): "
        f"{np.max(np.abs(deflection_increments(spec) / seq.deflection_increments - 1)):.1e}"
    ]
    if spec.n_layers >= 6:
        w_pub = deflection_increments_published(spec)
        lines.append(
            f"FINDING: Eq. 14 as published gives w_2 = {w_pub[2]:.5g} mm, the mechanics "
            f"(and Eq. 15 at i = 2) {seq.deflection_increments[2]:.5g} mm: a factor "
            f"{w_pub[2] / seq.deflection_increments[2]:.3g}"
        )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    if args.configuration != THREE_POINT:
        from verify.cli.analytic_cantilever import run as run_cantilever

        return run_cantilever(args)
    from verify.cli.analytic_cantilever import check_three_point_options

    check_three_point_options(args)
    if args.w_max is None:
        args.w_max = DEFAULT_W_MAX
    # every option checked (and the study and design computed) before anything is written
    spec = specimen_from_args(args)
    warnings = check_domain(spec, args.w_max, whose=MODEL)  # the specimen's, named first
    w_max = args.w_max = check_deflection(spec, args.w_max)
    out: Path = check_output_dir(args.out, "--out")
    rows = run_study(spec, args.study, w_max) if args.study else None
    design = None
    if args.thickness_budget is not None:
        try:
            design = design_for_thickness(args.thickness_budget, spec)
        except ValueError as err:
            raise ValueError(f"--thickness-budget: {err}") from None
    warn(warning_line("analytic", warnings))
    print(f"specimen: {spec}")
    print(f"stiffness ratio jammed/unjammed = {stiffness_ratio(spec):.4g} (n^2)")
    series = []
    grid = np.linspace(0.0, w_max, 401)
    columns: dict[str, np.ndarray] = {"w_mm": grid}
    for hyp in HYPOTHESES:
        print(f"\n{LABELS[hyp]}:")
        seq = slip_sequence(spec, hyp)
        print(events_table(seq))
        energy = dissipated_energy(spec, args.w_max, hyp)
        cyc = load_unload_cycle(spec, args.w_max, hyp)
        print(
            f"  cycle to {args.w_max:g} mm: peak {cyc.peak_load:.4g} N, residual deflection "
            f"{cyc.residual_deflection:.4g} mm, hysteresis energy {energy:.4g} N mm"
        )
        curve = loading_curve(spec, hyp)
        columns[f"F_{hyp}_N"] = curve(grid)
        events = [
            {
                "index": e.index,
                "interfaces": e.interfaces,
                "F_i_N": e.load_increment,
                "w_i_mm": e.deflection_increment,
                "load_N": e.load,
                "deflection_mm": e.deflection,
                "phase_stiffness_N_per_mm": e.stiffness,
            }
            for e in seq.events
        ]
        write_csv(out / f"events_{hyp}.csv", rows=events)
        w, f, branch = cyc.as_table()
        write_csv(
            out / f"cycle_{hyp}.csv", columns={"w_mm": w, "F_N": f, "unloading": branch.astype(int)}
        )
        inside = seq.deflections <= args.w_max
        series.append(
            Series(
                LABELS[hyp],
                w,
                f,
                seq.deflections[inside],
                seq.loads[inside],
                "-" if hyp == "clamped" else "--",
            )
        )
    print("\n" + closed_form_check(spec))
    write_csv(out / "curve.csv", columns=columns)
    if not args.no_plot:
        png = plot_curves(
            out / "curve.png",
            series,
            f"n = {spec.n_layers}, p = {spec.pressure * 1e3:g} kPa, "
            f"mu = {spec.friction:g}: load-unload to {args.w_max:g} mm",
        )
        print(f"plot: {png}")
    print(f"curves: {out / 'curve.csv'}, events_*.csv, cycle_*.csv")
    if rows is not None:
        write_csv(out / "study.csv", rows=rows)
        print(f"study ({len(rows)} rows): {out / 'study.csv'}")
        for r in rows:
            print("  " + ", ".join(f"{k}={_short(v)}" for k, v in list(r.items())[:8]))
    if design is not None:
        d = design
        print(
            f"design for {args.thickness_budget:g} mm of {spec.thickness:g} mm layers: "
            f"n = {d.n_layers}, stiffness ratio {d.stiffness_ratio:.4g}, jammed stiffness "
            f"{d.jammed_stiffness:.4g} N/mm, first slip at {d.first_slip_load:.4g} N / "
            f"{d.first_slip_deflection:.4g} mm"
        )
    return 0


def run_study(spec: Specimen, text: str, w_max: float) -> list[dict[str, object]]:
    """Parse PARAM=V1,V2,... and run ``analytic.parameter_study``."""
    name, sep, values = text.partition("=")
    name = name.strip()
    if not sep or name not in STUDY_PARAMETERS:
        raise ValueError(f"--study must be PARAM=V1,V2,... with PARAM in {STUDY_PARAMETERS}")
    kind = int if name == "n_layers" else float
    try:
        parsed = [kind(v) for v in values.split(",") if v.strip()]
    except ValueError:
        raise ValueError(f"--study: values of {name} must be {kind.__name__}s: {values}") from None
    if not parsed:
        raise ValueError("--study: no values given")
    if len(parsed) > MAX_STUDY_VALUES:
        raise ValueError(f"--study: at most {MAX_STUDY_VALUES} values, got {len(parsed)}")
    for value in parsed:  # each specimen checked before any is computed
        try:
            varied = spec.with_(**{name: value})
            check_domain(varied, w_max, whose=MODEL)
            check_deflection(varied, w_max)
        except ValueError as err:
            raise ValueError(f"--study: {name} = {value}: {err}") from None
    try:
        return parameter_study(spec, name, parsed, w_max=w_max)
    except ValueError as err:  # ClosedFormError, e.g. n_layers = 1
        raise ValueError(f"--study: {err}") from None


def warn(line: str | None) -> None:
    """A warning line (``analytic.domain.warning_line``) on stderr, if there is one."""
    if line is not None:
        print(line, file=sys.stderr, flush=True)


def _short(v: object) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)
