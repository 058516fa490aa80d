"""``fem.fixture_law.FixtureLaw``: the interface law's methods get their part of the state, the
fixture's history advances with it, and a state without new iterates stays the same object
(``StackProblem.residuals`` tells a converged state by identity)."""

import numpy as np

from fem.contact import SlipTrend
from fem.fixture_law import FixtureLaw, FixtureState, fixture_history
from fem.rollers import CircleContact, RigidCircle


class _Inner:
    """A stand-in interface law recording what it was given."""

    pairs = "pairs"
    friction = 0.4
    max_augmentations = 0

    def initial_state(self):
        return ("inner", 0)

    def converged(self, state):
        return state  # no iterates: the same object

    def start_iterate(self, u, state):
        return ("iterate", state)

    def advance_iterate(self, state, change, alpha):
        return (state, change, alpha)

    def iterate_correction(self, u, du, state):
        return ("change", state)

    def augment(self, u, state):
        return None

    def update(self, u, state):
        return ("inner", state[1] + 1), 2.0

    def stored_energy(self, u, state):
        return 1.5

    def evaluate(self, u, state, tangent=True):
        return ("evaluated", state, tangent)

    def predictor(self, state, trend):
        return ("predictor", state, trend)

    def iterate_residuals(self, u, state):
        return ("residuals", state)

    def fields(self, u, state):
        return {"state": state}


def _law():
    X = np.c_[np.linspace(-0.5, 0.5, 5), np.zeros(5)]
    contact = CircleContact(
        RigidCircle((0.0, -5.0), 5.0), np.arange(5), X, np.full(5, 0.25), 1e3, 0.0, 0.5, 1e3
    )
    return FixtureLaw(_Inner(), contact), contact


def test_every_method_gets_the_inner_part_and_the_history_travels():
    law, contact = _law()
    state = law.initial_state()
    assert state.inner == ("inner", 0) and np.allclose(state.fixture, contact.arc(contact.X))
    assert law.converged(state) is state  # identity kept
    it = law.start_iterate(None, state)
    assert it.inner == ("iterate", state.inner) and it.fixture is state.fixture
    assert law.iterate_correction(None, None, it) == ("change", it.inner)
    moved = law.advance_iterate(it, "c", 0.5)
    assert moved.inner == (it.inner, "c", 0.5) and moved.fixture is state.fixture
    assert law.evaluate(None, state, tangent=False) == ("evaluated", state.inner, False)
    ahead = law.predictor(state, SlipTrend(moved, 0.5, 0.1, it, 2.0, 0.1, 0.01))
    inner = ("predictor", state.inner, SlipTrend(moved.inner, 0.5, 0.1, it.inner, 2.0, 0.1, 0.01))
    assert ahead.inner == inner
    assert ahead.fixture is state.fixture
    no_earlier = law.predictor(state, SlipTrend(moved, 0.5)).inner
    assert no_earlier == ("predictor", state.inner, SlipTrend(moved.inner, 0.5))
    assert law.predictor(state, None).inner == ("predictor", state.inner, None)
    assert law.iterate_residuals(None, state) == ("residuals", state.inner)
    assert law.augment(None, state) is None
    assert (law.pairs, law.friction, law.max_augmentations) == ("pairs", 0.4, 0)
    assert fixture_history(state) is state.fixture and fixture_history("plain") is None


def test_update_advances_both_histories_and_adds_the_dissipation():
    law, contact = _law()
    state = law.initial_state()
    u = np.zeros(10)
    u[1::2] = -0.05  # pressed in
    u[0::2] = 0.05  # and slid past the Coulomb limit
    new, dissipated = law.update(u, state)
    assert isinstance(new, FixtureState) and new.inner == ("inner", 1)
    fixture, roller = contact.update(u, state.fixture)
    assert roller > 0 and dissipated == 2.0 + roller
    assert np.allclose(new.fixture, fixture) and not np.allclose(new.fixture, state.fixture)
    stored = law.stored_energy(u, new)
    assert stored == 1.5 + contact.stored_energy(u, new.fixture) and stored > 1.5


def test_fields_are_the_inner_laws_and_the_fixtures_under_the_support_prefix():
    """The interface law's fields unchanged, the fixture's contact (``CircleContact.fields``,
    its nodal forces and its reaction) under ``support_``, evaluated with the fixture's
    history."""
    from fem.fields import interface_fields, support_fields

    law, contact = _law()
    state = law.initial_state()
    u = np.zeros(10)
    u[1::2] = -0.05
    u[0::2] = 0.05  # slipping: the friction depends on the history
    fields = law.fields(u, state)
    assert interface_fields(fields) == {"state": state.inner}
    support = support_fields(fields)
    want = contact.fields(u, state.fixture)
    assert set(support) == {*want, "force_x", "force_y", "reaction"}
    for key, value in want.items():
        assert np.array_equal(support[key], value)
    assert np.allclose(support["reaction"], contact.reaction(u, state.fixture))
    assert np.allclose(support["force_y"].sum(), support["reaction"][1])
    assert np.any(support["traction"] != 0)  # the history was used
    assert np.allclose(support["traction"], contact.state(u, state.fixture).traction)
