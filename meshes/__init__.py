"""Meshes of a layer-jamming stack: n separate layers, coincident interface nodes, tagged.

``build_stack(specimen, resolution)`` returns a ``StackMesh`` (DOLFINx mesh, cell and facet
tags numbered as in ``meshes.tags``). ``cached_stack`` builds each parameter set once into a
cache folder; ``write_mesh`` writes .msh + XDMF; ``mesh_summary`` counts cells, nodes and DOFs;
``plot_mesh`` draws a PNG (needs pyvista); ``interface_pairs`` / ``interface_dof_pairs`` give
the coincident node / dof pairs of an interface.
"""

from meshes import tags
from meshes.interfaces import interface_dof_pairs, interface_pairs
from meshes.io import cache_key, cached_stack, read_stack, write_mesh
from meshes.plot import plot_mesh
from meshes.resolution import MeshError, Resolution
from meshes.stack import StackMesh, build_stack
from meshes.summary import mesh_summary

__all__ = [
    "MeshError",
    "Resolution",
    "StackMesh",
    "build_stack",
    "cache_key",
    "cached_stack",
    "interface_dof_pairs",
    "interface_pairs",
    "mesh_summary",
    "plot_mesh",
    "read_stack",
    "tags",
    "write_mesh",
]
