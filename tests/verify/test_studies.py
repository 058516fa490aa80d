"""Cross-case studies (Fig. 4b-f, 5a, 6): the ``sweep`` key, the grouping, tables, plots, report.

Fast: the FE side is the stored reference data (``reference/<case>/``), no solve.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from verify.cases.case_file import CaseError, load_case, load_suite

CASES_DIR = Path(__file__).resolve().parents[2] / "cases"

CASE = """
[case]
name = "x"
claim = "a claim"
suites = ["paper"]
{sweep}

[specimen]
preset = "paper-n20"

[solver]
w_max = 8.0

[[check]]
metric = "pre_slip_stiffness"
rtol = 0.01
"""


def test_sweep_key_is_not_an_fe_input(tmp_path):
    """Adding ``sweep`` leaves the FE cache key (hash of the FE inputs) unchanged."""
    plain, swept = tmp_path / "plain.toml", tmp_path / "swept.toml"
    plain.write_text(CASE.format(sweep=""))
    swept.write_text(CASE.format(sweep='sweep = "pressure"'))
    a, b = load_case(plain), load_case(swept)
    assert a.sweep is None and b.sweep == "pressure"
    assert a.key() == b.key()
    # the key of fig4b-n20, pinned: a study's field must not change it
    case = load_case(CASES_DIR / "fig4b-n20.toml")
    assert case.sweep == "n_layers"
    assert case.key() == "e91ab69c8cd4cc93"


def test_unknown_sweep_field_is_rejected(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text(CASE.format(sweep='sweep = "thickness"'))
    with pytest.raises(CaseError, match=r"bad\.toml.*sweep.*thickness"):
        load_case(p)


def test_paper_cases_declare_their_sweep():
    sweeps = {c.name: c.sweep for c in load_suite("paper")}
    assert {n for n, s in sweeps.items() if s == "n_layers"} == {
        f"fig4b-n{n}" for n in (8, 12, 16, 20)
    }
    assert {n for n, s in sweeps.items() if s == "pressure"} == {"fig4c-n20-p24", "fig4c-n20-p48"}
    assert sum(s == "friction" for s in sweeps.values()) == 4
    assert sum(s == "overhang" for s in sweeps.values()) == 5
    assert all(c.sweep is None for c in load_suite("quick"))


# --- grouping -------------------------------------------------------------------------------


def record(name, spec, w_max=8.0, status="pass"):
    """A case record as ``verify.suite.run`` writes it (only what the studies read)."""
    from verify.cases.case_file import CasePath
    from verify.store.records import CaseInputs, CaseRecord

    inputs = CaseInputs(spec, {}, {"w_max": w_max}, CasePath(w_max=w_max))
    return CaseRecord(name=name, study="", claim="", status=status, inputs=inputs)


def test_sweeps_group_cases_that_differ_in_the_swept_field_only():
    from analytic import Specimen
    from verify.studies.sweeps import sweep_groups

    base = Specimen()
    records = [
        record("n16", base.with_(n_layers=16)),
        record("n20", base),
        record("n12-p48", base.with_(n_layers=12, pressure=0.048)),  # two fields differ
        record("p48", base.with_(pressure=0.048)),
        record("n20-short", base, w_max=4.0),  # another path
    ]
    groups = sweep_groups(records, {"n16": "n_layers", "p48": "pressure"})
    members = {g.name: [r.name for r in g.members] for g in groups}
    assert members == {"n_layers": ["n16", "n20"], "pressure": ["p48", "n20"]}


def test_equal_values_count_once_and_a_second_group_gets_its_own_name():
    from analytic import Specimen
    from verify.studies.sweeps import sweep_groups

    base = Specimen()
    records = [
        record("a8", base.with_(n_layers=8)),
        record("a20", base),
        record("b20", base),  # same specimen as a20: one point, the declaring case kept
        record("c8", base.with_(n_layers=8, friction=0.3)),
        record("c20", base.with_(friction=0.3)),
    ]
    groups = sweep_groups(records, {"a8": "n_layers", "b20": "n_layers", "c8": "n_layers"})
    members = {g.name: [r.name for r in g.members] for g in groups}
    assert members == {"n_layers": ["a8", "b20"], "n_layers-2": ["c8", "c20"]}


def test_paper_sweeps():
    """fig4b-n20 is the 68 kPa point of the pressure sweep; not a friction or overhang point."""
    from verify.studies.sweeps import sweep_groups

    cases = load_suite("paper")
    records = [record(c.name, c.specimen, c.w_max) for c in cases]
    groups = sweep_groups(records, {c.name: c.sweep for c in cases if c.sweep})
    members = {g.name: [r.name for r in g.members] for g in groups}
    assert members == {
        "n_layers": ["fig4b-n8", "fig4b-n12", "fig4b-n16", "fig4b-n20"],
        "pressure": ["fig4c-n20-p24", "fig4c-n20-p48", "fig4b-n20"],
        "friction": [f"fig4f-mu0.{i}" for i in (2, 3, 4, 5)],
        "overhang": [f"fig5a-Lh{lh}" for lh in (0, 5, 10, 20, 40)],
    }


# --- tables and plots from the stored reference data -----------------------------------------

REFERENCE = Path(__file__).resolve().parents[2] / "reference"


@pytest.fixture(scope="module")
def paper_report(tmp_path_factory):
    """The paper suite's records against the stored FE, its studies and its report."""
    from verify.report.findings import analytic_findings
    from verify.report.page import ReportContent, read_records, write_report
    from verify.studies.sweeps import fe_curves, write_studies
    from verify.suite.run import run_cases

    out = tmp_path_factory.mktemp("paper")
    cases = load_suite("paper")
    run_cases(cases, out, out / "cache", None, progress=lambda m: None, reference=REFERENCE)  # type: ignore[arg-type]
    records = read_records(out, [c.name for c in cases])
    sweeps = {c.name: c.sweep for c in cases if c.sweep}
    curves = fe_curves(records, {c.name: REFERENCE / c.name for c in cases})
    studies = write_studies(out, records, sweeps, curves)
    write_report(out, ReportContent(records, "paper", analytic_findings(), studies))
    return out, {s.sweep.name: s for s in studies}


def read_table(path):
    import csv

    with open(path, newline="") as f:
        return {row["case"]: row for row in csv.DictReader(f)}


def stored_curve(name):
    """The stored FE curve read directly: loading (w, F) and the whole path."""
    import csv

    import numpy as np

    with open(REFERENCE / name / "fe_curve.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    w = np.array([float(r["w_mm"]) for r in rows])
    force = np.array([float(r["F_N"]) for r in rows])
    loading = np.array([r["unloading"] == "0" for r in rows])
    return w, force, loading


def test_fe_columns_are_the_stored_curves(paper_report):
    import numpy as np

    out, studies = paper_report
    table = read_table(studies["n_layers"].table)
    assert list(table) == ["fig4b-n8", "fig4b-n12", "fig4b-n16", "fig4b-n20"]
    for name, row in table.items():
        w, force, loading = stored_curve(name)
        assert float(row["fe_load_N"]) == pytest.approx(np.interp(8.0, w[loading], force[loading]))
        loop = float(np.sum(0.5 * (force[1:] + force[:-1]) * np.diff(w)))
        assert float(row["fe_energy_Nmm"]) == pytest.approx(loop, abs=1e-9)
    assert float(table["fig4b-n20"]["fe_load_N"]) == pytest.approx(9.046, abs=1e-3)


@pytest.mark.parametrize("sweep", ["n_layers", "pressure", "friction", "overhang"])
def test_model_columns_are_the_analytic_package(paper_report, sweep):
    """From a check's value (clamped energy, load_at) or computed: the same analytic numbers."""
    import analytic

    out, studies = paper_report
    cases = {c.name: c for c in load_suite("paper")}
    for name, row in read_table(studies[sweep].table).items():
        spec, w_max = cases[name].specimen, cases[name].w_max
        assert float(row["w_max_mm"]) == w_max
        w, _, loading = stored_curve(name)
        w_peak = float(w[loading].max())
        for hyp in ("clamped", "simply_supported"):
            load = analytic.load_at(analytic.loading_curve(spec, hyp), w_max)
            energy = analytic.dissipated_energy(spec, w_peak, hyp)
            assert float(row[f"{hyp}_load_N"]) == pytest.approx(float(load), rel=1e-12)
            assert float(row[f"{hyp}_energy_Nmm"]) == pytest.approx(energy, rel=1e-12)


def test_the_studies_show_the_papers_trends(paper_report):
    """Energy grows with n, p and mu; the clamped model is closer to FE than the simply
    supported one for every long-overhang case, the simply supported one for L_h = 0 (Fig. 6)."""
    out, studies = paper_report
    for sweep in ("n_layers", "pressure", "friction"):
        energies = [float(r["fe_energy_Nmm"]) for r in read_table(studies[sweep].table).values()]
        assert energies == sorted(energies) and energies[-1] > 30.0
        for row in read_table(studies[sweep].table).values():
            assert float(row["clamped_curve_error"]) <= float(row["simply_supported_curve_error"])
    overhang = read_table(studies["overhang"].table)
    err = {
        n: float(r["clamped_curve_error"]) - float(r["simply_supported_curve_error"])
        for n, r in overhang.items()
    }
    assert err["fig5a-Lh0"] > 0 and all(v < 0 for n, v in err.items() if n != "fig5a-Lh0")


def test_a_sweep_without_fe_data_is_noted(paper_report, tmp_path):
    """A member whose FE result is absent is left out of its sweep with a note."""
    from verify.report.page import read_records
    from verify.studies.sweeps import fe_curves, write_studies

    out, studies = paper_report
    members = ["fig4c-n20-p24", "fig4c-n20-p48", "fig4b-n20"]
    assert [r["case"] for r in studies["pressure"].rows] == members
    cases = load_suite("paper")
    records = read_records(out, [c.name for c in cases])
    dirs = {c.name: REFERENCE / c.name for c in cases if c.name != "fig4c-n20-p24"}
    sweeps = {c.name: c.sweep for c in cases if c.sweep}
    curves = fe_curves(records, dirs)
    studies = write_studies(tmp_path, records, sweeps, curves)
    pressure = {s.sweep.name: s for s in studies}["pressure"]
    assert [r["case"] for r in pressure.rows] == members[1:]
    assert any("fig4c-n20-p24" in n and "no FE data" in n for n in pressure.notes)


def test_fewer_than_two_cases_with_fe_skip_the_sweep(tmp_path):
    from analytic import Specimen
    from verify.studies.sweeps import write_studies

    base = Specimen()
    records = [record("n16", base.with_(n_layers=16), status="error"), record("n20", base)]
    (study,) = write_studies(tmp_path, records, {"n16": "n_layers"}, {})
    assert study.rows == () and study.table is None and study.images == ()
    assert study.notes == ("skipped: 0 of 2 cases have FE data",)
    assert not (tmp_path / "studies").exists()


# --- the report ------------------------------------------------------------------------------


def test_report_has_a_studies_section_with_its_images(paper_report):
    out, studies = paper_report
    md = (out / "summary.md").read_text()
    assert md.index("## Findings") < md.index("## Studies") < md.index("## Cases")
    for name in ("n_layers", "pressure", "friction", "overhang"):
        assert f"### {name} sweep: " in md
        for png in ("curves.png", "parameters.png"):
            assert (out / "studies" / name / png).stat().st_size > 10_000
            assert f"](studies/{name}/{png})" in md
    assert "| fig4b-n20 | 20 | 9.046 | 8.387 | 7.602 |" in md  # n, F(8 mm): FE, clamped, ss
    html = (out / "index.html").read_text()
    head, studies_part = html.split("<h2>Studies</h2>")
    # up to the next section (the stored studies' sections, then the cases)
    for following in ("solution-strategies", "vacuum-load-models", "cases"):
        studies_part = studies_part.split(f"<h2 id='{following}'>")[0]
    assert "<h2 id='findings'>Findings</h2>" in head
    assert studies_part.count("data:image/png;base64,") == 8  # embedded: self-contained
    assert 'src="studies/' not in html


def test_a_suite_without_sweeps_has_no_studies_section(tmp_path):
    from verify.cli.verify import sweeps_of
    from verify.report.page import ReportContent, read_records, write_report
    from verify.studies.sweeps import write_studies

    cases = load_suite("quick")
    records = read_records(tmp_path, [c.name for c in cases])  # all missing
    studies = write_studies(tmp_path, records, sweeps_of(cases), {})
    assert studies == []
    write_report(tmp_path, ReportContent(records, "quick", studies=studies))
    assert "Studies" not in (tmp_path / "summary.md").read_text()
    assert "Studies" not in (tmp_path / "index.html").read_text()


@pytest.mark.slow  # the whole stored paper suite through the command (CI runs it)
def test_verify_command_writes_the_studies_from_the_reference(tmp_path, monkeypatch):
    """The hook in ``layerjam verify``: sweeps from the case files, FE from reference/."""
    import verify.cli.verify as cmd
    from verify.cli import main

    monkeypatch.setattr(cmd, "_solver", lambda: pytest.fail("must not solve"))
    out = tmp_path / "report"
    args = ["verify", "--suite", "paper", "--use-reference", "--out", str(out)]
    main([*args, "--cache", str(tmp_path / "cache")])
    for name in ("n_layers", "pressure", "friction", "overhang"):
        assert (out / "studies" / name / "table.csv").is_file()
    assert "## Studies" in (out / "summary.md").read_text()


def test_two_runs_saving_one_plot_use_temporaries_of_their_own(tmp_path):
    """Two runs writing one --out's sweep plot at once: each through a temporary of its own
    (the fixed ``.curves.tmp.png`` made one of them fail), none left behind."""
    from verify.studies import sweeps

    names = []

    def figure():
        fig = sweeps.pyplot().figure(figsize=(1, 1))
        save = fig.savefig

        def savefig(path, **kwargs):
            names.append(Path(path).name)
            save(path, **kwargs)

        fig.savefig = savefig
        return fig

    png = tmp_path / "curves.png"
    sweeps._save(figure(), png)
    sweeps._save(figure(), png)
    assert len(set(names)) == 2 and png.read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["curves.png"]


# --- readable study plots and tables with units ----------------------------------------------

UNIT_SUFFIXES = ("_N", "_Nmm", "_mm", "_kPa")
UNITLESS = {"case", "n_layers", "friction", "clamped_curve_error", "simply_supported_curve_error"}


def test_every_table_column_carries_its_unit(paper_report):
    """The swept field is named with its unit (pressure in kPa, L_h in mm) like every other
    physical column; counts and ratios (n, mu, the relative curve errors) have none."""
    import csv

    _, studies = paper_report
    swept = {"n_layers": "n_layers", "pressure": "pressure_kPa", "friction": "friction"}
    swept["overhang"] = "overhang_mm"
    for name, study in studies.items():
        with open(study.table, newline="") as f:
            header = next(csv.reader(f))
        assert header[1] == swept[name]
        assert all(c in UNITLESS or c.endswith(UNIT_SUFFIXES) for c in header), header
    pressure = read_table(studies["pressure"].table)
    assert [float(r["pressure_kPa"]) for r in pressure.values()] == [24.0, 48.0, 68.0]
    overhang = read_table(studies["overhang"].table)
    assert [float(r["overhang_mm"]) for r in overhang.values()] == [0, 5, 10, 20, 40]


def _curves(study):
    from verify.store.fe_store import load_fe

    return {r.name: load_fe(REFERENCE / r.name) for r in study.sweep.members}


def _luminance(colour):
    from matplotlib.colors import to_rgb

    r, g, b = to_rgb(colour)
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def test_the_curves_figure_has_distinct_colours_and_a_legend(paper_report):
    """No end labels on top of each other: a legend, one distinct dark colour per member, and
    the overhang's L_h = 10, 20, 40 mm (one FE curve within 1e-3) as one entry."""
    import itertools

    import numpy as np
    from matplotlib.colors import to_rgb

    from verify.studies.sweeps import sweep_curves_figure

    _, studies = paper_report
    for name, study in studies.items():
        fig = sweep_curves_figure(study.sweep, _curves(study), study.title)
        try:
            assert len(fig.axes) == 2  # one panel per model
            for ax in fig.axes:
                assert not ax.texts  # no labels drawn at the curves' ends
                keys = [t.get_text() for t in ax.get_legend().get_texts()]
                members = [ln for ln in ax.get_lines() if ln.get_label() in keys[:-2]]
                colours = [to_rgb(ln.get_color()) for ln in members if ln.get_linestyle() == "-"]
                assert all(_luminance(c) < 0.7 for c in colours)
                for a, b in itertools.combinations(colours, 2):
                    assert np.linalg.norm(np.subtract(a, b)) > 0.3, (name, a, b)
                if name == "overhang":
                    assert keys[:3] == ["L_h = 0 mm", "L_h = 5 mm", "L_h = 10, 20, 40 mm"]
                if name == "n_layers":
                    assert keys[:4] == [f"n = {n}" for n in (8, 12, 16, 20)]
        finally:
            fig.clf()


def test_the_parameter_panels_are_padded_above_their_values(paper_report):
    import numpy as np

    from verify.studies.sweeps import sweep_parameters_figure

    _, studies = paper_report
    for study in studies.values():
        fig = sweep_parameters_figure(study.sweep.field, study.rows, study.title)
        for ax in fig.axes:
            top = max(np.nanmax(np.asarray(ln.get_ydata(), float)) for ln in ax.get_lines())
            assert ax.get_ylim()[1] >= 1.1 * top
        fig.clf()
