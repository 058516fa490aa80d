"""Cases and runs are listed in natural order everywhere (``layerjam.order``): n8 before n12,
Lh5 before Lh10, in the suite, the report's records and the stored studies' tables."""

from __future__ import annotations

import json

from layerjam.order import natural_key, natural_sorted
from verify.cases.case_file import REFERENCE_DIR, load_suite
from verify.report import rollers, strategies, vacuum
from verify.report.page import read_records
from verify.store.manifest import Identity, write_manifest
from verify.store.records import CaseRecord
from verify.studies import roller_files, vacuum_files

PAPER = [
    "fig4b-n8",
    "fig4b-n12",
    "fig4b-n16",
    "fig4b-n20",
    "fig4c-n20-p24",
    "fig4c-n20-p48",
    "fig4f-mu0.2",
    "fig4f-mu0.3",
    "fig4f-mu0.4",
    "fig4f-mu0.5",
    "fig5a-Lh0",
    "fig5a-Lh5",
    "fig5a-Lh10",
    "fig5a-Lh20",
    "fig5a-Lh40",
]
# the cantilever study's cases and their three-point half models, around the figures' cases
CANTILEVER = [f"cantilever-n{n}-{load}" for n in (2, 4, 8, 20) for load in ("tip", "uniform")]
HALF_MODELS = [f"three-point-n{n}-Lc{lc}" for n, lc in ((2, 5), (4, 10), (8, 20), (20, 50))]


def test_digits_count_as_numbers():
    assert natural_sorted(reversed(PAPER)) == PAPER
    assert natural_key("n8") < natural_key("n12") < natural_key("N16")
    assert natural_sorted(["b", "a10", "a9"]) == ["a9", "a10", "b"]


def test_the_paper_suite_is_in_natural_order():
    assert [c.name for c in load_suite("paper")] == CANTILEVER + PAPER + HALF_MODELS


def test_records_found_on_disk_are_in_natural_order(tmp_path):
    for name in ("fig5a-Lh10", "fig5a-Lh5", "fig4b-n12", "fig4b-n8"):
        folder = tmp_path / "cases" / name
        folder.mkdir(parents=True)
        record = CaseRecord(name=name, study="s", claim="c", status="pass")
        (folder / "case.json").write_text(json.dumps(record.to_json()))
        write_manifest(folder, Identity(name, "sha256:x", "r"))  # as verify seals it
    names = [r.name for r in read_records(tmp_path)]
    assert names == ["fig4b-n8", "fig4b-n12", "fig5a-Lh5", "fig5a-Lh10"]


def test_the_strategy_table_is_in_natural_order():
    found = strategies.read_strategies(REFERENCE_DIR)
    assert isinstance(found, strategies.Strategies)
    assert [r.case for r in found.rows] == PAPER


def test_the_roller_tables_are_in_natural_order():
    found = roller_files.read_study(REFERENCE_DIR / roller_files.FOLDER)
    labels = [r.run.label for r in rollers.comparisons(found)]  # type: ignore[arg-type]
    assert labels == natural_sorted(labels) and len(labels) > 3
    assert [r.run.n_layers for r in rollers.comparisons(found)][0] == 12  # type: ignore[arg-type]
    runs = [p.run.label for p in rollers.profiles(found)]  # type: ignore[arg-type]
    assert runs == natural_sorted(runs)


def test_the_vacuum_table_is_in_order_of_n_then_p():
    found = vacuum_files.read_study(REFERENCE_DIR / vacuum_files.FOLDER)
    specimens = [(r.n_layers, r.pressure_kpa) for r in vacuum.comparisons(found)]  # type: ignore[arg-type]
    assert specimens == sorted(specimens)
