"""Outputs of a run (CSV, JSON, XDMF, ParaView series, images) and ``layerjam solve``."""

import argparse
import contextlib
import csv
import gzip
import io
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

from fem import cli


def solve_args(out: Path, *more: str) -> argparse.Namespace:
    """``layerjam solve`` of a 2-layer stack to w = 0.2 mm, fields at 0.1 mm, with images."""
    parser = argparse.ArgumentParser()
    cli.add_arguments(parser)
    return parser.parse_args(
        [
            "--n-layers",
            "2",
            "--span",
            "20",
            "--overhang",
            "5",
            "--pressure",
            "0.0034",
            "--w-max",
            "0.2",
            "--max-increment",
            "0.05",
            "--fields-at",
            "0.1",
            "--out",
            str(out),
            "--images",
            *more,
        ]
    )


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("solve")
    args = solve_args(out, "--every", "2")
    console = io.StringIO()
    with contextlib.redirect_stdout(console):
        assert cli.run(args) == 0
    (out / "console.txt").write_text(console.getvalue())  # not a run's file: kept by the test
    return out


def _kept_steps(run_dir) -> list[int]:
    """w = 0.1 (--fields-at), w_max and the end of unloading, and every 2nd step (--every 2)."""
    steps = json.load(open(run_dir / "run.json"))["steps"]
    w, n = np.array(steps["w_mm"]), steps["n"]
    named = {int(np.argmin(np.abs(w - 0.1))), int(np.argmax(w)), n - 1}
    return sorted(named | set(range(0, n, 2)))


def test_curve_csv(run_dir):
    rows = list(csv.DictReader(open(run_dir / "curve.csv")))
    w = np.array([float(r["w_mm"]) for r in rows])
    F = np.array([float(r["F_N"]) for r in rows])
    assert rows[0]["phase"] == "vacuum" and rows[-1]["phase"] == "unload"
    assert w.max() == pytest.approx(0.2)
    assert F.max() > 0 and abs(F[-1]) < 1e-3 * F.max()
    assert {"iterations", "cuts", "dissipation_Nmm", "slip_fraction_j1"} <= set(rows[0])


def test_every_step_records_the_residual_and_the_rule_that_accepted_it(run_dir):
    """Accepted at |R| <= rtol ("rtol"), with a vanishing correction at 100 rtol ("stalled"),
    or once a correction changed the load by <= ``load_change`` of it ("load")."""
    from fem.settings import NewtonSettings

    s = NewtonSettings()
    rows = list(csv.DictReader(open(run_dir / "curve.csv")))
    limit = {"rtol": s.rtol, "stalled": 100 * s.rtol, "load": math.inf}
    for r in rows:
        assert r["rule"] in limit, r
        assert 0.0 <= float(r["residual"]) <= limit[r["rule"]], r
    steps = json.load(open(run_dir / "run.json"))["steps"]
    assert steps["rule"] == [r["rule"] for r in rows]
    assert "load" in steps["rule"]
    for rule, change in zip(steps["rule"], steps["load_change"], strict=True):
        if rule == "load":
            assert 0.0 <= change <= s.load_change
    assert steps["load_change"][0] is None  # the vacuum step: the load point is free
    assert steps["residual"] == [float(r["residual"]) for r in rows]
    # the history of the accepted attempt: one residual per iteration and the one before
    # them, ending at the accepted one; one status count per Jacobian after the first
    for its, hist, changes, res in zip(
        steps["iterations"],
        steps["residual_history"],
        steps["status_changes"],
        steps["residual"],
        strict=True,
    ):
        assert len(hist) == its + 1 and hist[-1] == res
        assert len(changes) == max(its - 1, 0) and all(c >= 0 for c in changes)
    assert any(sum(c) > 0 for c in steps["status_changes"])  # the stack slips: pairs flip


def test_json_record(run_dir):
    rec = json.load(open(run_dir / "run.json"))
    assert rec["specimen"]["n_layers"] == 2
    assert rec["settings"]["contact"]["k_normal"] > 0
    assert rec["settings"]["path"]["max_increment"] == 0.05
    assert len(rec["steps"]["iterations"]) == rec["steps"]["n"]
    assert {"dolfinx", "petsc", "numpy"} <= set(rec["software"])
    assert rec["wall_time"] > 0 and rec["dofs"] > 0
    assert rec["mesh"]["cells"] > 0


def test_fields_and_xdmf(run_dir):
    from fem.fields import FIELD_COLUMNS

    fields = sorted(run_dir.glob("fields_step*.csv"))
    assert [int(p.stem[11:]) for p in fields] == _kept_steps(run_dir)
    rows = list(csv.DictReader(open(fields[0])))
    assert list(rows[0]) == list(FIELD_COLUMNS.values())  # every column with its unit
    assert {int(r["interface_from_top"]) for r in rows} == {1}  # 2 layers: interface j = 1
    assert {int(r["status"]) for r in rows} <= {0, 1, 2}
    ratio = np.array([float(r["traction_ratio"]) for r in rows])
    assert np.all(np.abs(ratio) <= 1 + 1e-9)  # Coulomb
    assert (run_dir / "displacement.xdmf").exists() and (run_dir / "displacement.h5").exists()
    assert not list(run_dir.glob("support_*"))  # point supports: no support files


def test_read_fields_refuses_the_columns_without_units(tmp_path, run_dir):
    """A field CSV of the form before the units (``interface`` k from the bottom) is refused
    naming the file; a run's own reads with every column."""
    from fem.fields import FIELD_COLUMNS, read_fields_csv

    old = tmp_path / "old.csv.gz"
    text = (
        "interface,x,slip,plastic_slip,traction_ratio,pressure,gap_n,status\n"
        "0,0.0,1e-3,0,0.5,0.07,-1e-7,0\n2,1.0,2e-3,1e-3,1.0,0.07,-1e-7,1\n"
    )
    old.write_bytes(gzip.compress(text.encode()))
    with pytest.raises(ValueError, match=f"{old}: not a field CSV: no column interface_from_top"):
        read_fields_csv(old)
    new = read_fields_csv(sorted(run_dir.glob("fields_step*.csv"))[0])
    assert set(FIELD_COLUMNS.values()) <= set(new)


def test_paraview_series_plays_the_cycle_in_step_order(run_dir):
    """One PVD, time = the step index: increasing through loading and unloading (w is not);
    each VTU carries its step, phase, w and F as field data (those of run.json)."""
    import pyvista

    from fem.paraview import PHASE_CODES

    record = json.load(open(run_dir / "run.json"))
    w, F = np.array(record["steps"]["w_mm"]), np.array(record["steps"]["F_N"])
    phase = record["steps"]["phase"]
    assert not list(run_dir.glob("stack_*.pvd"))  # one series, not one per phase
    reader = pyvista.get_reader(str(run_dir / "stack.pvd"))
    times = np.array(reader.time_values)
    vtus = sorted((run_dir / "vtu").glob("step*.vtu"))
    steps = [int(p.stem[4:]) for p in vtus]
    assert set(range(0, record["steps"]["n"], 2)) <= set(steps)  # --every 2
    assert times.tolist() == [float(s) for s in steps] and np.all(np.diff(times) > 0)
    assert {"load", "unload"} <= {phase[s] for s in steps}
    assert np.any(np.diff(w[steps]) < 0)  # w runs back: it could not be the time
    for t, s in zip(times, steps, strict=True):
        reader.set_active_time_value(t)
        grid = reader.read()[0]
        fd = grid.field_data
        assert int(fd["step"][0]) == s and int(fd["phase"][0]) == PHASE_CODES[phase[s]]
        assert fd["w_mm"][0] == pytest.approx(w[s], rel=1e-9, abs=1e-12)
        assert fd["F_N"][0] == pytest.approx(F[s], rel=1e-9, abs=1e-12)
    assert {"displacement_mm", "slip_mm", "traction_ratio", "status"} <= set(grid.point_data)
    assert {"layer_from_top", "interface_from_top"} <= set(grid.cell_data)
    layers = grid.cell_data["layer_from_top"]
    assert set(layers[layers > 0].tolist()) == {1, 2}
    assert set(grid.cell_data["interface_from_top"].tolist()) == {0, 1}  # lines along j = 1
    assert grid.point_data["displacement_mm"].shape[1] == 3
    assert np.nanmax(np.abs(grid.point_data["slip_mm"])) > 0


def test_q2_cells_are_biquadratic_quads_in_vtk_order_with_no_orphan_point(run_dir):
    """Q2 cells as VTK_BIQUADRATIC_QUAD (9 nodes): corners counter-clockwise, mid-edges 01, 12,
    23, 30, centre (the reference mesh's edges are straight: each mid-node halves its edge);
    every point belongs to a cell."""
    import pyvista

    grid = pyvista.read(sorted((run_dir / "vtu").glob("step*.vtu"))[-1])
    assert set(grid.celltypes.tolist()) == {pyvista.CellType.BIQUADRATIC_QUAD, 3}
    cells = grid.cells_dict[pyvista.CellType.BIQUADRATIC_QUAD]
    assert cells.shape[1] == 9
    assert np.unique(np.concatenate([cells.ravel()])).size == grid.n_points  # no orphan
    x = np.asarray(grid.points)[:, :2]
    corners = x[cells[:, :4]]
    edges = 0.5 * (corners + np.roll(corners, -1, axis=1))
    # (points in 10 digits; a node out of order is a quarter of a cell, > 0.01 mm, away)
    assert np.abs(x[cells[:, 4:8]] - edges).max() < 1e-6
    assert np.abs(x[cells[:, 8]] - corners.mean(axis=1)).max() < 1e-6
    c = corners - corners.mean(axis=1, keepdims=True)
    area = 0.5 * np.sum(
        c[..., 0] * np.roll(c[..., 1], -1, 1) - np.roll(c[..., 0], -1, 1) * c[..., 1], 1
    )
    assert np.all(area > 0)  # counter-clockwise

    meshio = pytest.importorskip("meshio")
    mesh = meshio.read(sorted((run_dir / "vtu").glob("step*.vtu"))[-1])
    assert {"quad9", "line"} <= {c.type for c in mesh.cells}
    assert "slip_mm" in mesh.point_data and "layer_from_top" in mesh.cell_data


def test_status_off_the_interfaces_is_documented(run_dir):
    """Each status value in the series is one docs/output-files.md names: fem.fields.STATUS on
    the interfaces, NOT_AN_INTERFACE elsewhere."""
    import pyvista

    from fem.fields import STATUS
    from fem.paraview import NOT_AN_INTERFACE

    grid = pyvista.read(sorted((run_dir / "vtu").glob("step*.vtu"))[-1])
    seen = set(grid.point_data["status"].tolist())
    assert NOT_AN_INTERFACE in seen and seen <= set(STATUS) | {NOT_AN_INTERFACE}
    doc = (Path(__file__).resolve().parents[2] / "docs" / "output-files.md").read_text()
    doc = " ".join(doc.split())
    for code, name in STATUS.items():
        assert f"{code} {name}" in doc
    assert f"{NOT_AN_INTERFACE} off the interfaces" in doc


def test_xdmf_times_are_the_step_indices(run_dir):
    """The XDMF's times increase as the series' do (w repeats over a cycle). meshio reads it
    where h5py is installed, in a process without DOLFINx (docs/output-files.md: a wheel's
    HDF5 and Debian's, which DOLFINx loads, clash in one process)."""
    import subprocess
    import sys
    import xml.etree.ElementTree as ET

    steps = [int(p.stem[4:]) for p in sorted((run_dir / "vtu").glob("step*.vtu"))]
    root = ET.parse(run_dir / "displacement.xdmf").getroot()
    times = [float(t.get("Value")) for t in root.iter("Time")]
    assert times == [float(s) for s in steps]
    read = (
        "import json, sys, meshio\n"
        "with meshio.xdmf.TimeSeriesReader(sys.argv[1]) as r:\n"
        "    points, cells = r.read_points_cells()\n"
        "    t, data, _ = r.read_data(r.num_steps - 1)\n"
        "    shape = list(data['displacement_mm'].shape)\n"
        "    print(json.dumps([[c.type for c in cells], r.num_steps, t, len(points), shape]))\n"
    )
    probe = subprocess.run([sys.executable, "-c", "import h5py, meshio"], capture_output=True)
    if probe.returncode:
        pytest.skip("meshio's XDMF reader needs h5py")
    out = subprocess.run(
        [sys.executable, "-c", read, str(run_dir / "displacement.xdmf")],
        capture_output=True,
        text=True,
        check=True,
    )
    types, n, t, n_points, shape = json.loads(out.stdout)
    assert types == ["quad9"] and n == len(steps) and t == steps[-1]
    assert shape == [n_points, 3]


def test_run_record_names_the_code_revision(run_dir):
    from layerjam.revision import code_revision

    rec = json.load(open(run_dir / "run.json"))
    assert rec["revision"] == code_revision() and rec["revision"] != "unknown"


def test_the_console_shows_each_step_once_in_order(run_dir):
    """One line per step 1 .. n-1 (curve.csv's rows after the vacuum step 0), none twice: a
    trial the zero-load search re-took has a line of its own without a step index; the
    summary counts the same steps."""
    import re

    n = json.load(open(run_dir / "run.json"))["steps"]["n"]
    lines = (run_dir / "console.txt").read_text().splitlines()
    shown = [int(m.group(1)) for line in lines if (m := re.match(r"\[.* step +(\d+) ", line))]
    assert shown == list(range(1, n))
    summary = [line for line in lines if line.startswith(f"{n} steps (the vacuum step 0 and 1 ..")]
    assert len(summary) == 1
    trials = sum("trial" in line for line in lines if " step " not in line)
    assert (f"{trials} trial(s)" in summary[0]) == (trials > 0)


def test_a_stored_references_slip_image_says_what_its_scale_spans(tmp_path, monkeypatch):
    """A stored reference keeps its run's image at w_max (``save_slip_fields``): its colourbar
    note states the steps of its run the scale spans, not the run's slip_step*.png files that
    the reference folder does not hold."""
    import fem.output
    from verify.store.fe_store import SLIP_IMAGE, peak_step, save_slip_fields

    notes, draw = {}, fem.output.plot_slip

    def noting(result, step, path, **kw):
        notes[Path(path).name] = kw["scale"].note
        return draw(result, step, path, **kw)

    monkeypatch.setattr(fem.output, "plot_slip", noting)
    run, entry = tmp_path / "run", tmp_path / "entry"
    with contextlib.redirect_stdout(io.StringIO()):
        assert cli.run(solve_args(run)) == 0
    entry.mkdir()
    assert SLIP_IMAGE in [p.name for p in save_slip_fields(run, entry)]
    peak = f"slip_step{peak_step(fem.output.read_run(run)):04d}.png"
    assert (entry / SLIP_IMAGE).read_bytes() == (run / peak).read_bytes()
    assert len(notes) == 3  # w = 0.1 mm, w_max, the end of unloading
    assert notes[peak] == "one scale for the 3 drawn steps of its run"


def test_slip_image_has_a_colorbar_and_is_read_back(run_dir):
    """The PNG's size, and a colorbar: a column right of the stack with a colour gradient."""
    import matplotlib.image

    pngs = sorted(run_dir.glob("slip_step*.png"))
    assert [int(p.stem[9:]) for p in pngs] == _kept_steps(run_dir)
    img = matplotlib.image.imread(pngs[0])[..., :3]
    h, wid = img.shape[:2]
    assert wid == 1210 and 500 < h < 1000  # 11 in x 110 dpi; a stack and one profile row
    top = img[int(0.05 * h) : int(0.5 * h)]
    colours = [
        len({tuple(p) for p in np.round(top[:, x] * 255).astype(int)})
        for x in range(int(0.9 * wid), int(0.95 * wid))
    ]
    assert max(colours) > 50  # the colorbar's gradient, not a blank strip


def test_profiles_from_stored_fields(tmp_path):
    """The stacked slip-along-x plot renders from a stored reference's fields alone."""
    import matplotlib.image

    from fem.fields import read_fields_csv
    from fem.images import SlipScale, plot_slip_profiles

    ref = (
        Path(__file__).resolve().parents[2] / "reference" / "fig4b-n12" / "slip_fields_wmax.csv.gz"
    )
    table = read_fields_csv(ref)
    png = plot_slip_profiles(
        table, tmp_path / "p.png", span=100.0, overhang=40.0, scale=SlipScale(0.02)
    )
    img = matplotlib.image.imread(png)
    assert img.shape[1] == 1100 and img.shape[0] > 300


def test_reused_folder_holds_only_this_runs_files(tmp_path):
    """An earlier run's outputs are removed before writing; the user's files are kept."""
    from analytic.files import atomic_write_bytes, remove_outputs
    from fem.output import OUTPUT_PATTERNS

    for name in ("fields_step0999.csv", "slip_step0999.png", "vtu/step0999.vtu", "notes.txt"):
        (tmp_path / name).parent.mkdir(exist_ok=True)
        (tmp_path / name).write_text("old")
    (tmp_path / ".curve.abc.tmp.csv").write_text("killed")
    removed = remove_outputs(tmp_path, OUTPUT_PATTERNS)
    assert sorted(p.name for p in removed) == [
        ".curve.abc.tmp.csv",
        "fields_step0999.csv",
        "slip_step0999.png",
        "step0999.vtu",
    ]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]
    atomic_write_bytes(tmp_path / "a.csv", b"x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "notes.txt"]


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_atomic_files_respect_the_umask(tmp_path, umask, mode):
    from analytic.files import atomic_files, atomic_write_text

    old = os.umask(umask)
    try:
        p = atomic_write_text(tmp_path / "f.txt", "x")
        with atomic_files(tmp_path) as tmp:
            (tmp / "g.h5").write_text("y")
    finally:
        os.umask(old)
    assert p.stat().st_mode & 0o777 == mode
    assert (tmp_path / "g.h5").stat().st_mode & 0o777 == mode
    assert sorted(q.name for q in tmp_path.iterdir()) == ["f.txt", "g.h5"]  # no temporaries


def test_a_failed_write_leaves_the_old_file(tmp_path):
    from analytic.files import atomic_path

    (tmp_path / "curve.csv").write_text("whole")
    with pytest.raises(RuntimeError), atomic_path(tmp_path / "curve.csv") as tmp:
        tmp.write_text("half")
        raise RuntimeError("killed")
    assert [p.name for p in tmp_path.iterdir()] == ["curve.csv"]
    assert (tmp_path / "curve.csv").read_text() == "whole"


def test_bad_parameters_give_exit_code_2(tmp_path, capsys):
    parser = argparse.ArgumentParser()
    cli.add_arguments(parser)
    args = parser.parse_args(["--friction", "-1", "--out", str(tmp_path)])
    assert cli.run(args) == 2
    assert "friction" in capsys.readouterr().err
