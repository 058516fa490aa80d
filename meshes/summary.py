"""Size of a stack mesh: cells, nodes, DOFs, and how many entities carry each tag."""

from __future__ import annotations

from typing import Any

import numpy as np
from dolfinx import fem
from mpi4py import MPI

from meshes import tags
from meshes.stack import StackMesh


def mesh_summary(stack: StackMesh) -> dict[str, Any]:
    """Global counts (collective on the mesh's communicator).

    ``dofs_vector_q2`` is 2 x the number of Q2 nodes: the size of a vector Q2 displacement.
    ``cells_per_tag`` / ``facets_per_tag`` map tag names (``meshes.tags.name``) to counts.
    """
    mesh = stack.mesh
    tdim = mesh.topology.dim
    q2 = fem.VectorFunctionSpace(mesh, ("Lagrange", 2))
    mesh.topology.create_entities(tdim - 1)
    return {
        "layers": stack.specimen.n_layers,
        "order": stack.resolution.order,
        "cells": mesh.topology.index_map(tdim).size_global,
        "vertices": mesh.topology.index_map(0).size_global,
        "nodes": mesh.geometry.index_map().size_global,
        "dofs_vector_q2": q2.dofmap.index_map.size_global * q2.dofmap.index_map_bs,
        "cells_per_tag": _counts(stack.cell_tags, mesh.topology.index_map(tdim), mesh.comm),
        "facets_per_tag": _counts(stack.facet_tags, mesh.topology.index_map(tdim - 1), mesh.comm),
    }


def _counts(meshtags: Any, index_map: Any, comm: MPI.Comm) -> dict[str, int]:
    owned = meshtags.indices < index_map.size_local
    values, counts = np.unique(meshtags.values[owned], return_counts=True)
    local = dict(zip(values.tolist(), counts.tolist(), strict=True))
    merged: dict[int, int] = {}
    for part in comm.allgather(local):
        for tag, count in part.items():
            merged[tag] = merged.get(tag, 0) + count
    return {tags.name(tag): merged[tag] for tag in sorted(merged)}


def format_summary(summary: dict[str, Any]) -> str:
    """A few lines for a terminal."""
    lines = [
        f"layers {summary['layers']}, order {summary['order']}: {summary['cells']} cells, "
        f"{summary['nodes']} nodes, {summary['dofs_vector_q2']} DOFs (vector Q2)"
    ]
    for key in ("cells_per_tag", "facets_per_tag"):
        items = ", ".join(f"{name} {count}" for name, count in summary[key].items())
        lines.append(f"{key}: {items}")
    return "\n".join(lines)
