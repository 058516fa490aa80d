"""The manifest of a report's own tables: the files of the report folder that are read back
(by the results page) and that no case folder's manifest covers.

``layerjam verify`` writes it last, after everything else of the report: ``manifest.json`` in
the report folder, listing ``REPORT_FILES`` (the overview, the studies' tables, the measured
comparisons' metrics and fits; not the whole folder, since each case folder has its own). Its
identity: the case ``report:<suite>``, the hash of the suite's case names and their inputs
hashes (``suite_hash``) and the code revision. A reader checks it (``check_report``) before it
reads any of those files; one it does not vouch for is "damaged, not used".
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from pathlib import Path

from layerjam.revision import code_revision
from verify.store.manifest import Identity, Manifest, check_manifest, write_manifest

# the report's files read back, relative to the report folder (glob patterns)
REPORT_FILES = (
    "overview.csv",
    "studies/*/table.csv",
    "measured/*/metrics.csv",
    "measured/*/fit.csv",
)


def report_case(suite: str) -> str:
    """The case name of a suite's report in its manifest.

    Parameters
    ----------
    suite
        The suite's name (quick | paper).

    Returns
    -------
    str
        ``report:<suite>``.
    """
    return f"report:{suite}"


def suite_hash(inputs: Mapping[str, str]) -> str:
    """The hash of a report's cases: sorted compact JSON of case name -> inputs hash
    (``specimen_hash`` of each case's ``inputs()``).

    Parameters
    ----------
    inputs
        Case name -> its inputs hash.

    Returns
    -------
    str
        ``sha256:<hex>``.
    """
    blob = json.dumps(dict(inputs), sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return "sha256:" + hashlib.sha256(blob.encode()).hexdigest()


def report_files(report: Path) -> list[str]:
    """The files of ``REPORT_FILES`` that are in the report folder (relative POSIX paths,
    sorted).

    Parameters
    ----------
    report
        The report folder.

    Returns
    -------
    list[str]
        The paths.
    """
    found = {p for pattern in REPORT_FILES for p in report.glob(pattern) if p.is_file()}
    return sorted(p.relative_to(report).as_posix() for p in found)


def seal_report(report: Path, suite: str, inputs: Mapping[str, str]) -> Path:
    """Write the report folder's manifest of its ``REPORT_FILES`` (after every one of them).

    Parameters
    ----------
    report
        The report folder.
    suite
        The suite it reports.
    inputs
        Its cases: name -> inputs hash.

    Returns
    -------
    Path
        The manifest written.
    """
    identity = Identity(report_case(suite), suite_hash(inputs), code_revision())
    return write_manifest(report, identity, report_files(report))


def check_report(report: Path, suite: str) -> Manifest:
    """The report folder's manifest, checked: of the suite's report, every file of
    ``REPORT_FILES`` that is there listed with its bytes; ``DamagedFile`` naming the file
    otherwise.

    Parameters
    ----------
    report
        The report folder.
    suite
        The suite it must report.

    Returns
    -------
    Manifest
        The report's identity and files.
    """
    return check_manifest(report, report_case(suite), reads=report_files(report))
