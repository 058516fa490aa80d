"""Rigid roller supports: the stack's bottom face in penalty contact with a rigid circle.

The second test configuration beside ``fem.configuration.ThreePointBending`` (issue 17, item
1): the support at x = L/2 is a rigid cylinder of radius R whose top touches the bottom face at
(L/2, 0) in the reference state (centre (L/2, -R)); the load is still applied at the top
layer's node at x = 0. The gap of a bottom-face node at its deformed position x is analytic,

    g = |x - c| - R,   n = (x - c) / |x - c|      (no second mesh),

and the contact is a normal penalty on the nodes' tributary lengths w_i (per unit width):
traction k_N max(-g, 0) along n, residual -w_i k_N max(-g, 0) n, tangent
w_i k_N [n n^T + g (I - n n^T) / |x - c|] where g < 0. The roller is frictionless here (a
roller that turns freely); friction with the roller needs a history and is not built yet.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from analytic.specimen import Specimen
from fem.configuration import BoundaryDofs, nearest_node
from fem.settings import ContactSettings

DEFAULT_RADIUS = 5.0  # mm: the paper's support rollers, 1 cm in diameter (Section 3)
# the tangent's seat, x layer thickness: above the vacuum's through-thickness squeeze of the
# stack (p H / 2 E ~ 4e-5 mm at n = 20, 68 kPa), far below any deflection
SEAT = 1e-2
SEAT_STIFFNESS = 1e-6  # x k_N: the seated nodes' share of the normal penalty in the tangent


@dataclass(frozen=True)
class RigidCircle:
    """A rigid circle of ``radius`` [mm] about ``center`` (x, y) [mm]."""

    center: tuple[float, float]
    radius: float

    def gap(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(g, n, |x - c|) of the (m, 2) points ``x``: signed distance to the circle (< 0
        inside), the outward unit normal at the nearest circle point, the distance to c."""
        d = np.asarray(x, dtype=float) - np.asarray(self.center)[None, :]
        r = np.linalg.norm(d, axis=1)
        return r - self.radius, d / r[:, None], r


@dataclass(frozen=True)
class CircleContact:
    """Frictionless penalty contact of nodes (dofs 2i, 2i+1) with a rigid circle."""

    circle: RigidCircle
    nodes: np.ndarray  # (m,) node indices
    X: np.ndarray  # (m, 2) their reference coordinates
    weight: np.ndarray  # (m,) tributary lengths [mm]
    k_normal: float  # [N/mm^3]
    seat: float = 0.0  # [mm] nodes closer than this count as touching in the tangent

    def positions(self, u: np.ndarray) -> np.ndarray:
        return self.X + np.c_[u[2 * self.nodes], u[2 * self.nodes + 1]]

    def pressure(self, u: np.ndarray) -> np.ndarray:
        """Contact pressure per node [MPa] (>= 0)."""
        g, _, _ = self.circle.gap(self.positions(u))
        return self.k_normal * np.maximum(-g, 0.0)

    def residual(self, u: np.ndarray, n_dofs: int) -> np.ndarray:
        """The contact's share of R(u) (internal - external) [N/mm], all dofs."""
        g, n, _ = self.circle.gap(self.positions(u))
        f = (self.weight * self.k_normal * np.maximum(-g, 0.0))[:, None] * n  # on the stack
        out = np.zeros(n_dofs)
        np.add.at(out, 2 * self.nodes, -f[:, 0])
        np.add.at(out, 2 * self.nodes + 1, -f[:, 1])
        return out

    def tangent_blocks(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(nodes, (k, 2, 2) dR/du blocks) of the nodes in contact or within ``seat`` of it.

        A seated node (0 <= g < seat: no force) gets SEAT_STIFFNESS x k_N w n n^T: before
        loading the roller is the stack's only vertical support, and the nodes at g = 0 (the
        reference state) must hold the vertical rigid mode; the share is small enough that
        the tangent's inconsistency does not slow Newton."""
        g, n, r = self.circle.gap(self.positions(u))
        on = g < self.seat
        g, n, r = g[on], n[on], r[on]
        nn = np.einsum("mi,mj->mij", n, n)
        tt = np.eye(2)[None, :, :] - nn
        touching = g < 0
        k = self.weight[on] * self.k_normal * np.where(touching, 1.0, SEAT_STIFFNESS)
        curvature = np.where(touching, g / r, 0.0)
        blocks = k[:, None, None] * (nn + curvature[:, None, None] * tt)
        return self.nodes[on], blocks

    def reaction(self, u: np.ndarray) -> np.ndarray:
        """The force the circle exerts on the stack (x, y) [N/mm of width]."""
        g, n, _ = self.circle.gap(self.positions(u))
        return ((self.weight * self.k_normal * np.maximum(-g, 0.0))[:, None] * n).sum(axis=0)


@dataclass(frozen=True)
class RollerBending:
    """Three-point bending on the half model with a rigid roller of ``radius`` as the support.

    As ``ThreePointBending`` (u_x = 0 on the symmetry edge, u_y = -w at the top layer's node at
    x = 0, the total load F = 2 x reaction x b), but the bottom layer rests on the roller
    (``CircleContact`` on its bottom face) instead of a held node. ``k_normal`` None: the
    interfaces' normal penalty (``ContactSettings.k_normal``).
    """

    specimen: Specimen
    radius: float = DEFAULT_RADIUS
    k_normal: float | None = None
    name: str = "roller_bending"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.radius) and self.radius > 0):
            raise ValueError(f"roller radius must be a finite length > 0 mm, got {self.radius!r}")
        if self.k_normal is not None and not (np.isfinite(self.k_normal) and self.k_normal > 0):
            raise ValueError(f"roller k_normal must be > 0, got {self.k_normal!r}")

    @property
    def circle(self) -> RigidCircle:
        return RigidCircle((0.5 * self.specimen.span, -self.radius), self.radius)

    @property
    def load_point(self) -> tuple[float, float]:
        return (0.0, self.specimen.n_layers * self.specimen.thickness)

    @property
    def force_scale(self) -> float:
        return 2.0 * self.specimen.width  # half model per unit width -> whole specimen

    def boundary_dofs(self, V: Any, coords: np.ndarray, facet_tags: Any) -> BoundaryDofs:
        from dolfinx import fem

        from meshes import tags

        sym = fem.locate_dofs_topological(V, 1, facet_tags.find(tags.SYMMETRY))
        load = nearest_node(coords, self.load_point, 1e-6 * self.specimen.thickness)
        return BoundaryDofs((2 * np.asarray(sym, dtype=np.int64)).astype(np.int32), 2 * load + 1)

    def span_mask(self, x: np.ndarray) -> np.ndarray:
        return x <= 0.5 * self.specimen.span

    def fixture_contact(
        self, V: Any, coords: np.ndarray, facet_tags: Any, degree: int
    ) -> CircleContact:
        """The roller's contact with the bottom face's nodes (sorted by x, with weights)."""
        from dolfinx import fem

        from fem.interface import pairs_from_lines
        from meshes import tags

        bottom = np.asarray(fem.locate_dofs_topological(V, 1, facet_tags.find(tags.BOTTOM)))
        line = pairs_from_lines([bottom], [bottom], coords, degree)  # one side: its weights
        k = ContactSettings().k_normal if self.k_normal is None else self.k_normal
        seat = SEAT * self.specimen.thickness
        return CircleContact(self.circle, line.lower, line.X, line.weight, k, seat)
