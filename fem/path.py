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
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from mpi4py import MPI

from analytic.specimen import DEFAULT_W_MAX
from fem.configuration import Configuration
from fem.contact import ContactLawFactory, SlipTrend
from fem.problem import DEFAULT_LOADING, Loading, StackProblem
from fem.result import FEResult
from fem.settings import DEFAULT_SETTINGS, ConvergenceError, PathSettings, SolverSettings
from fem.solver import NewtonReport, NewtonSolver


@dataclass(frozen=True)
class Step:
    """One accepted step, as handed to a progress callback."""

    index: int
    phase: str
    w: float
    F: float
    iterations: int
    cuts: int
    increment: float


class LoadPath:
    """State of a stack along a displacement-controlled path (one object per run)."""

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
        self.records: list[dict[str, Any]] = []
        self.fields: dict[int, dict[str, np.ndarray]] = {}
        self.displacements: dict[int, np.ndarray] = {}
        self._energy = dict(work=0.0, pressure_work=0.0, dissipation=0.0)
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
        self._loaded: tuple[Any, ...] = ()  # the last unloading state with F > 0
        self._du_dw: np.ndarray | None = None  # the last step's du/dw, with a loading nose
        # the last two accepted steps: their increments [mm] and the law's states before them
        # (None: the vacuum step), from which the slip-rate predictor takes each pair's rate
        self._last_dw = 0.0
        self._before: Any = None
        self._earlier_dw = 0.0
        self._earlier: Any = None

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
        self._energy0 = (P.strain_energy(self.u), self._stored_energy(self.u, self.state))
        self._record("vacuum", rep, 0)
        self._keep()

    def advance(self, w_target: float, phase: str, until: Callable[[], bool] | None = None) -> None:
        """Move the load point to deflection ``w_target`` in adaptive increments, or until
        ``until()`` holds after an accepted step."""
        s = self.settings
        while not _reached(self.w, w_target):
            direction = float(np.sign(w_target - self.w))
            reversal = direction != self._direction
            cuts = 0
            while True:
                dw = min(self.increment, abs(w_target - self.w))
                w_try = self.w + direction * dw
                # a loading phase's last state is reversed from or stored: no front left behind
                final = phase == "load" and _reached(w_try, w_target)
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
        F_max = float(np.max(np.abs([r["F"] for r in self.records])))
        tol = 1e-4 * F_max if tol is None else tol
        # Masing: the unloading branch is the loading one scaled by two about the reversal, so
        # it sticks for twice the deflection the loading first slipped at
        self.increment = min(max(self.increment, s.initial_increment), 2.0 * self.onset_w)
        w_floor = -abs(self.records[-1]["w"]) - 1.0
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
        _, R_saved, _, w_saved, *_ = saved
        F_saved = self._load(saved[0], R_saved, w_saved)
        bracket = ZeroBracket(lo=self.w, F_lo=self.F, hi=w_saved, F_hi=F_saved)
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
                w_on, F_on = saved[3], self._load(saved[0], saved[1], saved[3])
                bracket = ZeroBracket(bracket.lo, bracket.F_lo, w_on, F_on)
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
        """The increment the curve asks for if the attempt is longer than it and than
        the chord floor (``_chord_floor``; then it is re-taken); None if its chord resolves
        the curve.

        Through the two last points of the attempt's branch and the attempt
        (``curve_resolution_increment``); a reversal's point begins the new branch. A step
        from an elastic state misses the curve by at most its load's departure from the
        elastic line (``elastic_departure_increment``), as points on that line give the
        parabola no curvature of the knee it ends in: for the first step after a reversal,
        which has no second point, the line of the elastic predictor
        (``NewtonReport.predicted_load``, with a driven dof); for an unloading step after one
        that stuck (``_stuck``), the branch's last chord (the predictor's load carries its
        own linearisation's error)."""
        s = self.settings
        recs = self.records
        if s.curve_tolerance <= 0 or dw <= self._chord_floor() or self._resume is not None:
            return None
        F = self._load(rep.u, rep.R, w)
        if reversal and not math.isnan(rep.predicted_load):
            F_elastic = -self.scale * rep.predicted_load
            return _longer(dw, elastic_departure_increment(dw, F, F_elastic, self._curve_error(F)))
        if len(recs) < 3:  # (the vacuum's point is no point of the loading branch)
            return None
        # (after a reversal with no driven dof, a loading nose, the two last points are the
        # other branch's: short steps rather than a missed knee)
        before = recs[-2:]
        if reversal and len(recs) >= 4 and abs(w - before[0]["w"]) <= 1e-6 * dw:
            # the step mirrors the last loading one: a parabola through two points at one
            # deflection is degenerate (it would pass any chord); take the point before
            before = [recs[-3], recs[-1]]
        needed = self._curve_increment(before, (w, F))
        if self._stuck():  # the branch's last chord is its elastic line
            (w0, F0), (w1, F1) = ((r["w"], r["F"]) for r in recs[-2:])
            F_elastic = F1 + (F1 - F0) / (w1 - w0) * (w - w1)
            departure = elastic_departure_increment(dw, F, F_elastic, self._curve_error(F))
            needed = min(needed, departure)
        return _longer(dw, needed)

    def _chord_floor(self) -> float:
        """The shortest step the curve control checks and re-takes: ``knee_floor`` at the
        first slip's deflection (before the first slip, none: ``onset_resolution``)."""
        return knee_floor(self.onset_w, self.settings)

    def _stuck(self) -> bool:
        """The last step unloaded and dissipated at most ``curve_tolerance`` of its work: it
        was elastic to the curve's tolerance, on a stack whose loading slipped, so that a
        reverse slip's knee lies ahead (an elastic stack's smooth unloading is the parabola's).
        On loading the first slip is located by the onset bisection."""
        recs = self.records
        if not self.onset_located or len(recs) < 2 or recs[-1]["phase"] != "unload":
            return False
        dissipated = abs(recs[-1]["dissipation"] - recs[-2]["dissipation"])
        return dissipated <= self.settings.curve_tolerance * abs(
            recs[-1]["work"] - recs[-2]["work"]
        )

    def _resolved_increment(self) -> float:
        """The longest next increment that keeps the curve resolved (``curve_tolerance``)."""
        s = self.settings
        recs = self.records
        if s.curve_tolerance <= 0 or len(recs) < 4 or recs[-2]["phase"] != recs[-1]["phase"]:
            return math.inf  # (recs[-3] may be the reversal the branch starts from)
        last = (recs[-1]["w"], recs[-1]["F"])
        return max(self._curve_increment(recs[-3:-1], last), s.min_increment)

    def _curve_increment(self, before: list[dict[str, Any]], last: tuple[float, float]) -> float:
        """``curve_resolution_increment`` through two recorded points and ``last`` (w, F), for
        an error of ``curve_tolerance`` x the largest |F| so far."""
        return curve_resolution_increment(
            [before[0]["w"], before[1]["w"], last[0]],
            [before[0]["F"], before[1]["F"], last[1]],
            self._curve_error(last[1]),
        )

    def _curve_error(self, F: float) -> float:
        """The error a chord may have: ``curve_tolerance`` x the largest |F| so far (and F)."""
        F_scale = max(max(abs(r["F"]) for r in self.records), abs(F))
        return self.settings.curve_tolerance * F_scale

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
        B = self.boundary
        self.problem.nose_descent = self.u_load0 + w_try  # a nose (if any) to w_try
        rep, self._trial_state = self._solve(
            self.state,
            B.all(),
            B.values(self.u_load0 - w_try),
            self._predictor(w_try, reversal),
            self._start(w_try),
            by_load=not tight,
        )
        return rep

    def _predictor(self, w_try: float, reversal: bool) -> Any | None:
        """The law's state for the step's predictor (``PathSettings.predictor``): elastic at a
        reversal; with "slip_rate", each pair's slip going on at its rate of the last step, in
        proportion to the increment (at most ``grow_factor`` x the last one), held stiffly
        where the rate was steady over the last two steps, and the pairs the stick/slip front
        is expected to reach held softly; with "tangent", or for the first
        step after the vacuum, None (the tangent of the accepted step)."""
        law, s = self.problem.law, self.settings
        if reversal:
            return law.predictor(self.state, None)
        if s.predictor == "tangent" or self._before is None:
            return None
        ratio = min((w_try - self.w) / self._last_dw, s.grow_factor)
        if ratio <= 0.0:  # back from the last step (a zero-load search from the reversal)
            return law.predictor(self.state, None)
        same_way = self._earlier is not None and self._earlier_dw * self._last_dw > 0.0
        trend = SlipTrend(
            self._before,
            ratio,
            s.slip_rate_stiffness,
            self._earlier if same_way else None,
            self._last_dw / self._earlier_dw if same_way else 1.0,
            s.steady_rate_tolerance,
            s.front_stiffness,
        )
        return law.predictor(self.state, trend)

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
        """Newton from the accepted step (or ``start``), then, for a law with multipliers,
        re-solves with them updated until ``augment`` finds them converged (Uzawa); the report
        counts every iteration. Not converged if a re-solve fails or ``max_augmentations`` do
        not suffice."""
        law = self.problem.law
        rep = self.solver.solve(
            self.u if start is None else start,
            state,
            dofs,
            values,
            predictor,
            load_dof=self.boundary.driven,
            by_load=by_load,
        )
        reports = [rep]
        while rep.converged and (updated := law.augment(rep.u, state)) is not None:
            if len(reports) > law.max_augmentations:
                rep = replace(rep, converged=False)
                break
            state = updated
            rep = self.solver.solve(rep.u, state, dofs, values, load_dof=self.boundary.driven)
            reports.append(rep)
        if len(reports) == 1:
            return rep, state
        return replace(
            rep,
            solves=len(reports),
            iterations=sum(r.iterations for r in reports),
            residuals=tuple(x for r in reports for x in r.residuals),
            status_changes=tuple(x for r in reports for x in r.status_changes),
        ), state

    def _accept(self, rep: NewtonReport, w: float, phase: str, cuts: int) -> None:
        P = self.problem
        du = rep.u - self.u
        fp = P.pressure_forces(rep.u)
        e = self._energy
        if P.nose is None:
            i = self._driven
            e["work"] += 0.5 * (self.R[i] + rep.R[i]) * du[i]
        else:  # the nose's force over its travel
            F_before, F_after = self._load(self.u, self.R, self.w), self._load(rep.u, rep.R, w)
            e["work"] += 0.5 * (F_before + F_after) * (w - self.w) / self.scale
            self._du_dw = (rep.u - self.u) / (w - self.w)
        e["pressure_work"] -= 0.5 * float(np.dot(self._fp + fp, du))
        new_state, diss = P.law.update(rep.u, self._trial_state)
        e["dissipation"] += diss
        self._earlier, self._earlier_dw = self._before, self._last_dw
        self._last_dw = w - self.w
        self.u, self.R, self._fp, self.w = rep.u, rep.R, fp, w
        old_state, self.state = self.state, new_state
        self._before = old_state
        self._record(phase, rep, cuts, old_state)
        self._keep()
        if phase == "unload" and self.F > 0:
            self._loaded = self._snapshot()  # the zero-load search's loaded end
        if self.progress is not None:
            r = self.records[-1]
            self.progress(
                Step(len(self.records) - 1, phase, w, r["F"], rep.iterations, cuts, self.increment)
            )

    def _snapshot(self) -> tuple[Any, ...]:
        """What ``_restore`` needs to return to the current accepted step."""
        return (
            self.u,
            self.R,
            self.state,
            self.w,
            dict(self._energy),
            self._fp,
            len(self.records),
            (self._before, self._last_dw, self._earlier, self._earlier_dw),
        )

    def _restore(self, saved: tuple[Any, ...]) -> None:
        self.u, self.R, self.state, self.w, energy, self._fp, n, steps = saved
        self._before, self._last_dw, self._earlier, self._earlier_dw = steps
        self._energy = dict(energy)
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

    def _stored_energy(self, u: np.ndarray, state: Any) -> float:
        """The springs of the interfaces, of a fixture and of a loading nose [N mm/mm]."""
        P = self.problem
        nose = 0.0 if P.nose is None else P.nose.stored_energy(u, P.nose_descent)
        return P.law.stored_energy(u, state) + nose

    def _record(self, phase: str, rep: NewtonReport, cuts: int, state: Any = None) -> None:
        P = self.problem
        # the stick/slip status of the step: evaluated with the history *before* it
        frac = self._slip_fractions(self.u, state if state is not None else self.state)
        if phase == "load" and np.max(frac, initial=0.0) >= self.settings.onset_fraction:
            if not self.onset_located:
                self.onset_w = self.w
            self.onset_located = True
        U_bulk = P.strain_energy(self.u) - self._energy0[0]
        U_int = self._stored_energy(self.u, self.state) - self._energy0[1]
        self.records.append(
            dict(
                w=self.w,
                F=self.F,
                phase=phase,
                iterations=rep.iterations,
                cuts=cuts,
                residual=rep.residuals[-1],
                rule=rep.rule,
                load_change=rep.load_change,
                residual_history=rep.residuals,
                status_changes=rep.status_changes,
                strain_energy=U_bulk,
                interface_energy=U_int,
                slip_fraction=frac,
                **self._energy,
            )
        )

    def _slip_fractions(self, u: np.ndarray, state: Any) -> np.ndarray:
        """Per interface, the share of its pairs between load point and support that slip."""
        P = self.problem
        resp = P.law.evaluate(u, state, tangent=False)
        slipping = resp.contact & ~resp.stick
        frac = np.zeros(self._n_interfaces)
        for k in range(self._n_interfaces):
            m = (P.pairs.interface == k) & self._span_mask
            frac[k] = float(np.mean(slipping[m])) if m.any() else 0.0
        return frac

    def _keep(self) -> None:
        if self.keep_every > 0 and (len(self.records) - 1) % self.keep_every == 0:
            self.store_fields()

    def store_fields(self) -> None:
        """Keep the interface fields and the displacement of the current step."""
        i = len(self.records) - 1
        self.fields[i] = self.problem.law.fields(self.u, self.state)
        self.displacements[i] = self.u.copy()

    def result(self, metadata: dict[str, Any] | None = None) -> FEResult:
        recs = self.records  # the first row is the vacuum step (w = 0, F = 0)
        c = self.scale

        def col(key: str, dtype: Any = float) -> np.ndarray:
            return np.array([r[key] for r in recs], dtype=dtype)

        meta = dict(metadata or {})
        meta.setdefault("wall_time", time.perf_counter() - self.t0)
        meta.setdefault("timings", self.solver.timings.as_dict())
        meta.setdefault("dofs", self.problem.n_dofs)
        meta.setdefault("pairs", self.problem.pairs.size)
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
            residual_history=tuple(r["residual_history"] for r in recs),
            status_changes=tuple(r["status_changes"] for r in recs),
            work=c * col("work"),
            pressure_work=c * col("pressure_work"),
            strain_energy=c * col("strain_energy"),
            interface_energy=c * col("interface_energy"),
            dissipation=c * col("dissipation"),
            slip_fraction=np.array([r["slip_fraction"] for r in recs]).reshape(len(recs), -1),
            fields=dict(self.fields),
            displacements=dict(self.displacements),
            metadata=meta,
            stack=self.problem.stack,
            pair_nodes=(self.problem.pairs.lower.copy(), self.problem.pairs.upper.copy()),
        )


@dataclass(frozen=True)
class ZeroBracket:
    """A bracket of the zero load on the unloading branch: F_lo < 0 at lo, F_hi > 0 at hi.

    Regula falsi with the Illinois rule: an end kept twice in a row has its load halved in the
    interpolation, which makes the plain method's one-sided creep (each creep a re-solve)
    superlinear.
    """

    lo: float
    F_lo: float
    hi: float
    F_hi: float
    kept: int = 0  # the end kept by the last update: +1 hi, -1 lo, 0 none yet

    def next_w(self) -> float:
        return self.lo + (self.hi - self.lo) * (0.0 - self.F_lo) / (self.F_hi - self.F_lo)

    def with_point(self, w: float, F: float) -> ZeroBracket:
        """The bracket after the load F at w (inside it)."""
        if F > 0:
            F_lo = 0.5 * self.F_lo if self.kept == -1 else self.F_lo
            return ZeroBracket(self.lo, F_lo, w, F, kept=-1)
        F_hi = 0.5 * self.F_hi if self.kept == 1 else self.F_hi
        return ZeroBracket(w, F, self.hi, F_hi, kept=1)


def _longer(dw: float, needed: float) -> float | None:
    """``needed`` if the step ``dw`` is longer than it (then it is re-taken), else None."""
    return needed if dw > needed else None


def _reached(w: float, target: float) -> bool:
    """``w`` is ``target`` to round-off."""
    return abs(target - w) <= 1e-12 * max(1.0, abs(target))


def curve_resolution_increment(w: Sequence[float], F: Sequence[float], error: float) -> float:
    """The increment h at which a chord misses a parabola through three points by ``error``.

    F'' ~ 2 (s2 - s1) / (w2 - w0) from the secant slopes s1, s2; a chord of length h misses a
    parabola by |F''| h^2 / 8 at its middle. Infinite for collinear points.
    """
    (w0, w1, w2), (F0, F1, F2) = w, F
    if not (w1 != w0 and w2 != w1 and w2 != w0):
        return math.inf
    curvature = abs(2.0 * ((F2 - F1) / (w2 - w1) - (F1 - F0) / (w1 - w0)) / (w2 - w0))
    if curvature == 0.0:
        return math.inf
    return math.sqrt(8.0 * error / curvature)


def elastic_departure_increment(dw: float, F: float, F_elastic: float, error: float) -> float:
    """The increment at which a step from an elastic state departs from its elastic
    predictor's load ``F_elastic`` by ``error``, the departure growing linearly in the step
    (past the knee it runs into; a chord from the elastic state misses a bilinear curve by at
    most the departure at the chord's end). Infinite when it departs by no more."""
    departure = abs(F - F_elastic)
    return math.inf if departure <= error else dw * error / departure


def knee_floor(w_onset: float, settings: PathSettings) -> float:
    """The shortest chord at a knee of a stack that first slips at ``w_onset``:
    ``onset_resolution``, or ``knee_resolution`` x ``w_onset`` where that is less (a stack that
    slips within microns has knees as narrow); ``onset_resolution`` for ``w_onset`` <= 0."""
    if not w_onset > 0:
        return settings.onset_resolution
    return min(settings.onset_resolution, settings.knee_resolution * w_onset)


def retake_increment(
    dw: float, needed: float, settings: PathSettings, floor: float | None = None
) -> float:
    """The increment a step of length ``dw`` whose chord misses the curve is re-taken with:
    0.9 x the ``needed`` one (over a long chord the knee's curvature is underestimated), at
    most half of ``dw`` (re-taking by halves alone costs a converged, discarded solve per
    halving), at least ``floor`` (default ``onset_resolution``)."""
    floor = settings.onset_resolution if floor is None else floor
    return max(min(dw / 2.0, 0.9 * needed), floor, settings.min_increment)


def next_increment(
    dw: float, planned: float, iterations: float, cuts: int, settings: PathSettings
) -> float:
    """The increment after an accepted step of length ``dw`` attempted with ``planned`` (longer
    when the phase's target cut the step short), whose Newton solves took ``iterations`` each
    (on average): halved after a hard step (more than ``hard_iterations``; not below
    ``onset_resolution`` by halving); else ``planned`` after a step the target cut short (its
    length says nothing of the next); else grown after an easy step (at most
    ``easy_iterations``, no cut); else ``dw``."""
    if iterations > settings.hard_iterations:
        return max(dw / 2.0, min(dw, settings.onset_resolution))
    if dw < planned:
        return planned
    if iterations <= settings.easy_iterations and cuts == 0:
        return grown_increment(dw, settings)
    return dw


def grown_increment(dw: float, settings: PathSettings) -> float:
    """The increment after an easy step of length ``dw``: x ``grow_factor``, capped."""
    return min(dw * settings.grow_factor, settings.max_increment)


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

    Interface fields and displacements are kept at each of ``field_deflections`` (loading,
    each in (0, w_max)), at ``w_max``, at the end of unloading and, with ``keep_every`` = k > 0,
    at every k-th converged step. ``friction``/``pressure`` override the specimen's values;
    ``configuration`` is the test fixture (default: the paper's three-point bending);
    ``lu_comm``: the ranks that share each LU, every one of them calling this with the same
    arguments. Raises ``ValueError`` on a bad path, ``ConvergenceError`` if a step cannot be
    converged.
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
