"""``layerjam solve``: one FE run from a preset or parameters into an output folder.

The main CLI (``verify/cli.py``) calls ``add_arguments(parser)`` and ``run(args)``; this module
also runs alone: ``python -m fem.cli --preset paper-n8 --w-max 8 --out runs/n8``.
"""

from __future__ import annotations

import argparse
import sys
import time

from analytic.specimen import PRESETS, Specimen, SpecimenError, preset
from fem.settings import ConvergenceError, SolverSettings

_SPECIMEN_OPTIONS = {
    "n_layers": int,
    "thickness": float,
    "width": float,
    "span": float,
    "overhang": float,
    "youngs_modulus": float,
    "poisson_ratio": float,
    "friction": float,
    "pressure": float,
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``layerjam solve``."""
    parser.add_argument("--preset", choices=sorted(PRESETS), help="a specimen of the paper")
    g = parser.add_argument_group("specimen overrides (mm, N, MPa)")
    for name, kind in _SPECIMEN_OPTIONS.items():
        g.add_argument("--" + name.replace("_", "-"), type=kind, default=None, dest=name)
    m = parser.add_argument_group("mesh")
    m.add_argument("--element-length", type=float, default=1.0, help="mm (default 1.0)")
    m.add_argument("--refined-length", type=float, default=None, help="mm at load and support")
    m.add_argument("--elements-per-layer", type=int, default=1)
    m.add_argument("--order", type=int, default=2, choices=(1, 2))
    s = parser.add_argument_group("solver")
    s.add_argument("--k-normal", type=float, default=SolverSettings.k_normal, help="N/mm^3")
    s.add_argument("--k-tangent", type=float, default=SolverSettings.k_tangent, help="N/mm^3")
    s.add_argument("--max-increment", type=float, default=SolverSettings.max_increment)
    s.add_argument("--w-max", type=float, default=8.0, help="largest deflection [mm]")
    s.add_argument("--no-unload", action="store_true", help="stop at w_max")
    s.add_argument(
        "--fields-at",
        type=float,
        nargs="*",
        default=(),
        help="also keep interface fields at these deflections [mm]",
    )
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--images", action="store_true", help="pyvista images of the slip")
    parser.add_argument("--quiet", action="store_true", help="no progress output")


def specimen_from_args(args: argparse.Namespace) -> Specimen:
    base = preset(args.preset) if args.preset else Specimen()
    changes = {k: getattr(args, k) for k in _SPECIMEN_OPTIONS if getattr(args, k) is not None}
    return base.with_(**changes)


def run(args: argparse.Namespace) -> int:
    """Solve one case; 0 on success, 2 on bad parameters, 3 if the solver did not converge."""
    from fem.output import write_result
    from fem.path import solve_cycle
    from meshes import Resolution, build_stack

    try:
        spec = specimen_from_args(args)
        resolution = Resolution(
            elements_per_layer=args.elements_per_layer,
            element_length=args.element_length,
            refined_length=args.refined_length,
            order=args.order,
        )
    except (SpecimenError, ValueError) as err:
        print(f"layerjam solve: {err}", file=sys.stderr)
        return 2
    settings = SolverSettings(
        k_normal=args.k_normal, k_tangent=args.k_tangent, max_increment=args.max_increment
    )
    t0 = time.perf_counter()
    stack = build_stack(spec, resolution)
    progress = None if args.quiet else _ProgressBar(args.w_max, t0)
    try:
        result = solve_cycle(
            stack,
            settings,
            args.w_max,
            progress=progress,
            field_deflections=args.fields_at,
            unload=not args.no_unload,
        )
    except ConvergenceError as err:
        print(f"\nlayerjam solve: {err}", file=sys.stderr)
        return 3
    folder = write_result(result, args.out, images=args.images)
    if not args.quiet:
        s = result.metadata
        print(
            f"\n{result.n_steps} steps, {int(result.iterations.sum())} Newton iterations, "
            f"{s['wall_time']:.1f} s; F_max = {result.F.max():.4g} N, "
            f"dissipated {result.dissipation[-1]:.4g} N mm -> {folder}"
        )
    return 0


class _ProgressBar:
    """One line per step: a bar of the deflection, the load, iterations and cuts."""

    def __init__(self, w_max: float, t0: float, width: int = 30) -> None:
        self.w_max, self.t0, self.width = w_max, t0, width

    def __call__(self, step) -> None:
        filled = int(round(self.width * min(max(step.w / self.w_max, 0.0), 1.0)))
        bar = "#" * filled + "." * (self.width - filled)
        print(
            f"[{bar}] {step.phase:6s} step {step.index:4d}  w = {step.w:8.4f} mm  "
            f"F = {step.F:10.4g} N  its {step.iterations:2d}  cuts {step.cuts}  "
            f"{time.perf_counter() - self.t0:7.1f} s",
            flush=True,
        )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="layerjam solve", description=__doc__)
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
