"""``layerjam solve``: one FE run from a preset or parameters into an output folder.

The main CLI (``verify/cli.py``) calls ``add_arguments(parser)`` and ``run(args)``; this module
also runs alone: ``python -m fem.cli --preset paper-n8 --w-max 8 --out runs/n8``. Every option
is checked before any work: a bad value exits with code 2 and one line naming the option.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from analytic.configurations import (
    CANTILEVER_LOADS,
    CONFIGURATIONS,
    THREE_POINT,
    cantilever_specimen,
    is_cantilever,
)
from analytic.domain import FE, check_domain, cli_names, domain_text, warning_line
from analytic.files import path_argument
from analytic.specimen import DEFAULT_W_MAX, Specimen
from analytic.specimen_options import add_specimen_arguments, check_deflection, specimen_from_args
from fem.bounds import (
    MAX_PENALTY_GAP,
    MAX_PENALTY_RATIO,
    MAX_STEPS,
    check_penalties,
    check_steps,
    check_support_resolved,
)
from fem.records import FinalSteps, Step
from fem.settings import (
    ContactSettings,
    ConvergenceError,
    PathSettings,
    SettingsError,
    SolverSettings,
)
from fem.supports import CLI_NAMES, DEFAULT_SUPPORT, KINDS, Support, support_of
from fem.vacuum import DEFAULT_VACUUM, NAMES, VacuumModel, vacuum_model
from layerjam.matplotlib_folder import use_private_folder
from meshes.cli import add_resolution_arguments, resolution_from_args
from meshes.resolution import check_mesh_size

if TYPE_CHECKING:
    from fem.result import FEResult
    from meshes.resolution import Resolution

# option -> the flat solver setting it sets
SOLVER_OPTIONS = {
    "--k-normal": "k_normal",
    "--k-tangent": "k_tangent",
    "--max-increment": "max_increment",
}


class OptionError(ValueError):
    """A command-line value is out of its range; the message names the option."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``layerjam solve``."""
    parser.epilog = (
        f"{domain_text()} The FE's own bounds (fem.bounds): penalties k h/E <= "
        f"{MAX_PENALTY_RATIO:g} and gaps under {MAX_PENALTY_GAP:g} h; a roller or nose radius "
        f"< L/2 that the nodes at the support resolve; at most {MAX_STEPS} loading steps."
    )
    add_specimen_arguments(parser, default=None)
    add_resolution_arguments(parser, full_model=False)
    s = parser.add_argument_group("solver")
    s.add_argument(
        "--k-normal",
        type=float,
        default=ContactSettings.k_normal,
        metavar="K",
        help="normal penalty [N/mm^3] (default %(default)g)",
    )
    s.add_argument(
        "--k-tangent",
        type=float,
        default=ContactSettings.k_tangent,
        metavar="K",
        help="tangential penalty [N/mm^3] (default %(default)g)",
    )
    s.add_argument(
        "--max-increment",
        type=float,
        default=PathSettings.max_increment,
        metavar="MM",
        help="largest deflection increment [mm] (default %(default)g)",
    )
    s.add_argument(
        "--w-max",
        type=float,
        default=None,
        metavar="MM",
        help=f"largest deflection [mm] (default {DEFAULT_W_MAX:g}; not with the uniform load)",
    )
    s.add_argument("--no-unload", action="store_true", help="stop at w_max")
    s.add_argument(
        "--vacuum",
        default=DEFAULT_VACUUM.value,
        metavar="MODEL",
        help=f"vacuum load model: {', '.join(NAMES)} (default %(default)s; "
        "docs/formulation.md, 'Vacuum load models')",
    )
    c = parser.add_argument_group("configuration")
    c.add_argument(
        "--configuration",
        default=THREE_POINT,
        choices=CONFIGURATIONS,
        metavar="NAME",
        help=f"{', '.join(CONFIGURATIONS)} (default %(default)s): the stack clamped at x = 0 "
        "under a tip load (--w-max) or a uniform pressure on top (--q-max), fem.cantilever",
    )
    c.add_argument(
        "--length",
        type=float,
        default=None,
        metavar="MM",
        help="the cantilever's length L_c [mm]: span 2 L_c, no overhang (default L/2 + L_h)",
    )
    c.add_argument(
        "--q-max",
        type=float,
        default=None,
        metavar="MPA",
        help="cantilever-uniform: the largest pressure on the top face [MPa] (required there); "
        "--fields-at then takes pressures",
    )
    c.add_argument(
        "--q-increment",
        type=float,
        default=None,
        metavar="MPA",
        help="cantilever-uniform: the first and largest pressure increment [MPa] (default "
        "q_max / 20)",
    )
    f = parser.add_argument_group("supports")
    f.add_argument(
        "--support",
        default=DEFAULT_SUPPORT.kind,
        metavar="KIND",
        help=f"test fixture's supports: {', '.join(KINDS)} (default %(default)s: the support "
        "node held; roller: rigid rollers in contact with the bottom face, fem.rollers)",
    )
    f.add_argument(
        "--roller-radius",
        type=float,
        default=None,
        metavar="MM",
        help=f"roller radius [mm] (with --support roller; default {DEFAULT_SUPPORT.radius:g})",
    )
    f.add_argument(
        "--roller-friction",
        type=float,
        default=None,
        metavar="MU",
        help="friction between the stack and the rollers (with --support roller; default 0: "
        "rollers that turn freely)",
    )
    f.add_argument(
        "--nose-radius",
        type=float,
        default=None,
        metavar="MM",
        help="load through a frictionless rigid loading nose of this radius [mm] (with "
        "--support roller; default: at the top node)",
    )
    s.add_argument(
        "--fields-at",
        type=float,
        nargs="*",
        default=(),
        metavar="MM",
        help="also keep interface fields at these deflections, each in (0, w_max) [mm] "
        "(at w_max and at the end of unloading they are always kept)",
    )
    parser.add_argument(
        "--every",
        type=int,
        default=0,
        metavar="K",
        help="also keep fields and displacement every K-th converged step, for the ParaView "
        "series (1: every step; default 0: only the steps above)",
    )
    parser.add_argument("--out", type=path_argument, required=True, help="output folder")
    parser.add_argument("--images", action="store_true", help="slip images (PNG) of the kept steps")
    parser.add_argument("--quiet", action="store_true", help="no progress output")


@dataclass(frozen=True)
class SolveInputs:
    """What ``layerjam solve`` runs, checked: specimen, resolution, settings and path."""

    specimen: Specimen
    resolution: Resolution
    settings: SolverSettings
    w_max: float
    field_deflections: tuple[float, ...]
    unload: bool
    keep_every: int = 0
    vacuum: VacuumModel = DEFAULT_VACUUM
    support: Support = DEFAULT_SUPPORT
    configuration: str = THREE_POINT
    q_max: float | None = None  # cantilever-uniform: the peak pressure [MPa]
    q_increment: float | None = None
    # where the specimen is outside the analytic model's domain but not the FE's, one sentence
    # each (``analytic.domain``): printed as one warning line before the solve
    warnings: tuple[str, ...] = ()
    fewest_steps: int = 0  # the loading steps the stepping cannot do with fewer


def _configuration_options(args: argparse.Namespace) -> tuple[str, float, float | None]:
    """The configuration's load options checked: (configuration, peak, increment), the peak a
    deflection [mm] or, for the uniform load, a pressure [MPa]."""
    name = args.configuration
    cantilever = is_cantilever(name)
    if not cantilever and args.length is not None:
        raise OptionError("--length: only with a cantilever --configuration")
    uniform = name == "cantilever-uniform"
    for option, value in (("--q-max", args.q_max), ("--q-increment", args.q_increment)):
        if value is not None and not uniform:
            raise OptionError(f"{option}: a uniform load's, only with cantilever-uniform")
        if value is not None and not (math.isfinite(value) and value > 0):
            raise OptionError(f"{option} must be a finite pressure > 0 [MPa], got {value}")
    if uniform:
        if args.w_max is not None:
            raise OptionError("--w-max: the tip load's; the uniform load's peak is --q-max")
        if args.q_max is None:
            raise OptionError("--q-max: cantilever-uniform needs its peak pressure [MPa]")
        return name, args.q_max, args.q_increment
    if cantilever and args.support != DEFAULT_SUPPORT.kind:
        raise OptionError("--support: the cantilever is clamped (three-point bending's supports)")
    return name, DEFAULT_W_MAX if args.w_max is None else args.w_max, None


def solve_inputs(args: argparse.Namespace) -> SolveInputs:
    """The checked inputs of a run; ``OptionError``, ``SettingsError``, ``SpecimenError``,
    ``VacuumError``, ``SupportError`` or ``MeshError`` (all ``ValueError``, each naming the
    option or field) when a value is bad."""
    from analytic.files import check_output_dir
    from meshes.resolution import check_against

    configuration, w_max, q_increment = _configuration_options(args)
    uniform = configuration == "cantilever-uniform"
    peak = "q_max" if uniform else "w_max"
    if not (math.isfinite(w_max) and w_max > 0):
        raise OptionError(f"--w-max must be a finite deflection > 0 [mm], got {w_max}")
    check_output_dir(args.out, "--out")  # before the solve, not after it
    fields_at = tuple(args.fields_at)
    bad = [w for w in fields_at if not 0.0 < w < w_max]  # nan fails too
    if bad:
        what = "pressure" if uniform else "deflection"
        raise OptionError(
            f"--fields-at: each {what} must be in (0, {peak} = {w_max:g}) "
            f"[{'MPa' if uniform else 'mm'}], got {', '.join(f'{w:g}' for w in bad)}"
        )
    if args.every < 0:
        raise OptionError(f"--every must be >= 0 (0: off), got {args.every}")
    vacuum = vacuum_model(args.vacuum, "--vacuum")
    support = support_of(
        args.support, args.roller_radius, args.roller_friction, CLI_NAMES, args.nose_radius
    )
    flat = {}
    for option, key in SOLVER_OPTIONS.items():
        value = getattr(args, key)
        try:
            SolverSettings.from_flat(**{key: value})
        except SettingsError as err:
            raise OptionError(f"{option}: {err}") from None
        flat[key] = value
    settings = SolverSettings.from_flat(**flat)
    specimen = cantilever_specimen(specimen_from_args(args), args.length)
    names = cli_names() | ({"span": "--length"} if args.length is not None else {})
    warnings = check_domain(specimen, None if uniform else w_max, whose=FE, names=names)
    if not uniform:
        check_deflection(specimen, w_max)
    resolution = resolution_from_args(args)
    check_against(specimen, resolution)
    check_mesh_size(specimen, resolution)
    check_penalties(settings, specimen)
    check_support_resolved(support, specimen, resolution)
    if uniform:
        dq = w_max / 20.0 if q_increment is None else q_increment
        names = {"max_increment": "--q-increment"}
        steps = check_steps(w_max, settings.path, names, first=dq, largest=dq, unit="MPa")
    else:
        steps = check_steps(w_max, settings.path, {"max_increment": "--max-increment"})
    return SolveInputs(
        specimen,
        resolution,
        settings,
        math.inf if uniform else w_max,  # (the uniform load's path is in pressure)
        fields_at,
        unload=not args.no_unload,
        keep_every=args.every,
        vacuum=vacuum,
        support=support,
        configuration=configuration,
        q_max=w_max if uniform else None,
        q_increment=q_increment,
        warnings=warnings,
        fewest_steps=steps,
    )


def run(args: argparse.Namespace) -> int:
    """Solve one case; 0 on success, 2 on bad parameters, 3 if the solver did not converge.

    Under ``mpirun -n N`` the N ranks solve the case together: each builds the same serial
    problem and they share every LU (``fem.linear``); rank 0 prints and writes the results.
    """
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    lead = comm.rank == 0
    try:
        inputs = solve_inputs(args)
    except ValueError as err:  # OptionError, SettingsError, SpecimenError, SupportError, ...
        if lead:
            print(f"layerjam solve: error: {err}", file=sys.stderr)
        return 2
    line = warning_line("solve", inputs.warnings)
    if lead and line is not None:
        print(line, file=sys.stderr, flush=True)

    from fem.output import write_result
    from fem.path import solve_cycle
    from fem.vacuum import Loading
    from meshes import build_stack

    t0 = time.perf_counter()
    stack = build_stack(inputs.specimen, inputs.resolution, comm=MPI.COMM_SELF)
    quiet = args.quiet or not lead
    progress = (
        None if quiet else _ProgressBar(inputs.w_max, t0, unload=inputs.unload, q_max=inputs.q_max)
    )
    try:
        if is_cantilever(inputs.configuration):  # fem.cantilever: clamped at x = 0
            from fem.cantilever import solve_cantilever_cycle

            result = solve_cantilever_cycle(
                stack,
                CANTILEVER_LOADS[inputs.configuration],
                w_max=None if inputs.q_max is not None else inputs.w_max,
                q_max=inputs.q_max,
                settings=inputs.settings,
                fields_at=inputs.field_deflections,
                unload=inputs.unload,
                loading=Loading.of(inputs.vacuum),
                keep_every=inputs.keep_every,
                increment=inputs.q_increment,
                progress=progress,
                lu_comm=comm,
            )
        else:
            result = solve_cycle(
                stack,
                inputs.settings,
                w_max=inputs.w_max,
                progress=progress,
                field_deflections=inputs.field_deflections,
                unload=inputs.unload,
                keep_every=inputs.keep_every,
                loading=Loading.of(inputs.vacuum),
                configuration=inputs.support.configuration(inputs.specimen),
                lu_comm=comm,
            )
    except ConvergenceError as err:  # on every rank alike: they take one path
        if progress is not None:
            progress.finish()
        if lead:
            print(f"\nlayerjam solve: {err}", file=sys.stderr)
        return 3
    if not lead:
        return 0
    result.metadata["vacuum"] = inputs.vacuum.value  # in the run's record
    result.metadata["support"] = inputs.support.as_dict()
    if progress is not None:
        progress.finish()
    folder = write_result(result, args.out, images=args.images)
    if not args.quiet:
        print("\n" + summary_line(result, progress.steps.n_discarded if progress else 0, folder))
    return 0


def summary_line(result: FEResult, discarded: int, folder: object) -> str:
    """The run in one line, counted as ``curve.csv`` counts: n steps, the vacuum step 0 and the
    steps 1 .. n-1 the console showed, the trials the zero-load search re-took (not steps), the
    steps' Newton iterations, wall time, peak load, dissipation and the folder."""
    n = result.n_steps
    trials = f"; {discarded} trial(s) past zero load re-taken" if discarded else ""
    return (
        f"{n} steps (the vacuum step 0 and 1 .. {n - 1} above{trials}), "
        f"{int(result.iterations.sum())} Newton iterations in them, "
        f"{result.metadata['wall_time']:.1f} s; F_max = {result.F.max():.4g} N, "
        f"dissipated {result.dissipation[-1]:.4g} N mm -> {folder}"
    )


class _ProgressBar:
    """One line per step: a bar of the path done (loading to the peak, then unloading, so it
    never runs backwards), the phase, the deflection, the load, iterations, cuts, time and an
    ETA. Under load control (``q_max``: the uniform load's peak pressure [MPa]) the bar
    follows the pressure q and each line shows it before the tip's deflection."""

    def __init__(
        self,
        w_max: float,
        t0: float,
        width: int = 30,
        unload: bool = True,
        q_max: float | None = None,
    ) -> None:
        self.w_max, self.t0, self.width, self.unload = w_max, t0, width, unload
        self.q_max = q_max
        self.done = 0.0
        # each step once, under its index in curve.csv; the zero-load search's re-taken
        # trials on a line of their own, without one
        self.steps = FinalSteps(self.show, self.show_trial)

    def fraction(self, phase: str, x: float) -> float:
        """Share of the path done at control value ``x`` (w [mm], or q [MPa] under load
        control), monotonic: loading is the first half when unloading follows (a
        displacement-controlled unloading stops at zero load, short of w = 0: the bar ends
        there)."""
        peak = self.w_max if self.q_max is None else self.q_max
        x = min(max(x / peak, 0.0), 1.0)
        if phase == "unload":
            now = 0.5 + 0.5 * (1.0 - x)
        elif phase == "load":
            now = 0.5 * x if self.unload else x
        else:  # the vacuum step
            now = 0.0
        self.done = max(self.done, now)
        return self.done

    def __call__(self, step: Step) -> None:
        self.steps(step)

    def finish(self) -> None:
        """Show the step still held (the path has ended)."""
        self.steps.finish()

    def show_trial(self, step: Step) -> None:
        print(
            f"{' ' * (self.width + 7)} {step.phase:6s} trial      w = {step.w:8.4f} mm  "
            f"F = {step.F:10.4g} N  past zero load: re-taken by the zero-load search",
            flush=True,
        )

    def show(self, step: Step) -> None:
        if self.q_max is None:
            frac, control = self.fraction(step.phase, step.w), ""
        else:
            q = step.q if step.q is not None else math.nan
            frac, control = self.fraction(step.phase, q), f"q = {q:9.4g} MPa  "
        elapsed = time.perf_counter() - self.t0
        eta = f"ETA {elapsed * (1 - frac) / frac:6.0f} s" if frac > 0.02 else "ETA      ? s"
        filled = int(round(self.width * frac))
        bar = "#" * filled + "." * (self.width - filled)
        print(
            f"[{bar}] {100 * frac:3.0f}% {step.phase:6s} step {step.index:4d}  {control}"
            f"w = {step.w:8.4f} mm  F = {step.F:10.4g} N  its {step.iterations:2d}  "
            f"cuts {step.cuts}  {elapsed:7.1f} s  {eta}",
            flush=True,
        )


def main(argv: Sequence[str] | None = None) -> int:
    """Run alone (``python -m ...``): matplotlib's folder a temporary one of its own, as the
    ``layerjam`` command's guards give it (``layerjam.matplotlib_folder``)."""
    use_private_folder()
    parser = argparse.ArgumentParser(prog="layerjam solve", description=__doc__)
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
