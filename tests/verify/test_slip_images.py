"""The report's slip images: drawn at report time, one scale per study, the model's slips."""

from __future__ import annotations

from pathlib import Path

import pytest

from verify.cases.case_file import REFERENCE_DIR, load_suite
from verify.report.slip_images import (
    MAP,
    OVERLAY,
    predicted_slipped,
    read_case_slip,
    scale_group,
    study_scales,
    write_slip_images,
    x_windows,
)


@pytest.fixture(scope="module")
def paper():
    return {c.name: c for c in load_suite("paper")}


def test_the_8_and_the_20_layer_stack_share_one_scale(paper):
    """Fig. 4b's n = 8 and n = 20 (``study`` "Fig. 4b,d" and "Fig. 4b,d, 6a") are one sweep:
    one scale, the 20-layer stack's 0.0203 mm, and one floor."""
    names = ("fig4b-n8", "fig4b-n12", "fig4b-n20", "fig5a-Lh10")
    slips = [read_case_slip(paper[n], REFERENCE_DIR / n) for n in names]
    assert all(s is not None for s in slips)
    scales = study_scales(slips)  # type: ignore[arg-type]
    group = scale_group(paper["fig4b-n8"])
    assert group == scale_group(paper["fig4b-n20"]) != scale_group(paper["fig5a-Lh10"])
    assert scales[group].vmax == pytest.approx(0.020298)
    assert scales[group].note == "one scale for the 3 cases of the n_layers sweep"
    assert scales[group].floor == pytest.approx(0.55 * 1.0069 / 1e4, rel=1e-3)
    assert scales[scale_group(paper["fig5a-Lh10"])].vmax == pytest.approx(0.00712516)
    assert slips[0].w == 8.0  # type: ignore[union-attr]


def test_the_model_predicts_no_slip_for_8_layers_and_the_middle_ones_for_20(paper):
    """The paper: n = 8 stays pre-slip to w0 = 11.3 mm; n = 20 slips from the middle out."""
    assert predicted_slipped(paper["fig4b-n8"], 8.0) == {
        "model (clamped)": (),
        "model (simply supported)": (),
    }
    n20 = predicted_slipped(paper["fig4b-n20"], 8.0)
    clamped, simply = n20["model (clamped)"], n20["model (simply supported)"]
    assert 10 in clamped and set(simply) <= set(clamped) and len(clamped) < 19
    assert clamped == tuple(range(clamped[0], clamped[-1] + 1))  # symmetric about j = 10
    assert clamped[0] + clamped[-1] == 20


def test_the_report_draws_both_images_and_drops_the_copied_ones(paper, tmp_path: Path):
    cases = [paper["fig4b-n8"], paper["fig4b-n20"]]
    for c in cases:
        (tmp_path / "cases" / c.name).mkdir(parents=True)
    stale = tmp_path / "cases" / "fig4b-n8" / "fe-slip_step0019.png"
    stale.write_bytes(b"png")
    written = write_slip_images(tmp_path, cases, {c.name: REFERENCE_DIR / c.name for c in cases})
    assert sorted(p.relative_to(tmp_path).as_posix() for p in written) == [
        f"cases/{c}/{f}" for c in ("fig4b-n20", "fig4b-n8") for f in (MAP, OVERLAY)
    ]
    assert not stale.exists()
    assert all(p.stat().st_size > 20_000 for p in written)


def test_a_case_without_fields_gets_no_image(paper, tmp_path: Path):
    case = paper["fig4b-n8"]
    (tmp_path / "cases" / case.name).mkdir(parents=True)
    assert write_slip_images(tmp_path, [case], {case.name: tmp_path / "nothing"}) == []


def test_cantilevers_of_different_lengths_get_their_own_x_range(paper):
    """L_c = 25 n h: 5 mm for n = 2, 50 mm for n = 20; a shared range would leave the 2-layer
    stack a tenth of the image. The overhang sweep (50 to 90 mm) keeps one range."""
    names = ("cantilever-n2-tip", "cantilever-n20-tip", "fig5a-Lh0", "fig5a-Lh40")
    slips = [read_case_slip(paper[n], REFERENCE_DIR / n) for n in names]
    windows = x_windows([s for s in slips if s is not None])
    assert windows["cantilever-n2-tip"][1] < 0.2 * windows["cantilever-n20-tip"][1]
    assert windows["fig5a-Lh0"] == windows["fig5a-Lh40"]


def test_a_sealed_case_folder_vouches_for_its_slip_images(paper, tmp_path: Path):
    """The images are drawn after the run sealed the case folder: sealed again, same case."""
    from verify.store.manifest import Identity, check_manifest, write_manifest

    case = paper["fig4b-n8"]
    folder = tmp_path / "cases" / case.name
    folder.mkdir(parents=True)
    (folder / "case.json").write_text("{}")
    write_manifest(folder, Identity(case.name, "sha256:x", "rev"))
    write_slip_images(tmp_path, [case], {case.name: REFERENCE_DIR / case.name}, progress=print)
    listed = check_manifest(folder, case.name).files
    assert {MAP, OVERLAY, "case.json"} <= set(listed)
