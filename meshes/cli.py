"""``layerjam mesh``: mesh a preset or custom specimen, print its size, write files / a PNG.

The main CLI (verify/cli.py) calls ``add_arguments`` and ``run``; ``python -m meshes.cli`` runs
it alone.
"""

from __future__ import annotations

import argparse
import sys

from analytic.specimen import PRESETS, SpecimenError, preset
from meshes.io import write_mesh
from meshes.resolution import MeshError, Resolution
from meshes.stack import build_stack
from meshes.summary import format_summary, mesh_summary

_OVERRIDES = {
    "n_layers": (int, "N", "number of layers n"),
    "thickness": (float, "MM", "layer thickness h [mm]"),
    "span": (float, "MM", "distance between the supports L [mm]"),
    "overhang": (float, "MM", "length beyond each support L_h [mm]"),
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``layerjam mesh``."""
    parser.add_argument(
        "--preset",
        default="paper-n20",
        choices=list(PRESETS),
        metavar="NAME",
        help=f"specimen: {', '.join(PRESETS)} (default %(default)s)",
    )
    for name, (kind, metavar, text) in _OVERRIDES.items():
        flag = "--" + name.replace("_", "-")
        parser.add_argument(
            flag, dest=name, type=kind, metavar=metavar, help=f"{text}; overrides the preset"
        )
    default = Resolution()
    res = parser.add_argument_group("resolution")
    res.add_argument(
        "--elements-per-layer",
        metavar="N",
        type=int,
        default=default.elements_per_layer,
        help="quads through each layer's thickness (default %(default)s)",
    )
    res.add_argument(
        "--element-length",
        metavar="MM",
        type=float,
        default=default.element_length,
        help="element length along x away from load point and support [mm] (default %(default)s)",
    )
    res.add_argument(
        "--refined-length",
        metavar="MM",
        type=float,
        default=None,
        help="element length at the load point and the support [mm] (default element-length/4)",
    )
    res.add_argument(
        "--refinement-radius",
        metavar="MM",
        type=float,
        default=default.refinement_radius,
        help="length of the graded zones around load point and support [mm] (default %(default)s)",
    )
    res.add_argument(
        "--order",
        type=int,
        default=default.order,
        choices=(1, 2),
        help="1: 4-node, 2: 9-node quadrilaterals (default %(default)s)",
    )
    res.add_argument(
        "--full-model", action="store_true", help="mesh the whole length (no symmetry edge)"
    )
    parser.add_argument("--out", metavar="DIR", help="write stack.msh, stack.xdmf/.h5, meta.json")
    parser.add_argument("--png", metavar="FILE", help="write a picture of the mesh")


def run(args: argparse.Namespace) -> int:
    """Build (and write) the mesh; 0 on success, 2 for impossible parameters."""
    try:
        specimen = preset(args.preset)
        changes = {k: getattr(args, k) for k in _OVERRIDES if getattr(args, k) is not None}
        specimen = specimen.with_(**changes)
        resolution = Resolution(
            elements_per_layer=args.elements_per_layer,
            element_length=args.element_length,
            refined_length=args.refined_length,
            refinement_radius=args.refinement_radius,
            order=args.order,
            full_model=args.full_model,
        )
        if args.out:
            stack = write_mesh(specimen, args.out, resolution)
        else:
            stack = build_stack(specimen, resolution)
    except (MeshError, SpecimenError) as error:
        print(f"layerjam mesh: error: {error}", file=sys.stderr)
        return 2
    summary = mesh_summary(stack)
    if stack.mesh.comm.rank == 0:
        print(format_summary(summary))
        if args.out:
            print(f"wrote {args.out}/stack.msh, stack.xdmf, stack.h5, meta.json")
    if args.png and stack.mesh.comm.size > 1:
        print("layerjam mesh: --png needs a serial run; no picture written", file=sys.stderr)
    elif args.png:
        from meshes.plot import plot_mesh

        plot_mesh(stack, args.png)
        print(f"wrote {args.png}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="layerjam mesh", description=__doc__.splitlines()[0])
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
