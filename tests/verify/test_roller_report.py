"""The roller study's stored files (verify.studies.roller_files) and the report's "Roller supports"
section (verify.report.rollers): read, check, compare, render; a damaged stored study is named
and never used."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

from verify.report.page import ReportContent, write_report
from verify.report.rollers import (
    FIGURE,
    capstan_estimate,
    clamped_load,
    comparisons,
    markdown_rollers,
    profiles,
)
from verify.store.integrity import Damaged, StoredStudy
from verify.store.manifest import MANIFEST, Identity, write_manifest
from verify.store.records import CaseRecord
from verify.store.reference_index import update_index
from verify.studies.roller_files import (
    CSV_NAME,
    FIELDS_NAME,
    FOLDER,
    JSON_NAME,
    W_MAX,
    Run,
    read_study,
    write_study,
)

STAMP = {"date": "2026-12-16 00:00 UTC", "revision": "test", "software": "none"}
# what a study's record holds of its provenance (schema 2): the revision and time it ran
PROVENANCE = {"revision": "abc", "created": "2026-12-16T00:00:00+00:00", "revisions": ["abc"]}
N = 12
WS = (1.0, 4.0, W_MAX)
POINT, ROLLER = Run(N), Run(N, 5.0, 0.3)


def rows(point=1.05, roller=1.02):
    """F = factor x the clamped model's at each checkpoint: the point supports 5% over it,
    the rollers 2% over it (so the rollers remove 3/5 of the excess)."""
    out = []
    for run, factor in ((POINT, point), (ROLLER, roller)):
        for w in WS:
            F = factor * clamped_load(run, w)
            out.append(
                {
                    **run.labels(),
                    "w_mm": w,
                    "F_N": F,
                    "reaction_y_N": F / 2,
                    "contact_length_mm": 0.3 if run.is_roller else 0.0,
                    "centre_mm": 49.2 if run.is_roller else 50.0,
                }
            )
    return out


def fields():
    """Interface pressure 1.1 p at mid-span (1.3 p on the middle interface), 3 p (point) /
    2 p (rollers) at the support."""
    p = POINT.specimen.pressure
    out = []
    for run, peak in ((POINT, 3.0), (ROLLER, 2.0)):
        for j in range(1, N):
            for x in np.arange(0.0, 90.0, 1.0):
                mid = 1.3 if j == N // 2 else 1.1
                ratio = peak if abs(x - 50) < 1 else (mid if 5 < x < 45 else 1.0)
                out.append(
                    {**run.labels(), "face_from_top": j, "x_mm": x, "pressure_MPa": ratio * p}
                )
    return out


RUNS = [{**r.labels(), "completed": True, "stopped": ""} for r in (POINT, ROLLER)]


def store(folder):
    write_study(folder, rows(), fields(), RUNS, PROVENANCE)
    return folder


def test_the_comparison_of_a_good_study(tmp_path):
    study = read_study(store(tmp_path))
    assert isinstance(study, StoredStudy) and study.revision == "abc"
    (c,) = comparisons(study)  # one roller run
    assert c.run == ROLLER and c.w == W_MAX and c.completed
    assert c.excess_point == pytest.approx(0.05) and c.excess_roller == pytest.approx(0.02)
    assert c.share_removed == pytest.approx(0.6)
    assert c.curve_deviation == pytest.approx(1 - 1.02 / 1.05)
    assert c.centre_shift == pytest.approx(0.8) and c.contact_length == pytest.approx(0.3)
    by_run = {p.run: p for p in profiles(study)}
    assert by_run[POINT].band_mean == pytest.approx((10 * 1.1 + 1.3) / 11)
    assert by_run[POINT].band_middle == pytest.approx(1.3)
    assert by_run[POINT].support_peak == pytest.approx(3.0)
    assert by_run[ROLLER].support_peak == pytest.approx(2.0)
    # 1 mm pairs: the band 5 < x < 45 holds x = 6 .. 44 (38 mm of trapezoids at 0.1, 0.3 on
    # the middle interface); near the support the peak at x = 50 over two 1 mm trapezoids
    assert by_run[POINT].band_excess == pytest.approx((10 * 0.1 + 0.3) * 38 / 11)
    assert by_run[POINT].support_excess == pytest.approx(2.0 * 1.0)
    assert by_run[ROLLER].support_excess == pytest.approx(1.0 * 1.0)


def test_the_capstan_estimate_by_hand():
    """n = 12 at 8 mm, x = 25 mm: kappa = 24 x 8 x 25 / 100^3, N / p = 0.55 x (90 - 25)."""
    want = 1 + 0.55 * 65 * 24 * 8 * 25 / 1e6
    assert capstan_estimate(POINT, 8.0, np.array([25.0]))[0] == pytest.approx(want)
    assert capstan_estimate(POINT, 8.0, np.array([50.0]))[0] == pytest.approx(1.0)


def test_no_study_no_section(tmp_path):
    assert read_study(tmp_path) is None and markdown_rollers(None) == []


def _rewrite(folder, name, edit):
    """Change a CSV and re-seal its checksum and manifest (a damage past both)."""
    path = folder / name
    path.write_text(edit(path.read_text()))
    record = json.loads((folder / JSON_NAME).read_text())
    record["checksums"][name] = "sha256:" + hashlib.sha256(path.read_bytes()).hexdigest()
    (folder / JSON_NAME).write_text(json.dumps(record))
    _reseal(folder)


def _reseal(folder):
    """The folder's manifest written again for its present bytes, of the identity it had (a
    damage past the manifest: what a writer with a defect would store)."""
    m = json.loads((folder / MANIFEST).read_text())
    write_manifest(folder, Identity(m["case"], m["specimen"], m["revision"]))


def _first(text, column):
    return text.split("\n")[1].split(",")[column]


DAMAGE = [
    # (the file, the damage, sealed again, the reason)
    (CSV_NAME, lambda t: t.replace(_first(t, 5), "1.5", 1), False, "sha256"),
    (FIELDS_NAME, lambda t: t[: len(t) // 2], False, "sha256"),
    (CSV_NAME, lambda t: t.replace(_first(t, 5), "nan", 1), True, "not finite"),
    (CSV_NAME, lambda t: t.replace(_first(t, 5), "abc", 1), True, "not a number"),
    (CSV_NAME, lambda t: t.replace("reaction_y_N", "R", 1), True, "missing column reaction_y_N"),
    (CSV_NAME, lambda t: t.replace("\n12,point", "\n12,pin", 1), True, "not one of"),
    (CSV_NAME, lambda t: t.replace("\n12,roller,5.0", "\n12,roller,0.0", 1), True, "radius"),
    (CSV_NAME, lambda t: t + t.split("\n")[1] + "\n", True, "appears twice"),
    (CSV_NAME, lambda t: t.split("\n")[0] + "\n", True, "no rows"),
    (FIELDS_NAME, lambda t: t.replace(",0.0,0.0,1,", ",0.0,0.0,13,", 1), True, "face_from_top"),
    (FIELDS_NAME, lambda t: t.replace("pressure_MPa", "p", 1), True, "missing column"),
]


@pytest.mark.parametrize(("name", "damage", "seal", "reason"), DAMAGE)
def test_a_damaged_csv_is_named_and_not_used(tmp_path, name, damage, seal, reason):
    folder = store(tmp_path)
    if seal:
        _rewrite(folder, name, damage)
    else:
        (folder / name).write_text(damage((folder / name).read_text()))
    found = read_study(folder)
    assert isinstance(found, Damaged) and found.name == name and reason in found.reason, found
    md = "\n".join(markdown_rollers(found))
    assert "damaged and not used" in md and "|" not in md  # no table


@pytest.mark.parametrize(
    ("edit", "reason"),
    [
        (None, "missing"),
        ("{", "JSONDecodeError"),
        ("[]", "not a JSON object"),
        ('{"checksums": {}, "runs": []}', "schema none, expected 2"),
        ('{"schema": 1, "checksums": {}, "runs": []}', "schema 1, expected 2"),
        ('{"schema": 2, "runs": []}', "no checksums"),
        (
            '{"schema": 2, "checksums": {}, "runs": [{"support": "x", "completed": true}]}',
            "runs must be",
        ),
    ],
)
def test_a_damaged_or_missing_record_is_named(tmp_path, edit, reason):
    folder = store(tmp_path)
    if edit is None:
        (folder / JSON_NAME).unlink()
    else:
        (folder / JSON_NAME).write_text(edit)
        _reseal(folder)
    found = read_study(folder)
    assert isinstance(found, Damaged) and found.name == JSON_NAME and reason in found.reason


def test_a_missing_fields_file_is_named(tmp_path):
    folder = store(tmp_path)
    (folder / FIELDS_NAME).unlink()
    found = read_study(folder)
    assert isinstance(found, Damaged) and found.name == FIELDS_NAME


def test_a_resumed_study_keeps_its_completed_runs_and_revisions(tmp_path):
    """``--resume`` reads the stored study once, checked: its completed runs' rows, fields and
    statuses, and every revision they were solved at; a damaged study is never resumed."""
    from verify.studies.roller_study import stored_runs

    assert stored_runs(tmp_path / "none") == ([], [], [], [])
    runs = [RUNS[0], {**RUNS[1], "completed": False, "stopped": "no convergence"}]
    provenance = {**PROVENANCE, "revision": "def", "revisions": ["abc", "def"]}
    write_study(tmp_path, rows(), fields(), runs, provenance)
    got_rows, got_fields, statuses, revisions = stored_runs(tmp_path)
    assert {r["support"] for r in got_rows} == {"point"} and len(got_rows) == len(WS)
    assert {f["support"] for f in got_fields} == {"point"} and statuses == [RUNS[0]]
    assert revisions == ["abc", "def"]
    (tmp_path / JSON_NAME).write_text("{}")
    with pytest.raises(SystemExit, match=f"{JSON_NAME} in .* is damaged"):
        stored_runs(tmp_path)


def test_the_report_shows_the_section_before_the_cases(tmp_path):
    ref, out = tmp_path / "reference", tmp_path / "report"
    ref.mkdir()
    content = ReportContent([CaseRecord.missing("fig4b-n12")], "t", stamp=STAMP, reference_dir=ref)
    write_report(out, content)
    assert "Roller supports" not in (out / "summary.md").read_text()
    assert not (out / FIGURE).exists()
    store(ref / FOLDER)
    update_index(ref, [f"{FOLDER}/manifest.json"])  # the reference folder lists it
    write_report(out, content)
    md, page = (out / "summary.md").read_text(), (out / "index.html").read_text()
    assert (out / FIGURE).is_file() and f"![roller supports]({FIGURE})" in md
    assert "[Roller supports](#roller-supports)" in md
    assert md.index("## Roller supports") < md.index("## Cases")
    assert "| 12 | 5 | 0.3 | 8 |" in md and "| +5.0% | +2.0% | 0.60 |" in md
    assert "rollers with friction +2.0% (R = 5 mm; share of the excess removed 0.60)" in md
    assert "frictionless" not in md  # no frictionless run in this study
    assert "max \\|F_r/F_p - 1\\| on the curve" in md  # the header's bars escaped
    findings = md[md.index("## Findings") : md.index("## Roller supports")]
    assert "- Roller supports (reference/rollers, F at 8 mm" in findings
    assert "<li>Roller supports (reference/rollers" in page
    section = page[page.index("<h2 id='roller-supports'>") : page.index("<h2 id='cases'>")]
    assert "data:image/png;base64," in section and "<td>0.60</td>" in section
    (ref / FOLDER / CSV_NAME).write_text("damaged\n")
    write_report(out, content)
    assert not (out / FIGURE).exists()  # no stale figure of a damaged study
    assert "damaged and not used" in (out / "summary.md").read_text()


def test_the_stored_study_is_whole_and_states_the_finding():
    """reference/rollers: read whole; every roller run completed; frictionless rollers leave
    most of the n = 20 excess (they remove less than half of it), roller friction adds to it
    at both n; the interface pressure's excess lies along the span (more than twice the one
    within 5 mm of the support) on rollers and on points alike."""
    from verify.report.page import REFERENCE_DIR

    study = read_study(REFERENCE_DIR / FOLDER)
    assert isinstance(study, StoredStudy), study
    rows = comparisons(study)
    assert rows and all(r.completed for r in rows)
    assert {r.run.n_layers for r in rows} >= {12, 20}
    for r in rows:
        assert r.excess_point > 0  # the FE over the clamped model on point supports
        if r.run.friction == 0 and r.run.n_layers == 20:
            assert 0 < r.share_removed < 0.5
        if r.run.friction > 0:
            assert r.share_removed < 0
    prof = profiles(study)
    assert prof and all(p.band_excess > 2 * p.support_excess > 0 for p in prof)


def test_the_stored_studys_figure_draws_a_few_curves_per_panel():
    """Six ratio panels (n = 12, 16, 20 by mu_r = 0, 0.3) of three radii each, one colour per
    radius and no other encoding, and the pressure along x for each support on a panel of its
    own; the 18 curves and three encodings of one panel are gone."""
    from matplotlib.colors import to_rgb

    from verify.report.page import REFERENCE_DIR
    from verify.report.rollers import rollers_figure

    study = read_study(REFERENCE_DIR / FOLDER)
    assert isinstance(study, StoredStudy)
    fig = rollers_figure(study)
    try:
        curves = [
            [ln for ln in ax.get_lines() if not ln.get_label().startswith("_")] for ax in fig.axes
        ]
        assert len(fig.axes) == 8 and all(1 <= len(c) <= 4 for c in curves)
        ratios = curves[:6]
        for panel in ratios:
            assert sorted(ln.get_label() for ln in panel) == ["R = 10 mm", "R = 2.5 mm", "R = 5 mm"]
            assert len({to_rgb(ln.get_color()) for ln in panel}) == 3
            assert {ln.get_linestyle() for ln in panel} == {"-"}
            assert {ln.get_marker() for ln in panel} == {"o"}
        titles = [ax.get_title() for ax in fig.axes]
        assert "n = 20, point supports: interface pressure at w = 8 mm" in titles
    finally:
        fig.clf()
