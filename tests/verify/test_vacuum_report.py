"""The report's "Vacuum load models" section (verify.report.vacuum) and its stored files
(verify.studies.vacuum_files): read, check, compare, render; a damaged stored study is named and
never used."""

from __future__ import annotations

import json

import pytest

from verify.report.page import ReportContent, write_report
from verify.report.vacuum import (
    FIGURE,
    cohesive_stiffness,
    comparisons,
    markdown_vacuum,
    ratio_at,
    slip_deflection,
    tangential_estimate,
)
from verify.store.integrity import Damaged, StoredStudy
from verify.store.manifest import MANIFEST, Identity, write_manifest
from verify.store.records import CaseRecord
from verify.store.reference_index import update_index
from verify.studies.vacuum_files import (
    CSV_NAME,
    FOLDER,
    JSON_NAME,
    read_study,
    specimen_of,
    write_study,
)

STAMP = {"date": "2026-12-16 00:00 UTC", "revision": "test", "software": "none"}
# what a study's record holds of its provenance (schema 2): the revision and time it ran
PROVENANCE = {"revision": "abc", "created": "2026-12-16T00:00:00+00:00"}
N, KPA = 20, 68.0  # w0 = 1.79 mm
WS = (0.25, 0.5, 1.0, 2.0, 3.0)


def rows(factor_pre=1.004, factor_post=1.09, rise=6.0):
    """A follower curve F = K0 w and two models: dead_end_tension (factor_pre before w0,
    factor_post after) and dead (0.8 everywhere)."""
    s = specimen_of(N, KPA)
    k0, w0 = cohesive_stiffness(s), slip_deflection(s)
    out = []
    for model, f in (("follower", None), ("dead_end_tension", None), ("dead", 0.8)):
        for w in WS:
            factor = 1.0 if model == "follower" else f or (factor_pre if w < w0 else factor_post)
            out.append(
                {
                    "n_layers": N,
                    "pressure_kPa": KPA,
                    "model": model,
                    "w_mm": w,
                    "F_N": factor * k0 * w,
                    "top_rise_mm": rise * w / 3,
                }
            )
    return out


RUNS = [
    {"n_layers": N, "pressure_kPa": KPA, "model": m, "completed": True, "stopped": ""}
    for m in ("follower", "dead_end_tension")
] + [{"n_layers": N, "pressure_kPa": KPA, "model": "dead", "completed": False, "stopped": "x"}]


def store(folder, data=None):
    write_study(folder, data or rows(), RUNS, PROVENANCE)
    return folder


def test_the_comparison_of_a_good_study(tmp_path):
    study = read_study(store(tmp_path))
    assert isinstance(study, StoredStudy) and study.revision == "abc"
    by_model = {c.model: c for c in comparisons(study)}
    tension, dead = by_model["dead_end_tension"], by_model["dead"]
    assert tension.w0 == pytest.approx(1.79, abs=0.01)
    assert tension.pre_slip == pytest.approx((1.004, 1.004))  # the points at w <= w0 / 2 only
    assert tension.ratio_last == pytest.approx(1.09) and tension.w_last == 3.0
    assert dead.pre_slip == pytest.approx((0.8, 0.8)) and dead.estimate_last is None
    assert not dead.completed and dead.stopped == "x"
    assert ratio_at(study, N, KPA, "dead_end_tension", 2.0) == pytest.approx(1.09)
    assert ratio_at(study, N, KPA, "dead_end_tension", 1.5) is None
    s = specimen_of(N, KPA)
    want = 1 + tangential_estimate(s, 3.0, cohesive_stiffness(s) * 3.0, 6.0)
    assert tension.estimate_last == pytest.approx(want)


def test_the_tangential_estimate_by_hand():
    """n = 20, F_fol = 10 N at w = 3 mm, rise 6 mm: K_free = K0 / 400, share 6 / (0.55 x 90)
    x 20 / 19."""
    s = specimen_of(N, KPA)
    k_free = cohesive_stiffness(s) / 400
    share = 6.0 / (0.55 * 90.0) * 20 / 19
    assert tangential_estimate(s, 3.0, 10.0, 6.0) == pytest.approx((10 - 3 * k_free) * share / 10)


def test_no_study_no_section(tmp_path):
    assert read_study(tmp_path) is None and markdown_vacuum(None) == []


def _rewrite_csv(folder, edit):
    """Change the CSV and re-seal its checksum and manifest (a damage past both)."""
    path = folder / CSV_NAME
    path.write_text(edit(path.read_text()))
    record = json.loads((folder / JSON_NAME).read_text())
    import hashlib

    record["checksums"][CSV_NAME] = "sha256:" + hashlib.sha256(path.read_bytes()).hexdigest()
    (folder / JSON_NAME).write_text(json.dumps(record))
    _reseal(folder)


def _reseal(folder):
    """The folder's manifest written again for its present bytes, of the identity it had (a
    damage past the manifest: what a writer with a defect would store)."""
    m = json.loads((folder / MANIFEST).read_text())
    write_manifest(folder, Identity(m["case"], m["specimen"], m["revision"]))


def _first_f(text):
    return text.split("\n")[1].split(",")[4]


DAMAGE = [
    # (the damage, sealed again, the file named, the reason)
    (lambda t: t.replace(_first_f(t), "1.5", 1), False, CSV_NAME, "sha256"),
    (lambda t: t[: len(t) // 2], False, CSV_NAME, "sha256"),
    (lambda t: t.replace(_first_f(t), "nan", 1), True, CSV_NAME, "not finite"),
    (lambda t: t.replace(_first_f(t), "abc", 1), True, CSV_NAME, "not a number"),
    (lambda t: t.replace("top_rise_mm", "rise", 1), True, CSV_NAME, "missing column top_rise_mm"),
    (lambda t: t.replace("dead_end_tension", "dead_tension", 1), True, CSV_NAME, "not one of"),
    (lambda t: t.replace("follower", "dead_end_tension"), True, CSV_NAME, "appears twice"),
    (lambda t: t.split("\n")[0] + "\n", True, CSV_NAME, "no rows"),
]


@pytest.mark.parametrize(("damage", "seal", "name", "reason"), DAMAGE)
def test_a_damaged_csv_is_named_and_not_used(tmp_path, damage, seal, name, reason):
    folder = store(tmp_path)
    if seal:
        _rewrite_csv(folder, damage)
    else:
        (folder / CSV_NAME).write_text(damage((folder / CSV_NAME).read_text()))
    found = read_study(folder)
    assert isinstance(found, Damaged) and found.name == name and reason in found.reason, found
    md = "\n".join(markdown_vacuum(found))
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
        ('{"schema": 2, "checksums": {}, "runs": [{"model": "x"}]}', "runs must be"),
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


def test_the_report_shows_the_section_after_the_strategies(tmp_path):
    ref, out = tmp_path / "reference", tmp_path / "report"
    ref.mkdir()
    content = ReportContent([CaseRecord.missing("fig4b-n20")], "t", stamp=STAMP, reference_dir=ref)
    write_report(out, content)
    assert "Vacuum load models" not in (out / "summary.md").read_text()
    assert not (out / FIGURE).exists()
    store(ref / FOLDER)
    update_index(ref, [f"{FOLDER}/manifest.json"])  # the reference folder lists it
    write_report(out, content)
    md, page = (out / "summary.md").read_text(), (out / "index.html").read_text()
    assert (out / FIGURE).is_file() and f"![vacuum models]({FIGURE})" in md
    section = page[page.index("<h2 id='vacuum-load-models'>") : page.index("<h2 id='cases'>")]
    assert "data:image/png;base64," in section
    assert "[Vacuum load models](#vacuum-load-models)" in md
    assert md.index("## Vacuum load models") < md.index("## Cases")
    assert "| 20 | 68 | dead_end_tension | 1.79 | 1 | 3 | 1.09 |" in md  # 3 digits
    assert "<a href='#vacuum-load-models'>Vacuum load models</a>" in page
    assert page.index("<h2 id='vacuum-load-models'>") < page.index("<h2 id='cases'>")
    assert "<td>dead_end_tension</td><td>1.79</td><td>1</td>" in page


def test_the_stored_study_is_whole_and_states_the_finding():
    """reference/vacuum_models: read whole; dead_end_tension agrees with the follower model
    before slip on every specimen (within 1e-3); the control (the dead load per layer) agrees
    after slip too; at n = 20, 68 kPa the excess after slip is the tangential-load estimate's
    (within 2% of F at 3-4 mm)."""
    from verify.report.page import REFERENCE_DIR

    study = read_study(REFERENCE_DIR / FOLDER)
    assert isinstance(study, StoredStudy), study
    rows = comparisons(study)
    tension = [r for r in rows if r.model == "dead_end_tension"]
    assert len(tension) == 6 and all(r.pre_slip is not None for r in tension)
    assert all(abs(x - 1) < 1e-3 for r in tension for x in r.pre_slip)
    control = [r for r in rows if r.model == "dead_end_tension_per_layer"]
    assert control and all(abs(r.ratio_last - 1) < 1e-3 for r in control)
    s = specimen_of(20, 68.0)
    for w in (3.0, 3.5, 4.0):
        ratio = ratio_at(study, 20, 68.0, "dead_end_tension", w)
        assert ratio is not None and ratio > 1.1
        point = {
            p.model: p for p in study.points if (p.n_layers, p.pressure_kpa, p.w) == (20, 68.0, w)
        }
        estimate = 1 + tangential_estimate(
            s, w, point["follower"].force, point["dead_end_tension"].top_rise
        )
        assert ratio == pytest.approx(estimate, abs=0.02)
