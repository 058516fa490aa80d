"""Command-line options that describe a specimen: a preset and overrides, units in the help."""

from __future__ import annotations

import argparse

from analytic.specimen import PRESETS, Specimen, preset

# option name -> (Specimen field, help with units)
OVERRIDES = {
    "n_layers": (int, "number of layers n"),
    "thickness": (float, "layer thickness h [mm]"),
    "width": (float, "width b [mm]"),
    "span": (float, "distance between the supports L [mm]"),
    "overhang": (float, "overhang beyond each support L_h [mm]"),
    "youngs_modulus": (float, "Young's modulus E [MPa]"),
    "poisson_ratio": (float, "Poisson's ratio nu"),
    "friction": (float, "friction coefficient mu"),
    "pressure": (float, "vacuum pressure p [MPa] (68 kPa = 0.068)"),
}


def add_specimen_arguments(parser: argparse.ArgumentParser, default: str = "paper-n20") -> None:
    group = parser.add_argument_group("specimen (mm, N, MPa)")
    group.add_argument(
        "--preset",
        default=default,
        choices=sorted(PRESETS),
        help=f"a specimen of the paper (default {default}); the options below override it",
    )
    for name, (kind, text) in OVERRIDES.items():
        group.add_argument(
            f"--{name.replace('_', '-')}", dest=name, type=kind, default=None, help=text
        )


def specimen_from_args(args: argparse.Namespace) -> Specimen:
    base = preset(args.preset)
    changes = {k: getattr(args, k) for k in OVERRIDES if getattr(args, k, None) is not None}
    return base.with_(**changes) if changes else base
