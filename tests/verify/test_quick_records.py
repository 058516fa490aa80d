"""The quick suite's FE records: every step accepted within the documented tolerance."""

from __future__ import annotations

import json

import pytest

from verify.cases import load_suite
from verify.fe_runner import solve_case

QUICK = load_suite("quick")


@pytest.fixture(scope="module", params=QUICK, ids=[c.name for c in QUICK])
def quick_run(request, tmp_path_factory):
    case = request.param
    work = tmp_path_factory.mktemp(case.name)
    solve_case(case, work, progress=lambda _: None)
    return case, json.loads((work / "fe" / "run.json").read_text())


def test_every_step_was_accepted_within_the_documented_tolerance(quick_run):
    """``rtol``: |R_free| <= rtol x scale; ``stalled``: <= 100 rtol with a vanishing correction
    (``fem.solver.NewtonSolver.solve``, README "What is checked")."""
    case, run = quick_run
    rtol = case.settings.newton.rtol
    limit = {"rtol": rtol, "stalled": 100 * rtol}
    steps = run["steps"]
    assert len(steps["rule"]) == len(steps["residual"]) == steps["n"] > 3
    for i, (rule, residual) in enumerate(zip(steps["rule"], steps["residual"], strict=True)):
        assert rule in limit, (case.name, i, rule)
        assert 0.0 <= residual <= limit[rule], (case.name, i, rule, residual)
