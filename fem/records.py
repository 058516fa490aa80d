"""What a load path keeps of each step: ``StepRecord``, the ``Step`` a progress callback
gets and ``FinalSteps``, which shows each step once. Pure Python: ``fem.curve_control`` reads
the records without a mesh."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class StepRecord:
    """One accepted step of the half model (forces per unit width but ``F``).

    ``F`` is the reported load [N] (``LoadPath.F``); the energies are the half model's per unit
    width [N mm/mm]: ``strain_energy`` and ``interface_energy`` relative to the vacuum state,
    ``work``, ``pressure_work`` and ``dissipation`` cumulated from it (``fem.energy``).
    """

    w: float  # deflection of the load point [mm]
    F: float
    phase: str  # "vacuum", "load" or "unload"
    iterations: int  # Newton iterations of the accepted attempt (every Uzawa re-solve's)
    cuts: int  # increment halvings after failed solves before it was accepted
    residual: float  # the last relative residual
    rule: str  # what accepted it: "rtol", "stalled" or "load" (``fem.solver``)
    load_change: float  # |dF| / |F| over the last iteration (nan: not evaluated)
    residual_history: tuple[float, ...]
    status_changes: tuple[int, ...]
    strain_energy: float
    interface_energy: float
    slip_fraction: np.ndarray  # per interface, the share of its span's pairs that slip
    work: float
    pressure_work: float
    dissipation: float


@dataclass(frozen=True)
class Step:
    """One accepted step, as handed to a progress callback."""

    index: int  # its row in curve.csv
    phase: str
    w: float  # the reported deflection [mm]
    F: float  # the reported load [N]
    iterations: int
    cuts: int
    increment: float  # the next increment of the control variable [mm, or MPa under q]
    q: float | None = None  # the surface pressure under load control [MPa] (None: w controls)


class FinalSteps:
    """Hands each accepted step to ``show`` once, when it is the path's for good.

    The zero-load search (``fem.path.LoadPath.unload_to_zero_force``) returns to the last
    unloading step with F > 0 and re-takes the steps after it under their indices: an
    unloading step with F <= 0 is held until the next step, and handed to ``discarded``
    instead if that one re-takes its index. Every other step is handed on at once (no search
    returns before a step with F > 0). ``finish()`` hands on the step still held.
    """

    def __init__(
        self, show: Callable[[Step], None], discarded: Callable[[Step], None] | None = None
    ) -> None:
        self.show, self.discard = show, discarded
        self.held: Step | None = None
        self.n_shown = 0
        self.n_discarded = 0

    def __call__(self, step: Step) -> None:
        if self.held is not None:
            if step.index <= self.held.index:  # re-taken: the held step is not the path's
                self.n_discarded += 1
                if self.discard is not None:
                    self.discard(self.held)
                self.held = None
            else:
                self.finish()
        if step.phase == "unload" and step.F <= 0.0:
            self.held = step
        else:
            self._show(step)

    def finish(self) -> None:
        if self.held is not None:
            self._show(self.held)
            self.held = None

    def _show(self, step: Step) -> None:
        self.n_shown += 1
        self.show(step)
