"""Load-controlled load-unload path: a surface pressure ramped up and back down.

The displacement-controlled path (``fem.path``) prescribes the deflection at one driven dof; a
distributed load has no such dof, so here the load parameter itself, the pressure q of a
``fem.surface_load.SurfaceLoad``, is stepped and the deflection at a watched dof (a
cantilever's tip) is measured:

1. Vacuum: the bag's pressure with q = 0 (the reference state, w = 0).
2. Loading: q to ``q_max`` in increments that grow after easy steps and are halved after hard
   ones and after a failed Newton solve (``fem.stepping.next_load_increment``; the failed
   attempt is discarded, the interface history advances on converged steps only).
3. Unloading: q back to 0 the same way; the load is zero at the end by construction, the
   deflection left is friction's.

Load control needs no arc length here: a jammed stack under a growing pressure softens as it
slips but never loses its stiffness (the slipped layers still bend: a cantilever stays
stiffer than its n free layers, n E_bar b h^3 / (4 L_c^3)), so q(w) is monotonic along each
branch and Newton from the last state converges; a structure that snaps through would need
one. Each step is Newton's (``fem.solver``) with every prescribed dof at rest, its first
correction taken whole (the load increment's linear response; the elastic predictor at the
reversal), its tolerance ``rtol`` (the load test needs a driven dof). The reported load F is
the pressure's resultant on the reference faces, q x their length x the width b [N]; the
energies are those of the displacement-controlled path (``fem.energy``), the load's work
being the trapezoid rule on its nodal forces like the vacuum's.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from mpi4py import MPI

from fem.configuration import Configuration, nearest_node
from fem.cycle_path import CyclePath
from fem.energy import vacuum_work
from fem.problem import StackProblem
from fem.records import Step
from fem.result import FEResult
from fem.settings import DEFAULT_SETTINGS, ConvergenceError, SolverSettings
from fem.solver import NewtonReport
from fem.step_solve import solve_with_multipliers
from fem.stepping import next_load_increment, reached
from fem.surface_load import SurfaceLoad
from fem.vacuum import DEFAULT_LOADING, Loading


class PressurePath(CyclePath):
    """State of a stack along a load-controlled path (one object per run).

    ``solve_pressure_cycle`` drives one: ``pressurise``, ``advance`` to q_max and back to 0,
    ``result``.

    Parameters
    ----------
    stack
        The ``meshes.StackMesh`` of the specimen.
    configuration
        The test fixture: its held dofs, ``force_scale`` and ``span_mask`` (its driven dof,
        if any, is not prescribed: nothing is driven under load control).
    surface_load
        Where the ramped pressure acts.
    watched_point
        The node whose downward displacement is reported as w [mm] (a cantilever's tip).
    settings
        Contact law, Newton and path settings (``grow_factor``, ``easy_iterations``,
        ``hard_iterations`` and ``max_cuts`` of the path).
    increment
        The first and the largest pressure increment [MPa], > 0.
    loading, friction, pressure
        The vacuum model, the Coulomb coefficient and the vacuum p [MPa] (None: the
        specimen's).
    progress
        Called with each accepted ``Step`` (None: silent); its ``w`` and ``F`` as recorded,
        its ``q`` the step's pressure and its ``increment`` the next one's increment [MPa].
    keep_every
        k > 0: also keep fields and displacement at every k-th converged step (0: no).
    lu_comm
        The ranks that share each LU, every one running this same path (one process by
        default).
    """

    def __init__(
        self,
        stack: Any,
        configuration: Configuration,
        surface_load: SurfaceLoad,
        watched_point: tuple[float, float],
        settings: SolverSettings = DEFAULT_SETTINGS,
        increment: float = 1e-3,
        loading: Loading = DEFAULT_LOADING,
        friction: float | None = None,
        pressure: float | None = None,
        progress: Callable[[Step], None] | None = None,
        keep_every: int = 0,
        lu_comm: MPI.Comm = MPI.COMM_SELF,
    ) -> None:
        if not (math.isfinite(increment) and increment > 0):
            raise ValueError(f"increment must be a finite pressure > 0 MPa, got {increment!r}")
        super().__init__(
            stack,
            settings,
            loading,
            friction,
            pressure,
            progress,
            keep_every,
            lu_comm,
            configuration=configuration,
            surface_load=surface_load,
        )
        P = self.problem
        self.held = P.boundary.held
        tol = 1e-6 * stack.specimen.thickness
        self.watched = 2 * nearest_node(P.coords, watched_point, tol) + 1
        self.loaded_length = _loaded_length(P, surface_load)
        self.largest = increment
        self.increment = increment
        self.q = 0.0
        self.pressures: list[float] = []  # q of each record [MPa]
        self.u_watched0 = 0.0
        self._fq = np.zeros(P.n_dofs)  # the surface load's forces at u and q

    # --- the path ------------------------------------------------------------------------
    def advance(self, q_target: float, phase: str) -> None:
        """Step the surface pressure to ``q_target`` [MPa] in adaptive increments.

        Parameters
        ----------
        q_target
            The pressure to reach [MPa] (less than the current one: unloading).
        phase
            ``"load"`` or ``"unload"``, recorded with each step.

        Raises
        ------
        ConvergenceError
            If a step does not converge within ``max_cuts`` halvings.
        """
        s = self.settings
        while not reached(self.q, q_target):
            direction = float(np.sign(q_target - self.q))
            reversal = direction != self._direction
            cuts = 0
            while True:
                dq = min(self.increment, abs(q_target - self.q))
                q_try = self.q + direction * dq
                self.problem.load_pressure = q_try
                rep, trial = self._solve(reversal)
                if rep.converged:
                    break
                cuts += 1
                self.increment = dq / 2.0
                if cuts > s.max_cuts:
                    self.problem.load_pressure = self.q
                    raise ConvergenceError(
                        f"{phase} step {len(self.records)}: no convergence from q = "
                        f"{self.q:.6g} MPa towards q = {q_try:.6g} MPa after {cuts} cuts "
                        f"(last increment {dq:.3g} MPa)"
                    )
            self._accept(rep, trial, q_try, phase, cuts)
            self._direction = direction
            per_solve = rep.iterations / rep.solves
            self.increment = next_load_increment(
                dq, self.increment, per_solve, cuts, self.largest, s
            )

    # --- internals -----------------------------------------------------------------------
    def _solve(self, reversal: bool = False) -> tuple[NewtonReport, Any]:
        """Newton from the accepted step at the problem's current pressure, held dofs at 0:
        its first correction whole (the load increment's linear response), with the elastic
        predictor at a ``reversal`` (the pairs that slipped stick as the load turns)."""
        law = self.problem.law
        return solve_with_multipliers(
            self.solver,
            self.u,
            self.state,
            self.held,
            np.zeros(self.held.size),
            law.predictor(self.state, None) if reversal else None,
            by_load=False,
            whole_first=True,
        )

    def _vacuum_solve(self) -> tuple[NewtonReport, Any]:
        """Newton for the vacuum alone: no surface load."""
        self.problem.load_pressure = 0.0
        return self._solve()

    def _zero_deflection(self) -> None:
        self.u_watched0 = float(self.u[self.watched])

    def _load_work(self, rep: NewtonReport, q: float, du: np.ndarray) -> float:
        """Minus the trapezoid rule on the surface load's residual share, from its forces at
        the accepted state to those at ``rep`` and the new pressure (kept for the next)."""
        fq = self.problem.surface_forces(rep.u)  # at the new pressure
        work = vacuum_work(self._fq, fq, du)
        self._fq = fq
        return work

    def _move_to(self, rep: NewtonReport, q: float) -> None:
        self.u, self.q = rep.u, q

    def _noted(self, phase: str, slip_fraction: np.ndarray) -> None:
        self.pressures.append(self.q)

    def _step(self, phase: str, rep: NewtonReport, cuts: int) -> Step:
        """The last record as the progress callback gets it, with its pressure q."""
        return replace(super()._step(phase, rep, cuts), q=self.q)

    def _own_metadata(self) -> dict[str, Any]:
        return {"loaded_length": self.loaded_length, "control": "load"}

    @property
    def w(self) -> float:
        """The watched dof's deflection from the vacuum state, downward positive [mm]."""
        return -(float(self.u[self.watched]) - self.u_watched0)

    @property
    def F(self) -> float:
        """The surface load's resultant on the reference faces, q x length x width [N]."""
        return self.scale * self.q * self.loaded_length


def _loaded_length(problem: StackProblem, load: SurfaceLoad) -> float:
    """The reference length of the faces the surface load presses [mm]."""
    import ufl
    from dolfinx import fem
    from petsc4py import PETSc

    mesh = problem.stack.mesh
    ds = ufl.Measure("ds", domain=mesh, subdomain_data=problem.stack.facet_tags)
    one = fem.Constant(mesh, PETSc.ScalarType(1.0))
    return float(fem.assemble_scalar(fem.form(one * ds(load.faces))).real)


def solve_pressure_cycle(
    stack: Any,
    configuration: Configuration,
    surface_load: SurfaceLoad,
    watched_point: tuple[float, float],
    q_max: float,
    settings: SolverSettings = DEFAULT_SETTINGS,
    increment: float | None = None,
    field_loads: Sequence[float] = (),
    unload: bool = True,
    friction: float | None = None,
    pressure: float | None = None,
    loading: Loading = DEFAULT_LOADING,
    keep_every: int = 0,
    progress: Callable[[Step], None] | None = None,
    lu_comm: MPI.Comm = MPI.COMM_SELF,
) -> FEResult:
    """Vacuum, surface pressure up to ``q_max`` [MPa], back to 0: a load-controlled cycle.

    Parameters
    ----------
    stack
        The ``meshes.StackMesh`` of the specimen.
    configuration
        The test fixture (held dofs, ``force_scale``, ``span_mask``).
    surface_load
        Where the ramped pressure acts.
    watched_point
        The node whose downward displacement is w [mm].
    q_max
        The largest pressure [MPa], finite and > 0.
    settings
        Contact law, Newton and path settings.
    increment
        The first and largest pressure increment [MPa]; None: q_max / 20.
    field_loads
        Loading pressures in (0, q_max) [MPa] at which the interface fields and the
        displacement are kept (also kept: at ``q_max`` and at the end of unloading).
    unload
        Unload to zero pressure after ``q_max`` (False: stop there).
    friction, pressure
        Override the specimen's friction coefficient and vacuum pressure [MPa].
    loading
        The vacuum model (``fem.vacuum.Loading``).
    keep_every
        k > 0: also keep fields and displacement at every k-th converged step.
    progress
        Called with each accepted ``Step`` (None: silent).
    lu_comm
        The ranks that share each LU, every one of them calling this with the same arguments.

    Returns
    -------
    FEResult
        The converged path, the vacuum step first; w the watched deflection [mm], F the
        resultant [N]; metadata with specimen, settings, q_max and the pressures of the steps.

    Raises
    ------
    ValueError
        On a bad path (``q_max``, ``field_loads``, ``keep_every``).
    ConvergenceError
        If a step cannot be converged.
    """
    if not (math.isfinite(q_max) and q_max > 0):
        raise ValueError(f"q_max must be a finite pressure > 0 MPa, got {q_max!r}")
    outside = [q for q in field_loads if not 0 < q < q_max]
    if outside:
        raise ValueError(f"field_loads must lie in (0, q_max = {q_max:g}) MPa: {outside}")
    if keep_every < 0:
        raise ValueError(f"keep_every must be >= 0, got {keep_every}")
    path = PressurePath(
        stack,
        configuration,
        surface_load,
        watched_point,
        settings,
        increment=q_max / 20.0 if increment is None else increment,
        loading=loading,
        friction=friction,
        pressure=pressure,
        progress=progress,
        keep_every=keep_every,
        lu_comm=lu_comm,
    )
    path.pressurise()
    for q in sorted(float(x) for x in field_loads):
        path.advance(q, "load")
        path.store_fields()
    path.advance(q_max, "load")
    path.store_fields()
    if unload:
        path.advance(0.0, "unload")
        path.store_fields()
    return path.result(
        {
            "specimen": stack.specimen.as_dict(),
            "settings": settings.as_dict(),
            "q_max": q_max,
            "load_pressure": path.pressures,
        }
    )
