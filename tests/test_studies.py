"""Cross-case studies (Fig. 4b-f, 5a, 6): the ``sweep`` key, the grouping, tables, plots, report.

Fast: the FE side is the stored reference data (``reference/<case>/``), no solve.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from verify.cases import CaseError, load_case, load_suite

CASES_DIR = Path(__file__).resolve().parent.parent / "cases"

CASE = """
[case]
name = "x"
claim = "a claim"
suites = ["paper"]
{sweep}

[specimen]
preset = "paper-n20"

[solver]
w_max = 8.0

[[check]]
metric = "pre_slip_stiffness"
rtol = 0.01
"""


def test_sweep_key_is_not_an_fe_input(tmp_path):
    """Adding ``sweep`` leaves the FE cache key (hash of the FE inputs) unchanged."""
    plain, swept = tmp_path / "plain.toml", tmp_path / "swept.toml"
    plain.write_text(CASE.format(sweep=""))
    swept.write_text(CASE.format(sweep='sweep = "pressure"'))
    a, b = load_case(plain), load_case(swept)
    assert a.sweep is None and b.sweep == "pressure"
    assert a.key() == b.key()
    # the key of fig4b-n20 as it was before the sweep key existed (its cached FE stays valid)
    case = load_case(CASES_DIR / "fig4b-n20.toml")
    assert case.sweep == "n_layers"
    assert case.key() == "9f117c8a74b8ac0f"


def test_unknown_sweep_field_is_rejected(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text(CASE.format(sweep='sweep = "thickness"'))
    with pytest.raises(CaseError, match=r"bad\.toml.*sweep.*thickness"):
        load_case(p)


def test_paper_cases_declare_their_sweep():
    sweeps = {c.name: c.sweep for c in load_suite("paper")}
    assert {n for n, s in sweeps.items() if s == "n_layers"} == {
        f"fig4b-n{n}" for n in (8, 12, 16, 20)
    }
    assert {n for n, s in sweeps.items() if s == "pressure"} == {"fig4c-n20-p24", "fig4c-n20-p48"}
    assert sum(s == "friction" for s in sweeps.values()) == 4
    assert sum(s == "overhang" for s in sweeps.values()) == 5
    assert all(c.sweep is None for c in load_suite("quick"))
