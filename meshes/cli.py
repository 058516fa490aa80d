"""``layerjam mesh``: mesh a preset or custom specimen, print its size, write files / a PNG.

The main CLI (verify/cli/dispatch.py) calls ``add_arguments`` and ``run``; ``python -m
meshes.cli`` runs it alone.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from analytic.domain import FE, check_domain, domain_text
from analytic.files import path_argument
from analytic.specimen_options import add_specimen_arguments, specimen_from_args
from layerjam.matplotlib_folder import use_private_folder
from meshes.resolution import Resolution, check_against, check_mesh_size
from meshes.summary import format_summary, mesh_summary

# the specimen overrides `layerjam mesh` takes: the geometry in the plane of the mesh
GEOMETRY = ("n_layers", "thickness", "span", "overhang")
DESCRIPTION = "mesh a preset or custom specimen, print its size, write files / a PNG"


def add_resolution_arguments(parser: argparse.ArgumentParser, full_model: bool = True) -> None:
    """The ``meshes.Resolution`` options (``layerjam mesh`` and ``solve``); ``full_model``:
    offer ``--full-model`` too (the FE runs on the half model)."""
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
    if full_model:
        res.add_argument(
            "--full-model", action="store_true", help="mesh the whole length (no symmetry edge)"
        )


def resolution_from_args(args: argparse.Namespace) -> Resolution:
    """The resolution the options give (``MeshError`` naming a bad field)."""
    return Resolution(
        elements_per_layer=args.elements_per_layer,
        element_length=args.element_length,
        refined_length=args.refined_length,
        refinement_radius=args.refinement_radius,
        order=args.order,
        full_model=getattr(args, "full_model", False),
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``layerjam mesh``."""
    parser.epilog = domain_text()
    add_specimen_arguments(parser, fields=GEOMETRY)
    add_resolution_arguments(parser)
    parser.add_argument(
        "--out",
        type=path_argument,
        metavar="DIR",
        help="write stack.msh, stack.xdmf/.h5, meta.json",
    )
    parser.add_argument(
        "--png", type=path_argument, metavar="FILE", help="write a picture of the mesh (*.png)"
    )


def run(args: argparse.Namespace) -> int:
    """Build (and write) the mesh; 0 on success, 2 for impossible parameters."""
    from analytic.files import atomic_path, check_output_dir, check_output_file

    try:
        specimen = specimen_from_args(args)
        check_domain(specimen, whose=FE)  # the geometry: a mesh has no load
        if args.out is not None:
            check_output_dir(args.out, "--out")
        if args.png is not None:
            check_output_file(args.png, "--png", suffix=".png")
        resolution = resolution_from_args(args)
        check_against(specimen, resolution)
        check_mesh_size(specimen, resolution)
        from meshes.io import write_mesh
        from meshes.stack import build_stack

        if args.out is not None:
            stack = write_mesh(specimen, args.out, resolution)
        else:
            stack = build_stack(specimen, resolution)
    except ValueError as error:  # MeshError, SpecimenError, OutputPathError: name the option
        print(f"layerjam mesh: error: {error}", file=sys.stderr)
        return 2
    summary = mesh_summary(stack)
    if stack.mesh.comm.rank == 0:
        print(format_summary(summary))
        if args.out is not None:
            print(f"wrote {args.out}/stack.msh, stack.xdmf, stack.h5, meta.json")
    if args.png is not None and stack.mesh.comm.size > 1:
        print("layerjam mesh: --png needs a serial run; no picture written", file=sys.stderr)
    elif args.png is not None:
        from meshes.plot import plot_mesh

        with atomic_path(args.png) as tmp:  # the file named, whole (the temporary ends in .png)
            plot_mesh(stack, tmp)
        print(f"wrote {args.png}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run alone (``python -m ...``): matplotlib's folder a temporary one of its own, as the
    ``layerjam`` command's guards give it (``layerjam.matplotlib_folder``)."""
    use_private_folder()
    parser = argparse.ArgumentParser(prog="layerjam mesh", description=DESCRIPTION)
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
