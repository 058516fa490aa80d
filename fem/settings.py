"""Solver settings: one frozen description of every numerical choice of the FE model.

Units: mm, N, MPa. Penalties are tractions per unit gap (N/mm^3 = MPa/mm).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any


class ConvergenceError(RuntimeError):
    """Newton did not converge after the allowed number of increment cuts.

    The message names the step and the deflection it failed at; no unconverged curve is ever
    returned.
    """


@dataclass(frozen=True)
class SolverSettings:
    """Numerical settings of the layer-stack FE model (mm, N, MPa)."""

    # interface law
    k_normal: float = 1.0e6  # normal penalty kN [N/mm^3]
    # tangential penalty kT [N/mm^3], softer than kN. Its elastic slip costs the pre-slip
    # stiffness 0.19% at 3e3 against 1e4 (n = 20, 68 kPa), but deep in slip a softer kT keeps
    # the stick/slip pairs from chattering: n = 8, L = 40 mm, 6.8 kPa to 16 w0 took 6081 Newton
    # iterations at 1e4 and 564 at 3e3. Cases deep in slip set it (or use the AL variant).
    # At 68 kPa the gain is small: n = 20, 2 mm, 0 -> 8 mm -> 0 took 724 iterations at 3e3
    # (loop energy -0.1%) and 1785 at 1e3 against 800 at 1e4. For scale: the paper's Abaqus
    # model caps the elastic slip at 5e-5 (its model's length unit, not stated); in mm that is
    # kT = mu p / 5e-5 = 750 N/mm^3 at the limit, so 1e4 (elastic slip 3.7e-6 mm at
    # mu p = 0.037 MPa) is the stricter.
    k_tangent: float = 1.0e4
    augmented_lagrangian: bool = False  # Uzawa updates of the multipliers within each step
    al_tolerance: float = 1.0e-3  # relative change of the multipliers ending the AL loop
    al_max_updates: int = 20
    # Newton
    # residual tolerance relative to the force scale of the problem. Measured on n = 20, 2 mm,
    # 0 -> 8 mm -> 0: 1e-6 gives the same curve (F_max to 2e-10, dissipation to 4e-9) in 4%
    # fewer iterations (median 6 -> 5); 1e-5 moves F_max by 2e-6 and costs 40% more
    # iterations (steps that fail from inexact starts)
    rtol: float = 1.0e-8
    utol: float = 1.0e-10  # [mm] a correction this small with |R| < 100 rtol: converged
    max_iterations: int = 25
    # give an attempt up early (and cut the increment) if after ``stall_iterations`` the
    # residual is still above ``stall_residual`` (relative); 0 disables. Off: n = 20, 2 mm,
    # 0 -> 8 mm -> 0 took 1408 / 911 iterations with 8 / 12 against 787 (the late iterations
    # of a hard step converge more often than a cut saves)
    stall_iterations: int = 0
    stall_residual: float = 1.0e-5
    # give an attempt up as diverging once its residual exceeds ``divergence_ratio`` times the
    # smallest residual it reached after the predictor (0 disables): a diverging attempt
    # (residuals rising to 1e7) otherwise spends all ``max_iterations`` before its cut
    divergence_ratio: float = 1.0e3
    # linear solves: MUMPS LU; with reuse_factorization the LU of the first iteration of a
    # step preconditions GMRES for the later ones (refactored if GMRES needs > krylov_max_its).
    # Off: the stick/slip set changes in most iterations; refactoring whenever it changed and
    # reusing otherwise refactored 708 of 800 iterations and was 9% slower (n = 20, 2 mm)
    reuse_factorization: bool = False
    krylov_max_its: int = 30
    krylov_rtol: float = 1.0e-10
    line_search: bool = True
    line_search_max_halvings: int = 8
    # path (displacement control)
    initial_increment: float = 0.05  # first deflection increment [mm]
    min_increment: float = 1.0e-5  # smallest increment before giving up [mm]
    max_increment: float = 0.5  # [mm]
    grow_factor: float = 2.0  # increment growth after an easy step
    easy_iterations: int = 10  # a step that converges in at most this many iterations is easy
    # after a failed attempt (cut), the next ``retry_after`` easy steps grow the increment to
    # at most ``ceiling_fraction`` x the increment that failed (0: off, failures forgotten at
    # once). Off by default: with 4, n = 20 (0 -> 8 mm -> 0) took 7.5% fewer iterations, but
    # the paper suite 7.4% more (p = 24 kPa +24%, the other 14 cases +1.7%)
    retry_after: int = 0
    ceiling_fraction: float = 0.75
    max_cuts: int = 12  # bisections allowed within one step
    quadrature_degree: int = 4
    # slip onset: the first loading step in which an interface slips over ``onset_fraction``
    # of its length between load point and support is re-taken with halved increments until
    # it is at most ``onset_resolution`` [mm] long (0 disables), so the first slip is located
    # to that resolution instead of to the width of a grown increment
    onset_fraction: float = 0.5
    onset_resolution: float = 0.01

    def with_(self, **changes: Any) -> SolverSettings:
        return replace(self, **changes)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


DEFAULT_SETTINGS = SolverSettings()
