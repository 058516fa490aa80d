"""Comparison files (`verify.measured.comparison_file`): a measured curve, its specimen, fit and
scatter as one TOML file; `layerjam compare --case`, the suite's comparisons and the report
section."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from analytic import load_unload_cycle, preset
from verify.cases.case_file import CaseError
from verify.cli import main
from verify.measured.comparison_file import COMPARISONS_DIR, load_comparison, load_comparisons
from verify.measured.runs import read_comparisons, run_comparisons
from verify.report.measured import findings, html_comparisons, markdown_comparisons
from verify.report.page import verdict
from verify.store.reference_index import update_index

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "reference"
SHIPPED = COMPARISONS_DIR / "synthetic-paper-n20.toml"

# a comparison of a curve made by the clamped model itself (mu = 0.55), with noise
BASE = """
[comparison]
name = "model-made"
claim = "the clamped model's own curve, noise sd 0.01 N"
suites = ["quick"]
hypothesis = "clamped"

[measured]
file = "curve.csv"
at_w = [4.0, 8.0]

[specimen]
preset = "paper-n20"

[fit]
parameters = ["mu"]
bootstrap = 20

[scatter]
mu = "normal:0.05"
samples = 2000

[truth]
mu = 0.55
"""


def _model_curve(path: Path, noise: float = 0.01, seed: int = 3) -> Path:
    cyc = load_unload_cycle(preset("paper-n20"), 8.0, "clamped")
    wl = np.linspace(0.0, 8.0, 201)
    wu = np.linspace(8.0, cyc.residual_deflection, 60)[1:]
    f = np.concatenate([cyc.loading(wl), cyc.unloading_load(wu)])
    f += np.random.default_rng(seed).normal(0.0, noise, f.size)
    rows = [f"{w:.4f},{x:.6f}" for w, x in zip(np.concatenate([wl, wu]), f, strict=True)]
    path.write_text("w_mm,F_N\n" + "\n".join(rows) + "\n")
    return path


@pytest.fixture
def folder(tmp_path):
    d = tmp_path / "measured"
    d.mkdir()
    _model_curve(d / "curve.csv")
    (d / "model-made.toml").write_text(BASE)
    return d


def test_the_shipped_comparison_file_is_read():
    c = load_comparison(SHIPPED, REFERENCE)
    assert c.name == "synthetic-paper-n20" and set(c.suites) == {"quick", "paper"}
    assert c.measured.resolve() == ROOT / "data" / "measured" / "synthetic-paper-n20.csv"
    assert c.fe_reference == REFERENCE / "fig4b-n20"
    assert c.fit == ("friction",) and c.truth == {"friction": 0.55}
    assert {s.field for s in c.scatter} == {"friction", "pressure"}
    assert c.specimen == preset("paper-n20") and c.at_w == (4.0, 8.0)
    assert [x.name for x in load_comparisons("paper", COMPARISONS_DIR, REFERENCE)] == [c.name]


@pytest.mark.parametrize(
    "old, new, match",
    [
        ("[truth]", "[truths]", r"unknown table \[truths\]"),
        ('file = "curve.csv"', 'file = "curve.csv"\nunit = "mm"', r"\[measured\] unknown key unit"),
        ('file = "curve.csv"', 'file = "nothere.csv"', r"\[measured\] file: .*no such file"),
        ('file = "curve.csv"', 'file = "curve.csv"\nw_unit = "ft"', r"\[measured\] w_unit"),
        ("at_w = [4.0, 8.0]", "at_w = [4.0, 200.0]", r"\[measured\] at_w must be a finite"),
        ("at_w = [4.0, 8.0]", 'at_w = "4"', r"\[measured\] at_w: must be a list"),
        ("at_w = [4.0, 8.0]", 'fe_reference = "nowhere"', r"\[measured\] fe_reference: .*no such"),
        ('parameters = ["mu"]', 'parameters = ["nu"]', r"\[fit\] parameters: cannot fit 'nu'"),
        ("bootstrap = 20", "bootstrap = -1", r"\[fit\] bootstrap must be in"),
        ("bootstrap = 20", "bootstrap = 2.5", r"\[fit\] bootstrap: must be an integer"),
        ("bootstrap = 20", 'refine_fe = "yes"', r"\[fit\] refine_fe: must be true or false"),
        ("bootstrap = 20", "refine_fe = true\nfe_element_length = -1", r"\[fit\] fe_element_le"),
        ("bootstrap = 20", "fe_element_length = 2.0", r"\[fit\] fe_element_length: only with"),
        ('parameters = ["mu"]', 'parameters = ["E"]\nrefine_fe = true', r"\[fit\] refine_fe: ref"),
        ("[fit]", "[fit]\nw_max = 0.0", r"\[fit\] w_max must be a finite"),
        ('mu = "normal:0.05"', 'mu = "gauss:0.05"', r"\[scatter\] mu: .*normal:WIDTH"),
        ('mu = "normal:0.05"', "mu = 0.05", r"\[scatter\] mu: must be"),
        ("samples = 2000", "samples = 0", r"\[scatter\] samples must be in"),
        ("mu = 0.55\n", "mu = -1\n", r"\[truth\] mu: must be a number > 0"),
        ('hypothesis = "clamped"', 'hypothesis = "pinned"', r"\[comparison\] hypothesis"),
        ('name = "model-made"', 'name = "a/b"', r"\[comparison\] name"),
        ('preset = "paper-n20"', 'preset = "paper-n20"\npressure = 0.0', r"\[specimen\]"),
    ],
)
def test_bad_comparison_files_name_the_key(folder, old, new, match):
    path = folder / "model-made.toml"
    assert old in BASE
    path.write_text(BASE.replace(old, new, 1))
    with pytest.raises(CaseError, match=match):
        load_comparison(path, REFERENCE)


def _read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_compare_case_is_the_same_comparison_as_its_options(tmp_path, capsys):
    by_file, by_options = tmp_path / "file", tmp_path / "options"
    # the shipped file beside a copy of it (its curve in the same place), at_w off the default
    shipped = SHIPPED.read_text()
    assert "at_w = [4.0, 8.0]" in shipped
    (tmp_path / "cases" / "measured").mkdir(parents=True)
    copy = tmp_path / "cases" / "measured" / "copy.toml"
    copy.write_text(shipped.replace("at_w = [4.0, 8.0]", "at_w = [3.0, 6.5]"))
    (tmp_path / "data" / "measured").mkdir(parents=True)
    curve = ROOT / "data" / "measured" / "synthetic-paper-n20.csv"
    (tmp_path / "data" / "measured" / curve.name).write_bytes(curve.read_bytes())
    assert main(["compare", "--case", str(copy), "--out", str(by_file), "--no-plot"]) == 0
    options = ["--measured", str(curve)]
    options += ["--preset", "paper-n20", "--fe-reference", str(REFERENCE / "fig4b-n20")]
    options += ["--at-w", "3,6.5", "--fit", "mu", "--scatter", "mu=normal:0.05", "p=uniform:0.1"]
    assert main(["compare", *options, "--out", str(by_options), "--no-plot"]) == 0
    capsys.readouterr()
    assert "F_at_6.5mm" in (by_file / "metrics.csv").read_text()
    assert (by_file / "metrics.csv").read_text() == (by_options / "metrics.csv").read_text()
    assert (by_file / "bands.csv").read_text() == (by_options / "bands.csv").read_text()
    fit_file, fit_options = _read(by_file / "fit.csv"), _read(by_options / "fit.csv")
    assert [r["friction"] for r in fit_file] == [r["friction"] for r in fit_options]
    # the file states the truth: the record says how far the fit is from it
    record = json.loads((by_file / "comparison.json").read_text())
    clamped = next(r for r in record["fit"] if r["hypothesis"] == "clamped")
    assert clamped["friction_true"] == 0.55 and clamped["friction_covered"] is False
    assert clamped["friction_bias"] == pytest.approx(0.050, abs=0.005)


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--fit", "mu"], "--fit: not with --case"),
        (["--preset", "paper-n8"], "--preset: not with --case"),
        (["--samples", "10"], "--samples: not with --case"),
    ],
)
def test_options_beside_a_case_file_exit_2(tmp_path, capsys, extra, message):
    out = tmp_path / "out"
    assert main(["compare", "--case", str(SHIPPED), *extra, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err
    assert not out.exists()


def test_compare_without_a_curve_exit_2(tmp_path, capsys):
    assert main(["compare", "--out", str(tmp_path / "out")]) == 2
    assert "--measured" in capsys.readouterr().err


def test_a_model_made_curve_is_recovered_and_reported(folder, tmp_path):
    comparisons = load_comparisons("quick", folder, REFERENCE)
    out = tmp_path / "report"
    lines: list[str] = []
    assert run_comparisons(comparisons, out, lines.append) == []
    assert "model-made: 260 rows; clamped mu = 0.55" in lines[0]
    [record] = read_comparisons(out, ["model-made"])
    assert not record.error
    [row] = record.data["fit"]
    assert row["friction_covered"] is True and abs(row["friction_bias"]) < 1e-3
    assert row["friction_lo"] < 0.55 < row["friction_hi"]
    assert findings([record]) == [
        f"measured curve model-made: the clamped fit gives friction = {row['friction']:.4g} "
        f"[{row['friction_lo']:.4g}, {row['friction_hi']:.4g}] against the true 0.55 "
        f"({100 * row['friction_bias']:+.1f}%); the 95% interval covers it"
    ]
    text = "\n".join(markdown_comparisons([record]))
    assert "| clamped | friction |" in text and "| yes |" in text
    assert "![model-made](measured/model-made/compare.png)" in text
    assert "data:image/png;base64," in "".join(html_comparisons([record]))


def test_a_damaged_record_or_curve_is_named_and_fails_the_verdict(folder, tmp_path):
    comparisons = load_comparisons("quick", folder, REFERENCE)
    out = tmp_path / "report"
    run_comparisons(comparisons, out, lambda _: None)
    record_file = out / "measured" / "model-made" / "comparison.json"
    record_file.write_text(record_file.read_text()[:100])
    [damaged] = read_comparisons(out, ["model-made"])
    assert damaged.error.startswith("damaged: JSONDecodeError")
    assert "damaged" in "".join(html_comparisons([damaged]))
    assert f"**{damaged.error}**" in markdown_comparisons([damaged])
    assert findings([damaged]) == [f"measured curve model-made: {damaged.error}"]
    assert not verdict([_passing_record()], [damaged]) and verdict([_passing_record()], [])
    # the curve itself damaged after the file was checked: an error record, not a comparison
    (folder / "curve.csv").write_text("w_mm,F_N\n0,0\n1,nan\n")
    lines: list[str] = []
    assert run_comparisons(comparisons, out, lines.append) == ["model-made"]
    [failed] = read_comparisons(out, ["model-made"])
    assert failed.error.startswith("not run: MeasuredError") and not record_file.exists()
    assert "error: MeasuredError" in lines[0]
    assert read_comparisons(out, ["other"])[0].error == "missing: not run"


def test_a_record_of_another_schema_is_damaged_and_not_used(folder, tmp_path):
    """comparison.json and error.json of another schema version (or of none): damaged, named
    with both versions, never shown as this comparison."""
    from verify.measured.engine import SCHEMA

    comparisons = load_comparisons("quick", folder, REFERENCE)
    out = tmp_path / "report"
    run_comparisons(comparisons, out, lambda _: None)
    record_file = out / "measured" / "model-made" / "comparison.json"
    data = json.loads(record_file.read_text())
    assert data["schema"] == SCHEMA
    record_file.write_text(json.dumps({**data, "schema": SCHEMA + 1}))
    [damaged] = read_comparisons(out, ["model-made"])
    assert damaged.error == f"damaged: comparison.json: schema {SCHEMA + 1}, expected {SCHEMA}"
    record_file.unlink()
    error_file = out / "measured" / "model-made" / "error.json"
    error_file.write_text(json.dumps({"name": "model-made", "error": "x", "traceback": ""}))
    [damaged] = read_comparisons(out, ["model-made"])
    assert damaged.error == f"damaged: error.json: schema none, expected {SCHEMA}"


def _passing_record():
    from verify.store.records import CaseRecord

    return CaseRecord(name="x", study="", claim="", status="pass")


def test_verify_runs_the_suites_comparisons(tmp_path, monkeypatch, capsys):
    """`layerjam verify` with a case and a comparison file: the report has the section; with
    --report-only it is read back, not re-run; a case filter runs no comparison."""
    import verify.cli.verify as cmd
    from tests.verify.test_suite import CASE, model_fe

    cases = tmp_path / "cases"
    cases.mkdir()
    (cases / "a.toml").write_text(CASE.format(name="a-n20", n=20))
    measured = cases / "measured"
    measured.mkdir()
    _model_curve(measured / "curve.csv")
    # the comparison's FE reference (a case's name) is the entry of --reference-dir
    with_fe = BASE.replace("at_w = [4.0, 8.0]", 'at_w = [4.0, 8.0]\nfe_reference = "fig4b-n20"')
    (measured / "model-made.toml").write_text(with_fe)
    monkeypatch.setattr(cmd, "_solver", lambda: lambda c, w, p: model_fe(c))
    out = tmp_path / "out"
    common = ["--cases-dir", str(cases), "--cache", str(tmp_path / "cache"), "--out", str(out)]
    elsewhere = ["--reference-dir", str(tmp_path / "elsewhere")]
    (tmp_path / "elsewhere").mkdir()
    assert main(["verify", *common, *elsewhere]) == 2  # no fig4b-n20 there
    assert "elsewhere/fig4b-n20: no such folder" in capsys.readouterr().err
    shutil.copytree(REFERENCE / "fig4b-n20", tmp_path / "elsewhere" / "fig4b-n20")
    update_index(tmp_path / "elsewhere", ["fig4b-n20/manifest.json"])
    assert main(["verify", *common, *elsewhere]) == 0
    summary = (out / "summary.md").read_text()
    assert "## Measured curves" in summary and "### model-made" in summary
    assert "FE: " in summary and "elsewhere/fig4b-n20" in summary
    assert "1 measured-curve comparison, 0 failed" in capsys.readouterr().out
    # --report-only (after --case-index jobs) runs the comparisons with the report
    record = out / "measured" / "model-made" / "comparison.json"
    record.unlink()
    assert main(["verify", *common, "--report-only"]) == 0
    assert record.is_file() and "### model-made" in (out / "summary.md").read_text()
    other = tmp_path / "o2"
    assert main(["verify", *common[:4], "--out", str(other), "--case", "a-n20"]) == 0
    assert not (other / "measured").exists()
    # a malformed comparison file stops the run before any case is solved
    (measured / "model-made.toml").write_text(BASE.replace("bootstrap = 20", "bootstrap = -2"))
    monkeypatch.setattr(cmd, "_solver", lambda: pytest.fail("must not solve"))
    assert main(["verify", *common[:4], "--out", str(tmp_path / "o3")]) == 2
    assert "[fit] bootstrap" in capsys.readouterr().err


def test_a_fit_against_the_truth_is_covered_only_inside_its_interval():
    from verify.measured.engine import _against_truth

    for true, covered in ((0.49, False), (0.5, True), (0.55, True), (0.6, True), (0.61, False)):
        row = _against_truth("friction", 0.55, (0.5, 0.6), true)
        assert row["friction_covered"] is covered, true
        assert row["friction_bias"] == pytest.approx(0.55 / true - 1)
