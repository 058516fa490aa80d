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

This module runs the path and keeps its state (``LoadPath``, ``solve_cycle``). The rules it
applies have their own modules: the increments (``fem.stepping``), the curve-resolution
control (``fem.curve_control``), one step's predictor, Newton and Uzawa re-solves
(``fem.step_solve``), the energy balance (``fem.energy``) and what is kept of each step
(``fem.records``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from mpi4py import MPI

from analytic.specimen import DEFAULT_W_MAX
from fem import curve_control
from fem.configuration import Configuration
from fem.contact import ContactLawFactory
from fem.energy import Energies, driven_work, nose_work, stored_energy, vacuum_work
from fem.problem import StackProblem
from fem.records import Step, StepRecord
from fem.result import FEResult
from fem.settings import DEFAULT_SETTINGS, ConvergenceError, PathSettings, SolverSettings
from fem.solver import NewtonReport, NewtonSolver
from fem.step_record import slip_fractions, step_record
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


class LoadPath:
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
        self.t0 = time.perf_counter()
        self.keep_every = keep_every  # also keep fields and displacement every k-th step (0: no)
        self.settings: PathSettings = settings.path
        self.all_settings = settings
        self.problem = StackProblem(
            stack, settings, loading, friction, pressure, law=law, configuration=configuration
        )
        self.solver = NewtonSolver(self.problem, settings.newton, lu_comm)
        self.progress = progress
        P = self.problem
        self.boundary = P.boundary
        self.scale = P.configuration.force_scale
        self.u = np.zeros(P.n_dofs)
        self.state = P.law.initial_state()
        self.R = np.zeros(P.n_dofs)
        self.u_load0 = 0.0
        self.w = 0.0
        self.records: list[StepRecord] = []
        self.fields: dict[int, dict[str, np.ndarray]] = {}
        self.displacements: dict[int, np.ndarray] = {}
        self.energies = Energies()
        self._fp = np.zeros(P.n_dofs)
        self._span_mask = P.configuration.span_mask(P.pairs.X[:, 0])
        self._n_interfaces = stack.specimen.n_layers - 1
        self.increment = self.settings.initial_increment
        self.onset_located = False  # a loading step has passed the first slip
        self.onset_w = math.inf  # the deflection of that step [mm]
        self.onset_refinements = 0  # attempts re-taken shorter to locate it
        self._resume: float | None = None  # the increment to go on with once it is located
        self._direction = 1.0  # sign of the last accepted deflection increment
        self._trial_state = self.state
        self._loaded: Snapshot | None = None  # the last unloading state with F > 0
        self._du_dw: np.ndarray | None = None  # the last step's du/dw, with a loading nose
        self._last_steps = LastSteps()  # for the slip-rate predictor

    # --- the path ------------------------------------------------------------------------
    def pressurise(self) -> None:
        """Apply the vacuum with the load point free; the reference state of the test."""
        P = self.problem
        held = self.boundary.held
        rep, state = self._solve(self.state, held, np.zeros(held.size))
        if not rep.converged:
            raise ConvergenceError(
                f"vacuum step: no convergence in {rep.iterations} iterations "
                f"(residuals {rep.residuals[-3:]})"
            )
        self.u, self.R = rep.u, rep.R
        self.state, _ = P.law.update(self.u, state)
        if P.nose is not None:  # w counts from where the nose touches the pressurised stack
            self.u_load0 = P.nose.touching_descent(self.u)
            P.nose_descent = self.u_load0
        else:
            self.u_load0 = float(self.u[self._driven])
        self._fp = P.pressure_forces(self.u)
        self._energy0 = (P.strain_energy(self.u), stored_energy(P, self.u, self.state))
        self._record("vacuum", rep, 0)
        self._keep()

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
            self._accept(rep, w_try, phase, cuts)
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

    def _accept(self, rep: NewtonReport, w: float, phase: str, cuts: int) -> None:
        """Make the converged attempt ``rep`` to ``w`` the accepted step: energies, the law's
        history, the record, kept fields and the progress callback."""
        P = self.problem
        du = rep.u - self.u
        fp = P.pressure_forces(rep.u)
        if P.nose is None:
            work = driven_work(self.R, rep.R, du, self._driven)
        else:  # the nose's force over its travel
            F_before, F_after = self._load(self.u, self.R, self.w), self._load(rep.u, rep.R, w)
            work = nose_work(F_before, F_after, w - self.w, self.scale)
            self._du_dw = (rep.u - self.u) / (w - self.w)
        pressure_work = vacuum_work(self._fp, fp, du)
        new_state, diss = P.law.update(rep.u, self._trial_state)
        self.energies = self.energies.after_step(work, pressure_work, diss)
        self._last_steps = self._last_steps.after(self.state, w - self.w)
        self.u, self.R, self._fp, self.w = rep.u, rep.R, fp, w
        old_state, self.state = self.state, new_state
        self._record(phase, rep, cuts, old_state)
        self._keep()
        if phase == "unload" and self.F > 0:
            self._loaded = self._snapshot()  # the zero-load search's loaded end
        if self.progress is not None:
            r = self.records[-1]
            self.progress(
                Step(len(self.records) - 1, phase, w, r.F, rep.iterations, cuts, self.increment)
            )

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

    def _record(self, phase: str, rep: NewtonReport, cuts: int, state: Any = None) -> None:
        P = self.problem
        # the stick/slip status of the step: evaluated with the history *before* it
        frac = self._slip_fractions(self.u, state if state is not None else self.state)
        if phase == "load" and np.max(frac, initial=0.0) >= self.settings.onset_fraction:
            if not self.onset_located:
                self.onset_w = self.w
            self.onset_located = True
        self.records.append(
            step_record(
                P,
                self.u,
                self.state,
                self._energy0,
                self.energies,
                w=self.w,
                F=self.F,
                phase=phase,
                rep=rep,
                cuts=cuts,
                slip_fraction=frac,
            )
        )

    def _slip_fractions(self, u: np.ndarray, state: Any) -> np.ndarray:
        """Per interface, the share of its pairs between load point and support that slip."""
        return slip_fractions(self.problem, u, state, self._span_mask, self._n_interfaces)

    def _keep(self) -> None:
        if self.keep_every > 0 and (len(self.records) - 1) % self.keep_every == 0:
            self.store_fields()

    def store_fields(self) -> None:
        """Keep the interface fields and the displacement of the current step."""
        i = len(self.records) - 1
        self.fields[i] = self.problem.law.fields(self.u, self.state)
        self.displacements[i] = self.u.copy()

    def result(self, metadata: dict[str, Any] | None = None) -> FEResult:
        """The path so far as an ``FEResult`` (loads and energies of the whole specimen), with
        ``metadata`` and the run's wall time, timings, sizes and onset refinements.

        Parameters
        ----------
        metadata
            Entries for ``FEResult.metadata`` (they take precedence over the run's own).

        Returns
        -------
        FEResult
            Every recorded step, the vacuum step first; loads [N] and energies [N mm] of the
            whole specimen.
        """
        recs = self.records  # the first row is the vacuum step (w = 0, F = 0)
        c = self.scale

        def col(key: str, dtype: Any = float) -> np.ndarray:
            return np.array([getattr(r, key) for r in recs], dtype=dtype)

        meta = dict(metadata or {})
        meta.setdefault("wall_time", time.perf_counter() - self.t0)
        meta.setdefault("timings", self.solver.timings.as_dict())
        meta.setdefault("dofs", self.problem.n_dofs)
        meta.setdefault("pairs", self.problem.pairs.size)
        # the penalty k_T: the slip images' noise floor (``fem.images.noise_floor``)
        meta.setdefault("k_tangent_N_mm3", self.all_settings.contact.k_tangent)
        meta.setdefault("onset_refinements", self.onset_refinements)
        meta.setdefault("lu_ranks", self.solver.linear.comm.size)
        return FEResult(
            w=col("w"),
            F=col("F"),
            phase=col("phase", object).astype(str),
            iterations=col("iterations", int),
            cuts=col("cuts", int),
            residual=col("residual"),
            rule=col("rule", object).astype(str),
            load_change=col("load_change"),
            residual_history=tuple(r.residual_history for r in recs),
            status_changes=tuple(r.status_changes for r in recs),
            work=c * col("work"),
            pressure_work=c * col("pressure_work"),
            strain_energy=c * col("strain_energy"),
            interface_energy=c * col("interface_energy"),
            dissipation=c * col("dissipation"),
            slip_fraction=np.array([r.slip_fraction for r in recs]).reshape(len(recs), -1),
            fields=dict(self.fields),
            displacements=dict(self.displacements),
            metadata=meta,
            stack=self.problem.stack,
            pair_nodes=(self.problem.pairs.lower.copy(), self.problem.pairs.upper.copy()),
        )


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
