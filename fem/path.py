"""Displacement-controlled load-unload path with adaptive increments.

1. Vacuum: the pressure is applied with the load point free (only symmetry and the support
   hold the stack), so the load is zero at w = 0.
2. Loading: the load point is moved down to ``w_max`` in increments that grow after easy steps,
   are halved after hard ones (``next_increment``) and after a failed Newton solve (the failed
   attempt is discarded; the interface history only advances on converged steps). Too many
   halvings raise ``ConvergenceError``.
   The last loading step, whose state the unloading starts from, is converged to ``rtol``:
   the load test leaves a front's tail for the next step to take up, and the next step goes
   the other way.
3. Unloading: the load point moves back up until the load returns to zero, the first step at
   most twice the first slip's deflection (Masing); the first step past zero load stops it,
   and the crossing is bracketed and found by regula falsi.

This module runs the path and keeps its state (``LoadPath``, ``solve_cycle``); what it shares
with the load-controlled path (the vacuum step, each accepted step's energies, record and
progress, the result) is ``fem.cycle_path.CyclePath``'s. The rules it applies have their own
modules: the increments (``fem.stepping``), the curve-resolution
control (``fem.curve_control``), one step's predictor, Newton and Uzawa re-solves
(``fem.step_solve``), the energy balance (``fem.energy``) and what is kept of each step
(``fem.records``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from mpi4py import MPI

from analytic.specimen import DEFAULT_W_MAX
from fem import curve_control
from fem.configuration import Configuration
from fem.contact import ContactLawFactory
from fem.cycle_path import CyclePath
from fem.energy import Energies, driven_work, nose_work
from fem.records import Step
from fem.result import FEResult
from fem.settings import DEFAULT_SETTINGS, ConvergenceError, SolverSettings
from fem.solver import NewtonReport
from fem.step_solve import LastSteps, predictor_state, solve_with_multipliers
from fem.stepping import ZeroBracket, knee_floor, next_increment, reached, retake_increment
from fem.vacuum import DEFAULT_LOADING, Loading


@dataclass(frozen=True)
class Snapshot:
    """An accepted step's state, to return to (``LoadPath._restore``): the zero-load search
    starts each iterate from its bracket's loaded end."""

    u: np.ndarray
    R: np.ndarray
    state: Any  # the law's converged history
    w: float
    energies: Energies
    fp: np.ndarray  # the vacuum's forces at u
    n_records: int  # the records up to and with this step
    last_steps: LastSteps


class LoadPath(CyclePath):
    """State of a stack along a displacement-controlled path (one object per run).

    ``solve_cycle`` drives one: ``pressurise``, ``advance`` to w_max, ``unload_to_zero_force``,
    ``result``.

    Parameters
    ----------
    stack
        The ``meshes.StackMesh`` of the specimen.
    settings
        Contact law, Newton and path settings.
    loading
        The vacuum model (``fem.vacuum.Loading``).
    friction
        Coulomb coefficient mu between layers; None: the specimen's.
    pressure
        Vacuum p [MPa]; None: the specimen's.
    progress
        Called with each accepted ``Step`` (None: silent).
    law
        Builds the interface formulation; None: the one ``settings.contact.law`` names.
    configuration
        The test fixture; None: the paper's three-point bending.
    keep_every
        k > 0: also keep fields and displacement at every k-th converged step (0: no).
    lu_comm
        The ranks that share each LU, every one running this same path (one process by
        default).
    """

    w: float = 0.0  # the load point's deflection [mm]: the controlled variable, not read off

    def __init__(
        self,
        stack: Any,
        settings: SolverSettings = DEFAULT_SETTINGS,
        loading: Loading = DEFAULT_LOADING,
        friction: float | None = None,
        pressure: float | None = None,
        progress: Callable[[Step], None] | None = None,
        law: ContactLawFactory | None = None,
        configuration: Configuration | None = None,
        keep_every: int = 0,
        lu_comm: MPI.Comm = MPI.COMM_SELF,
    ) -> None:
        """``lu_comm``: the ranks that share each LU, every one running this same path (one
        process by default)."""
        super().__init__(
            stack,
            settings,
            loading,
            friction,
            pressure,
            progress,
            keep_every,
            lu_comm,
            law=law,
            configuration=configuration,
        )
        self.boundary = self.problem.boundary
        self.R = np.zeros(self.problem.n_dofs)
        self.u_load0 = 0.0
        self.w = 0.0
        self.increment = self.settings.initial_increment
        self.onset_located = False  # a loading step has passed the first slip
        self.onset_w = math.inf  # the deflection of that step [mm]
        self.onset_refinements = 0  # attempts re-taken shorter to locate it
        self._resume: float | None = None  # the increment to go on with once it is located
        self._trial_state = self.state
        self._loaded: Snapshot | None = None  # the last unloading state with F > 0
        self._du_dw: np.ndarray | None = None  # the last step's du/dw, with a loading nose
        self._last_steps = LastSteps()  # for the slip-rate predictor

    # --- the path ------------------------------------------------------------------------
    def advance(self, w_target: float, phase: str, until: Callable[[], bool] | None = None) -> None:
        """Move the load point to deflection ``w_target`` in adaptive increments, or until
        ``until()`` holds after an accepted step.

        Parameters
        ----------
        w_target
            The load-point deflection to reach [mm] (smaller than the current one: unloading).
        phase
            ``"load"`` or ``"unload"``, recorded with each step (loading also locates the first
            slip by bisection).
        until
            Checked after each accepted step; the walk stops when it returns True.

        Raises
        ------
        ConvergenceError
            If a step does not converge within ``max_cuts`` bisections or ``min_increment``.
        """
        s = self.settings
        while not reached(self.w, w_target):
            direction = float(np.sign(w_target - self.w))
            reversal = direction != self._direction
            cuts = 0
            while True:
                dw = min(self.increment, abs(w_target - self.w))
                w_try = self.w + direction * dw
                # a loading phase's last state is reversed from or stored: no front left behind
                final = phase == "load" and reached(w_try, w_target)
                rep = self._attempt(w_try, reversal=reversal, tight=final)
                if rep.converged and phase == "load" and self._passes_onset(rep, dw):
                    if self._resume is None:
                        self._resume = self.increment  # go on with it once located
                    self.increment = dw / 2.0  # locate the first slip: re-take a shorter step
                    self.onset_refinements += 1
                    continue
                if rep.converged:
                    needed = self._missing_chord(rep, w_try, dw, reversal=reversal)
                    if needed is None:
                        break
                    self.increment = retake_increment(dw, needed, s, self._chord_floor())
                    continue
                cuts += 1
                self.increment = dw / 2.0
                if cuts > s.max_cuts or self.increment < s.min_increment:
                    raise ConvergenceError(
                        f"{phase} step {len(self.records)}: no convergence from w = "
                        f"{self.w:.6g} mm towards w = {w_try:.6g} mm after {cuts} cuts "
                        f"(last increment {dw:.3g} mm, residuals {_fmt(rep.residuals[-3:])})"
                    )
            self._accept(rep, self._trial_state, w_try, phase, cuts)
            self._direction = direction
            if self._resume is not None:  # bisecting towards the first slip
                self.increment = dw
                if self.onset_located:
                    self.increment, self._resume = self._resume, None
            else:  # (the increment attempted: longer than dw if the target cut the step short)
                per_solve = rep.iterations / rep.solves  # (a law's Uzawa re-solves: one each)
                self.increment = next_increment(dw, self.increment, per_solve, cuts, s)
            if self._resume is None:
                self.increment = min(self.increment, self._resolved_increment())
            if until is not None and until():
                return

    def unload_to_zero_force(self, tol: float | None = None) -> None:
        """Move the load point back until the load returns to zero (regula falsi at the end)."""
        s = self.settings
        F_max = float(np.max(np.abs([r.F for r in self.records])))
        tol = 1e-4 * F_max if tol is None else tol
        # Masing: the unloading branch is the loading one scaled by two about the reversal, so
        # it sticks for twice the deflection the loading first slipped at
        self.increment = min(max(self.increment, s.initial_increment), 2.0 * self.onset_w)
        w_floor = -abs(self.records[-1].w) - 1.0
        self._loaded = self._snapshot()
        if self.F > tol:  # one walk, so that no target cuts a step short on the way
            self.advance(w_floor, "unload", until=lambda: self.F <= tol)
        if self.F > tol:
            raise ConvergenceError(f"unloading: the load did not return to zero by w = {self.w}")
        if self.F < -tol:
            self._close_zero_load(tol)

    def _close_zero_load(self, tol: float) -> None:
        """Find |F| <= ``tol`` between the last unloading step with F > 0 and the overshooting
        one after it (``ZeroBracket``), each iterate solved from the bracket's loaded end: one
        short step instead of the whole way from before the overshoot. An iterate reached in
        several steps moves the loaded end to the last of them with F > 0."""
        saved = self._loaded
        assert saved is not None  # (set before the unloading's first step)
        F_saved = self._load(saved.u, saved.R, saved.w)
        bracket = ZeroBracket(lo=self.w, F_lo=self.F, hi=saved.w, F_hi=F_saved)
        for _ in range(30):
            self._restore(saved)
            self._loaded = saved
            w_star = bracket.next_w()
            self.increment = abs(self.w - w_star)
            self.advance(w_star, "unload")
            if abs(self.F) <= tol or abs(bracket.hi - bracket.lo) < self.settings.min_increment:
                return
            if self.F < 0 and self._loaded is not saved:  # a step on the way ended loaded
                saved = self._loaded
                assert saved is not None
                F_on = self._load(saved.u, saved.R, saved.w)
                bracket = ZeroBracket(bracket.lo, bracket.F_lo, saved.w, F_on)
            bracket = bracket.with_point(self.w, self.F)
            if self.F > 0:
                saved = self._snapshot()
        raise ConvergenceError(
            f"unloading: the zero load was not found to {tol:.3g} N between w = "
            f"{bracket.lo:.6g} and {bracket.hi:.6g} mm in 30 regula falsi iterations"
        )

    # --- internals -----------------------------------------------------------------------
    def _missing_chord(
        self, rep: NewtonReport, w: float, dw: float, reversal: bool = False
    ) -> float | None:
        """The increment the curve asks for if the converged attempt ``rep`` (to ``w``, of
        length ``dw``) is longer than it and than the chord floor (then it is re-taken); None
        if its chord resolves the curve or is not checked (``fem.curve_control``; nor while
        the first slip is bisected for)."""
        if self._resume is not None or not curve_control.checks_chord(
            dw, self._chord_floor(), self.settings
        ):
            return None
        F = self._load(rep.u, rep.R, w)
        F_elastic = -self.scale * rep.predicted_load if reversal else math.nan
        return curve_control.missing_chord(
            self.records, w, dw, F, self.settings, self.onset_located, reversal, F_elastic
        )

    def _chord_floor(self) -> float:
        """The shortest step the curve control checks and re-takes: ``knee_floor`` at the
        first slip's deflection (before the first slip, none: ``onset_resolution``)."""
        return knee_floor(self.onset_w, self.settings)

    def _resolved_increment(self) -> float:
        """The longest next increment that keeps the curve resolved (``curve_tolerance``)."""
        return curve_control.resolved_increment(self.records, self.settings)

    def _passes_onset(self, rep: NewtonReport, dw: float) -> bool:
        """This attempt is longer than ``onset_resolution`` (or ``knee_resolution`` x the
        deflection it starts from, where that is less: the located step's chord spans the
        first slip's knee) and contains the first slip."""
        s = self.settings
        if s.onset_resolution <= 0 or dw <= knee_floor(self.w, s) or self.onset_located:
            return False
        fractions = self._slip_fractions(rep.u, self.state)
        return bool(np.max(fractions, initial=0.0) >= s.onset_fraction)

    def _attempt(self, w_try: float, reversal: bool = False, tight: bool = False) -> NewtonReport:
        """Solve the step to ``w_try`` from the accepted one; ``tight``: not accepted by the
        load test (``NewtonSolver.solve``'s ``by_load``)."""
        B = self.boundary
        self.problem.nose_descent = self.u_load0 + w_try  # a nose (if any) to w_try
        predictor = predictor_state(
            self.problem.law, self.state, self._last_steps, w_try - self.w, reversal, self.settings
        )
        rep, self._trial_state = self._solve(
            self.state,
            B.all(),
            B.values(self.u_load0 - w_try),
            predictor,
            self._start(w_try),
            by_load=not tight,
        )
        return rep

    def _start(self, w_try: float) -> np.ndarray | None:
        """Newton's start with a loading nose: the last step's du/dw extrapolated to
        ``w_try``, so that the stack follows a nose that moves away from it (from the accepted
        step it would start out of contact, held by nothing); None: the accepted step."""
        if self.problem.nose is None or self._du_dw is None:
            return None
        return self.u + (w_try - self.w) * self._du_dw

    def _solve(
        self,
        state: Any,
        dofs: np.ndarray,
        values: np.ndarray,
        predictor: Any | None = None,
        start: np.ndarray | None = None,
        by_load: bool = True,
    ) -> tuple[NewtonReport, Any]:
        """``solve_with_multipliers`` from the accepted step (or ``start``)."""
        return solve_with_multipliers(
            self.solver,
            self.u if start is None else start,
            state,
            dofs,
            values,
            predictor,
            load_dof=self.boundary.driven,
            by_load=by_load,
        )

    def _vacuum_solve(self) -> tuple[NewtonReport, Any]:
        """Newton for the vacuum alone: the held dofs at rest, the load point free."""
        held = self.boundary.held
        return self._solve(self.state, held, np.zeros(held.size))

    def _take(self, rep: NewtonReport) -> None:
        self.u, self.R = rep.u, rep.R

    def _zero_deflection(self) -> None:
        """w counts from the pressurised load point, or from where a nose touches it."""
        P = self.problem
        if P.nose is not None:  # w counts from where the nose touches the pressurised stack
            self.u_load0 = P.nose.touching_descent(self.u)
            P.nose_descent = self.u_load0
        else:
            self.u_load0 = float(self.u[self._driven])

    def _load_work(self, rep: NewtonReport, w: float, du: np.ndarray) -> float:
        """The driven dof's reaction over its travel, or the nose's force over its descent
        (whose du/dw the next step's start extrapolates)."""
        if self.problem.nose is None:
            return driven_work(self.R, rep.R, du, self._driven)
        F_before, F_after = self._load(self.u, self.R, self.w), self._load(rep.u, rep.R, w)
        self._du_dw = (rep.u - self.u) / (w - self.w)
        return nose_work(F_before, F_after, w - self.w, self.scale)

    def _move_to(self, rep: NewtonReport, w: float) -> None:
        self._last_steps = self._last_steps.after(self.state, w - self.w)
        self.u, self.R, self.w = rep.u, rep.R, w

    def _accepted(self, phase: str) -> None:
        if phase == "unload" and self.F > 0:
            self._loaded = self._snapshot()  # the zero-load search's loaded end

    def _snapshot(self) -> Snapshot:
        """What ``_restore`` needs to return to the current accepted step."""
        return Snapshot(
            self.u,
            self.R,
            self.state,
            self.w,
            self.energies,
            self._fp,
            len(self.records),
            self._last_steps,
        )

    def _restore(self, saved: Snapshot) -> None:
        """Return to the accepted step of ``saved``: the records and kept fields after it go."""
        self.u, self.R, self.state, self.w = saved.u, saved.R, saved.state, saved.w
        self.energies, self._fp, self._last_steps = saved.energies, saved.fp, saved.last_steps
        n = saved.n_records
        del self.records[n:]
        for d in (self.fields, self.displacements):
            for k in [k for k in d if k >= n]:
                del d[k]

    @property
    def F(self) -> float:
        """Total load [N] at the current state (2 b x reaction of the half model)."""
        return self._load(self.u, self.R, self.w)

    def _load(self, u: np.ndarray, R: np.ndarray, w: float) -> float:
        """The reported load [N] at deflection ``w``: the residual ``R``'s reaction at the
        driven dof, or a loading nose's force on the stack at ``u``."""
        nose = self.problem.nose
        if nose is not None:
            return self.scale * nose.load(u, self.u_load0 + w)
        return -self.scale * float(R[self._driven])

    @property
    def _driven(self) -> int:
        driven = self.boundary.driven
        if driven is None:
            raise ValueError(f"{self.problem.configuration.name}: no driven dof and no nose")
        return driven

    def _noted(self, phase: str, slip_fraction: np.ndarray) -> None:
        """The first loading step with ``onset_fraction`` of an interface slipping: the
        first slip's deflection (the status evaluated with the history before the step)."""
        if phase == "load" and np.max(slip_fraction, initial=0.0) >= self.settings.onset_fraction:
            if not self.onset_located:
                self.onset_w = self.w
            self.onset_located = True

    def _own_metadata(self) -> dict[str, Any]:
        return {"onset_refinements": self.onset_refinements}


def solve_cycle(
    stack: Any,
    settings: SolverSettings = DEFAULT_SETTINGS,
    w_max: float = DEFAULT_W_MAX,
    progress: Callable[[Step], None] | None = None,
    field_deflections: Sequence[float] = (),
    unload: bool = True,
    friction: float | None = None,
    pressure: float | None = None,
    loading: Loading = DEFAULT_LOADING,
    keep_every: int = 0,
    configuration: Configuration | None = None,
    lu_comm: MPI.Comm = MPI.COMM_SELF,
) -> FEResult:
    """Vacuum, load to ``w_max`` [mm], unload to zero load: the paper's test on one stack.

    Parameters
    ----------
    stack
        The ``meshes.StackMesh`` of the specimen.
    settings
        Contact law, Newton and path settings.
    w_max
        The largest deflection [mm], finite and > 0.
    progress
        Called with each accepted ``Step`` (None: silent).
    field_deflections
        Loading deflections in (0, w_max) [mm] at which the interface fields and the
        displacement are kept (also kept: at ``w_max`` and at the end of unloading).
    unload
        Unload to zero load after ``w_max`` (False: stop there).
    friction, pressure
        Override the specimen's friction coefficient and vacuum pressure [MPa].
    loading
        The vacuum model (``fem.vacuum.Loading``).
    keep_every
        k > 0: also keep fields and displacement at every k-th converged step.
    configuration
        The test fixture (default: the paper's three-point bending).
    lu_comm
        The ranks that share each LU, every one of them calling this with the same arguments.

    Returns
    -------
    FEResult
        The converged path, the vacuum step first, with metadata (specimen, settings, w_max,
        timings).

    Raises
    ------
    ValueError
        On a bad path (``w_max``, ``field_deflections``, ``keep_every``).
    ConvergenceError
        If a step cannot be converged.
    """
    if not (math.isfinite(w_max) and w_max > 0):
        raise ValueError(f"w_max must be a finite deflection > 0 mm, got {w_max!r}")
    outside = [x for x in field_deflections if not 0 < x < w_max]
    if outside:
        raise ValueError(f"field_deflections must lie in (0, w_max = {w_max:g}) mm: {outside}")
    if keep_every < 0:
        raise ValueError(f"keep_every must be >= 0, got {keep_every}")
    path = LoadPath(
        stack,
        settings,
        loading,
        friction=friction,
        pressure=pressure,
        progress=progress,
        keep_every=keep_every,
        configuration=configuration,
        lu_comm=lu_comm,
    )
    path.pressurise()
    for w in sorted(float(x) for x in field_deflections):
        path.advance(w, "load")
        path.store_fields()
    path.advance(w_max, "load")
    path.store_fields()
    if unload:
        path.unload_to_zero_force()
        path.store_fields()
    return path.result(
        {"specimen": stack.specimen.as_dict(), "settings": settings.as_dict(), "w_max": w_max}
    )


def _fmt(values: Sequence[float]) -> str:
    return ", ".join(f"{v:.2e}" for v in values)
