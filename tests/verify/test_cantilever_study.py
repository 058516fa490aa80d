"""The report's cantilever study, from the paper suite's stored FE references."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from analytic import cantilever as model
from verify.cases.case_file import REFERENCE_DIR, load_suite
from verify.compare.metrics import FECurve, compare_case
from verify.report import cantilever as study_section
from verify.report.findings import upper_bound_findings
from verify.store.fe_store import has_fe, load_fe
from verify.suite.run import CaseOutcome, case_record


@pytest.fixture(scope="module")
def solved():
    """The records of the study's cases and their half models, and their stored folders."""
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
    return records, dirs


@pytest.fixture(scope="module")
def study(solved):
    found = study_section.read_study(*solved)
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
    """Every n against its half model (span 2 L_c, no overhang, the same mesh and w_max): the
    curves agree to 0.1% (stiffness, load at 0.5 and 1.5 w_0 and w_max, loop energy); the
    cantilever first slips up to 0.7% earlier."""
    found = study_section.twin_comparisons(study)
    assert [t.n for t in found] == list(model.PRESET_LAYERS)
    for t in found:
        assert t.twin == study_section.THREE_POINT_TWIN[t.n]
        assert t.stiffness == pytest.approx(1.0, abs=1e-3)
        assert t.energy == pytest.approx(1.0, abs=1e-3)
        assert [w for w, _ in t.loads][-1] == max(
            c.curve.loading[0].max() for c in study.cases if c.n == t.n and c.tip
        )
        assert len(t.loads) == 3 and all(r == pytest.approx(1.0, abs=1e-3) for _, r in t.loads)
        assert 0.99 < t.slip_load < 1.0 and 0.99 < t.slip_deflection < 1.0
    rows = study_section.twin_rows(study)
    assert [r[0] for r in rows] == ["2", "4", "8", "20"]
    assert all(len(r) == len(study_section.TWIN_HEADER) for r in rows)


def test_the_half_models_are_left_out_of_the_three_point_headline(solved):
    """Companions of the cantilevers, not the paper's cases: no "At w = .. mm the FE is above
    the clamped model" line of their own; the same record in another study has one."""
    names = set(study_section.THREE_POINT_TWIN.values())
    twins = [r for r in solved[0] if r.name in names]
    assert len(twins) == 4 and all(r.study == study_section.TWIN_STUDY for r in twins)
    rows = [
        {"case": r.name, "fe_load_N": 1.0, "clamped_load_N": 1.1, "first_slip_F_ratio": 1.0}
        for r in twins
    ]
    assert upper_bound_findings(twins, rows) == []
    others = [dataclasses.replace(r, study="Fig. 5a") for r in twins]
    assert len(upper_bound_findings(others, rows)) == 4  # one per w_max


def _curve(w, force, onset):
    w, force = np.asarray(w, float), np.asarray(force, float)
    return FECurve(w, force, np.arange(len(w)) >= 4, {1: onset})


def test_a_cantilever_that_is_half_its_twin_has_every_ratio_one():
    """P(w) = F(w)/2 on the same points: every ratio 1; P(w) = 0.6 F(w) slipping earlier: the
    stiffness and energy 1.2, the onsets' ratio, the first slip's load at each curve's onset."""
    cant = model.CANTILEVER_PRESETS["cantilever-n2"]
    w0 = model.first_slip_deflection(cant)
    w = w0 * np.array([0.0, 0.4, 1.2, 2.0, 0.8, 0.4])
    f3 = np.array([0.0, 2.0, 5.0, 6.0, 1.0, 0.0])
    twin = _curve(w, f3, 0.6 * w0)
    half = study_section.StudyCase(None, cant, _curve(w, 0.5 * f3, 0.6 * w0))  # type: ignore[arg-type]
    t = study_section.compare_twin(half, twin)
    assert (t.stiffness, t.slip_load, t.slip_deflection, t.energy) == pytest.approx((1, 1, 1, 1))
    assert t.onsets == pytest.approx((1.0, 1.0))
    assert [w for w, _ in t.loads] == pytest.approx([0.5 * w0, 1.5 * w0, 2.0 * w0])
    assert [r for _, r in t.loads] == pytest.approx([1.0] * 3)
    early = study_section.StudyCase(None, cant, _curve(w, 0.6 * f3, 0.5 * w0))  # type: ignore[arg-type]
    t = study_section.compare_twin(early, twin)
    assert (t.stiffness, t.energy, t.slip_deflection) == pytest.approx((1.2, 1.2, 5 / 6))
    assert t.onsets == pytest.approx((5 / 6, 5 / 6))
    assert t.slip_load == pytest.approx(0.6 * 2.375 / (0.5 * 2.75))  # F3 at 0.5 and 0.6 w0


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
