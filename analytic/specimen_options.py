"""The command-line options that describe a specimen: a preset and overrides of its fields.

One table (``OPTIONS``: field, type, help with the unit) that every ``layerjam`` command uses;
``add_specimen_arguments`` adds ``--preset`` and one ``--<field>`` option per entry (a command
may take a subset), ``specimen_from_args`` builds the ``Specimen`` (validated: a bad value
raises ``SpecimenError`` naming the field). Units: mm, N, MPa.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from dataclasses import dataclass

from .specimen import PRESETS, Specimen, SpecimenError, preset


@dataclass(frozen=True)
class SpecimenOption:
    """One override: a ``Specimen`` field, its type and its help text (with the unit)."""

    field: str
    kind: type[int] | type[float]
    help: str
    metavar: str

    @property
    def flag(self) -> str:
        return "--" + self.field.replace("_", "-")


OPTIONS: tuple[SpecimenOption, ...] = (
    SpecimenOption("n_layers", int, "number of layers n", "N"),
    SpecimenOption("thickness", float, "layer thickness h [mm]", "MM"),
    SpecimenOption("width", float, "width b [mm]", "MM"),
    SpecimenOption("span", float, "distance between the supports L [mm]", "MM"),
    SpecimenOption("overhang", float, "overhang beyond each support L_h [mm]", "MM"),
    SpecimenOption("youngs_modulus", float, "Young's modulus E [MPa]", "MPA"),
    SpecimenOption("poisson_ratio", float, "Poisson's ratio nu [-]", "NU"),
    SpecimenOption("friction", float, "friction coefficient mu [-]", "MU"),
    SpecimenOption("pressure", float, "vacuum pressure p [MPa] (68 kPa = 0.068)", "MPA"),
)
BY_FIELD: dict[str, SpecimenOption] = {o.field: o for o in OPTIONS}
DEFAULT_PRESET = "paper-n20"


def add_specimen_arguments(
    parser: argparse.ArgumentParser,
    default: str | None = DEFAULT_PRESET,
    fields: Sequence[str] | None = None,
) -> None:
    """``--preset`` (``default``; None: ``Specimen()``, which is ``DEFAULT_PRESET``) and the
    overrides of ``fields`` (all of ``OPTIONS`` when None)."""
    chosen = [BY_FIELD[f] for f in fields] if fields is not None else list(OPTIONS)
    group = parser.add_argument_group("specimen (mm, N, MPa)")
    start = f"default {default}" if default is not None else f"default {DEFAULT_PRESET}"
    group.add_argument(
        "--preset",
        default=default,
        choices=sorted(PRESETS),
        metavar="NAME",
        help=f"a specimen of the paper: {', '.join(PRESETS)} ({start}); the options below "
        "override its fields",
    )
    for option in chosen:
        group.add_argument(
            option.flag,
            dest=option.field,
            type=option.kind,
            default=None,
            metavar=option.metavar,
            help=option.help,
        )


def specimen_from_args(args: argparse.Namespace) -> Specimen:
    """The preset (``Specimen()`` without one) with the overrides given on the command line."""
    name = getattr(args, "preset", None)
    base = preset(name) if name is not None else Specimen()
    changes = {
        o.field: getattr(args, o.field) for o in OPTIONS if getattr(args, o.field, None) is not None
    }
    for name, value in changes.items():  # one by one, so that the message names the option
        try:
            base.with_(**{name: value})
        except SpecimenError as err:
            raise SpecimenError(f"{BY_FIELD[name].flag}: {err}") from None
    return base.with_(**changes) if changes else base


def check_deflection(spec: Specimen, w_max: float, option: str = "--w-max") -> float:
    """``w_max`` [mm] if it is a finite deflection in (0, L]; ``SpecimenError`` naming
    ``option`` otherwise (the model is a small-deflection beam model: past the span it means
    nothing)."""
    if not (isinstance(w_max, int | float) and math.isfinite(w_max) and 0 < w_max <= spec.span):
        raise SpecimenError(
            f"{option} must be a finite deflection in (0, L = {spec.span:g}] mm, got {w_max}"
        )
    return float(w_max)
