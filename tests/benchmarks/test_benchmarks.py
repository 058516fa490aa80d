"""The benchmark scripts keep running, and the figures they derive are what they say."""

from __future__ import annotations

import csv
import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_slipped_interfaces_count_the_slips_of_loading_over_half_the_length():
    bench = _load("fem_benchmark")
    phase = np.array(["vacuum", "load", "load", "unload"])
    frac = np.array(
        [
            [0.0, 0.0, 0.0, 0.0],
            [0.2, 0.1, 0.5, 0.0],
            [0.6, 0.4, 0.3, 0.0],
            [0.1, 0.9, 0.0, 1.0],  # unloading: reverse slip is not a loading event
        ]
    )
    assert bench.slipped_interfaces(frac, phase) == 2  # interfaces 0 (0.6) and 2 (0.5)
    assert bench.slipped_interfaces(frac, phase, share=0.55) == 1


def test_scaling_fits_the_exponents_of_power_laws():
    bench = _load("fem_benchmark")
    rows = [
        {
            "n": n,
            "curve_s": 3.0 * n**2.5,
            "s_per_it": 0.01 * n**1.25,
            "dofs": 1000 * n,
            "its_all": 7 * n**1.25,
            "slipped": 0.5 * n**1.75,
        }
        for n in (12, 16, 20)
    ]
    text = bench.scaling(rows, events=True)
    assert "curve 2.50, per iteration 1.25, dofs 1.00, iterations 1.25" in text
    assert text.endswith("slipped interfaces 1.75")
    assert "slipped" not in bench.scaling(rows)


def test_the_fe_benchmark_runs_and_prints_a_row_per_stack(tmp_path):
    table = tmp_path / "bench.csv"
    run = subprocess.run(
        [sys.executable, str(BENCHMARKS / "fem_benchmark.py"), "--n", "2", "--w-max", "0.5"]
        + ["--element-length", "5", "--csv", str(table)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=BENCHMARKS.parent,
    )
    assert run.returncode == 0, run.stderr
    rows = [line.split() for line in run.stdout.splitlines() if line.split()[:1] == ["2"]]
    assert len(rows) == 1
    assert int(rows[0][-1]) == 0  # two layers, 0.5 mm: no slip
    assert float(rows[0][13]) > 0  # F_max
    with table.open() as f:
        records = list(csv.DictReader(f))
    assert len(records) == 1
    assert int(records[0]["n"]) == 2 and int(records[0]["slipped"]) == 0
    assert abs(float(records[0]["F_max"]) - float(rows[0][13])) <= 5e-5  # printed to 1e-4
