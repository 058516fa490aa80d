"""Meshes of a layer-jamming stack: n separate layers, coincident interface nodes, tagged.

``build_stack(specimen, resolution)`` returns a ``StackMesh`` (DOLFINx mesh, cell and facet
tags as numbered in ``meshes.tags``).
"""

from meshes.resolution import MeshError, Resolution
from meshes.stack import StackMesh, build_stack

__all__ = ["MeshError", "Resolution", "StackMesh", "build_stack"]
