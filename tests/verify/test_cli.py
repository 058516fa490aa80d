"""The `layerjam` command line: analytic subcommand outputs, help, and bad input."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from analytic import Specimen, loading_curve
from verify.cli.dispatch import build_parser, main


def _read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k != "interfaces"}


def test_analytic_writes_table_curves_and_plot(tmp_path, capsys):
    rc = main(["analytic", "--preset", "paper-n12", "--w-max", "8", "--out", str(tmp_path)])
    assert rc == 0
    out = capsys.readouterr().out
    assert "clamped after first slip" in out and "simply supported" in out
    assert "FINDING: Eq. 14" in out
    curve = _read_csv(tmp_path / "curve.csv")
    expected = loading_curve(Specimen(n_layers=12), "clamped")(curve["w_mm"])
    assert curve["F_clamped_N"] == pytest.approx(expected)
    events = _read_csv(tmp_path / "events_simply_supported.csv")
    assert events["index"].tolist() == list(range(6))
    cycle = _read_csv(tmp_path / "cycle_clamped.csv")
    assert cycle["F_N"][0] == 0 and cycle["F_N"][-1] == 0 and cycle["unloading"].max() == 1
    assert (tmp_path / "curve.png").stat().st_size > 10_000


def test_overrides_and_odd_n(tmp_path, capsys):
    rc = main(
        ["analytic", "--n-layers", "7", "--pressure", "0.024", "--out", str(tmp_path), "--no-plot"]
    )
    assert rc == 0
    out = capsys.readouterr().out
    assert "n_layers=7" in out and "pressure=0.024" in out
    assert "not applicable" in out
    assert not (tmp_path / "curve.png").exists()


@pytest.mark.parametrize(
    ("option", "value", "name"),
    [
        ("--thickness", "-0.1", "thickness"),
        ("--n-layers", "0", "n_layers"),
        ("--friction", "-1", "friction"),
    ],
)
def test_bad_input_names_the_parameter(tmp_path, capsys, option, value, name):
    rc = main(["analytic", option, value, "--out", str(tmp_path)])
    assert rc == 2
    assert name in capsys.readouterr().err
    assert not (tmp_path / "curve.csv").exists()


def test_help_documents_units():
    text = build_parser()._subparsers._group_actions[0].choices["analytic"].format_help()
    for unit in ("[mm]", "[MPa]", "w-max"):
        assert unit in text


def test_study_and_design(tmp_path, capsys):
    rc = main(
        [
            "analytic",
            "--study",
            "pressure=0.024,0.048,0.068",
            "--thickness-budget",
            "10",
            "--out",
            str(tmp_path),
            "--no-plot",
        ]
    )
    assert rc == 0
    out = capsys.readouterr().out
    assert "n = 100, stiffness ratio 1e+04" in out
    study = _read_csv(tmp_path / "study.csv")
    assert study["pressure_kPa"].tolist() == [24, 48, 68]
    assert (study["energy_clamped_Nmm"] > 0).all() and (study["first_slip_load_N"] > 0).all()
    assert "pressure" not in study
    assert "pressure_kPa,first_slip_load_N," in (tmp_path / "study.csv").read_text()
    assert main(["analytic", "--study", "colour=1,2", "--out", str(tmp_path)]) == 2
    assert "--study" in capsys.readouterr().err


# --- the specimen options: one table for every command ---------------------------------------


def _subparser(name):
    return build_parser()._subparsers._group_actions[0].choices[name]


def _actions(parser):
    return {a.dest: a for a in parser._actions}


def test_the_option_table_covers_every_specimen_field():
    from dataclasses import fields

    from analytic.specimen_options import OPTIONS

    assert [o.field for o in OPTIONS] == [f.name for f in fields(Specimen)]
    assert all("[" in o.help for o in OPTIONS if o.kind is float)  # units ([-]: none)


@pytest.mark.parametrize(
    ("command", "preset", "taken"),
    [
        ("analytic", "paper-n20", None),
        ("solve", None, None),  # no preset: Specimen(), the paper's n = 20 specimen
        ("mesh", "paper-n20", ("n_layers", "thickness", "span", "overhang")),
    ],
)
def test_every_command_takes_its_specimen_options_from_the_table(command, preset, taken):
    from analytic.specimen_options import OPTIONS

    actions = _actions(_subparser(command))
    assert actions["preset"].default == preset
    for option in OPTIONS:
        if taken is not None and option.field not in taken:
            assert option.field not in actions
            continue
        action = actions[option.field]
        assert action.option_strings == [option.flag]
        assert action.type is option.kind and action.help == option.help
        assert action.default is None


def test_specimen_from_args_applies_the_overrides_to_the_preset():
    import argparse

    from analytic.specimen import preset
    from analytic.specimen_options import add_specimen_arguments, specimen_from_args

    parser = argparse.ArgumentParser()
    add_specimen_arguments(parser, default=None, fields=("n_layers", "span"))
    assert specimen_from_args(parser.parse_args([])) == Specimen()
    args = parser.parse_args(["--preset", "paper-mu0.3", "--n-layers", "6", "--span", "50"])
    assert specimen_from_args(args) == preset("paper-mu0.3").with_(n_layers=6, span=50.0)
    with pytest.raises(SystemExit):
        parser.parse_args(["--pressure", "0.01"])  # not one of this parser's fields
