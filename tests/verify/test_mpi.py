"""`mpirun -n 2 layerjam verify`: the ranks share the cases, rank 0 writes one report."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

TINY = """
[case]
name = "{name}"
claim = "two layers, coarse: pre-slip stiffness"
suites = ["quick"]
[specimen]
n_layers = 2
span = 20.0
overhang = 2.0
pressure = {p}
[mesh]
element_length = 2.0
[solver]
w_max = 0.4
unload = false
initial_increment = 0.1
max_increment = 0.2
[[check]]
metric = "pre_slip_stiffness"
rtol = 0.02
"""


@pytest.mark.mpi
def test_two_ranks_share_the_suite(tmp_path, mpi_env):
    cases = tmp_path / "cases"
    cases.mkdir()
    for i, p in enumerate((0.0272, 0.0544)):  # w0 = 0.57 and 1.14 mm: no slip, quick
        (cases / f"c{i}.toml").write_text(TINY.format(name=f"tiny-{i}", p=p))
    out = tmp_path / "out"
    cmd = [
        "mpirun",
        "-n",
        "2",
        sys.executable,
        "-m",
        "verify.cli",
        "verify",
        "--cases-dir",
        str(cases),
        "--out",
        str(out),
        "--cache",
        str(tmp_path / "cache"),
    ]
    run = subprocess.run(
        cmd,
        env=mpi_env,
        capture_output=True,
        text=True,
        timeout=300,
        cwd=Path(__file__).resolve().parents[2],
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert "[0] [tiny-0] pass (" in run.stdout  # one line per case, no step lines
    assert "[1] [tiny-1] pass (" in run.stdout
    assert "step" not in run.stdout
    assert run.stdout.count("verdict: PASS: 2 cases - 2 passed, 0 with a known disagreement") == 1
    for i in range(2):
        assert (
            json.loads((out / "cases" / f"tiny-{i}" / "case.json").read_text())["status"] == "pass"
        )
    assert "Verdict: PASS" in (out / "summary.md").read_text()


@pytest.mark.mpi
def test_a_failure_on_rank_1_ends_the_job(tmp_path, mpi_env):
    """A Python-level failure on one rank (here: rank 1 cannot write its case's record, as its
    folder is a file) ends both ranks with a non-zero exit within seconds, not a deadlock.
    From stored curves (--use-reference --reference-dir): no solve."""

    import numpy as np

    from verify.cases.case_file import load_case
    from verify.compare.metrics import FECurve
    from verify.store.fe_store import save_fe

    cases, reference, out = tmp_path / "cases", tmp_path / "reference", tmp_path / "out"
    cases.mkdir()
    w = np.linspace(0.0, 0.4, 21)
    for i, p in enumerate((0.0272, 0.0544)):
        (cases / f"c{i}.toml").write_text(TINY.format(name=f"tiny-{i}", p=p))
        c = load_case(cases / f"c{i}.toml")
        prov = {"case": c.name, **c.inputs()}  # the entry's manifest: of this case and inputs
        save_fe(FECurve(w, 10.0 * w, np.zeros(w.size, bool)), reference / c.name, prov)
    (out / "cases").mkdir(parents=True)
    (out / "cases" / "tiny-1").write_text("in the way")  # rank 1's case folder
    cmd = [
        "mpirun",
        "-n",
        "2",
        sys.executable,
        "-m",
        "verify.cli",
        "verify",
        "--cases-dir",
        str(cases),
        "--out",
        str(out),
        "--use-reference",
        "--reference-dir",
        str(reference),
    ]
    run = subprocess.run(  # a deadlock shows as TimeoutExpired: no wall time asserted
        cmd,
        env=mpi_env,
        capture_output=True,
        text=True,
        timeout=60,
        cwd=Path(__file__).resolve().parents[2],
    )
    assert run.returncode != 0, run.stdout + run.stderr
    assert "rank 1 failed" in run.stderr, run.stderr
