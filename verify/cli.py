"""The `layerjam` command: analytic | mesh | solve | verify (units: mm, N, MPa)."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from typing import NoReturn

# subcommand -> (module with add_arguments/run, one-line help). Imported lazily, so that
# `layerjam analytic` works without DOLFINx or gmsh.
COMMANDS = {
    "analytic": (
        "verify.analytic_cmd",
        "slip table, curves (CSV) and plot of the analytical model",
    ),
    "mesh": ("meshes.cli", "build a stacked-layer mesh with gmsh and print its size"),
    "solve": ("fem.cli", "run one FE load-unload case with DOLFINx"),
    "verify": ("verify.suite_cmd", "run a verification suite and write its report"),
    "compare": (
        "verify.compare_cmd",
        "a measured curve against the model and FE: metrics, mu fit, scatter bands",
    ),
}


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (``layerjam solve: error: argument --w-max: ...``,
    exit 2) instead of the usage block and the error."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="layerjam",
        description="Verification suite for layer-jamming mechanics (Caruso et al. 2023). "
        "Units: mm, N, MPa.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module, text) in COMMANDS.items():
        p = sub.add_parser(name, help=text, description=text)
        try:
            mod = importlib.import_module(module)
        except ImportError as err:  # a part not installed or not written yet
            p.set_defaults(_unavailable=f"layerjam {name} is unavailable: {err}")
            continue
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:  # --help (0) or a bad option (2, one line already printed)
        return exit_.code if isinstance(exit_.code, int) else 2
    if getattr(args, "_unavailable", None):
        print(args._unavailable, file=sys.stderr)
        return 2
    try:
        return int(args._run(args))
    except ValueError as err:  # bad input: SpecimenError, MeshError, ... name the parameter
        print(f"layerjam {args.command}: error: {_one_line(err)}", file=sys.stderr)
        return 2


def _one_line(err: Exception) -> str:
    return " ".join(str(err).split())


if __name__ == "__main__":
    sys.exit(main())
