"""The interface law and a frictional fixture's history as one ``ContactLaw`` for the path.

``LoadPath`` advances one history (``law.update`` on converged steps) and hands it to the
problem; a fixture with friction (``fem.rollers.CircleContact``) has its own (the arc position
each node sticks at). ``FixtureLaw`` carries both in a ``FixtureState``: every method of the
interface law gets its own part, ``update`` also advances the fixture's (and adds its
dissipation), ``stored_energy`` adds the fixture's springs. ``StackProblem`` reads the fixture's
part to add its residual and tangent. Newton's local iterates are the interface law's alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fem.contact import ContactLaw, InterfaceResponse, SlipTrend
from fem.interface import NodePairs
from fem.rollers import CircleContact


@dataclass(frozen=True)
class FixtureState:
    """The interface law's state (with Newton's iterates, if any) and the fixture's history."""

    inner: Any
    fixture: np.ndarray | None


def fixture_history(state: Any) -> np.ndarray | None:
    """The fixture's history in a state (None: not a ``FixtureState``)."""
    return state.fixture if isinstance(state, FixtureState) else None


class FixtureLaw:
    """``ContactLaw`` of the interface law ``inner`` plus the history of ``contact``."""

    def __init__(self, inner: ContactLaw, contact: CircleContact) -> None:
        self.inner = inner
        self.contact = contact

    def _with(self, state: FixtureState, inner: Any) -> FixtureState:
        return state if inner is state.inner else FixtureState(inner, state.fixture)

    @property
    def pairs(self) -> NodePairs:
        return self.inner.pairs

    @property
    def friction(self) -> float:
        return self.inner.friction

    @property
    def max_augmentations(self) -> int:
        return self.inner.max_augmentations

    def initial_state(self) -> FixtureState:
        return FixtureState(self.inner.initial_state(), self.contact.initial_history())

    def evaluate(
        self, u: np.ndarray, state: FixtureState, tangent: bool = True
    ) -> InterfaceResponse:
        return self.inner.evaluate(u, state.inner, tangent=tangent)

    def predictor(self, state: FixtureState, trend: SlipTrend | None) -> FixtureState:
        inner = None if trend is None else trend.histories(lambda s: s.inner)
        return FixtureState(self.inner.predictor(state.inner, inner), state.fixture)

    def start_iterate(self, u: np.ndarray, state: FixtureState) -> FixtureState:
        return self._with(state, self.inner.start_iterate(u, state.inner))

    def iterate_correction(self, u: np.ndarray, du: np.ndarray, state: FixtureState) -> Any:
        return self.inner.iterate_correction(u, du, state.inner)

    def iterate_residuals(
        self, u: np.ndarray, state: FixtureState
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.inner.iterate_residuals(u, state.inner)

    def advance_iterate(self, state: FixtureState, change: Any, alpha: float) -> FixtureState:
        return self._with(state, self.inner.advance_iterate(state.inner, change, alpha))

    def converged(self, state: FixtureState) -> FixtureState:
        return self._with(state, self.inner.converged(state.inner))

    def augment(self, u: np.ndarray, state: FixtureState) -> FixtureState | None:
        updated = self.inner.augment(u, state.inner)
        return None if updated is None else FixtureState(updated, state.fixture)

    def update(self, u: np.ndarray, state: FixtureState) -> tuple[FixtureState, float]:
        inner, dissipated = self.inner.update(u, state.inner)
        fixture, more = self.contact.update(u, state.fixture)
        return FixtureState(inner, fixture), dissipated + more

    def stored_energy(self, u: np.ndarray, state: FixtureState) -> float:
        springs = self.contact.stored_energy(u, state.fixture)
        return self.inner.stored_energy(u, state.inner) + springs

    def fields(self, u: np.ndarray, state: FixtureState) -> dict[str, np.ndarray]:
        """The interface law's per-pair fields and the fixture's contact along the face
        (``support_fields``, under ``fem.fields.SUPPORT_PREFIX``)."""
        return {**self.inner.fields(u, state.inner), **support_fields(self.contact, u, state)}


def support_fields(
    contact: CircleContact, u: np.ndarray, state: FixtureState
) -> dict[str, np.ndarray]:
    """The fixture's contact per node sorted by x (``CircleContact.fields``) with the forces
    on the stack [N/mm of width], and ``reaction`` (x, y) [N/mm], each key prefixed
    ``support_`` (``fem.fields.SUPPORT_PREFIX``)."""
    history = state.fixture
    out = contact.fields(u, history)
    order = np.argsort(contact.X[:, 0], kind="stable")
    forces = contact.forces(u, history)[order]
    out |= {"force_x": forces[:, 0], "force_y": forces[:, 1]}
    out["reaction"] = contact.reaction(u, history)
    return {f"support_{k}": np.asarray(v) for k, v in out.items()}
