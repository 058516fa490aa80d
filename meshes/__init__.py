"""Meshes of a layer-jamming stack: n separate layers, coincident interface nodes, tagged.

``build_stack(specimen, resolution)`` returns a ``StackMesh`` (DOLFINx mesh, cell and facet
tags numbered as in ``meshes.tags``). ``cached_stack`` builds each parameter set once into a
cache folder; ``write_mesh`` writes .msh + XDMF; ``mesh_summary`` counts cells, nodes and DOFs;
``plot_mesh`` draws a PNG (matplotlib); ``interface_pairs`` / ``interface_dof_pairs`` give
the coincident node / dof pairs of an interface.

The names are imported from their submodules on first use (PEP 562), so that the pure-Python
parts (``meshes.tags``, ``meshes.resolution``, ``meshes.grading``, ``meshes.summary``'s
``format_summary``) load without DOLFINx, gmsh or PETSc.
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:
    from meshes import tags
    from meshes.interfaces import interface_dof_pairs, interface_pairs
    from meshes.io import cache_key, cached_stack, read_stack, write_mesh
    from meshes.plot import plot_mesh
    from meshes.resolution import MeshError, Resolution
    from meshes.stack import StackMesh, build_stack
    from meshes.summary import mesh_summary

# Public name -> the submodule that defines it ("tags" is the submodule itself).
_SOURCES = {
    "MeshError": "meshes.resolution",
    "Resolution": "meshes.resolution",
    "StackMesh": "meshes.stack",
    "build_stack": "meshes.stack",
    "cache_key": "meshes.io",
    "cached_stack": "meshes.io",
    "interface_dof_pairs": "meshes.interfaces",
    "interface_pairs": "meshes.interfaces",
    "mesh_summary": "meshes.summary",
    "plot_mesh": "meshes.plot",
    "read_stack": "meshes.io",
    "tags": "meshes.tags",
    "write_mesh": "meshes.io",
}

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


def __getattr__(name: str) -> object:
    """Import a public name from its submodule and keep it in the package's namespace."""
    source = _SOURCES.get(name)
    if source is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    module = _importlib.import_module(source)
    value = module if source == f"{__name__}.{name}" else getattr(module, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The namespace with every public name, imported yet or not."""
    return sorted(set(globals()) | set(__all__))
