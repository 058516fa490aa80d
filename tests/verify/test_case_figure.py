"""The case figure (``cases/<case>/curve.png``): inspected as a matplotlib Figure before saving."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.patches import Polygon

from verify.cases.case_file import load_case
from verify.store.case_figure import case_figure, energy_note
from verify.store.fe_store import load_fe
from verify.suite.run import case_title, model_cycles, plot_case

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "reference"


@pytest.fixture(scope="module")
def n20():
    case = load_case(ROOT / "cases" / "fig4b-n20.toml")
    fe = load_fe(REFERENCE / case.name)
    fig = case_figure(fe, model_cycles(case, fe), case_title(case))
    yield case, fe, fig
    import matplotlib.pyplot as plt

    plt.close(fig)


def _polygon_area(xy: np.ndarray) -> float:
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def test_the_fe_slip_onsets_are_marked_next_to_the_models_events(n20):
    case, fe, fig = n20
    top = fig.axes[0]
    stored = json.loads((REFERENCE / case.name / "fe_record.json").read_text())["slip_onset_mm"]
    onsets = [ln for ln in top.get_lines() if ln.get_marker() == "x"]
    assert len(onsets) == 1 and onsets[0].get_label().startswith("FE slip onsets")
    assert np.allclose(onsets[0].get_xdata(), sorted(stored.values()))
    wl, fl = fe.loading
    assert np.allclose(onsets[0].get_ydata(), np.interp(sorted(stored.values()), wl, fl))
    events = [ln for ln in top.get_lines() if ln.get_marker() == "o" and len(ln.get_xdata())]
    assert len(events) == 2  # both models' slip events


def test_a_residual_panel_shows_fe_minus_each_model(n20):
    case, fe, fig = n20
    bottom = fig.axes[1]
    assert "F_FE - F_model" in bottom.get_ylabel() and "w [mm]" in bottom.get_xlabel()
    lines = {ln.get_label(): ln for ln in bottom.get_lines() if not ln.get_label().startswith("_")}
    for model in model_cycles(case, fe):
        load = lines[f"{model.label}, loading"]
        w, df = load.get_xdata(), load.get_ydata()
        assert w[-1] == pytest.approx(8.0)
        model_f = np.interp(8.0, *model.loading)
        assert df[-1] == pytest.approx(fe.load_at(8.0) - model_f, rel=1e-9)
        assert f"{model.label}, unloading" in lines


def test_unloading_is_drawn_as_boldly_as_loading_in_dark_colours(n20):
    _, _, fig = n20
    for ax in fig.axes:
        for line in ax.get_lines():
            if line.get_linestyle() in ("None", "") or line.get_label().startswith("_"):
                continue  # markers only, the zero line, legend keys
            assert line.get_linewidth() >= 1.5, line.get_label()
            r, g, b = to_rgb(line.get_color())
            luminance = 0.2126 * r + 0.7152 * g + 0.0722 * b
            assert luminance < 0.6, (line.get_label(), line.get_color())


def test_the_loop_is_shaded_with_its_area(n20):
    _, fe, fig = n20
    (loop,) = [p for p in fig.axes[0].patches if isinstance(p, Polygon)]
    assert loop.get_label() == "FE loop (area)"
    # closed from the last point (F within 1e-3 N of zero) straight back to the origin
    assert _polygon_area(loop.get_xy()) == pytest.approx(fe.loop_area(), rel=1e-4)


def test_both_energies_are_stated_and_their_difference_explained(n20):
    _, fe, fig = n20
    text = " ".join(t.get_text() for t in fig.texts)
    assert "loop energy (shaded area) 43.58 N mm" in text
    assert "friction dissipation (summed over the interfaces) 40.61 N mm" in text
    assert "difference, 2.96 N mm, is the elastic energy left at F = 0" in text
    assert text == energy_note(fe)


def test_a_curve_without_dissipation_states_the_loop_energy_only(n20):
    from dataclasses import replace

    _, fe, _ = n20
    assert energy_note(replace(fe, meta={})) == "FE loop energy (shaded area) 43.58 N mm"
    loading = replace(fe, unloading=np.zeros_like(fe.unloading))
    assert energy_note(loading).startswith("FE: loading only, no loop; FE friction dissipation")


def test_the_png_is_written(n20, tmp_path):
    case, fe, _ = n20
    png = plot_case(case, fe, tmp_path / "curve.png")
    assert png.stat().st_size > 20_000
