"""Increment control of the load path (pure logic, no FE solve)."""

import pytest

from fem.path import grown_increment
from fem.settings import SolverSettings

S = SolverSettings(grow_factor=2.0, max_increment=0.5, retry_after=4, ceiling_fraction=0.75)


def test_grows_by_the_factor_up_to_the_maximum():
    assert grown_increment(0.1, S, None, 1) == (pytest.approx(0.2), None)
    assert grown_increment(0.4, S, None, 1) == (pytest.approx(0.5), None)


def test_stays_below_an_increment_that_failed():
    # 0.5 failed, 0.25 converged: the next try is 0.375, not 0.5 again
    inc, ceiling = grown_increment(0.25, S, 0.5, 1)
    assert inc == pytest.approx(0.375) and ceiling == 0.5
    # never shrinks because of the ceiling
    inc, _ = grown_increment(0.45, S, 0.5, 2)
    assert inc == pytest.approx(0.45)
    # far below the ceiling: plain growth
    inc, _ = grown_increment(0.05, S, 0.5, 2)
    assert inc == pytest.approx(0.1)


def test_the_ceiling_is_forgotten_after_retry_after_easy_steps():
    assert grown_increment(0.25, S, 0.5, 4)[1] == 0.5
    inc, ceiling = grown_increment(0.25, S, 0.5, 5)
    assert ceiling is None and inc == pytest.approx(0.5)


def test_retry_after_zero_is_the_old_rule_and_the_default():
    old = S.with_(retry_after=0)
    assert grown_increment(0.25, old, 0.5, 1) == (pytest.approx(0.5), None)
    assert SolverSettings().retry_after == 0
