"""`layerjam compare`: a measured load-unload curve against the model (and a stored FE curve).

The options, or a comparison file that gives them (``--case``,
``verify.measured.comparison_file``), make one ``Comparison``, checked before anything is read
or written; ``verify.measured.engine.compare_measured`` runs it into ``--out`` (metrics.csv,
metrics.md, compare.png, fit.csv, bands.csv and last comparison.json). Units: mm, N, MPa.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from analytic import HYPOTHESES
from analytic.files import check_output_dir, path_argument
from analytic.identify import IdentificationError, parse_parameters
from analytic.specimen_options import OPTIONS, add_specimen_arguments, specimen_from_args
from analytic.uncertainty import ScatterError, parse_scatter
from verify.cases.case_file import REFERENCE_DIR
from verify.measured.comparison_file import (
    OPTION_NAMES,
    Comparison,
    check_comparison,
    check_used,
    load_comparison,
)
from verify.measured.curve import F_UNITS, W_UNITS
from verify.measured.engine import compare_measured
from verify.measured.fe_refine import DEFAULT_ELEMENT_LENGTH


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--case",
        type=path_argument,
        metavar="TOML",
        help="a comparison file (docs/case-files.md): the options below, as a file; "
        "with it give only --out, --no-plot and --reference-dir",
    )
    parser.add_argument(
        "--measured", type=path_argument, metavar="CSV", help="measured load-unload curve"
    )
    parser.add_argument("--w-unit", choices=sorted(W_UNITS), help="unit of w if the file has none")
    parser.add_argument("--f-unit", choices=sorted(F_UNITS), help="unit of F if the file has none")
    add_specimen_arguments(parser, default=None)
    parser.add_argument(
        "--fe-reference",
        type=path_argument,
        metavar="FOLDER",
        help="a stored FE result of the same specimen (reference/<case>/) to overlay; its "
        "record's specimen must be the compared one",
    )
    parser.add_argument(
        "--at-w",
        metavar="MM,MM",
        help="deflections for 'F at w' [mm] (default: half the measured peak and the peak)",
    )
    parser.add_argument(
        "--fit",
        metavar="mu|mu,E",
        help="identify mu (and E) by least squares on the analytic model",
    )
    parser.add_argument(
        "--fit-w-max",
        type=float,
        metavar="MM",
        help="fit only the loading branch up to this deflection [mm] (no unloading; with --fit)",
    )
    parser.add_argument(
        "--bootstrap",
        type=int,
        metavar="B",
        help="residual-bootstrap refits for the fit's second interval (default 200; 0: none; "
        "with --fit)",
    )
    parser.add_argument(
        "--refine-fe",
        action="store_true",
        default=None,
        help="refine the fitted mu on FE curves of the specimen (verify.measured.fe_refine; with "
        "--fit mu; a few FE solves)",
    )
    parser.add_argument(
        "--fe-element-length",
        type=float,
        metavar="MM",
        help=f"element length of the refinement's mesh [mm] (default {DEFAULT_ELEMENT_LENGTH:g})",
    )
    parser.add_argument(
        "--scatter",
        nargs="+",
        metavar="P=DIST:W",
        help="Monte Carlo bands: e.g. mu=normal:0.05 p=uniform:0.1 E=normal:100:abs "
        "(relative unless :abs; P one of mu, E, p, h)",
    )
    parser.add_argument(
        "--samples", type=int, help="Monte Carlo samples (default 10000; with --scatter)"
    )
    parser.add_argument(
        "--seed",
        type=int,
        help="random seed (default 0; with --scatter or a --fit with a bootstrap)",
    )
    parser.add_argument(
        "--hypothesis",
        choices=(*HYPOTHESES, "both"),
        help="model(s) for the fit and the bands (default both; with --fit or --scatter)",
    )
    parser.add_argument(
        "--reference-dir",
        type=path_argument,
        default=REFERENCE_DIR,
        metavar="DIR",
        help="where a comparison file's fe_reference (a case name) is stored (default %(default)s)",
    )
    parser.add_argument(
        "--out", type=path_argument, default=Path("compare-out"), help="output folder"
    )
    parser.add_argument("--no-plot", action="store_true", help="skip the PNG")


# the options a comparison file replaces (``--case``): none of them may be given with it
FILE_OPTIONS = (
    "measured",
    "w_unit",
    "f_unit",
    "preset",
    *(o.field for o in OPTIONS),
    "fe_reference",
    "at_w",
    "fit",
    "fit_w_max",
    "bootstrap",
    "refine_fe",
    "fe_element_length",
    "scatter",
    "samples",
    "seed",
    "hypothesis",
)


# Comparison field -> the option that sets it, for the options that need a fit or scatter
GIVEN = {
    "fit_w_max": "fit_w_max",
    "bootstrap": "bootstrap",
    "samples": "samples",
    "seed": "seed",
    "hypotheses": "hypothesis",
}


def _at_w(text: str | None) -> tuple[float, ...] | None:
    if text is None:
        return None
    try:
        return tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise ValueError(f"--at-w must be deflections in mm separated by commas: {text}") from None


def comparison_from_args(args: argparse.Namespace) -> Comparison:
    """The comparison the options describe (``--case``: the file's), checked; ``ValueError``
    naming the option or the file's key."""
    if args.case is not None:
        given = [name for name in FILE_OPTIONS if getattr(args, name, None) is not None]
        if given:
            flag = "--" + given[0].replace("_", "-")
            raise ValueError(f"{flag}: not with --case (the comparison file gives it)")
        return load_comparison(args.case, args.reference_dir)
    if args.measured is None:
        raise ValueError("--measured: a measured curve is needed (or --case FILE)")
    if args.fe_element_length is not None and not args.refine_fe:
        raise ValueError("--fe-element-length: only with --refine-fe (it would be unused)")
    default = lambda value, fallback: fallback if value is None else value  # noqa: E731
    hypothesis = default(args.hypothesis, "both")
    fit: tuple[str, ...] = ()
    if args.fit is not None:
        names = [n for n in args.fit.split(",") if n.strip()]
        if not names:
            raise ValueError("--fit: no parameter given (mu, or mu,E)")
        try:
            fit = parse_parameters(names)
        except IdentificationError as err:
            raise ValueError(f"--fit: {err}") from None
    try:
        scatter = parse_scatter(args.scatter) if args.scatter else ()
    except ScatterError as err:
        raise ValueError(f"--scatter: {err}") from None
    comparison = Comparison(
        measured=args.measured,
        specimen=specimen_from_args(args),
        w_unit=args.w_unit,
        f_unit=args.f_unit,
        fe_reference=args.fe_reference,
        at_w=_at_w(args.at_w),
        fit=fit,
        fit_w_max=args.fit_w_max,
        bootstrap=default(args.bootstrap, 200),
        scatter=scatter,
        samples=default(args.samples, 10_000),
        seed=default(args.seed, 0),
        hypotheses=HYPOTHESES if hypothesis == "both" else (hypothesis,),
        refine_fe=bool(args.refine_fe),
        fe_element_length=default(args.fe_element_length, DEFAULT_ELEMENT_LENGTH),
    )
    check_comparison(comparison, OPTION_NAMES)
    used = {field for field, option in GIVEN.items() if getattr(args, option, None) is not None}
    check_used(comparison, used, OPTION_NAMES)
    return comparison


def run(args: argparse.Namespace) -> int:
    # every option checked before the file is read and anything written
    comparison = comparison_from_args(args)
    out = check_output_dir(args.out, "--out")
    compare_measured(comparison, out, plot=not args.no_plot)
    return 0
