"""Typed records from case file to report: ``Case`` (path, settings), ``CaseRecord``, keys."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from verify.cases.case_file import CaseError, CasePath, load_case
from verify.store.records import CaseInputs, CaseRecord, CheckRecord

ROOT = Path(__file__).resolve().parents[2]
COMMITTED = sorted((ROOT / "reference" / "report" / "cases").glob("*/case.json"))


# --- the FE cache key is pinned ------------------------------------------------------------


def test_the_key_of_a_case_file_is_pinned():
    """The key of case inputs of schema 2 (every table, {} for one the file leaves out): a change of
    the inputs' form shows here, not as cache entries that are never found again."""
    case = load_case(ROOT / "cases" / "quick-n4-cycle.toml")
    assert case.key() == "fda189ee3a2fb94a"
    assert json.dumps(case.inputs()) == (
        '{"specimen": {"n_layers": 4, "thickness": 0.1, "width": 60.0, "span": 40.0, '
        '"overhang": 10.0, "youngs_modulus": 1700.0, "poisson_ratio": 0.156, "friction": 0.55, '
        '"pressure": 0.0068}, "mesh": {"element_length": 1.0}, "solver": {"w_max": 0.6, '
        '"initial_increment": 0.03, "max_increment": 0.06, "field_deflections": [0.45]}, '
        '"support": {}, "configuration": {}}'
    )


# --- the typed parts of a case ---------------------------------------------------------------


def test_a_case_has_its_path_and_settings_typed():
    case = load_case(ROOT / "cases" / "quick-n4-cycle.toml")
    assert case.load_path == CasePath(w_max=0.6, unload=True, field_deflections=(0.45,))
    assert (case.w_max, case.unload, case.field_deflections) == (0.6, True, (0.45,))
    assert case.settings.path.initial_increment == 0.03
    assert case.settings.path.max_increment == 0.06
    assert case.settings.contact.k_tangent == 1.0e4  # the default: not in the case file
    assert case.solver["field_deflections"] == [0.45]  # the table as written, for the key


def test_the_path_defaults():
    from analytic.specimen import DEFAULT_W_MAX

    assert CasePath.from_table({}, "x") == CasePath(DEFAULT_W_MAX, True, ())
    assert CasePath.from_table({"w_max": 4, "field_deflections": [2]}, "x").field_deflections == (
        2.0,
    )


CASE = """
[case]
name = "x"
claim = "a claim"
suites = ["quick"]

[specimen]
n_layers = 4

[solver]
w_max = 2.0
k_tangent = 3000.0

[[check]]
metric = "pre_slip_stiffness"
rtol = 0.01
"""


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        ("w_max = 2.0", "w_max = inf", r"\[solver\] w_max"),
        ("w_max = 2.0", "w_max = 0", r"\[solver\] w_max"),
        ("w_max = 2.0", 'w_max = "2"', r"\[solver\] w_max"),
        ("w_max = 2.0", "w_max = 2.0\nunload = 1", r"\[solver\] unload"),
        ("w_max = 2.0", "w_max = 2.0\nfield_deflections = [1.0, 2.5]", "field_deflections"),
        ("w_max = 2.0", "w_max = 2.0\nfield_deflections = 1.0", "field_deflections"),
        ("k_tangent = 3000.0", "k_tangnet = 3000.0", r"\[solver\] k_tangnet: unknown"),
        ("k_tangent = 3000.0", "k_tangent = 0.0", r"\[solver\] k_tangent: k_tangent must"),
        ("k_tangent = 3000.0", 'k_tangent = "soft"', r"\[solver\] k_tangent:.*float"),
        ("k_tangent = 3000.0", "reuse_factorization = true", "reuse_factorization"),  # removed
        ("k_tangent = 3000.0", "max_increment = 1e-6", r"\[solver\].*min_increment"),
    ],
)
def test_a_bad_solver_table_names_file_table_and_key(tmp_path, old, new, match):
    assert old in CASE
    p = tmp_path / "bad.toml"
    p.write_text(CASE.replace(old, new, 1))
    with pytest.raises(CaseError, match=r"bad\.toml: .*" + match):
        load_case(p)


def test_the_solver_table_reaches_the_settings(tmp_path):
    p = tmp_path / "x.toml"
    p.write_text(CASE)
    case = load_case(p)
    assert case.settings.contact.k_tangent == 3000.0
    assert case.settings.flat()["k_tangent"] == 3000.0 and case.w_max == 2.0


# --- the per-case record ---------------------------------------------------------------------


def test_there_are_committed_records():
    assert len(COMMITTED) >= 15


@pytest.mark.parametrize("path", COMMITTED, ids=[p.parent.name for p in COMMITTED])
def test_every_committed_record_round_trips(path):
    """Read as a ``CaseRecord`` and written back: the same JSON, to the byte."""
    text = path.read_text()
    record = CaseRecord.from_json(json.loads(text), where=str(path))
    assert json.dumps(record.to_json(), indent=2) + "\n" == text
    assert record.name == path.parent.name and record.has_fe
    assert all(isinstance(c, CheckRecord) for c in record.checks) and record.checks
    assert record.inputs is not None
    case = load_case(ROOT / "cases" / f"{record.name}.toml")
    assert record.inputs.to_json() == case.inputs()  # the committed report is of these cases
    assert record.specimen == case.specimen and record.path == case.load_path


def test_a_record_of_a_run_reads_back_equal(tmp_path):
    """What ``verify.suite.run`` writes is what the report reads."""
    from verify.compare.metrics import compare_case
    from verify.report.page import read_records
    from verify.store.fe_store import load_fe
    from verify.suite.run import CaseOutcome, _write_record, case_record, seal_case_dir

    case = load_case(ROOT / "cases" / "fig4b-n20.toml")
    fe = load_fe(ROOT / "reference" / "fig4b-n20")
    results = tuple(compare_case(case, fe))
    outcome = CaseOutcome(case, "pass", results, "", 1.5, True)
    _write_record(outcome, tmp_path, fe, "")
    seal_case_dir(case, tmp_path)
    (back,) = read_records(tmp_path)
    assert back == case_record(outcome, fe)
    assert back.inputs == CaseInputs.of(case) and back.w_max == 8.0
    label = "pre_slip_stiffness vs clamped"
    check = back.check(label)
    assert check is not None and check.kind == "rtol" and check.values is not None
    assert back.check("no such check") is None


def test_a_missing_record_has_no_inputs():
    record = CaseRecord.missing("never-run")
    assert record.status == "missing" and record.inputs is None and not record.has_fe
    with pytest.raises(ValueError, match="never-run.*no inputs"):
        record.specimen  # noqa: B018


def test_a_broken_record_names_its_file(tmp_path):
    from verify.report.page import read_records

    folder = tmp_path / "cases" / "x"
    folder.mkdir(parents=True)
    data = {**CaseRecord.missing("x").to_json(), "status": "maybe"}
    (folder / "case.json").write_text(json.dumps(data))
    with pytest.raises(CaseError, match=r"x/case\.json: not a case record.*status"):
        read_records(tmp_path)


def test_where_the_fe_files_are_round_trips():
    """``fe_source``/``fe_output``: always in the JSON ("" when unknown), read back as written."""
    record = CaseRecord.missing("x")
    assert (record.to_json()["fe_source"], record.to_json()["fe_output"]) == ("", "")
    data = {**record.to_json(), "fe_source": "solved", "fe_output": "/c/abc/fe"}
    back = CaseRecord.from_json(data)
    assert (back.fe_source, back.fe_output) == ("solved", "/c/abc/fe")
    assert back.to_json() == data


def test_a_record_of_another_schema_is_refused_naming_its_file(tmp_path):
    """A case.json of another schema version, or of none (one written before the field), is
    damaged and not used: the error names the file and both versions."""
    from verify.report.page import read_records
    from verify.store.records import SCHEMA

    data = CaseRecord.missing("x").to_json()
    folder = tmp_path / "cases" / "x"
    folder.mkdir(parents=True)
    older = {k: v for k, v in data.items() if k != "schema"}
    for record, shown in (({**data, "schema": SCHEMA + 1}, SCHEMA + 1), (older, "none")):
        (folder / "case.json").write_text(json.dumps(record))
        message = rf"x/case\.json: damaged, not used: schema {shown}, expected {SCHEMA}$"
        with pytest.raises(CaseError, match=message):
            read_records(tmp_path)


def test_a_record_without_a_field_is_refused():
    """Schema 2 has every field: a record without one is not a case record."""
    data = CaseRecord.missing("x").to_json()
    for key in ("message", "fe_source", "cached", "checks"):
        with pytest.raises(CaseError, match=f"not a case record: KeyError: '{key}'"):
            CaseRecord.from_json({k: v for k, v in data.items() if k != key})


def test_the_fe_folder_is_stored_relative_to_the_record_and_resolves_from_anywhere(
    tmp_path, monkeypatch
):
    """A run in ``work/`` stores ``.cache/fe/<key>`` relative to ``report/cases/x``; read from
    another working folder it is the same folder. An absolute path (older records) stays."""
    from verify.store.records import resolved_path, stored_path

    work = tmp_path / "work"
    entry, case_dir = work / ".cache" / "fe" / "key", work / "report" / "cases" / "x"
    entry.mkdir(parents=True)
    case_dir.mkdir(parents=True)
    monkeypatch.chdir(work)
    stored = stored_path(Path(".cache/fe/key"), Path("report/cases/x"))
    assert stored == "../../../.cache/fe/key"
    monkeypatch.chdir(tmp_path)
    record = CaseRecord.from_json({**CaseRecord.missing("x").to_json(), "fe_output": stored})
    assert record.fe_folder(case_dir) == entry.resolve()
    assert resolved_path(str(entry), tmp_path / "other") == entry.resolve()
    assert resolved_path("", case_dir) is None
