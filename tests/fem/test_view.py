"""``layerjam view`` and ``fem.view``: a small run rendered off-screen and read back."""

import argparse
import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pyvista")

from fem import cli, view  # noqa: E402
from verify.cli.dispatch import main  # noqa: E402


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """Two layers, every step kept: the fixture of ``layerjam view`` (about 4 s)."""
    out = tmp_path_factory.mktemp("view-run")
    parser = argparse.ArgumentParser()
    cli.add_arguments(parser)
    argv = ["--n-layers", "2", "--span", "20", "--overhang", "5", "--pressure", "0.0034"]
    argv += ["--w-max", "0.2", "--max-increment", "0.05", "--every", "1", "--quiet"]
    with contextlib.redirect_stdout(io.StringIO()):
        assert cli.run(parser.parse_args([*argv, "--out", str(out)])) == 0
    return out


REFERENCE = Path(__file__).resolve().parents[2] / "reference" / "fig4b-n12"


def _render(code: str) -> None:
    """Run ``code`` (with ``fem.view`` as ``view``) in a process of its own: VTK's scalar bar
    aborts the process if DOLFINx was loaded before pyvista, as in a test worker."""
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-c", "import pyvista\nfrom fem import view\n" + code],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-3000:]


def _image(path):
    import matplotlib.image

    return np.round(matplotlib.image.imread(path)[..., :3] * 255).astype(int)


def test_the_series_is_the_whole_cycle_in_step_order(run_dir):
    series = view.read_series(run_dir)
    record = json.loads((run_dir / "run.json").read_text())
    assert series.steps == list(range(record["steps"]["n"]))
    phases = [f.phase for f in series.frames]
    assert phases[0] == "vacuum" and phases[-1] == "unload"
    assert phases.index("unload") > max(i for i, p in enumerate(phases) if p == "load")
    assert [f.w for f in series.frames] == pytest.approx(record["steps"]["w_mm"])
    assert view.frame_index(series, w=0.2) == int(np.argmax(record["steps"]["w_mm"]))
    lo, hi = view.field_range(series, "slip_mm")
    assert lo == -hi and hi > 0  # one scale for every step


def test_a_png_has_its_size_and_a_scalar_bar(run_dir, tmp_path):
    png = tmp_path / "v.png"
    _render(f"view.write_png(view.read_series({str(run_dir)!r}), {str(png)!r}, 'slip_mm', -1, 50)")
    img = _image(png)
    assert img.shape[:2] == (view.WINDOW[1], view.WINDOW[0])
    bar = view.SCALAR_BAR
    h, w = img.shape[:2]
    y0 = int(h * (1 - bar["position_y"] - bar["height"]))
    region = img[y0 : int(h * (1 - bar["position_y"])), int(w * 0.3) : int(w * 0.7)]
    assert len({tuple(p) for p in region.reshape(-1, 3)}) > 50  # a gradient, not blank


def test_the_stack_colours_differ_between_a_stuck_and_a_slipped_step(run_dir, tmp_path):
    """By status: the vacuum step sticks everywhere (no slip colour), w_max slips."""
    series = view.read_series(run_dir)
    stuck = series.frames[0].interfaces.point_data["status"]
    assert set(np.unique(stuck).tolist()) == {0}
    peak = view.frame_index(series, w=0.2)
    assert 1 in series.frames[peak].interfaces.point_data["status"]
    slip_colour = np.array([33, 145, 140])  # viridis at the middle of three colours
    counts = []
    for index in (0, peak):
        png = tmp_path / f"s{index}.png"
        _render(
            f"view.write_png(view.read_series({str(run_dir)!r}), {str(png)!r}, 'status', {index})"
        )
        img = _image(png)[: int(0.8 * view.WINDOW[1])]  # the stack, above the scalar bar
        counts.append(int((np.abs(img - slip_colour).max(axis=2) < 12).sum()))
    assert counts[0] == 0 and counts[1] > 200


def test_a_movie_has_one_frame_per_step(run_dir, tmp_path):
    from PIL import Image

    series = view.read_series(run_dir)
    gif = tmp_path / "m.gif"
    _render(f"view.write_movie(view.read_series({str(run_dir)!r}), {str(gif)!r}, 'status', 20.0)")
    assert Image.open(gif).n_frames == len(series.frames)


def test_verify_case_folders_lead_to_their_run(run_dir, tmp_path):
    entry = tmp_path / "cache-entry"  # a verify cache entry: the run in fe/
    entry.mkdir()
    (entry / "fe").symlink_to(run_dir)
    (entry / "fe_record.json").write_text(json.dumps({"provenance": {"case": "n2-small"}}))
    assert view.read_series(entry).case == "n2-small"
    report_case = tmp_path / "cases" / "n2-small"  # a report's case: case.json names it
    report_case.mkdir(parents=True)
    (report_case / "case.json").write_text(json.dumps({"fe_output": str(entry)}))
    assert view.read_series(report_case).steps == view.read_series(run_dir).steps


def test_a_case_folder_naming_its_run_relatively_is_read_from_another_folder(
    run_dir, tmp_path, monkeypatch
):
    """A verify case.json stores its FE folder relative to itself (verify.store.records
    .stored_path): ``layerjam view`` on the case folder works from any working folder."""
    entry = tmp_path / "run" / ".cache" / "fe" / "key"
    entry.mkdir(parents=True)
    (entry / "fe").symlink_to(run_dir)
    (entry / "fe_record.json").write_text(json.dumps({"provenance": {"case": "n2-small"}}))
    report_case = tmp_path / "run" / "report" / "cases" / "n2-small"
    report_case.mkdir(parents=True)
    (report_case / "case.json").write_text(json.dumps({"fe_output": "../../../.cache/fe/key"}))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    assert view.read_series(report_case).case == "n2-small"
    monkeypatch.chdir(tmp_path / "run")
    assert view.read_series("report/cases/n2-small").steps == view.read_series(run_dir).steps


def test_a_reference_shows_its_fields_at_w_max_undeformed(tmp_path):
    from pathlib import Path

    ref = Path(__file__).resolve().parents[2] / "reference" / "fig4b-n12"
    series = view.read_series(ref)
    assert len(series.frames) == 1 and not series.deformed
    frame = series.frames[0]
    assert frame.w == pytest.approx(8.0) and frame.interfaces.n_cells > 0
    assert "no displacement" in view.title(series, frame, 1.0)
    with pytest.raises(view.ViewError, match="--step 3"):
        view.frame_index(series, step=3)
    png = tmp_path / "r.png"
    _render(f"view.write_png(view.read_series({str(ref)!r}), {str(png)!r}, 'slip_mm')")
    assert _image(png).shape[:2] == (view.WINDOW[1], view.WINDOW[0])


@pytest.mark.parametrize(
    "argv, name",
    [
        (["--field", "gap"], "--field"),
        (["--step", "-1"], "--step"),
        (["--exaggeration", "0"], "--exaggeration"),
        (["--exaggeration", "nan"], "--exaggeration"),
        (["--w", "inf"], "--w"),
        (["--png", "x.jpg"], "--png"),
        (["--movie", "m.mp4"], "--movie"),
        (["--step", "1", "--w", "2"], "--w"),
    ],
)
def test_bad_input_exits_2_naming_it_before_any_work(
    run_dir, tmp_path, capsys, monkeypatch, argv, name
):
    def no_work(*a, **k):
        raise AssertionError("read before the options were checked")

    monkeypatch.setattr(view, "read_series", no_work)
    assert main(["view", str(run_dir), "--png", str(tmp_path / "a.png"), *argv]) == 2  # last wins
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and name in err[0]


def test_what_a_folder_lacks_is_named(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["view", str(tmp_path), "--png", str(tmp_path / "a.png")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "stack.pvd" in err[0] and "fe_record.json" in err[0]
    assert main(["view", str(tmp_path)]) == 2  # no display, no --png
    assert "--png" in capsys.readouterr().err


def test_the_command_writes_a_png(run_dir, tmp_path):
    import subprocess
    import sys

    png = tmp_path / "c.png"
    argv = [str(run_dir), "--field", "status", "--w", "0.1", "--png", str(png)]
    done = subprocess.run(
        [sys.executable, "-m", "verify.cli", "view", *argv], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "nearest kept step" in done.stdout


def test_rendering_after_dolfinx_is_refused_not_aborted(monkeypatch, tmp_path):
    assert view.vtk_after_dolfinx(["numpy", "dolfinx", "pyvista"])
    assert view.vtk_after_dolfinx(["dolfinx"])
    assert not view.vtk_after_dolfinx(["pyvista", "dolfinx"])
    assert not view.vtk_after_dolfinx(["numpy", "pyvista"])
    monkeypatch.setattr(view, "vtk_after_dolfinx", lambda loaded: True)
    with pytest.raises(RuntimeError, match="import pyvista before DOLFINx"):
        view.write_png(view.read_series(REFERENCE), tmp_path / "never.png")
