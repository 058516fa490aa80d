"""What every load-unload path of a stack shares, whatever it controls.

A path applies the vacuum (``pressurise``), steps a control variable out and back
(``advance``) and hands back what it kept (``result``). ``CyclePath`` holds the state and the
steps common to them: the vacuum step, the acceptance of a converged step (its energies, the
law's history, the record, the kept fields, the progress callback) and the ``FEResult``. A
subclass supplies the control: the load point's deflection (``fem.path.LoadPath``) or a surface
pressure (``fem.load_control.PressurePath``): its Newton solves, how the load does work over a
step, and what w and F it reports.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
from mpi4py import MPI

from fem.configuration import Configuration
from fem.contact import ContactLawFactory
from fem.energy import Energies, stored_energy, vacuum_work
from fem.problem import StackProblem
from fem.records import Step, StepRecord
from fem.result import FEResult
from fem.settings import ConvergenceError, PathSettings, SolverSettings
from fem.solver import NewtonReport, NewtonSolver
from fem.step_record import slip_fractions, step_record
from fem.surface_load import SurfaceLoad
from fem.vacuum import Loading


class CyclePath:
    """State of a stack along a load-unload path (one object per run); a subclass controls it.

    Parameters
    ----------
    stack
        The ``meshes.StackMesh`` of the specimen.
    settings
        Contact law, Newton and path settings.
    loading
        The vacuum model (``fem.vacuum.Loading``).
    friction, pressure
        The Coulomb coefficient and the vacuum p [MPa] (None: the specimen's).
    progress
        Called with each accepted ``Step`` (None: silent).
    keep_every
        k > 0: also keep fields and displacement at every k-th converged step (0: no).
    lu_comm
        The ranks that share each LU, every one running this same path.
    law
        Builds the interface formulation; None: the one ``settings.contact.law`` names.
    configuration
        The test fixture; None: the paper's three-point bending.
    surface_load
        A pressure the path ramps (None: none).
    """

    def __init__(
        self,
        stack: Any,
        settings: SolverSettings,
        loading: Loading,
        friction: float | None,
        pressure: float | None,
        progress: Callable[[Step], None] | None,
        keep_every: int,
        lu_comm: MPI.Comm,
        law: ContactLawFactory | None = None,
        configuration: Configuration | None = None,
        surface_load: SurfaceLoad | None = None,
    ) -> None:
        self.t0 = time.perf_counter()
        self.keep_every = keep_every  # also keep fields and displacement every k-th step (0: no)
        self.settings: PathSettings = settings.path
        self.all_settings = settings
        self.problem = StackProblem(
            stack,
            settings,
            loading,
            friction,
            pressure,
            law=law,
            configuration=configuration,
            surface_load=surface_load,
        )
        P = self.problem
        self.solver = NewtonSolver(P, settings.newton, lu_comm)
        self.progress = progress
        self.scale = P.configuration.force_scale
        self.u = np.zeros(P.n_dofs)
        self.state = P.law.initial_state()
        self.records: list[StepRecord] = []
        self.fields: dict[int, dict[str, np.ndarray]] = {}
        self.displacements: dict[int, np.ndarray] = {}
        self.energies = Energies()
        self._fp = np.zeros(P.n_dofs)  # the vacuum's forces at u
        self._energy0 = (0.0, 0.0)  # strain and stored energy of the vacuum state
        self._span_mask = P.configuration.span_mask(P.pairs.X[:, 0])
        self._n_interfaces = stack.specimen.n_layers - 1
        self._direction = 1.0  # sign of the last accepted control increment

    # --- what the control supplies -------------------------------------------------------
    increment: float  # the next control increment

    @property
    def w(self) -> float:
        """The reported deflection [mm] at the current state."""
        raise NotImplementedError

    @property
    def F(self) -> float:
        """The reported load [N] at the current state."""
        raise NotImplementedError

    def _vacuum_solve(self) -> tuple[NewtonReport, Any]:
        """Newton for the vacuum alone, the load point free: (report, the law's trial)."""
        raise NotImplementedError

    def _take(self, rep: NewtonReport) -> None:
        """Make the vacuum solve's displacement (and what goes with it) the current state."""
        self.u = rep.u

    def _zero_deflection(self) -> None:
        """Take the pressurised state as the one w counts from."""
        raise NotImplementedError

    def _load_work(self, rep: NewtonReport, x: float, du: np.ndarray) -> float:
        """The load's work over the step to control value ``x``, per unit width [N mm/mm]."""
        raise NotImplementedError

    def _move_to(self, rep: NewtonReport, x: float) -> None:
        """Make ``rep`` and the control value ``x`` the current state (the law's history is
        moved on by ``_accept``)."""
        raise NotImplementedError

    def _noted(self, phase: str, slip_fraction: np.ndarray) -> None:
        """What the control keeps of a step before its record (nothing by default)."""

    def _accepted(self, phase: str) -> None:
        """What the control keeps of an accepted step after its record (nothing by default)."""

    def _own_metadata(self) -> dict[str, Any]:
        """The control's entries of the result's metadata."""
        return {}

    # --- the path ------------------------------------------------------------------------
    def pressurise(self) -> None:
        """Apply the vacuum with the load point free; the reference state of the test."""
        P = self.problem
        rep, state = self._vacuum_solve()
        if not rep.converged:
            raise ConvergenceError(
                f"vacuum step: no convergence in {rep.iterations} iterations "
                f"(residuals {rep.residuals[-3:]})"
            )
        self._take(rep)
        self.state, _ = P.law.update(self.u, state)
        self._zero_deflection()
        self._fp = P.pressure_forces(self.u)
        self._energy0 = (P.strain_energy(self.u), stored_energy(P, self.u, self.state))
        self._record("vacuum", rep, 0)
        self._keep()

    def _accept(self, rep: NewtonReport, trial: Any, x: float, phase: str, cuts: int) -> None:
        """Make the converged attempt ``rep`` to control value ``x`` the accepted step:
        energies, the law's history (from its ``trial``), the record, kept fields and the
        progress callback."""
        P = self.problem
        du = rep.u - self.u
        fp = P.pressure_forces(rep.u)
        work = self._load_work(rep, x, du)
        pressure_work = vacuum_work(self._fp, fp, du)
        new_state, diss = P.law.update(rep.u, trial)
        self.energies = self.energies.after_step(work, pressure_work, diss)
        self._move_to(rep, x)
        self._fp = fp
        old_state, self.state = self.state, new_state
        self._record(phase, rep, cuts, old_state)
        self._keep()
        self._accepted(phase)
        if self.progress is not None:
            self.progress(self._step(phase, rep, cuts))

    def _step(self, phase: str, rep: NewtonReport, cuts: int) -> Step:
        """The last record as the progress callback gets it."""
        r = self.records[-1]
        return Step(len(self.records) - 1, phase, r.w, r.F, rep.iterations, cuts, self.increment)

    def _record(self, phase: str, rep: NewtonReport, cuts: int, state: Any = None) -> None:
        """Record the current state; its stick/slip status is evaluated with the history
        before the step (``state``; None: the current one)."""
        P = self.problem
        frac = self._slip_fractions(self.u, state if state is not None else self.state)
        self._noted(phase, frac)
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
        """Per interface, the share of its pairs in the configuration's span that slip."""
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
        ``metadata`` and the run's wall time, timings, sizes and the control's own entries.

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
        for key, value in self._own_metadata().items():
            meta.setdefault(key, value)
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
