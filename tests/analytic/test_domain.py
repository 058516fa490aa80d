"""The model's domain (analytic.domain): each bound refused or warned of, where it applies."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from analytic import domain
from analytic.domain import CASE, FE, MODEL, check_domain, warning_line
from analytic.specimen import PRESETS, Specimen, SpecimenError

PAPER = Specimen()


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_the_papers_specimens_lie_inside_without_a_warning(name):
    for whose in (MODEL, FE, CASE):
        assert check_domain(PRESETS[name], 8.0, whose=whose) == ()


def test_every_case_file_loads_inside_the_domain():
    """Case files are checked strictly (CASE): every stored case still loads."""
    from verify.cases.case_file import CASES_DIR, load_case

    for path in sorted(Path(CASES_DIR).glob("*.toml")):
        load_case(path)


@pytest.mark.parametrize(
    ("changes", "names"),
    [
        ({"thickness": 1e6}, "--span / --n-layers / --thickness"),  # first slip 6e7 N
        ({"span": 1e-6}, "--span / --n-layers / --thickness"),  # K = 3.3e24 N/mm
        ({"n_layers": 300}, "--n-layers"),  # L/(n h) = 3.3
        ({"pressure": 0.2}, "--pressure"),  # two atmospheres
        ({"youngs_modulus": 1e-6}, "--pressure / --youngs-modulus: p/E"),
        ({"youngs_modulus": 2e6}, "--youngs-modulus"),
        ({"friction": 6.0}, "--friction"),
    ],
)
def test_outside_the_model_is_refused_naming_the_parameters(changes, names):
    with pytest.raises(SpecimenError, match=re.escape(names)):
        check_domain(PAPER.with_(**changes), 8.0)


def test_the_fe_runs_a_deep_beam_with_a_warning_the_model_refuses():
    deep = PAPER.with_(span=6.0, overhang=2.0)  # L/(n h) = 3
    with pytest.raises(SpecimenError, match="below the model's 4"):
        check_domain(deep, 0.5, whose=MODEL)
    (warned,) = check_domain(deep, 0.5, whose=FE)
    assert "L/(n h) = 3 < 4" in warned and "the FE does" in warned
    with pytest.raises(SpecimenError, match="below the FE's 1"):
        check_domain(PAPER.with_(span=1.5, overhang=1.0), 0.5, whose=FE)


def test_a_large_deflection_is_warned_of_and_refused_for_a_case():
    (model,) = check_domain(PAPER, 20.0, whose=MODEL)
    (fe,) = check_domain(PAPER, 20.0, whose=FE)
    assert "w_max/L = 0.2 > 0.1" in model and "the FE applies" in fe
    with pytest.raises(SpecimenError, match=r"\[solver\] w_max: w_max/L = 0.2"):
        check_domain(PAPER, 20.0, whose=CASE, deflection="[solver] w_max")
    assert check_domain(PAPER, domain.MAX_DEFLECTION_RATIO * PAPER.span) == ()  # the bound in


def test_the_bending_strain_of_thick_sheets_is_warned_of():
    thick = Specimen(n_layers=1, thickness=10.0)  # 6 h w / L^2 = 0.048 at 8 mm
    (warned,) = check_domain(thick, 8.0)
    assert "6 h w_max/L^2 = 0.048 > 0.02" in warned
    line = warning_line("analytic", check_domain(thick, 20.0))
    assert line is not None and line.count("\n") == 0 and line.count("; ") == 1


def test_the_domain_is_in_the_help_of_each_command():
    from verify.cli.dispatch import build_parser

    for command in ("analytic", "solve", "mesh"):
        parser = build_parser(only=[command])
        sub = next(a for a in parser._actions if a.dest == "command")
        text = " ".join(sub.choices[command].format_help().split())
        assert "L/(n h) >= 4" in text and "p/E <= 0.01" in text, command
        assert "also >= 1e-08" in text, command


def test_the_analytic_command_warns_in_one_line_and_runs(tmp_path, capsys):
    from verify.cli import main

    assert main(["analytic", "--w-max", "20", "--no-plot", "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert err.startswith("layerjam analytic: warning: w_max/L = 0.2") and err.count("\n") == 1
    assert (tmp_path / "o" / "curve.csv").is_file()


@pytest.mark.parametrize("pressure", [0.0, 1e-7, 1.6e-5])
def test_the_fe_needs_a_vacuum_the_model_does_not(pressure):
    """p = 0 (and p/E below 1e-8) ends the FE in "no convergence": refused for solve, mesh and
    case files, naming --pressure and the floor; the model takes it (an unjammed stack)."""
    spec = Specimen(pressure=pressure)
    assert check_domain(spec, 2.0, whose=MODEL) == ()
    for whose in (FE, CASE):
        with pytest.raises(SpecimenError, match=r"^--pressure: p/E = .*below the FE's 1e-08"):
            check_domain(spec, 2.0, whose=whose)
    assert check_domain(Specimen(pressure=1.8e-5), 2.0, whose=FE) == ()


def test_solve_refuses_no_vacuum_before_any_work(tmp_path):
    """``solve --pressure 0`` used to end in exit 3 "no convergence" at the first load step; it
    is refused at input, one line, and writes nothing."""
    import subprocess
    import sys

    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "verify.cli", "solve", "--pressure", "0", "--out", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "--pressure: p/E = 0, below the FE's" in lines[0], proc.stderr
    assert not out.exists()
