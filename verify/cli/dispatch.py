"""The `layerjam` command: analytic | mesh | solve | verify | compare | view (mm, N, MPa).

Building the parser imports no DOLFINx, PETSc or gmsh: each subcommand's module is imported
only when that subcommand is asked for, and those modules import the FE stack inside ``run``.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys
from collections.abc import Collection, Sequence
from typing import Any, NoReturn

from layerjam.packages import shadowed_packages
from verify.cli.guards import guarded

# subcommand -> (module with add_arguments/run, one-line help). Imported lazily, so that
# `layerjam analytic` works without DOLFINx or gmsh.
COMMANDS = {
    "analytic": (
        "verify.cli.analytic",
        "slip table, curves (CSV) and plot of the analytical model",
    ),
    "mesh": ("meshes.cli", "build a stacked-layer mesh with gmsh and print its size"),
    "solve": ("fem.cli", "run one FE load-unload case with DOLFINx"),
    "verify": ("verify.cli.verify", "run a verification suite and write its report"),
    "compare": (
        "verify.cli.compare",
        "a measured curve against the model and FE: metrics, mu fit, scatter bands",
    ),
    "view": ("verify.cli.view", "show a run's steps (or a reference) with pyvista, or render them"),
}

VERBOSE_HELP = "also show the libraries' messages (FFCx/cffi compiler lines, VTK warnings)"


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (``layerjam solve: error: argument --w-max: ...``,
    exit 2) instead of the usage block and the error."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


class _VersionAction(argparse.Action):
    """``--version``: the versions are looked up only when it is asked for."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, *args: Any, **kwargs: Any) -> None:
        print(version_text())
        parser.exit()


def version_text() -> str:
    """``layerjam --version``: this code's version and git revision, Python, and the FE stack
    (DOLFINx from its installed metadata; PETSc, the library, from petsc4py)."""
    from fem.versions import installed_version, petsc_version
    from layerjam import __version__
    from verify.store.provenance import code_revision

    return "\n".join(
        (
            f"layerjam {__version__}",
            f"revision {code_revision()}",
            f"python {sys.version.split()[0]}",
            f"DOLFINx {installed_version('dolfinx')}",
            f"PETSc {petsc_version()} (petsc4py {installed_version('petsc4py')})",
            f"gmsh {installed_version('gmsh')}",
        )
    )


def build_parser(only: Collection[str] | None = None) -> argparse.ArgumentParser:
    """The whole parser; with ``only``, only those subcommands' modules are imported and their
    options added (the others keep their one-line help: ``layerjam --help`` imports none)."""
    parser = _Parser(
        prog="layerjam",
        description="Verification suite for layer-jamming mechanics (Caruso et al. 2023). "
        "Units: mm, N, MPa.",
    )
    parser.add_argument(
        "--version", action=_VersionAction, help="version, git revision, DOLFINx/PETSc versions"
    )
    # its own dest: a subcommand's --verbose default would overwrite it
    parser.add_argument("--verbose", action="store_true", dest="verbose_global", help=VERBOSE_HELP)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module, text) in COMMANDS.items():
        p = sub.add_parser(name, help=text, description=text)
        if only is not None and name not in only:
            continue
        try:
            mod = importlib.import_module(module)
        except ImportError as err:  # a part not installed or not written yet
            p.set_defaults(_unavailable=f"layerjam {name} is unavailable: {err}")
            continue
        mod.add_arguments(p)
        if "--verbose" not in p._option_string_actions:  # `verify` has its own, a superset
            p.add_argument("--verbose", action="store_true", help=VERBOSE_HELP)
        p.set_defaults(_run=mod.run)
    return parser


def _commands(argv: Sequence[str]) -> list[str]:
    """The subcommand named in ``argv`` (its first word that is not an option: the global
    options take no value), or none."""
    for word in argv:
        if not word.startswith("-"):
            return [word] if word in COMMANDS else []
    return []


def _dash_dash_value(argv: Sequence[str]) -> str | None:
    """The option given as ``--name=--``, or None: argparse drops the ``--`` and hands the
    command an empty list for the value, which no option takes."""
    for word in argv:
        if word == "--":
            return None  # what follows is no option
        if word.startswith("--") and word.endswith("=--"):
            return word[: -len("=--")]
    return None


def main(argv: Sequence[str] | None = None) -> int:
    """``layerjam ...``: the exit code; the OS's faults (Ctrl-C, a full disk, a closed or full
    stdout) are one line on stderr (``verify.cli.guards``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    no_petsc_signal_handlers()
    named = _commands(argv)
    return guarded(named[0] if named else "", lambda: _main(argv))


def _main(argv: list[str]) -> int:
    shadowed = shadowed_packages()
    if shadowed:
        print(
            f"{', '.join(shadowed)}: another package of that name shadows layerjam's "
            "(install layerjam in a venv of its own)",
            file=sys.stderr,
        )
        return 2
    empty = _dash_dash_value(argv)
    if empty is not None:
        command = " ".join(["layerjam", *_commands(argv)])
        print(f"{command}: error: {empty}: '--' is not a value", file=sys.stderr)
        return 2
    parser = build_parser(only=_commands(argv))
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:  # --help (0) or a bad option (2, one line already printed)
        return exit_.code if isinstance(exit_.code, int) else 2
    if getattr(args, "_unavailable", None):
        print(args._unavailable, file=sys.stderr)
        return 2
    if args.verbose_global:
        args.verbose = True
    quiet_libraries(verbose=bool(getattr(args, "verbose", False)))
    try:
        return int(args._run(args))
    except ValueError as err:  # bad input: SpecimenError, MeshError, ... name the parameter
        print(f"layerjam {args.command}: error: {_one_line(err)}", file=sys.stderr)
        return 2


def quiet_libraries(verbose: bool = False) -> None:
    """Keep the libraries' chatter out of normal output; ``verbose`` lets it through.

    FFCx compiles forms through cffi, which sets the root logger to INFO for the build and
    logs every compiler line (``INFO:root:x86_64-linux-gnu-gcc ...``) to the handler FFCx's
    ``logging.basicConfig()`` installs: a root handler of our own, installed first, at WARNING,
    drops them whatever level the logger is set to. VTK (``meshes.plot``) reads
    ``LAYERJAM_VERBOSE``.
    """
    global _handler
    level = logging.INFO if verbose else logging.WARNING
    root = logging.getLogger()
    if not root.handlers:  # else someone (a test's capture) logs already: theirs to set
        logging.basicConfig()  # the format FFCx would install
        _handler = root.handlers[0]
    if _handler is not None:
        _handler.setLevel(level)
    for name in ("ffcx", "UFL"):
        logging.getLogger(name).setLevel(level)
    if verbose:
        os.environ["LAYERJAM_VERBOSE"] = "1"
    else:
        os.environ.pop("LAYERJAM_VERBOSE", None)


_handler: logging.Handler | None = None  # the root handler quiet_libraries installed


def no_petsc_signal_handlers() -> None:
    """Keep PETSc from installing its signal handlers when the FE modules load it.

    PETSc catches SIGPIPE (which Python ignores, to raise BrokenPipeError instead): with its
    handler, ``layerjam mesh ... | head -1`` ends in "Caught signal number 13 Broken Pipe" and
    MPI_ABORT. ``PETSC_OPTIONS`` is read when PETSc initialises, so this must run before
    petsc4py is imported; a user's own signal-handler option is kept.
    """
    options = os.environ.get("PETSC_OPTIONS", "")
    if "signal_handler" not in options:
        os.environ["PETSC_OPTIONS"] = f"{options} -no_signal_handler".strip()


def _one_line(err: Exception) -> str:
    return " ".join(str(err).split())
