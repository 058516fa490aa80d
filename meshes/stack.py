"""The stack mesh as DOLFINx sees it, built from a specimen and a resolution."""

from __future__ import annotations

from dataclasses import dataclass

import dolfinx.mesh
import gmsh
from dolfinx.io import gmshio
from mpi4py import MPI

from analytic.specimen import Specimen
from meshes.gmsh_model import build_model, gmsh_session
from meshes.resolution import DEFAULT_RESOLUTION, Resolution, check_against

GDIM = 2


@dataclass(frozen=True)
class StackMesh:
    """A DOLFINx mesh of the stack with its tags (see ``meshes.tags``) and parameters."""

    mesh: dolfinx.mesh.Mesh
    cell_tags: dolfinx.mesh.MeshTags
    facet_tags: dolfinx.mesh.MeshTags
    specimen: Specimen
    resolution: Resolution
    support_point: tuple[float, float]  # (L/2, 0): bottom of layer 0 at the support (a node)
    load_point: tuple[float, float]  # (0, n h): top of layer n-1 at the centre (a node)


def build_stack(
    specimen: Specimen, resolution: Resolution = DEFAULT_RESOLUTION, comm: MPI.Comm = MPI.COMM_WORLD
) -> StackMesh:
    """Mesh the stack with gmsh on rank 0 of ``comm`` and distribute it with DOLFINx."""
    check_against(specimen, resolution)
    if comm.rank == 0:
        with gmsh_session():
            build_model(specimen, resolution)
            mesh, cell_tags, facet_tags = gmshio.model_to_mesh(gmsh.model, comm, 0, gdim=GDIM)
    else:
        mesh, cell_tags, facet_tags = gmshio.model_to_mesh(gmsh.model, comm, 0, gdim=GDIM)
    return stack_mesh(mesh, cell_tags, facet_tags, specimen, resolution)


def stack_mesh(
    mesh: dolfinx.mesh.Mesh,
    cell_tags: dolfinx.mesh.MeshTags,
    facet_tags: dolfinx.mesh.MeshTags,
    specimen: Specimen,
    resolution: Resolution,
) -> StackMesh:
    """Wrap a mesh and its tags with the parameters and the support / load points."""
    mesh.name = "stack"
    cell_tags.name = "cell_tags"
    facet_tags.name = "facet_tags"
    return StackMesh(
        mesh=mesh,
        cell_tags=cell_tags,
        facet_tags=facet_tags,
        specimen=specimen,
        resolution=resolution,
        support_point=(0.5 * specimen.span, 0.0),
        load_point=(0.0, specimen.n_layers * specimen.thickness),
    )
