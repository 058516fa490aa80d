"""Frictional interfaces between layers: coincident node pairs, penalty contact, Coulomb friction.

Each interface k lies between layer k (its *lower* side) and layer k+1 (its *upper* side). The
mesh gives both sides their own nodes at the same reference positions, so an interface is a list
of node pairs i, ordered along x, each with a tributary length w_i (the integral of the node's
shape function along the edge: l/6, 2l/3, l/6 on a quadratic edge; l/2, l/2 on a linear one).

Small sliding, finite rotation. The gap of pair i is the difference of the partners'
displacements, g = u_up - u_low, resolved in the deformed interface frame

    xbar_j = X_j + (u_low_j + u_up_j) / 2,   d_i = xbar_{i+1} - xbar_{i-1},
    t_i = d_i / |d_i|,   n_i = (-t_y, t_x)   (pointing from the lower to the upper layer),
    g_N = g . n,   g_T = g . t,

(one-sided differences at the ends). The frame depends on the neighbours' displacements; its
rotation is linearised exactly, so each pair couples 6 nodes (12 dofs).

Law (per unit length, penalty form):

    p_N = k_N <-g_N>                           (contact test g_N <= 0)
    t_trial = k_T (g_T - s)                    (s: slip, from the last converged step)
    t_T = t_trial              if |t_trial| <= mu p_N        (stick)
        = mu p_N sign(t_trial) otherwise                     (slip, return mapping)

with residual r_i = w_i (-p_N grad g_N + t_T grad g_T) and its consistent tangent. The slip s is
updated only on converged steps (``InterfaceLaw.update``). In the augmented-Lagrangian variant the
penalty tractions are shifted by multipliers lambda_N, lambda_T held fixed during a Newton solve
and updated (Uzawa) between solves: p_N = <lambda_N - k_N g_N>, t_trial = lambda_T + k_T (g_T - s).

The law only sees numpy arrays of node displacements, so any other formulation (Nitsche, mortar)
can sit beside it with the same three methods: ``evaluate``, ``update``, ``fields``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# Local ordering of the 12 dofs of a pair: nodes [low(i-1), up(i-1), low(i), up(i), low(i+1),
# up(i+1)], each (x, y). B_G maps them to the gap g of pair i, B_D to the frame chord d_i. Both
# are per-node coefficients c times the 2x2 identity, B = kron(c, I); products B^T X B' of a
# 2x2 X are then kron(c c'^T, X), which the tangent builds block by block (``_add_kron``).
_C_G = np.array([0.0, 0.0, -1.0, 1.0, 0.0, 0.0])  # g = up(i) - low(i)


def _frame_coefficients(lower_share: float) -> np.ndarray:
    """d = xbar(i+1) - xbar(i-1) with xbar = a x_low + (1 - a) x_up: per-node coefficients."""
    a = lower_share
    return np.array([-a, -(1 - a), 0.0, 0.0, a, 1 - a])


def _frame_map(lower_share: float) -> np.ndarray:
    """The 2x12 map of the local dofs to the frame chord d."""
    return np.kron(_frame_coefficients(lower_share)[None, :], np.eye(2))


_B_G = np.kron(_C_G[None, :], np.eye(2))


def _add_kron(K: np.ndarray, c: np.ndarray, X: np.ndarray) -> None:
    """K += kron(c, X_i) for (m, 12, 12) K, a (6, 6) node-coefficient matrix and (m, 2, 2) X.

    Only the non-zero node blocks of c are touched (8 of 36 for B_G^T X B_D).
    """
    blocks = K.reshape(-1, 6, 2, 6, 2)
    for i, j in zip(*np.nonzero(c), strict=True):
        blocks[:, i, :, j, :] += c[i, j] * X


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
class InterfaceState:
    """History of the interfaces: converged slip s and (AL) multipliers, one value per pair."""

    slip: np.ndarray
    lambda_n: np.ndarray
    lambda_t: np.ndarray

    @classmethod
    def zero(cls, m: int) -> InterfaceState:
        return cls(slip=np.zeros(m), lambda_n=np.zeros(m), lambda_t=np.zeros(m))


@dataclass(frozen=True)
class InterfaceResponse:
    """The law evaluated at one displacement: gaps, tractions, status, local residual/tangent."""

    gap_n: np.ndarray  # (m,) normal gap g_N [mm], > 0 open
    gap_t: np.ndarray  # (m,) tangential gap g_T [mm]
    pressure: np.ndarray  # (m,) normal contact pressure p_N [MPa], >= 0
    traction_t: np.ndarray  # (m,) tangential traction t_T [MPa]
    contact: np.ndarray  # (m,) bool, in contact
    stick: np.ndarray  # (m,) bool, sticking (in contact and below the Coulomb limit)
    residual: np.ndarray = field(repr=False)  # (m, 12)
    tangent: np.ndarray = field(repr=False)  # (m, 12, 12) d residual / d local dofs


@dataclass(frozen=True)
class PenaltyCoulomb:
    """Penalty (optionally augmented-Lagrangian) normal contact with Coulomb friction."""

    pairs: NodePairs
    friction: float
    k_normal: float
    k_tangent: float
    frame_lower_share: float = 0.5  # the frame follows a x_low + (1 - a) x_up
    # pressure already applied to both sides as a follower load (the vacuum, each layer in the
    # bag): the pairs then transmit p_N - background; Coulomb still acts on the full p_N.
    background_pressure: float = 0.0

    def initial_state(self) -> InterfaceState:
        return InterfaceState.zero(self.pairs.size)

    def gather(self, u: np.ndarray) -> np.ndarray:
        """(m, 12) local dof values from the global unrolled displacement vector."""
        return u[self.pairs.local_dofs()]

    def evaluate(
        self,
        u: np.ndarray,
        state: InterfaceState,
        tangent: bool = True,
        limit_sticks: bool = False,
    ):
        """Gaps, tractions and the local residual (and tangent) at displacement ``u``.

        A pair exactly at the Coulomb limit has the same traction on both branches; it is put
        on the slip branch (its slip goes on), or with ``limit_sticks`` on the stick branch
        (the right predictor when the loading reverses).
        """
        pairs = self.pairs
        q = self.gather(u)
        uv = q.reshape(-1, 6, 2)
        g = uv[:, 3] - uv[:, 2]
        BD = _frame_map(self.frame_lower_share)
        d = pairs.X[pairs.next] - pairs.X[pairs.prev] + q @ BD.T
        ld = np.linalg.norm(d, axis=1)
        t = d / ld[:, None]
        n = np.stack([-t[:, 1], t[:, 0]], axis=1)
        gN = np.einsum("ij,ij->i", g, n)
        gT = np.einsum("ij,ij->i", g, t)

        kN, kT, mu = self.k_normal, self.k_tangent, self.friction
        pN_trial = state.lambda_n - kN * gN
        contact = pN_trial >= 0.0  # the `<=` contact test (g_N <= 0 when lambda_N = 0)
        pN = np.where(contact, pN_trial, 0.0)
        t_trial = state.lambda_t + kT * (gT - state.slip)
        limit = mu * pN
        # strictly inside the cone: a pair exactly at the limit (it slipped in the last step)
        # starts the next step on the slip branch, so the predictor keeps its slip tangent
        if limit_sticks:
            stick = contact & (np.abs(t_trial) <= limit * (1.0 + 1e-12)) & (limit > 0.0)
        else:
            stick = contact & (np.abs(t_trial) < limit * (1.0 - 1e-12))
        sgn = np.sign(t_trial)
        tT = np.where(stick, t_trial, limit * sgn)

        # gradients of g_N, g_T with respect to the 12 local dofs
        gradN = n @ _B_G + (-gT / ld)[:, None] * (n @ BD)
        gradT = t @ _B_G + (gN / ld)[:, None] * (n @ BD)
        w = pairs.weight
        pX = pN - self.background_pressure  # the normal traction the pair transmits
        residual = w[:, None] * (-pX[:, None] * gradN + tT[:, None] * gradT)
        if not tangent:
            return InterfaceResponse(
                gN, gT, pN, tT, contact, stick, residual, np.zeros((0, 12, 12))
            )

        dpN = np.where(contact, -kN, 0.0)[:, None] * gradN
        dtT = np.where(stick[:, None], kT * gradT, (mu * sgn)[:, None] * dpN)
        # material part -gradN (x) dpN + gradT (x) dtT, as one (12 x 2)(2 x 12) product per pair
        K = np.stack([-gradN, gradT], axis=2) @ np.stack([dpN, dtT], axis=1)

        # geometric terms: second derivatives of g_N, g_T through the rotating frame,
        # H = B_G^T X B_D + (B_G^T X B_D)^T + B_D^T Y B_D with X = d(n or t)/dd, Y = d2 g/dd2,
        # weighted by the tractions: -p_X H_N + t_T H_T
        nn = n[:, :, None] * n[:, None, :]
        tn = t[:, :, None] * n[:, None, :]
        sym = tn + tn.transpose(0, 2, 1)
        inv = 1.0 / ld
        inv2 = inv**2
        mixN = -tn * inv[:, None, None]  # d n / d d
        mixT = nn * inv[:, None, None]  # d t / d d
        ddN = (gT[:, None, None] * sym - gN[:, None, None] * nn) * inv2[:, None, None]
        ddT = (-gT[:, None, None] * nn - gN[:, None, None] * sym) * inv2[:, None, None]
        sN, sT = -pX[:, None, None], tT[:, None, None]
        cD = _frame_coefficients(self.frame_lower_share)
        C = np.outer(_C_G, cD)
        X = sN * mixN + sT * mixT
        _add_kron(K, C, X)
        _add_kron(K, C.T, X.transpose(0, 2, 1))
        _add_kron(K, np.outer(cD, cD), sN * ddN + sT * ddT)
        K *= w[:, None, None]
        return InterfaceResponse(gN, gT, pN, tT, contact, stick, residual, K)

    def update(self, u: np.ndarray, state: InterfaceState) -> tuple[InterfaceState, float]:
        """History after a converged step, and the frictional work dissipated in it [N mm/mm]."""
        r = self.evaluate(u, state, tangent=False)
        kT = self.k_tangent
        # slip s such that lambda_T + k_T (g_T - s) = t_T
        slip = np.where(r.stick, state.slip, r.gap_t - (r.traction_t - state.lambda_t) / kT)
        dissipation = float(np.sum(self.pairs.weight * r.traction_t * (slip - state.slip)))
        return InterfaceState(slip, state.lambda_n, state.lambda_t), dissipation

    def stored_energy(self, u: np.ndarray, state: InterfaceState) -> float:
        """Elastic energy held by the penalty springs [N mm/mm] (penalty form, lambda = 0)."""
        r = self.evaluate(u, state, tangent=False)
        kN, kT = self.k_normal, self.k_tangent
        e = 0.5 * r.pressure**2 / kN + 0.5 * (r.traction_t - state.lambda_t) ** 2 / kT
        return float(np.sum(self.pairs.weight * e))

    def augment(self, u: np.ndarray, state: InterfaceState) -> tuple[InterfaceState, float]:
        """Uzawa update: multipliers <- converged tractions; returns the relative change."""
        r = self.evaluate(u, state, tangent=False)
        new = InterfaceState(state.slip, r.pressure.copy(), r.traction_t.copy())
        scale = max(float(np.max(np.abs(r.pressure), initial=0.0)), 1e-300)
        change = max(
            float(np.max(np.abs(new.lambda_n - state.lambda_n), initial=0.0)),
            float(np.max(np.abs(new.lambda_t - state.lambda_t), initial=0.0)),
        )
        return new, change / scale

    def fields(self, u: np.ndarray, state: InterfaceState) -> dict[str, np.ndarray]:
        """Per-pair output fields along x: slip, t_T/(mu p_N), p_N, stick/slip state."""
        r = self.evaluate(u, state, tangent=False)
        limit = self.friction * r.pressure
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(limit > 0, r.traction_t / limit, 0.0)
        status = np.where(~r.contact, 2, np.where(r.stick, 0, 1))  # 0 stick, 1 slip, 2 open
        return {
            "interface": self.pairs.interface,
            "x": self.pairs.X[:, 0],
            "slip": r.gap_t,
            "plastic_slip": state.slip,
            "traction_ratio": ratio,
            "pressure": r.pressure,
            "gap_n": r.gap_n,
            "status": status,
        }


@dataclass(frozen=True)
class TangentPattern:
    """The CSR pattern of the interfaces' tangent and where each local entry adds into it.

    Built once per stack (the pairs never change): per Newton iteration the tangent is then one
    ``np.bincount`` into ``data`` order instead of a COO -> CSR conversion (a fifth of the
    Jacobian's time at n = 20).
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


def assemble(pairs: NodePairs, response: InterfaceResponse, n_dofs: int):
    """Global residual vector and (COO) tangent of the interfaces, unrolled dof numbering."""
    import scipy.sparse as sp

    dofs = pairs.local_dofs()
    r = np.bincount(dofs.ravel(), weights=response.residual.ravel(), minlength=n_dofs)
    if response.tangent.size == 0:
        return r, None
    rows = np.broadcast_to(dofs[:, :, None], response.tangent.shape).ravel()
    cols = np.broadcast_to(dofs[:, None, :], response.tangent.shape).ravel()
    K = sp.coo_matrix((response.tangent.ravel(), (rows, cols)), shape=(n_dofs, n_dofs))
    return r, K
