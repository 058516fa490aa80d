"""Physical tags of a stack mesh: the one place where their names and numbers live.

Layers are numbered k = 0 .. n-1 from the bottom (layer 0 rests on the support, layer n-1
carries the load). Interface k (k = 0 .. n-2) lies between layer k and layer k+1; it has two
sides, each a separate set of facets with its own nodes:

- ``interface_lower(k)``: the top edge of layer k,
- ``interface_upper(k)``: the bottom edge of layer k+1.

Cells (dim 2) carry ``layer(k)``. Facets (dim 1) carry the interface sides and the outer edges.
The support and the load point are nodes, not gmsh entities that DOLFINx imports: their
coordinates come with the mesh (``meshes.StackMesh.support_point`` / ``load_point``); gmsh also
gets point physical groups ``SUPPORT`` and ``LOAD`` for viewers.
"""

from __future__ import annotations

# Facets on the outer boundary.
TOP = 1  # top edge of the top layer (vacuum)
BOTTOM = 2  # bottom edge of the bottom layer (vacuum)
FREE_END = 3  # x = +(L/2 + L_h) edges of every layer (vacuum); and x = -(L/2 + L_h) in a full model
SYMMETRY = 4  # x = 0 edges of every layer (half model only)

# Points (gmsh only; DOLFINx 0.5 imports cell and facet tags).
SUPPORT = 5
LOAD = 6

_LAYER0 = 100
_LOWER0 = 1000
_UPPER0 = 2000
MAX_LAYERS = 899


def layer(k: int) -> int:
    """Cell tag of layer k (0 = bottom)."""
    _check(k, MAX_LAYERS)
    return _LAYER0 + k


def interface_lower(k: int) -> int:
    """Facet tag of the top edge of layer k: the lower side of interface k."""
    _check(k, MAX_LAYERS - 1)
    return _LOWER0 + k


def interface_upper(k: int) -> int:
    """Facet tag of the bottom edge of layer k+1: the upper side of interface k."""
    _check(k, MAX_LAYERS - 1)
    return _UPPER0 + k


def _check(k: int, top: int) -> None:
    if not 0 <= k < top:
        raise ValueError(f"layer/interface index must be in [0, {top}), got {k}")


NAMES = {
    TOP: "top",
    BOTTOM: "bottom",
    FREE_END: "free_end",
    SYMMETRY: "symmetry",
    SUPPORT: "support",
    LOAD: "load",
}


def name(tag: int) -> str:
    """The physical name of a tag: "top", ..., "layer_3", "interface_lower_2", ..."""
    if tag in NAMES:
        return NAMES[tag]
    for base, prefix in ((_UPPER0, "interface_upper"), (_LOWER0, "interface_lower")):
        if base <= tag < base + MAX_LAYERS - 1:
            return f"{prefix}_{tag - base}"
    if _LAYER0 <= tag < _LAYER0 + MAX_LAYERS:
        return f"layer_{tag - _LAYER0}"
    raise ValueError(f"{tag} is not a stack mesh tag")
