"""How closely a test may ask two FE results to agree: derived from the solver's tolerances.

A Newton solve is accepted with a residual on the free dofs of at most ``100 rtol`` times the
problem's residual scale (the "stalled" rule; the "rtol" rule is 1x) or, with the load rule on,
once a correction moves the load by at most ``load_change |F|`` (``fem.solver``). An unbalanced
nodal force is carried to the prescribed dofs at most whole, so the load of an accepted state
lies within ``100 rtol x scale`` of the exact discrete solution's (load rule off), and two solves
of one problem that differ only in round-off (another LU scaling, another CPU or BLAS, another
DOLFINx release) agree within twice that. Nothing closer is guaranteed: 1e-9 may hold on one
machine and fail on the next.

Under load control (``fem.load_control``) the load is the prescribed one and the deflection
is what the residual moves: an unbalanced residual r on the free dofs is an extra load on the
stack, whose components sum to at most sqrt(n_free) |r|, and no nodal force moves a
cantilever's tip more than the same force at the tip does (Maxwell-Betti: the tip's deflection
under a force at a node is the node's under that force at the tip, largest at the tip), nor
than the compliance of its n free layers (the softest the slipping stack gets):
``deflection_tolerance``.

Bit-identity is asserted only where the same binary gets the same inputs (a mesh built twice,
a file read back, the ranks of one solve); each such test says so.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from fem.cycle_path import CyclePath
from fem.settings import NewtonSettings


def force_tolerance(path: CyclePath, newton: NewtonSettings | None = None) -> float:
    """The largest |F_a - F_b| [N] of two converged solves of ``path``'s problem (load rule off).

    ``2 x 100 rtol x`` the residual scale, in the load's units (``path.scale``).
    """
    newton = newton or path.solver.settings
    assert newton.load_change == 0.0, "with the load rule on, use load_rule_tolerance"
    return 2.0 * 100.0 * newton.rtol * path.solver.scale * path.scale


def load_rule_tolerance(F: float, newton: NewtonSettings | None = None) -> float:
    """The largest |F_a - F_b| [N] at a load F when either solve may stop by the load rule."""
    newton = newton or NewtonSettings()
    return 2.0 * newton.load_change * abs(F)


def deflection_tolerance(
    path: CyclePath,
    compliance: float,
    rules: Iterable[str] = ("stalled",),
    newton: NewtonSettings | None = None,
) -> float:
    """The largest |w_a - w_b| [mm] of two converged load-controlled solves of ``path``'s
    problem at one load.

    Each leaves at most ``rtol x`` the residual scale of unbalanced force (per unit width,
    2-norm) on the free dofs, ``100 rtol x`` if accepted as stalled; its components sum to at
    most sqrt(n_free) times that, and each moves the watched point by at most ``compliance``
    times itself.

    Parameters
    ----------
    path
        The path (its solver's settings and residual scale, its held dofs).
    compliance
        An upper bound on the watched point's deflection per unit force at it along the path,
        per unit width [mm / (N/mm)] (for a cantilever: its n free layers', the softest the
        slipping stack gets).
    rules
        The rules that accepted the solves compared (``curve.csv``'s ``rule``; by default
        any).
    newton
        The Newton settings the solves used (None: the path's).
    """
    newton = newton or path.solver.settings
    rules = set(rules)
    assert rules <= {"rtol", "stalled"}, f"no load rule under load control: {rules}"
    residual = (100.0 if "stalled" in rules else 1.0) * newton.rtol * path.solver.scale
    n_free = path.problem.n_dofs - np.unique(path.problem.boundary.held).size
    return 2.0 * residual * math.sqrt(n_free) * compliance
