"""The results page reads a stored file only once its manifest vouches for it: a tampered
report table (overview, study table, measured metrics) or case record, FE reference, strategy
comparison or stored study ends ``python -m verify.report.results_page`` (and ``--check``) with
exit 2 and one line naming the file."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from verify.report import results_page
from verify.store.manifest import MANIFEST, Identity, write_manifest

REFERENCE = Path(__file__).resolve().parents[2] / "reference"


@pytest.fixture(scope="module")
def sealed(tmp_path_factory):
    """A copy of the reference folder with a report of the three cases the roller section
    needs, written by ``verify --use-reference`` (its case folders sealed by
    ``seal_case_dir``)."""
    from verify.cli import main

    ref = tmp_path_factory.mktemp("sealed") / "reference"
    shutil.copytree(REFERENCE, ref, ignore=shutil.ignore_patterns("report"))
    argv = ["verify", "--suite", "paper", "--use-reference", "--reference-dir", str(ref)]
    argv += ["--case", "fig4b-n12", "--case", "fig4b-n16", "--case", "fig4b-n20"]
    argv += ["--out", str(ref / "report")]
    assert main(argv) == 0
    return ref


@pytest.fixture
def reference(sealed, tmp_path):
    ref = tmp_path / "reference"
    shutil.copytree(sealed, ref)
    return ref


def _run(reference, capsys, *extra):
    out = reference.parent / "results.md"
    argv = ["--reference", str(reference), "--out", str(out)]
    argv += ["--readme", str(reference.parent / "README.md"), *extra]
    code = results_page.main(argv)
    return code, [line for line in capsys.readouterr().err.splitlines() if line.strip()]


def _case_record(ref):
    path = ref / "report" / "cases" / "fig4b-n20" / "case.json"
    record = json.loads(path.read_text())
    record["checks"][0]["fe"] *= 1.05  # well formed, of this schema
    path.write_text(json.dumps(record, indent=2) + "\n")
    return path


def _case_without_manifest(ref):
    path = ref / "report" / "cases" / "fig4b-n12" / MANIFEST
    path.unlink()
    return path


def _case_partial_manifest(ref):
    """A manifest that lists the record but not the images the report shows."""
    folder = ref / "report" / "cases" / "fig4b-n12"
    write_manifest(folder, Identity(folder.name, "sha256:" + "0" * 64, "test"), ["case.json"])
    return folder / MANIFEST


def _overview(ref):
    path = ref / "report" / "overview.csv"
    path.write_text(path.read_text().replace("pass", "fail", 1))
    return path


def _study_table(ref):
    path = next((ref / "report" / "studies").glob("*/table.csv"))
    path.write_text(path.read_text() + path.read_text().splitlines()[1] + "\n")
    return path


def _unlisted_metrics(ref):
    """A measured comparison's metrics that the report's manifest does not list."""
    path = ref / "report" / "measured" / "extra" / "metrics.csv"
    path.parent.mkdir(parents=True)
    path.write_text("metric,unit,measured,clamped,simply_supported,fe\n")
    return path


def _report_without_manifest(ref):
    path = ref / "report" / MANIFEST
    path.unlink()
    return path


def _report_of_another_suite(ref):
    report = ref / "report"
    identity = json.loads((report / MANIFEST).read_text())
    write_manifest(report, Identity("report:quick", identity["specimen"], "test"), ["overview.csv"])
    return report / MANIFEST


def _fe_record(ref):
    path = ref / "fig4b-n8" / "fe_record.json"
    record = json.loads(path.read_text())
    record["provenance"]["revision"] = "f" * 40
    path.write_text(json.dumps(record, indent=2) + "\n")
    return path


def _strategies(ref):
    path = ref / "strategy_agreement.csv"
    path.write_text(path.read_text().replace("0.0", "0.1", 1))
    return path


def _rollers(ref):
    path = ref / "rollers" / "rollers.csv"
    path.write_text(path.read_text() + path.read_text().splitlines()[1] + "\n")
    return path


def _vacuum(ref):
    path = ref / "vacuum_models" / "vacuum_models.json"
    path.write_text(path.read_text().replace('"follower"', '"follower" ', 1))
    return path


@pytest.mark.parametrize(
    "tamper",
    [
        _case_record,
        _case_without_manifest,
        _case_partial_manifest,
        _overview,
        _study_table,
        _unlisted_metrics,
        _report_without_manifest,
        _report_of_another_suite,
        _fe_record,
        _strategies,
        _rollers,
        _vacuum,
    ],
)
@pytest.mark.parametrize("check", [False, True], ids=["write", "check"])
def test_a_file_its_manifest_does_not_vouch_for_ends_the_page_naming_it(
    reference, capsys, tamper, check
):
    extra = ("--check",) if check else ()
    code, err = _run(reference, capsys, *extra)
    assert code in (0, 1), err  # whole: written, or (--check) current or stale
    named = tamper(reference)
    code, err = _run(reference, capsys, *extra)
    assert code == 2 and len(err) == 1 and str(named) in err[0], err
    assert "damaged" in err[0] and "Traceback" not in err[0]
