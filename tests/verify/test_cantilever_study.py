"""The report's cantilever study, from the paper suite's stored FE references."""

from __future__ import annotations

import numpy as np
import pytest

from analytic import cantilever as model
from verify.cases.case_file import REFERENCE_DIR, load_suite
from verify.compare.metrics import compare_case
from verify.report import cantilever as study_section
from verify.store.fe_store import has_fe, load_fe
from verify.suite.run import CaseOutcome, case_record


@pytest.fixture(scope="module")
def study():
    cases = [c for c in load_suite("paper") if c.study == study_section.STUDY]
    cases += [c for c in load_suite("paper") if c.name in study_section.THREE_POINT_TWIN.values()]
    records, dirs = [], {}
    for c in cases:
        folder = REFERENCE_DIR / c.name
        if not has_fe(folder):
            pytest.skip(f"no stored reference of {c.name}")
        fe = load_fe(folder)
        checks = tuple(compare_case(c, fe))
        records.append(case_record(CaseOutcome(c, "pass", checks, "", 0.0, True), fe))
        dirs[c.name] = folder
    found = study_section.read_study(records, dirs)
    assert found is not None
    return found


def test_every_preset_is_in_the_study_tip_and_uniform(study):
    assert [(c.n, c.tip) for c in study.cases] == [
        (n, tip) for n in model.PRESET_LAYERS for tip in (True, False)
    ]
    for c in study.cases:
        name = f"cantilever-n{c.n}" + ("" if c.tip else "-distributed")
        preset = model.CANTILEVER_PRESETS[name]  # its specimen's span is unused
        assert (c.cantilever.length, c.cantilever.load) == (preset.length, preset.load)
        assert c.cantilever.specimen.n_layers == preset.specimen.n_layers


def test_the_uniform_load_front_moves_out_between_the_estimates(study):
    """The FE's mid-interface front grows with the load and, past a tenth of the length, lies
    beyond the static L_c (1 - P_0/P) and below 1.7 x the kinematic 1.5 L_c (1 - P_0/P) (n = 2
    slips early: its front is 1.65 x_s at 1.25 P_0, 0.95 x_s at 3 P_0)."""
    for c in study.cases:
        if c.tip:
            continue
        assert len(c.fronts) >= 4
        mid = np.array([f.fe_mid for f in c.fronts])
        assert np.all(np.diff(mid) >= 0) and mid[-1] > 0.2 * c.cantilever.length
        for f in c.fronts:
            if f.static > 0.1 * c.cantilever.length:
                assert f.static < f.fe_mid < 1.7 * f.kinematic


def test_the_tip_load_is_the_three_point_half_model(study):
    ((n, pre, end, w_end),) = study_section.twin_ratios(study)
    assert n == 20 and pre == pytest.approx(1.0, abs=2e-3) and end == pytest.approx(1.0, abs=0.01)
    assert w_end == pytest.approx(4.0)


def test_the_section_and_its_figure(study, tmp_path):
    lines = study_section.markdown_cantilever(study, study_section.FIGURE)
    text = "\n".join(lines)
    assert f"## {study_section.TITLE}" in text and "cantilever-n20-uniform" in text
    assert len(study_section.findings(study)) == 6
    png = study_section.figure_of(tmp_path, study)
    assert png is not None and png.stat().st_size > 20_000
    assert study_section.figure_of(tmp_path, None) is None and not png.exists()


def test_the_farthest_slipping_pair_leaves_the_clamp_out():
    rows = [
        {"interface_from_top": "1", "x_mm": "0", "status": "1"},
        {"interface_from_top": "1", "x_mm": "2.5", "status": "1"},
        {"interface_from_top": "1", "x_mm": "3", "status": "0"},
        {"interface_from_top": "2", "x_mm": "4", "status": "1"},
    ]
    assert study_section.farthest_slipping(rows, 1) == 2.5
    assert study_section.farthest_slipping(rows, None) == 4.0
    assert study_section.farthest_slipping(rows[:1], 1) == 0.0
