"""docs/results.md is written from reference/ by `python -m verify.report.results_page`, and
is current."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pandas as pd
import pytest

from verify.report import results_page
from verify.report.report_manifest import check_report, report_files
from verify.store.integrity import DamagedFile
from verify.store.manifest import Identity, write_manifest

REPO = Path(__file__).resolve().parents[2]
PAGE = REPO / "docs" / "results.md"


def copy_inputs(to: Path) -> Path:
    """The stored files the page is read from, copied into ``to``/reference with what their
    manifests vouch for: a file's whole folder (a top-level file: with the folder's
    manifests; the report's tables: with the report folder and its manifest)."""
    source, reference = REPO / "reference", to / "reference"
    for pattern in results_page.INPUTS:
        for path in source.glob(pattern):
            folder = path.parent.relative_to(source)
            if folder == Path("."):
                reference.mkdir(parents=True, exist_ok=True)
                for file in (path, *source.glob("*manifest.json")):
                    shutil.copy2(file, reference / file.name)
            else:
                shutil.copytree(path.parent, reference / folder, dirs_exist_ok=True)
    return reference


def test_the_stored_page_is_current(capsys):
    assert results_page.main(["--check"]) == 0, capsys.readouterr().err
    assert PAGE.read_text() == results_page.render(REPO / "reference")


def test_a_stale_page_fails_naming_the_difference(tmp_path, capsys):
    stale = tmp_path / "results.md"
    stale.write_text(PAGE.read_text().replace("| fig4b-n20 | pass |", "| fig4b-n20 | FAIL |", 1))
    readme = tmp_path / "README.md"
    readme.write_text((REPO / "README.md").read_text())
    assert results_page.main(["--check", "--out", str(stale), "--readme", str(readme)]) == 1
    err = capsys.readouterr().err
    assert "stale" in err and "-| fig4b-n20 | FAIL |" in err and "+| fig4b-n20 | pass |" in err


def test_a_missing_page_fails(tmp_path):
    absent = tmp_path / "absent.md"
    assert results_page.main(["--check", "--out", str(absent), "--readme", str(absent)]) == 1


def _edit_overview(reference: Path) -> Path:
    """Change fig4b-n20's load at w_max and largest excess in the copy's overview.csv."""
    overview = reference / "report" / "overview.csv"
    table = pd.read_csv(overview)
    table.loc[table.case == "fig4b-n20", ["fe_load_N", "max_excess_over_clamped"]] = [12.345, 0.2]
    table.to_csv(overview, index=False)
    return overview


def _options(reference: Path, tmp_path: Path) -> list[str]:
    out, readme = tmp_path / "results.md", tmp_path / "README.md"
    readme.write_text((REPO / "README.md").read_text())
    return ["--reference", str(reference), "--out", str(out), "--readme", str(readme)]


def test_an_edited_overview_is_refused_naming_it(tmp_path, capsys):
    reference = copy_inputs(tmp_path)
    results_page.render(reference)  # whole as stored
    overview = _edit_overview(reference)
    with pytest.raises(DamagedFile, match=re.escape(str(overview))):
        results_page.render(reference)
    with pytest.raises(DamagedFile, match=re.escape(str(overview))):
        results_page.headline(reference)
    assert results_page.main(_options(reference, tmp_path)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(overview) in err and "damaged" in err, err
    assert not (tmp_path / "results.md").exists()


def test_a_changed_input_changes_the_page(tmp_path):
    reference = copy_inputs(tmp_path)
    before = results_page.render(reference)
    report = reference / "report"
    identity = check_report(report, results_page.SUITE).identity
    _edit_overview(reference)
    write_manifest(report, identity, report_files(report))  # sealed again, as verify does
    after = results_page.render(reference)
    assert after != before
    assert "| fig4b-n20 | pass |" in after and "12.3 / 8.39 / 7.60" in after
    options = _options(reference, tmp_path)
    out, readme = Path(options[3]), Path(options[5])
    out.write_text(before)
    assert results_page.main(["--check", *options]) == 1
    assert results_page.main(options) == 0
    assert out.read_text() == after
    assert "| largest F FE / clamped model - 1 |" in readme.read_text()
    assert "| +2.67% to +20.0% |" in readme.read_text()  # the README's table follows
    assert results_page.main(["--check", *options]) == 0


def test_the_readme_table_is_written_between_its_markers():
    readme = (REPO / "README.md").read_text()
    table = readme[readme.index(results_page.README_BEGIN) : readme.index(results_page.README_END)]
    assert table.count("\n|") == len(results_page.headline(REPO / "reference"))
    assert "| cases | PASS: 27 cases - 17 passed, 10 with a known disagreement, 0 failed;" in table


def test_the_page_reads_every_section_it_names():
    page = PAGE.read_text()
    for title in (
        "The paper suite",
        "Where the paper's claims do not hold",
        "Studies",
        "Solution strategies",
        "Vacuum load models",
        "Roller supports",
        "Measured curve",
    ):
        assert f"## {title}" in page


@pytest.mark.parametrize(
    ("x", "text"),
    [
        (0.99727, "0.997"),
        (1.0036, "1.00"),
        (338.0, "338"),
        (489.6, "490"),
        (4.0e-7, "4.00e-07"),
        (None, ""),
    ],
)
def test_three_significant_digits(x, text):
    assert results_page.g(x) == text


def test_table_figures_carry_three_significant_digits():
    """Every decimal in a table cell of the page has at most 3 significant digits (the
    friction intervals, 4, where 3 would not separate their ends)."""
    for line in PAGE.read_text().splitlines():
        if not line.startswith("|") or "interval" in line:
            continue
        cells = line.split("|")
        cells = [c for c in cells if not re.search(r"\[\d", c)]  # the intervals
        for number in re.findall(r"(?<![\w.-])\d+\.\d+(?:e-?\d+)?", " ".join(cells)):
            mantissa = number.split("e")[0].replace(".", "").lstrip("0")
            assert len(mantissa) <= 3, f"{number} in {line}"


@pytest.mark.parametrize(
    "text", ['{"name": "x", "status": "pa', "", "[" * 100_000 + "]" * 100_000, "[1, 2]"]
)
def test_results_page_names_a_damaged_case_record(text, tmp_path, capsys, monkeypatch):
    page = results_page

    record = tmp_path / "reference" / "report" / "cases" / "fig4b-n20" / "case.json"
    record.parent.mkdir(parents=True)
    record.write_text(text)
    inputs = results_page.suite_inputs()["fig4b-n20"]  # the case file's inputs
    write_manifest(record.parent, Identity("fig4b-n20", inputs, "r"))  # as verify seals it
    with pytest.raises(ValueError, match=re.escape(str(record))):  # DamagedFile, CaseError
        page.declared_checks(tmp_path / "reference")
    monkeypatch.setattr(page, "render", page.declared_checks)  # the page's other inputs
    argv = ["--reference", str(tmp_path / "reference"), "--out", str(tmp_path / "results.md")]
    assert page.main([*argv, "--readme", str(tmp_path / "none.md")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and str(record) in err, err
    assert not (tmp_path / "results.md").exists()
