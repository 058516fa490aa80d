"""Slip images from stored fields: one scale, a noise floor, one exaggeration, readable rows."""

from __future__ import annotations

import colorsys
from pathlib import Path

import numpy as np
import pytest
from matplotlib.colors import to_rgb

from fem.fields import read_fields_csv
from fem.images import (
    EXAGGERATION,
    NO_SLIP_COLOUR,
    OPEN_COLOUR,
    OVERHANG_ALPHA,
    OVERHANG_COLOUR,
    SLIPPING_COLOUR,
    SlipScale,
    noise_floor,
    pyplot,
    shown_slip,
)
from fem.slip_map import StackOutline, slip_map_figure, slip_overlay_figure

REFERENCE = Path(__file__).resolve().parents[2] / "reference"
K_TANGENT = 1.0e4  # the paper cases' default k_T [N/mm^3] (fem.settings.ContactSettings)


def fields(case: str) -> dict[str, np.ndarray]:
    return read_fields_csv(REFERENCE / case / "slip_fields_wmax.csv.gz")


def test_the_noise_floor_hides_the_8_layer_stacks_penalty_stretch_not_the_20_layers_slip():
    """n = 8 at 8 mm: 3.1e-6 mm of elastic stretch under mu p_max / k_T = 1.35e-5 mm: no pair
    shown as slipping; n = 20: 0.0203 mm of slip, its slipping pairs shown."""
    n8, n20 = fields("fig4b-n8"), fields("fig4b-n20")
    floor8 = noise_floor(n8, 0.55, K_TANGENT)
    assert floor8 == pytest.approx(0.55 * 0.245457 / K_TANGENT)
    assert np.abs(n8["slip_mm"]).max() == pytest.approx(3.09e-6, rel=1e-2)
    assert shown_slip(n8, floor8).mask.all()
    floor20 = noise_floor(n20, 0.55, K_TANGENT)
    assert floor20 < 1e-4 < 0.0203
    shown = shown_slip(n20, floor20)
    assert (~shown.mask).sum() > 0.5 * (n20["status"] == 1).sum()
    assert not shown_slip(n20, 0.0).mask.any()  # no floor (mu = 0): nothing hidden


def _stack(case: str) -> StackOutline:
    from verify.store.fe_store import read_record

    spec = read_record(REFERENCE / case)["provenance"]["specimen"]
    return StackOutline(spec["n_layers"], spec["thickness"], spec["span"], spec["overhang"])


@pytest.fixture(scope="module")
def maps():
    """The map figures of n = 8 and n = 20 on one scale, the x range of the study."""
    scale = SlipScale(0.0203, 5.5e-5, "one scale for the 2 cases of the n_layers sweep")
    figs = {
        c: slip_map_figure(fields(c), _stack(c), scale, c, xlim=(-1.0, 98.4))
        for c in ("fig4b-n8", "fig4b-n20")
    }
    yield figs
    for f in figs.values():
        pyplot().close(f)


def test_every_map_has_the_same_vertical_exaggeration_and_x_scale(maps):
    for fig in maps.values():
        ax = fig.axes[0]
        assert ax.get_aspect() == pytest.approx(EXAGGERATION)
        assert ax.get_xlim() == pytest.approx((-1.0, 98.4))
    # equal inches per mm of x: the same figure width and axes share
    widths = {f.get_size_inches()[0] * f.axes[0].get_position().width for f in maps.values()}
    assert len({round(w, 6) for w in widths}) == 1
    # the drawn stack of 20 layers is 2.5 x that of 8 (at the same exaggeration)
    heights = {c: f.get_size_inches()[1] * f.axes[0].get_position().height for c, f in maps.items()}
    assert heights["fig4b-n20"] > heights["fig4b-n8"]


def test_the_colourbar_states_the_studys_scale_and_the_floor_and_no_run_images(maps):
    for fig in maps.values():
        label = fig.axes[1].get_ylabel()
        assert "[mm]" in label and "one scale for the 2 cases of the" in label.replace("\n", " ")
        assert "no slip" in label and "5.5e-05" in label
        assert "images of this run" not in label
        assert fig.axes[1].get_ylim()[1] == pytest.approx(0.0203)


def test_the_overhang_band_ends_at_the_stacks_end(maps):
    """The band spans L/2 .. L/2 + L_h = 50 .. 90 mm (it ran 0.5 mm past the end)."""
    for fig in maps.values():
        ax = fig.axes[0]
        blue = to_rgb(OVERHANG_COLOUR)
        bands = [p for p in ax.patches if p.get_facecolor()[:3] == pytest.approx(blue)]
        assert len(bands) == 1
        corners = bands[0].get_transform().transform(bands[0].get_path().vertices)
        x = ax.transData.inverted().transform(corners)[:, 0]
        assert (x.min(), x.max()) == pytest.approx((50.0, 90.0))


def test_the_title_names_the_case(maps):
    assert maps["fig4b-n20"]._suptitle.get_text() == "fig4b-n20"


def test_every_row_of_the_per_interface_panel_has_a_value_axis_with_its_unit(maps):
    rows = maps["fig4b-n20"].axes[2:]
    assert len(rows) == 19
    for ax in rows:
        labels = [t.get_text() for t in ax.get_yticklabels()]
        assert "0.02 mm" in labels and "0" in labels
        assert ax.get_ylabel().startswith("j=")
        assert ax.get_ylim()[1] == pytest.approx(1.3 * 0.0203)


def _over_band(colour: str, alpha: float = 1.0) -> np.ndarray:
    band = OVERHANG_ALPHA * np.array(to_rgb(OVERHANG_COLOUR)) + (1 - OVERHANG_ALPHA)
    return alpha * np.array(to_rgb(colour)) + (1 - alpha) * band


def test_slipping_does_not_read_as_open_or_as_no_slip_over_the_overhang_band():
    """Drawn over the blue band, slipping is saturated and far from the open and no-slip greys
    (the former orange at alpha 0.45 came out a beige of saturation 0.24)."""
    slipping = _over_band(SLIPPING_COLOUR)
    for grey in (_over_band(OPEN_COLOUR), _over_band(NO_SLIP_COLOUR)):
        assert np.linalg.norm(slipping - grey) > 0.4
    assert colorsys.rgb_to_hsv(*slipping)[1] > 0.6
    assert colorsys.rgb_to_hsv(*_over_band("#f4a261", 0.45))[1] < 0.3  # the old one fails


def test_the_overlay_draws_the_models_slipped_interfaces_solid():
    table = fields("fig4b-n20")
    scale = SlipScale(0.0203, 5.5e-5, "one scale for the 4 cases of the n_layers sweep")
    predicted = {"model (clamped)": (3, 4, 5), "model (simply supported)": (5,)}
    fig = slip_overlay_figure(table, _stack("fig4b-n20"), scale, "fig4b-n20", predicted)
    ax = fig.axes[0]
    curves = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 10]
    assert len(curves) == 19
    solid = [ln for ln in curves if ln.get_linestyle() == "-"]
    assert len(solid) == 3
    text = " ".join(t.get_text() for t in ax.texts)
    assert "model (clamped): j = 3-5 slipped (3 of 19)" in text
    assert "model (simply supported): j = 5 slipped (1 of 19)" in text
    assert ax.get_xlabel().startswith("x [mm]") and ax.get_ylabel() == "slip s_j(x) [mm]"
    pyplot().close(fig)
