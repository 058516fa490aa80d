"""The analytical model against the stored FE reference curves of the paper suite.

``reference/<case>/`` holds FE results of ``layerjam verify --suite paper --store-reference``
(CSV + JSON with provenance). These tests re-run the comparison in seconds without FE: if the
analytical package changes its predictions, the checks of the paper cases say so.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from verify.cases.case_file import load_suite
from verify.compare.metrics import compare_case
from verify.store.fe_store import has_fe, load_fe

REFERENCE = Path(__file__).resolve().parents[2] / "reference"
CASES = load_suite("paper")
STORED = [c for c in CASES if has_fe(REFERENCE / c.name)]


def test_every_paper_case_has_reference_data():
    """The whole paper suite is stored (until then: an expected failure naming what is missing)."""
    missing = [c.name for c in CASES if c not in STORED]
    if missing:
        pytest.xfail(f"paper cases without reference data yet: {missing}")
    assert all(has_fe(REFERENCE / c.name) for c in CASES)


def test_no_stale_reference_folders():
    """Every stored folder belongs to a paper case (or is the report of the stored suite, or
    a stored study the report reads: ``verify.report.vacuum``, ``verify.studies.roller_files``)."""
    from verify.report.vacuum import FOLDER
    from verify.studies.roller_files import FOLDER as ROLLERS

    names = {c.name for c in CASES} | {"report", FOLDER, ROLLERS}
    stale = [p.name for p in REFERENCE.glob("*") if p.is_dir() and p.name not in names]
    assert not stale, f"reference folders of no paper case: {stale}"


# Checks that a case expects to pass but the stored FE fails: findings, reported in docs/findings.md
# with these numbers and pinned at their size (error of the check), so that a change of the
# model or of the data shows either way.
KNOWN_DISAGREEMENTS = {
    # geometric stiffening of the cohesive 8-layer stack (nonlinear FE vs linear beam): +2.2%
    # at 8 mm (w/L = 0.08); the paper calls the response "linear" up to 8 mm
    ("fig4b-n8", "load_at @ 8 mm vs clamped"): 0.0222,
    # Fig. 5a (n = 20, to 4 mm): with L_h >= 10 mm the FE exceeds the clamped "upper bound" by up
    # to 1.5% near 4 mm (F(4 mm) = 7.918 N vs 7.803 N), beyond the 1% slack
    ("fig5a-Lh10", "upper_bound_excess vs clamped"): 0.0147,
    ("fig5a-Lh20", "upper_bound_excess vs clamped"): 0.0147,
    ("fig5a-Lh40", "upper_bound_excess vs clamped"): 0.0147,
}


@pytest.mark.parametrize("case", STORED, ids=[c.name for c in STORED])
def test_model_meets_the_paper_cases_on_stored_fe(case):
    fe = load_fe(REFERENCE / case.name)
    results = compare_case(case, fe)
    unexpected = []
    for r in results:
        known = KNOWN_DISAGREEMENTS.get((case.name, r.check.label))
        if known is not None:
            # declared in the case file (expect = "fail"): reported, not failing the case
            assert r.status == "known-disagreement", f"{r.check.label} now passes: {r.status}"
            assert r.error == pytest.approx(known, rel=0.05), r.check.label
        elif r.failed:
            unexpected.append(
                f"{r.check.label}: FE {r.fe:.4g} model {r.model:.4g} err {r.error:.3g} "
                f"tol {r.tolerance}"
            )
    assert not unexpected, unexpected


@pytest.mark.parametrize("case", STORED, ids=[c.name for c in STORED])
def test_reference_provenance(case):
    import json

    record = json.loads((REFERENCE / case.name / "fe_record.json").read_text())
    prov = record["provenance"]
    assert prov["specimen"] == case.specimen.as_dict()
    assert prov["mesh"] == case.mesh and prov["solver"] == case.solver
    assert prov["software"]["dolfinx"] and prov["revision"]


@pytest.mark.parametrize("case", STORED, ids=[c.name for c in STORED])
def test_reference_slip_fields_at_w_max(case):
    """The stored per-pair fields at w_max agree with the stored slip onsets: every interface
    the FE recorded as slipped slips over at least its onset fraction (half) of its span at
    w_max, the others not."""
    import csv
    import gzip
    import json

    import numpy as np

    with gzip.open(REFERENCE / case.name / "slip_fields_wmax.csv.gz", "rt") as f:
        rows = list(csv.DictReader(f))
    n = case.specimen.n_layers
    j = np.array([int(r["interface_from_top"]) for r in rows])  # fem.fields' numbering
    x = np.array([float(r["x_mm"]) for r in rows])
    slipping = np.array([int(r["status"]) == 1 for r in rows])
    assert set(j) == set(range(1, n))
    onset = json.loads((REFERENCE / case.name / "fe_record.json").read_text())["slip_onset_mm"]
    slipped = {int(i) for i in onset}  # the model's numbering, from the top too
    span = x <= 0.5 * case.specimen.span
    share = {i: slipping[(j == i) & span].mean() for i in range(1, n)}
    fraction = case.settings.path.onset_fraction  # 0.5; the uniform load's 0.05
    assert {i for i, s in share.items() if s >= fraction} == slipped
    assert (REFERENCE / case.name / "slip_wmax.png").stat().st_size > 1000
