"""The report's "Solution strategies" section (verify.report.strategies): read, validate, render."""

from __future__ import annotations

import json
import math

import pytest

from verify.report.page import ReportContent, write_report
from verify.report.strategies import (
    CSV_NAME,
    JSON_NAME,
    MANIFEST_NAME,
    Strategies,
    html_strategies,
    markdown_strategies,
    read_strategies,
    seal_strategies,
)
from verify.store.integrity import Damaged
from verify.store.io import write_csv
from verify.store.reference_index import update_index

STAMP = {"date": "2026-12-13 00:00 UTC", "revision": "test", "software": "none"}
LABELS = {
    "reference": "penalty law, branch test rho = 1 (trial traction), revision 45f33a5",
    "candidate": "penalty law, rho = 0.01 <Alart-Curnier>",  # escaped in the HTML
}


def row(case, loading=1.23e-4, unloading=4.56e-4, f_wmax=-7.89e-5, energy=2.34e-3, s=(61.5, 32.25)):
    """A row as ``benchmarks/strategy_agreement.py``'s ``agreement()`` gives it."""
    return {
        "case": case,
        "loading_dev": loading,
        "unloading_dev": unloading,
        "F_wmax_rel": f_wmax,
        "loop_energy_rel": energy,
        "ref_steps": 135,
        "cand_steps": 120,
        "ref_iterations": 829,
        "cand_iterations": 374,
        "ref_median": 6.0,
        "cand_median": 3.0,
        "ref_seconds": s[0],
        "cand_seconds": s[1],
    }


def rows(**first):
    return [
        row("fig4b-n20", **first),
        row("fig4f-mu0.2", loading=2.5e-4, energy=-5.5e-3),
        row("fig5a-Lh0", energy=math.nan, s=(10.0, 20.0)),  # lossless; no loop energy
    ]


def store(folder, table, sidecar=LABELS):
    write_csv(folder / CSV_NAME, rows=table)
    if sidecar is not None:
        (folder / JSON_NAME).write_text(json.dumps(sidecar))
    else:
        (folder / JSON_NAME).unlink(missing_ok=True)
    seal_strategies(folder, "test")
    return folder


def test_a_good_table_renders_both_forms_with_the_numbers_and_the_verdict(tmp_path):
    found = read_strategies(store(tmp_path, rows()))
    assert isinstance(found, Strategies)
    assert found.reference == LABELS["reference"] and found.tolerance.force == 0.003
    md = "\n".join(markdown_strategies(found))
    page = "\n".join(html_strategies(found))
    for text in (md, page):
        assert "Solution strategies" in text
        for number in ("0.000123", "0.000456", "-7.89e-05", "0.00234", "-0.0055", "829 / 374"):
            assert number in text
        assert "6 / 3" in text and "61.5 / 32.25" in text
        assert (
            "Largest deviations: F 0.000456 (fig4b-n20), loop energy 0.0055 (fig4f-mu0.2)" in text
        )
        assert "all 3 cases within the tolerances" in text
        assert "Total seconds: reference 133.0, candidate 84.5" in text
    assert "| fig5a-Lh0 | 0.000123 | 0.000456 | -7.89e-05 | - |" in md  # lossless: "-"
    assert "max \\|dF\\|/F_max loading" in md  # a "|" does not split the Markdown table
    assert LABELS["reference"] in md and LABELS["candidate"] in md
    assert "&lt;Alart-Curnier&gt;" in page and "<Alart-Curnier>" not in page
    assert "<td>-</td>" in page and "class='pass'" in page


@pytest.mark.parametrize(
    "outside, what",
    [({"unloading": 3.5e-3}, "F"), ({"energy": -0.0125}, "loop energy"), ({"loading": 0.004}, "F")],
)
def test_one_case_outside_a_tolerance_flips_the_verdict(tmp_path, outside, what):
    found = read_strategies(store(tmp_path, rows(**outside)))
    md = "\n".join(markdown_strategies(found))
    page = "\n".join(html_strategies(found))
    for text in (md, page):
        assert "1 of 3 cases outside the tolerances: fig4b-n20" in text, what
        assert "within the tolerances" not in text
    assert "class='FAIL'" in page


def test_the_sidecars_tolerances_are_used_and_generic_labels_without_it(tmp_path):
    loose = {**LABELS, "tolerance": {"F": 0.005, "loop_energy": 0.02}}
    found = read_strategies(store(tmp_path, rows(loading=0.004), sidecar=loose))
    assert "all 3 cases within the tolerances (F 0.005, loop energy 0.02)" in "\n".join(
        markdown_strategies(found)
    )
    (tmp_path / JSON_NAME).unlink()  # deleted: its manifest lists it
    found = read_strategies(tmp_path)
    assert isinstance(found, Damaged) and found.name == JSON_NAME and "missing" in found.reason
    found = read_strategies(store(tmp_path, rows(loading=0.004), sidecar=None))
    assert isinstance(found, Strategies) and found.tolerance.force == 0.003
    md = "\n".join(markdown_strategies(found))
    assert "the strategy of the stored references" in md and "1 of 3 cases outside" in md


def test_without_the_file_there_is_no_section(tmp_path):
    (tmp_path / JSON_NAME).write_text(json.dumps(LABELS))  # a sidecar alone is not a section
    assert read_strategies(tmp_path) is None
    assert markdown_strategies(None) == [] and html_strategies(None) == []


def _drop_column(table):
    return [{k: v for k, v in r.items() if k != "unloading_dev"} for r in table]


def _set(col, value):
    def change(table):
        table[1] = {**table[1], col: value}
        return table

    return change


@pytest.mark.parametrize(
    "damage, reason",
    [
        (_drop_column, "missing column unloading_dev"),
        (_set("loading_dev", "abc"), "loading_dev = 'abc' is not a number"),
        (_set("unloading_dev", "inf"), "unloading_dev = 'inf' is not finite"),
        (_set("loop_energy_rel", "inf"), "loop_energy_rel = 'inf' is not finite"),
        (_set("F_wmax_rel", "nan"), "F_wmax_rel = 'nan' is not finite"),
        (_set("cand_seconds", "fast"), "cand_seconds = 'fast' is not a number"),
    ],
)
def test_a_damaged_table_is_reported_and_its_numbers_not_shown(tmp_path, damage, reason):
    table = damage(rows())
    found = read_strategies(store(tmp_path, table))
    assert isinstance(found, Damaged) and reason in found.reason
    md = markdown_strategies(found)
    page = "\n".join(html_strategies(found))
    assert md[2:] == ["## Solution strategies", "", md[4], ""]  # one line, no table
    for text in (md[4], page):
        assert f"{CSV_NAME} (reference folder) is damaged and not used" in text
        assert reason in text.replace("&#x27;", "'")
        for number in ("0.000123", "829", "Largest deviations", "<table", "Traceback"):
            assert number not in text


def test_an_unreadable_table_or_sidecar_is_damaged(tmp_path):
    (tmp_path / CSV_NAME).write_bytes(b"\xff\xfe\x00case,loading_dev\n")
    found = read_strategies(tmp_path)
    assert isinstance(found, Damaged) and "UnicodeDecodeError" in found.reason
    store(tmp_path, rows(), sidecar=None)
    (tmp_path / JSON_NAME).write_text('{"reference": "x", "tolerance": {"F": -1}}')
    found = read_strategies(tmp_path)
    assert isinstance(found, Damaged) and found.name == JSON_NAME
    (tmp_path / JSON_NAME).write_text("{not json")
    assert isinstance(read_strategies(tmp_path), Damaged)


def test_the_report_shows_the_section_after_the_studies(tmp_path):
    from verify.store.records import CaseRecord

    ref, out = tmp_path / "reference", tmp_path / "report"
    ref.mkdir()
    content = ReportContent([CaseRecord.missing("fig4b-n20")], "t", stamp=STAMP, reference_dir=ref)
    write_report(out, content)
    assert "Solution strategies" not in (out / "summary.md").read_text()
    assert "Solution strategies" not in (out / "index.html").read_text()

    store(ref, rows())
    update_index(ref, [MANIFEST_NAME])  # the reference folder lists it
    write_report(out, content)
    md, page = (out / "summary.md").read_text(), (out / "index.html").read_text()
    assert "[Solution strategies](#solution-strategies)" in md
    assert md.index('<a id="solution-strategies"></a>') < md.index("## Solution strategies")
    assert md.index("## Solution strategies") < md.index("## Cases")
    assert "all 3 cases within the tolerances" in md and "| fig4f-mu0.2 | 0.00025 |" in md
    assert "<a href='#solution-strategies'>Solution strategies</a>" in page
    assert page.index("<h2 id='solution-strategies'>") < page.index("<h2 id='cases'>")
    assert "<td>fig4f-mu0.2</td><td>0.00025</td>" in page


# --- the manifest: an edited, deleted or unlisted file, another set of references ---------------


def _edit_csv(folder):
    path = folder / CSV_NAME
    path.write_text(path.read_text().replace("0.000123", "0.000124"))  # well-formed
    return CSV_NAME


def _edit_json(folder):
    (folder / JSON_NAME).write_text(json.dumps({**LABELS, "candidate": "another"}))
    return JSON_NAME


def _delete_json(folder):
    (folder / JSON_NAME).unlink()
    return JSON_NAME


def _delete_csv(folder):
    (folder / CSV_NAME).unlink()
    return CSV_NAME


def _no_manifest(folder):
    (folder / MANIFEST_NAME).unlink()
    return MANIFEST_NAME


def _another_reference(folder):
    from verify.store.manifest import Identity, write_manifest

    # the entry of a compared case re-stored (other inputs) after the comparison was made
    write_manifest(folder / "fig4b-n20", Identity("fig4b-n20", "sha256:" + "0" * 64, "r"))
    return MANIFEST_NAME


@pytest.mark.parametrize(
    "tamper", [_edit_csv, _edit_json, _delete_json, _delete_csv, _no_manifest, _another_reference]
)
def test_a_file_the_manifest_does_not_vouch_for_is_damaged_and_not_shown(tmp_path, tamper):
    (tmp_path / "fig4b-n20").mkdir()
    store(tmp_path, rows())
    assert isinstance(read_strategies(tmp_path), Strategies)
    name = tamper(tmp_path)
    found = read_strategies(tmp_path)
    assert isinstance(found, Damaged) and found.name == name, found
    assert "0.000124" not in "\n".join(markdown_strategies(found))


def test_a_sidecar_written_after_the_manifest_is_not_used(tmp_path):
    store(tmp_path, rows(), sidecar=None)
    (tmp_path / JSON_NAME).write_text(json.dumps(LABELS))
    found = read_strategies(tmp_path)
    assert isinstance(found, Damaged) and found.name == JSON_NAME
    assert "not in strategy_agreement.manifest.json" in found.reason


def test_the_stored_comparison_is_vouched_for_by_its_manifest():
    from pathlib import Path

    reference = Path(__file__).resolve().parents[2] / "reference"
    assert isinstance(read_strategies(reference), Strategies)
