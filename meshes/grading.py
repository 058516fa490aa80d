"""Divisions along x: the same in every layer, graded towards the load point and the support.

The x axis is cut at the load point (x = 0), the support (x = L/2) and the edges of the refined
zones around them. Each piece (a ``Segment``) is meshed as a transfinite curve: uniform, or a
geometric progression whose smallest element, ``fine_length``, touches the load point or the
support. Zones that would overlap are cut at the midpoint between centres; zones beyond the
free end are cut at the free end; a zone is at least one fine element long, and is extended
to the midpoint / free end rather than leave less than a fine element there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from analytic.specimen import Specimen
from meshes.resolution import Resolution


@dataclass(frozen=True)
class Segment:
    """A piece [x0, x1] of the x axis with ``n_elements`` elements.

    ``coef`` is the ratio of successive element lengths from x0 to x1 (gmsh "Progression"):
    > 1 when the fine end is x0, < 1 when it is x1, 1 for uniform.
    """

    x0: float
    x1: float
    n_elements: int
    coef: float = 1.0

    @property
    def length(self) -> float:
        return self.x1 - self.x0

    def nodes(self) -> NDArray[np.float64]:
        """x of the n_elements + 1 nodes, as gmsh places them on a straight line."""
        i = np.arange(self.n_elements + 1, dtype=float)
        if self.coef == 1.0:
            t = i / self.n_elements
        else:
            t = (self.coef**i - 1.0) / (self.coef**self.n_elements - 1.0)
        return self.x0 + t * self.length


def x_segments(specimen: Specimen, resolution: Resolution) -> tuple[Segment, ...]:
    """The segments from x = 0 (half model) or x = -(L/2 + L_h) (full model) to L/2 + L_h."""
    half = _half_segments(specimen, resolution)
    if not resolution.full_model:
        return half
    mirrored = tuple(Segment(-s.x1, -s.x0, s.n_elements, 1.0 / s.coef) for s in reversed(half))
    return mirrored + half


def x_nodes(specimen: Specimen, resolution: Resolution) -> NDArray[np.float64]:
    """All node x coordinates along a layer edge, vertices only (sorted, no duplicates)."""
    segments = x_segments(specimen, resolution)
    parts = [s.nodes()[:-1] for s in segments] + [np.array([segments[-1].x1])]
    return np.concatenate(parts)


def _half_segments(specimen: Specimen, resolution: Resolution) -> tuple[Segment, ...]:
    support = 0.5 * specimen.span
    end = support + specimen.overhang
    fine, coarse = resolution.fine_length, resolution.element_length
    r_in = _zone(resolution.refinement_radius, 0.5 * support, fine)
    r_out = _zone(resolution.refinement_radius, specimen.overhang, fine)
    pieces = [
        (0.0, r_in, "start"),
        (r_in, support - r_in, None),
        (support - r_in, support, "end"),
        (support, support + r_out, "start"),
        (support + r_out, end, None),
    ]
    segments = []
    for x0, x1, fine_end in pieces:
        if x1 == x0:  # an empty zone (radius 0, or cut to the room there is)
            continue
        if fine_end is None:
            segments.append(Segment(x0, x1, _uniform_count(x1 - x0, coarse)))
            continue
        n, ratio = graded_division(x1 - x0, fine, coarse)
        segments.append(Segment(x0, x1, n, ratio if fine_end == "start" else 1.0 / ratio))
    return tuple(segments)


def _zone(radius: float, room: float, fine: float) -> float:
    """The length of a refined zone: at least one fine element, at most ``room``.

    Snapped to ``room`` if less than a fine element would be left over, so that no sliver
    element appears between a zone and the midpoint or the free end.
    """
    if radius == 0.0:
        return 0.0
    zone = max(radius, fine)
    return room if zone > room - fine else zone


def _uniform_count(length: float, size: float) -> int:
    return max(1, math.ceil(length / size - 1e-9))


def graded_division(length: float, fine: float, coarse: float) -> tuple[int, float]:
    """(n, q): n elements growing by q, the first ``fine`` long, the last <= ``coarse``.

    The fewest elements that do it; uniform (q = 1, elements <= fine) if the piece is short.
    """
    if fine >= coarse:
        return _uniform_count(length, coarse), 1.0
    n_uniform = _uniform_count(length, fine)  # enough elements of at most ``fine``
    if n_uniform <= 2:
        return n_uniform, 1.0
    lo, hi = 1, n_uniform  # the last size shrinks as n grows: bisect for the fewest that fit
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if fine * _ratio(length / fine, mid) ** (mid - 1) <= coarse * (1.0 + 1e-9):
            hi = mid
        else:
            lo = mid
    if hi == n_uniform:
        return n_uniform, 1.0
    return hi, _ratio(length / fine, hi)


def _ratio(total: float, n: int) -> float:
    """q > 1 with 1 + q + ... + q^(n-1) = total (> n >= 2), by bisection."""
    lo: float = 1.0
    hi: float = total ** (1.0 / (n - 1))  # the sum is at least q^(n-1)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if (mid**n - 1.0) / (mid - 1.0) < total:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-15 * hi:
            break
    return 0.5 * (lo + hi)
