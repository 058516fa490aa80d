"""Load-deflection curves of the piecewise-linear model: loading, unloading, hysteresis.

Loading (Caruso et al. 2023, Fig. 2b): straight segments between the critical points
(2 sum F_i, sum w_i) of ``analytic.slip``, then the full-slip branch with the stiffness of n free
layers.

Unloading (Fig. 4d-f). Derivation and assumptions:

1. At reversal every interface sticks again: a slipped interface carries +mu p and must see a
   shear change of -2 mu p before it slips backwards; an intact one is below mu p. So the
   stack first unloads as one cohesive beam, with the pre-slip stiffness (48 E_bar I / L^3 in
   both hypotheses: a cohesive stack is a simply supported solid beam).
2. A change of load dF acts on the same linear structure as on the virgin path (same blocks,
   same Jourawski shear rates, same stiffness rule, the clamping re-established by the cohesive
   overhangs at the first reverse slip); only the thresholds differ. Interfaces that slipped
   forward reverse-slip after a shear change of 2 mu p, twice their virgin threshold. Interfaces
   that had not slipped cannot reverse-slip before the load is back to zero: on the virgin path
   each interface's shear grows monotonically, so its change during unloading,
   2 tau_virgin(dF/2), stays below tau_max + mu p.
3. Hence Masing's rule holds exactly for this model: the unloading branch from (w_max, F_max) is
   F_max - F = 2 f((w_max - w) / 2), f the virgin loading curve, down to F = 0, where the stack
   keeps a residual deflection (it is in three-point bending: the load cannot pull).

The hysteresis energy is the area between the loading and the unloading branch (the paper's
"area under each hysteresis curve", Section 5.1): work put in minus work given back. It is
zero for a cycle that stays in the pre-slip phase. (Part of it is elastic energy locked in by
the residual slips, released only if the stack is pushed back; the FE separates that part.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .slip import Hypothesis, slip_sequence
from .specimen import Specimen


@dataclass(frozen=True)
class LoadCurve:
    """Piecewise-linear virgin loading curve: vertices and the slope after the last one."""

    deflection: np.ndarray  # mm, starts at 0, strictly increasing
    load: np.ndarray  # N
    final_stiffness: float  # N/mm, beyond the last vertex (full slip)

    def __call__(self, w: np.ndarray | float) -> np.ndarray:
        """Load [N] at deflection(s) ``w`` [mm] >= 0; vectorised."""
        return load_at(self, w)


def loading_curve(spec: Specimen, hypothesis: Hypothesis = "clamped") -> LoadCurve:
    """The virgin loading curve through the critical points of Eqs. 8-15 (derived)."""
    seq = slip_sequence(spec, hypothesis)
    w = np.concatenate([[0.0], seq.deflections])
    f = np.concatenate([[0.0], seq.loads])
    keep = np.concatenate([[True], np.diff(w) > 0])  # mu p = 0: all slips at w = 0
    return LoadCurve(w[keep], f[keep], seq.full_slip_stiffness)


def load_at(curve: LoadCurve, w: np.ndarray | float) -> np.ndarray:
    """F(w) on the loading curve, including the full-slip branch past the last slip."""
    w_arr = np.asarray(w, dtype=float)
    if np.any(w_arr < 0) or not np.all(np.isfinite(w_arr)):
        raise ValueError("deflection must be finite and >= 0")
    f = np.interp(w_arr, curve.deflection, curve.load)
    beyond = w_arr > curve.deflection[-1]
    return np.where(
        beyond, curve.load[-1] + curve.final_stiffness * (w_arr - curve.deflection[-1]), f
    )


def deflection_at(curve: LoadCurve, f: np.ndarray | float) -> np.ndarray:
    """Inverse of ``load_at``: deflection [mm] at which the loading curve carries ``f`` [N]."""
    f_arr = np.asarray(f, dtype=float)
    if np.any(f_arr < 0) or not np.all(np.isfinite(f_arr)):
        raise ValueError("load must be finite and >= 0")
    w = np.interp(f_arr, curve.load, curve.deflection)
    beyond = f_arr > curve.load[-1]
    return np.where(
        beyond, curve.deflection[-1] + (f_arr - curve.load[-1]) / curve.final_stiffness, w
    )


@dataclass(frozen=True)
class Cycle:
    """A load-unload cycle to ``w_max``: both branches as vertex lists (exact polylines)."""

    w_max: float
    loading: LoadCurve
    load_deflection: np.ndarray  # loading branch vertices, 0 .. w_max
    load_force: np.ndarray
    unload_deflection: np.ndarray  # unloading branch vertices, w_max .. residual
    unload_force: np.ndarray

    @property
    def peak_load(self) -> float:
        return float(self.load_force[-1])

    @property
    def residual_deflection(self) -> float:
        """Deflection at which the unloading load returns to zero [mm]."""
        return float(self.unload_deflection[-1])

    def unloading_load(self, w: np.ndarray | float) -> np.ndarray:
        """Load on the unloading branch at deflection(s) w in [residual, w_max]."""
        w_arr = np.asarray(w, dtype=float)
        if np.any(w_arr > self.w_max * (1 + 1e-12)) or np.any(
            w_arr < self.residual_deflection * (1 - 1e-12)
        ):
            raise ValueError(
                f"w must lie on the unloading branch [{self.residual_deflection}, {self.w_max}]"
            )
        return np.interp(w_arr, self.unload_deflection[::-1], self.unload_force[::-1])

    def as_table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(w, F, branch) with branch 0 = loading, 1 = unloading, for CSV output."""
        w = np.concatenate([self.load_deflection, self.unload_deflection[1:]])
        f = np.concatenate([self.load_force, self.unload_force[1:]])
        branch = np.concatenate(
            [np.zeros(self.load_deflection.size), np.ones(self.unload_deflection.size - 1)]
        )
        return w, f, branch


def load_unload_cycle(spec: Specimen, w_max: float, hypothesis: Hypothesis = "clamped") -> Cycle:
    """Loading to ``w_max`` [mm], then unloading by Masing's rule until the load is zero."""
    if not np.isfinite(w_max) or w_max <= 0:
        raise ValueError(f"w_max must be > 0, got {w_max}")
    curve = loading_curve(spec, hypothesis)
    inside = curve.deflection < w_max
    w_load = np.concatenate([curve.deflection[inside], [w_max]])
    f_load = load_at(curve, w_load)
    f_max = float(f_load[-1])
    # Unloading vertices: the virgin vertices scaled by 2, while dF <= F_max.
    x_end = float(deflection_at(curve, 0.5 * f_max))  # virgin deflection at half the peak
    xs = np.concatenate([curve.deflection[curve.deflection < x_end], [x_end]])
    w_unload = w_max - 2.0 * xs
    f_unload = f_max - 2.0 * load_at(curve, xs)
    f_unload[-1] = 0.0
    return Cycle(w_max, curve, w_load, f_load, w_unload, f_unload)


def _polyline_integral(x: np.ndarray, y: np.ndarray) -> float:
    """Exact integral of a polyline (trapezoid rule on its vertices)."""
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def work_input(cycle: Cycle) -> float:
    """Work done on the stack while loading, int_0^w_max F dw [N mm]."""
    return _polyline_integral(cycle.load_deflection, cycle.load_force)


def work_returned(cycle: Cycle) -> float:
    """Work given back while unloading to zero load [N mm]."""
    return -_polyline_integral(cycle.unload_deflection, cycle.unload_force)


def dissipated_energy(spec: Specimen, w_max: float, hypothesis: Hypothesis = "clamped") -> float:
    """Hysteresis energy of a load-unload cycle to ``w_max`` [N mm] (Fig. 4d-f).

    The area between the loading and unloading branches (see the module doc for what it
    contains).
    """
    cycle = load_unload_cycle(spec, w_max, hypothesis)
    return work_input(cycle) - work_returned(cycle)
