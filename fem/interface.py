"""Interfaces between layers as coincident node pairs: geometry, weights, assembly pattern.

Each interface k lies between layer k (its *lower* side) and layer k+1 (its *upper* side). The
mesh gives both sides their own nodes at the same reference positions, so an interface is a list
of node pairs i, ordered along x, each with a tributary length w_i (the integral of the node's
shape function along the edge: l/6, 2l/3, l/6 on a quadratic edge; l/2, l/2 on a linear one).
A pair's local dofs are those of the pair and of its two neighbours along x (12 dofs), which a
law's rotating frame couples (``fem.penalty``). Contact laws: ``fem.contact``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class NodePairs:
    """All coincident node pairs of all interfaces of a stack, ordered along x per interface.

    Node indices are block (node) indices of a 2D vector function space; the dofs of node j are
    2 j and 2 j + 1.
    """

    lower: np.ndarray  # (m,) node on the lower side (top edge of layer k)
    upper: np.ndarray  # (m,) node on the upper side (bottom edge of layer k+1)
    X: np.ndarray  # (m, 2) reference position
    weight: np.ndarray  # (m,) tributary length [mm]
    interface: np.ndarray  # (m,) interface index k
    prev: np.ndarray  # (m,) pair index of the neighbour at smaller x (itself at the end)
    next: np.ndarray  # (m,) pair index of the neighbour at larger x (itself at the end)

    @property
    def size(self) -> int:
        return int(self.lower.size)

    def local_nodes(self) -> np.ndarray:
        """(m, 6) nodes of the 12 local dofs of each pair, in the local ordering."""
        p, q = self.prev, self.next
        return np.stack(
            [
                self.lower[p],
                self.upper[p],
                self.lower,
                self.upper,
                self.lower[q],
                self.upper[q],
            ],
            axis=1,
        )

    def local_dofs(self) -> np.ndarray:
        """(m, 12) unrolled dof indices in the local ordering."""
        nodes = self.local_nodes()
        return np.stack([2 * nodes, 2 * nodes + 1], axis=2).reshape(-1, 12)


def pairs_from_lines(
    lower: list[np.ndarray],
    upper: list[np.ndarray],
    coords: np.ndarray,
    degree: int,
    tol: float = 1.0e-9,
) -> NodePairs:
    """Match the nodes of each interface's two sides by position and give them weights.

    ``lower[k]``/``upper[k]`` are the node indices on the two sides of interface k, ``coords``
    the (num_nodes, >=2) reference node coordinates. Each side must be one straight horizontal
    line whose nodes, sorted by x, alternate vertex / interior node(s) as on Lagrange edges.
    """
    out: dict[str, list[np.ndarray]] = {k: [] for k in ("lo", "up", "X", "w", "k", "pv", "nx")}
    offset = 0
    for k, (lo, up) in enumerate(zip(lower, upper, strict=True)):
        lo = np.asarray(lo)[np.argsort(coords[lo, 0], kind="stable")]
        up = np.asarray(up)[np.argsort(coords[up, 0], kind="stable")]
        if lo.size != up.size:
            raise ValueError(f"interface {k}: {lo.size} lower nodes but {up.size} upper nodes")
        x_lo, x_up = coords[lo, :2], coords[up, :2]
        if not np.allclose(x_lo, x_up, atol=tol * max(1.0, np.abs(x_lo).max())):
            raise ValueError(f"interface {k}: the two sides' nodes do not coincide")
        if np.ptp(x_lo[:, 1]) > tol * max(1.0, np.abs(x_lo).max()):
            raise ValueError(f"interface {k} is not a horizontal line")
        m = lo.size
        if (m - 1) % degree != 0:
            raise ValueError(f"interface {k}: {m} nodes do not make degree-{degree} edges")
        x = x_lo[:, 0]
        w = np.zeros(m)
        vertices = np.arange(0, m, degree)
        lengths = np.diff(x[vertices])
        if degree == 1:
            w[:-1] += lengths / 2
            w[1:] += lengths / 2
        elif degree == 2:
            mids = x[vertices[:-1] + 1]
            if not np.allclose(mids, 0.5 * (x[vertices[:-1]] + x[vertices[1:]])):
                raise ValueError(f"interface {k}: edge nodes are not at the edge midpoints")
            w[vertices[:-1]] += lengths / 6
            w[vertices[1:]] += lengths / 6
            w[vertices[:-1] + 1] += 2 * lengths / 3
        else:
            raise ValueError(f"degree {degree} not supported (1 or 2)")
        idx = np.arange(m)
        out["lo"].append(lo)
        out["up"].append(up)
        out["X"].append(x_lo)
        out["w"].append(w)
        out["k"].append(np.full(m, k))
        out["pv"].append(offset + np.maximum(idx - 1, 0))
        out["nx"].append(offset + np.minimum(idx + 1, m - 1))
        offset += m
    cat = {key: np.concatenate(v) if v else np.zeros(0) for key, v in out.items()}
    return NodePairs(
        lower=cat["lo"].astype(np.int64),
        upper=cat["up"].astype(np.int64),
        X=cat["X"].reshape(-1, 2),
        weight=cat["w"],
        interface=cat["k"].astype(np.int64),
        prev=cat["pv"].astype(np.int64),
        next=cat["nx"].astype(np.int64),
    )


@dataclass(frozen=True)
class TangentPattern:
    """The CSR pattern of the interfaces' tangent and where each local entry adds into it.

    Built once per stack (the pairs never change): per Newton iteration the tangent is then one
    ``np.bincount`` into ``data`` order instead of a COO -> CSR conversion.
    """

    indptr: np.ndarray  # (n_dofs + 1,) int32
    indices: np.ndarray  # (nnz,) int32
    slot: np.ndarray  # (m * 144,) position in the CSR data of each local entry

    @classmethod
    def of(cls, pairs: NodePairs, n_dofs: int) -> TangentPattern:
        dofs = pairs.local_dofs()
        rows = np.broadcast_to(dofs[:, :, None], (dofs.shape[0], 12, 12)).ravel()
        cols = np.broadcast_to(dofs[:, None, :], (dofs.shape[0], 12, 12)).ravel()
        key = rows.astype(np.int64) * n_dofs + cols
        unique, slot = np.unique(key, return_inverse=True)
        urows = unique // n_dofs
        indptr = np.zeros(n_dofs + 1, dtype=np.int32)
        np.cumsum(np.bincount(urows, minlength=n_dofs), out=indptr[1:])
        return cls(indptr, (unique % n_dofs).astype(np.int32), slot.astype(np.int64))

    def values(self, tangent: np.ndarray) -> np.ndarray:
        """CSR data of the summed tangent from the (m, 12, 12) local tangents."""
        return np.bincount(self.slot, weights=tangent.ravel(), minlength=self.indices.size)


def assemble_residual(pairs: NodePairs, local: np.ndarray, n_dofs: int) -> np.ndarray:
    """The global vector of the (m, 12) local residuals, unrolled dof numbering."""
    dofs = pairs.local_dofs()
    return np.bincount(dofs.ravel(), weights=local.ravel(), minlength=n_dofs)


def assemble_tangent(pairs: NodePairs, local: np.ndarray, n_dofs: int) -> Any:
    """The global (scipy COO) matrix of the (m, 12, 12) local tangents."""
    import scipy.sparse as sp

    dofs = pairs.local_dofs()
    rows = np.broadcast_to(dofs[:, :, None], local.shape).ravel()
    cols = np.broadcast_to(dofs[:, None, :], local.shape).ravel()
    return sp.coo_matrix((local.ravel(), (rows, cols)), shape=(n_dofs, n_dofs))
