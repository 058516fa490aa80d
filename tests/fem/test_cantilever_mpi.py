"""``mpirun -n 2 layerjam solve --configuration cantilever-...``: the ranks share each LU of the
cantilever's path, tip and uniform load, and give the one-process curve to the solver's
tolerance (``tests/tolerances.py``; the two LUs differ in round-off, so not bit for bit)."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from analytic.specimen import Specimen
from tests.tolerances import deflection_tolerance, force_tolerance, load_rule_tolerance

ROOT = Path(__file__).resolve().parents[2]
SPEC = Specimen(n_layers=4, span=40.0, overhang=0.0, pressure=0.0068, friction=0.55)
L_C = 20.0
# the uniform load's first slip, P_0 / (b L_c) = 2 mu p h n / (3 L_c) [MPa]
Q_SLIP = 2.0 * SPEC.friction * SPEC.pressure * SPEC.thickness * SPEC.n_layers / (3.0 * L_C)
SHEETS = ["--n-layers", "4", "--pressure", "0.0068", "--friction", "0.55", "--length", "20"]
LOADS = {
    "tip": ["--configuration", "cantilever-tip", "--w-max", "0.6", "--max-increment", "0.05"],
    "uniform": [
        "--configuration",
        "cantilever-uniform",
        "--q-max",
        f"{2.0 * Q_SLIP}",
        "--q-increment",
        f"{0.2 * Q_SLIP}",
    ],
}


def _run(command: list[str], env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    """``command`` from the project's root; it must succeed."""
    run = subprocess.run(command, env=env, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert run.returncode == 0, run.stdout + run.stderr
    return run


def _rows(folder: Path) -> list[dict[str, str]]:
    with open(folder / "curve.csv") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def _curve(rows: list[dict[str, str]]) -> np.ndarray:
    return np.array([[float(r["w_mm"]), float(r["F_N"])] for r in rows])


def _branches(curve: np.ndarray, x: int) -> tuple[np.ndarray, np.ndarray]:
    """(loading, unloading) rows of a (w, F) curve up to and from its peak of column ``x`` (w
    under the tip load, F under the uniform one), each sorted by that column."""
    k = int(np.argmax(curve[:, x]))
    loading, unloading = curve[: k + 1], curve[k:]
    return loading, unloading[np.argsort(unloading[:, x], kind="stable")]


def _tolerance(load: str, rules: set[str]) -> float:
    """The solver's tolerance of the path the runs solve, on their mesh: under the tip load
    ``force_tolerance`` [N] (the rtol and stalled rules; the load rule's is added at each
    load), under the uniform one ``deflection_tolerance`` [mm] for the ``rules`` that
    accepted the steps, with the tip compliance of the n free layers per unit width,
    4 L_c^3 / (n E_bar h^3)."""
    from fem.cantilever import Cantilever
    from fem.load_control import PressurePath
    from fem.path import LoadPath
    from meshes import Resolution, build_stack

    stack = build_stack(SPEC, Resolution(element_length=2.0))
    if load == "tip":
        path = LoadPath(stack, configuration=Cantilever(SPEC))
        return force_tolerance(path, replace(path.solver.settings, load_change=0.0))
    config = Cantilever(SPEC, "distributed")
    assert config.surface_load is not None and config.length == L_C
    path = PressurePath(stack, config, config.surface_load, config.tip_point)
    s = SPEC
    compliance = 4.0 * L_C**3 / (s.n_layers * s.plane_strain_modulus * s.thickness**3)
    return deflection_tolerance(path, compliance, rules)


@pytest.mark.mpi
@pytest.mark.parametrize("load", sorted(LOADS))
def test_the_cantilever_on_two_ranks_gives_the_one_process_curve(tmp_path, mpi_env, load):
    """The tip load is displacement-controlled (its F within the load rule's tolerance at each
    w, the curves read at each other's points); the uniform load is load-controlled (its w
    within ``deflection_tolerance`` at each load)."""
    solve = [sys.executable, "-m", "fem.cli", *SHEETS, "--element-length", "2", *LOADS[load]]
    _run([*solve, "--out", str(tmp_path / "one")], mpi_env)
    two = _run(["mpirun", "-n", "2", *solve, "--out", str(tmp_path / "two")], mpi_env)
    assert two.stdout.count("Newton iterations") == 1  # rank 0 alone reports
    for folder, ranks in (("one", 1), ("two", 2)):
        assert json.loads((tmp_path / folder / "run.json").read_text())["lu_ranks"] == ranks
    rows = {folder: _rows(tmp_path / folder) for folder in ("one", "two")}
    a, b = _curve(rows["one"]), _curve(rows["two"])
    assert a.shape[0] > 10 and b.shape[0] > 10
    x, y = (0, 1) if load == "tip" else (1, 0)  # the control, the reading
    tolerance = _tolerance(load, {r["rule"] for run in rows.values() for r in run})
    for one, other in ((a, b), (b, a)):
        for mine, theirs in zip(_branches(one, x), _branches(other, x), strict=True):
            got = np.interp(mine[:, x], theirs[:, x], theirs[:, y])
            allowed = np.full(mine.shape[0], tolerance)
            if load == "tip":  # either solve may stop by the load rule
                allowed += [load_rule_tolerance(F) for F in mine[:, 1]]
            assert np.all(np.abs(got - mine[:, y]) <= allowed)
    # a check, not a formality: the tolerance is far below the curve's own range
    assert tolerance < 1e-3 * np.abs(a[:, y]).max()
