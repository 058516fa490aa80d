"""What a researcher sees first in a report: what was checked, the verdict with its whole count,
the revisions flagged where they are not the checkout's, the overview figure, the findings each
stated once with every metric defined; then units in every table, relative paths, natural
order and the case sections' declared disagreements."""

from __future__ import annotations

import json
import re
from dataclasses import replace
from pathlib import Path

import pytest

from verify.cases.case_file import REFERENCE_DIR, load_suite
from verify.compare.metrics import METRICS
from verify.report.findings import check_findings, upper_bound_findings
from verify.report.legend import METRIC_DEFINITIONS
from verify.report.overview import overview_rows
from verify.report.overview_figure import FIGURE, write_overview_figure
from verify.report.page import ReportContent, markdown, read_records, write_report
from verify.report.revisions import FLAG, Revisions, revision_lines
from verify.report.strategies import todays_solver
from verify.report.verdict import tally
from verify.store.format import number_range
from verify.studies.sweeps import fe_curves, write_studies

STAMP = {"date": "2026-12-24 00:00 UTC", "revision": "a" * 40, "software": "none"}
SAME = Revisions("a" * 40, "a" * 40, {})


@pytest.fixture(scope="module")
def stored():
    """The stored paper report's records, their FE curves (reference/<case>) and overview."""
    records = read_records(REFERENCE_DIR / "report")
    dirs = {r.name: REFERENCE_DIR / r.name for r in records}
    records = [replace(r, fe_output=str(dirs[r.name])) for r in records]
    curves = fe_curves(records, dirs)
    return records, curves, overview_rows(records, curves)


@pytest.fixture(scope="module")
def report(stored, tmp_path_factory):
    records, curves, rows = stored
    out = tmp_path_factory.mktemp("report")
    sweeps = {c.name: c.sweep for c in load_suite("paper") if c.sweep is not None}
    studies = write_studies(out, records, sweeps, curves)
    assert write_overview_figure(out / FIGURE, records, studies, curves) is not None
    content = ReportContent(
        records, "paper", (), studies, rows, stamp=STAMP, suite="paper", revisions=SAME
    )
    write_report(out, content)
    return out, content


def test_the_verdict_counts_passed_disagreeing_findings_and_failures(stored):
    records = stored[0]
    t = tally(records)
    assert (t.cases, t.passed, t.disagreeing, t.failed) == (27, 17, 10, 0)
    assert (t.findings, t.finding_cases) == (11, 10) and t.ok
    failed = [replace(records[0], status="FAIL"), *records[1:]]
    assert not tally(failed).ok and tally(failed).failed == 1
    assert t.sentence().startswith("PASS: 27 cases - 17 passed, 10 with a known disagreement, 0 f")


def test_the_report_opens_with_the_paper_both_models_the_suite_verdict_and_figure(report):
    out, _ = report
    md = (out / "summary.md").read_text()
    top = md[: md.index("## Legend")]
    assert "Caruso et al." in top and "clamped" in top and "simply supported" in top
    assert "the paper suite, 27 cases" in top
    assert "### Verdict: PASS: 27 cases - 17 passed, 10 with a known disagreement, 0 failed" in top
    assert top.index("![overview](overview.png)") < top.index("## Findings")
    page = (out / "index.html").read_text()
    assert page.index("class='verdict pass'") < page.index('alt="the FE curves against both')
    assert page.index('alt="the FE curves against both') < page.index("id='findings'")
    assert (out / FIGURE).stat().st_size > 20_000


def test_a_revision_other_than_the_checkouts_is_flagged():
    clean = revision_lines(Revisions("a" * 40, "a" * 40, {"a" * 40: ("x",)}))
    assert not any(line.startswith(FLAG) for line in clean)
    old = revision_lines(
        Revisions("b" * 40, "a" * 40, {"c" * 40: ("x", "y")}),
        behind=lambda r: 20,
        fe_changed=lambda r: True,
    )
    assert old[0].startswith(FLAG) and "bbbbbbb" in old[0] and "aaaaaaa" in old[0]
    assert old[1].startswith(FLAG) and "2 cases solved by ccccccc, 20 commits before" in old[1]
    assert "changed since" in old[1]
    same = revision_lines(
        Revisions("a" * 40, "a" * 40, {"c" * 40: ("x",)}), lambda r: 1, lambda r: False
    )
    assert not same[1].startswith(FLAG) and "1 commit before" in same[1]  # stored, FE unchanged
    unsure = revision_lines(
        Revisions("a" * 40, "a" * 40, {"c" * 40 + "-dirty": ("x",)}), lambda r: 1, lambda r: False
    )
    assert unsure[1].startswith(FLAG)
    dirty = revision_lines(Revisions("a" * 40 + "-dirty", "a" * 40 + "-dirty", {}))
    assert dirty[0].startswith(FLAG) and "uncommitted" in dirty[0]


def test_each_finding_is_stated_once_with_its_range_and_cases(stored):
    lines = check_findings(stored[0])
    between = [line for line in lines if line.startswith("between_bounds")]
    excess = [line for line in lines if line.startswith("upper_bound_excess")]
    assert len(between) == 1 and len(excess) == 1
    assert "9 cases: " in between[0] and re.search(r"FE 0\.2\d+ to 0\.5\d+", between[0])
    assert "3 cases: fig5a-Lh10, fig5a-Lh20, fig5a-Lh40" in excess[0]


def test_the_headline_the_fe_above_the_clamped_upper_bound_is_computed(stored):
    records, _, rows = stored
    at8 = upper_bound_findings(records, rows)[0]
    assert at8.startswith("At w = 8 mm the FE is above the clamped model")
    assert "in 9 of 9 cases" in at8 and "(fig4f-mu0.2) to +8.68% (fig4c-n20-p48)" in at8
    bigger = [{**r, "fe_load_N": 2 * r["fe_load_N"]} for r in rows]
    assert "+8.68%" not in upper_bound_findings(records, bigger)[0]
    at4 = upper_bound_findings(records, rows)[1]  # the overhang sweep: fig5a-Lh0 lies below
    assert "in 4 of 5 cases that slip before it, below it in the others: " in at4


def test_every_metric_is_defined_in_the_legend(report):
    assert set(METRIC_DEFINITIONS) == set(METRICS)
    md = (report[0] / "summary.md").read_text()
    legend = md[md.index("## Legend") : md.index("Case status:")]
    for metric in ("between_bounds", "upper_bound_excess", "slip_order", "load_at"):
        assert f"- **{metric}**: " in legend


def test_a_case_section_shows_its_known_disagreement_and_its_claim_is_true(report):
    md = (report[0] / "summary.md").read_text()
    section = md[md.index("### fig5a-Lh10") : md.index("### fig5a-Lh20")]
    assert section.startswith("### fig5a-Lh10 (pass, with 1 known disagreement)")
    assert "- Known disagreement, upper_bound_excess vs clamped: FE 0.0147" in section
    assert "from L_h = 10 mm on, the FE lies up to 1.5% above the clamped model" in section
    claim = next(c for c in load_suite("paper") if c.name == "fig5a-Lh10").claim
    assert '"all the possible behaviors obtained by varying L_h fall between' in claim
    assert "The FE does not" in claim


def test_the_cases_table_names_both_times_and_no_path_is_absolute(report):
    out, _ = report
    md = (out / "summary.md").read_text()
    assert "| case | study | status | FE solve [s] | comparison [s] | FE curve | FE files |" in md
    cases = md[md.index("## Cases") :].splitlines()
    row = next(line for line in cases if line.startswith("| [fig4b-n20]"))
    solve = json.loads((REFERENCE_DIR / "fig4b-n20" / "fe_record.json").read_text())
    assert f"| {solve['meta']['wall_time']:#.3g} |" in row  # the FE's time, not the compare's
    assert "`reference/fig4b-n20`" in row
    for page in (md, (out / "index.html").read_text()):
        assert not re.search(r"(?<![\w.])/(work|tmp|home|root)/", page)


def test_every_table_states_units(report):
    md = (report[0] / "summary.md").read_text()
    text_columns = {
        "case", "study", "status", "check", "model", "run", "support", "metric", "unit", "n",
        "hypothesis", "parameter", "FE curve", "FE files", "covered", "error (kind)", "tolerance",
        "FE", "measured", "clamped", "simply supp.", "estimate", "95% interval", "bootstrap",
        "true", "bias",
    }  # fmt: skip
    lines = md.splitlines()
    headers = [lines[i] for i in range(len(lines) - 1) if lines[i + 1].startswith("|---")]
    assert len(headers) > 8
    for header in headers:
        for cell in [c.strip() for c in re.split(r"(?<!\\)\|", header)[1:-1]]:
            assert "[" in cell or cell in text_columns, (cell, header)


def test_a_range_prints_with_to_and_three_digits():
    assert number_range([-2.1701, -2.1333]) == "-2.17 to -2.13"
    assert number_range([0.28892, 0.28896]) == "0.289"
    assert number_range([float("nan")]) == "-"


def test_the_solver_section_describes_todays_defaults():
    from fem.settings import PathSettings

    text = todays_solver()
    assert f"curve_tolerance = {PathSettings().curve_tolerance:g}" in text
    assert "FE code" not in text and "docs/changelog.md" in text


def test_the_stored_cases_table_lists_cases_in_natural_order(report):
    md = (report[0] / "summary.md").read_text()
    order = re.findall(r"^\| \[(fig[^\]]+)\]", md[md.index("## Cases") :], re.M)
    assert order[:4] == ["fig4b-n8", "fig4b-n12", "fig4b-n16", "fig4b-n20"]
    assert order[-5:] == ["fig5a-Lh0", "fig5a-Lh5", "fig5a-Lh10", "fig5a-Lh20", "fig5a-Lh40"]
    assert Path(report[0] / FIGURE).is_file() and markdown(report[1], report[0])


def test_a_report_with_a_missing_case_states_it_and_its_findings(stored, tmp_path):
    records, _, rows = stored
    from verify.store.records import CaseRecord

    with_missing = [*records, CaseRecord.missing("not-run")]
    assert len(upper_bound_findings(with_missing, rows)) == 2
    content = ReportContent(with_missing, "t", overview=rows, stamp=STAMP, revisions=SAME)
    assert "1 failed" in markdown(content, tmp_path)
