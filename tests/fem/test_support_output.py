"""``layerjam solve --support roller``: the support's contact pressure and reaction in the run's
files at the kept steps (point supports write none: ``tests/fem/test_output.py``)."""

import argparse
import json

import numpy as np
import pandas as pd
import pytest

from fem import cli

MU = 0.3


@pytest.fixture(scope="module")
def roller_dir(tmp_path_factory):
    """2 layers on L = 20 mm on rollers of R = 5 mm with roller friction 0.3, to 0.2 mm."""
    out = tmp_path_factory.mktemp("rollers")
    parser = argparse.ArgumentParser()
    cli.add_arguments(parser)
    argv = ["--n-layers", "2", "--span", "20", "--overhang", "5", "--pressure", "0.0034"]
    argv += ["--w-max", "0.2", "--max-increment", "0.05", "--fields-at", "0.1", "--no-unload"]
    argv += ["--support", "roller", "--roller-radius", "5", "--roller-friction", str(MU)]
    assert cli.run(parser.parse_args([*argv, "--out", str(out), "--quiet"])) == 0
    return out


def test_the_support_files_are_written_at_the_kept_steps(roller_dir):
    from fem.fields import FIELD_COLUMNS, REACTION_COLUMNS, SUPPORT_COLUMNS

    kept = sorted(int(p.stem[11:]) for p in roller_dir.glob("fields_step*.csv"))
    support = sorted(int(p.stem[12:]) for p in roller_dir.glob("support_step*.csv"))
    assert support == kept and len(kept) == 2  # w = 0.1 (--fields-at) and w_max
    reaction = pd.read_csv(roller_dir / "support_reaction.csv")
    assert list(reaction.columns) == list(REACTION_COLUMNS)
    assert reaction["step"].tolist() == kept
    first = pd.read_csv(roller_dir / f"support_step{kept[0]:04d}.csv")
    assert list(first.columns) == list(SUPPORT_COLUMNS.values())  # every column with its unit
    # the interface fields keep their columns (the support's are not among them)
    fields = pd.read_csv(roller_dir / f"fields_step{kept[-1]:04d}.csv")
    assert list(fields.columns) == list(FIELD_COLUMNS.values())
    record = json.load(open(roller_dir / "run.json"))
    assert record["support"] == {"kind": "roller", "radius_mm": 5.0, "friction": MU}


def test_the_reaction_is_half_the_load_and_the_sum_of_the_nodal_forces(roller_dir):
    """One support carries F / 2 (the vacuum is self-equilibrated): Newton's residual is
    below 1e-6 of the load's scale, so 1e-5 of F holds."""
    reaction = pd.read_csv(roller_dir / "support_reaction.csv")
    curve = pd.read_csv(roller_dir / "curve.csv")
    loaded = reaction[reaction["w_mm"] > 0]
    assert len(loaded) == 2
    for _, r in loaded.iterrows():
        assert r["F_N"] == pytest.approx(curve["F_N"][int(r["step"])], rel=1e-12)
        assert r["reaction_y_N"] == pytest.approx(0.5 * r["F_N"], rel=1e-5)
        nodes = pd.read_csv(roller_dir / f"support_step{int(r['step']):04d}.csv")
        assert nodes["force_y_N"].sum() == pytest.approx(r["reaction_y_N"], rel=1e-9)
        assert nodes["force_x_N"].sum() == pytest.approx(r["reaction_x_N"], rel=1e-9, abs=1e-15)


def test_the_pressure_distribution_is_a_contact_patch_at_the_coulomb_limit(roller_dir):
    """Pressure >= 0, on a patch near x = L/2 whose resultant is the reaction; the friction
    on the rollers is at most mu t_N; the pressure centre is the load-weighted x."""
    reaction = pd.read_csv(roller_dir / "support_reaction.csv")
    r = reaction.iloc[-1]
    nodes = pd.read_csv(roller_dir / f"support_step{int(r['step']):04d}.csv")
    p = nodes["pressure_MPa"].to_numpy()
    assert np.all(p >= 0) and p.max() == pytest.approx(r["pressure_max_MPa"])
    on = p > 0
    assert 0 < on.sum() < len(p)
    assert np.all(np.abs(nodes["X_mm"][on] - 10.0) < 1.0)  # around the support x = L/2
    assert np.all(np.abs(nodes["friction_MPa"]) <= MU * p * (1 + 1e-9))
    width = 60.0  # the default specimen's b [mm]
    resultant = (p * nodes["tributary_length_mm"]).sum() * width
    assert resultant == pytest.approx(r["reaction_y_N"], rel=0.01)  # normal ~ vertical
    assert r["contact_length_mm"] == pytest.approx(nodes["tributary_length_mm"][on].sum())
    centre = (p * nodes["tributary_length_mm"] * nodes["x_mm"]).sum()
    centre /= (p * nodes["tributary_length_mm"]).sum()
    assert r["pressure_centre_x_mm"] == pytest.approx(centre)
