"""Which code wrote a report and solved its FE curves, flagged where either is not the
checkout's: the report's revision and the FE results' (their ``fe_record.json`` provenance)."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from layerjam.revision import changed_between, code_revision, commits_between, short
from verify.store.fe_store import RECORD, read_record
from verify.store.manifest import check_manifest
from verify.store.provenance import FE_SOURCES
from verify.store.records import CaseRecord

FLAG = "⚠"


@dataclass(frozen=True)
class Revisions:
    """The report's revision, the checkout's, and the FE results' (revision -> cases)."""

    report: str
    checkout: str
    fe: Mapping[str, tuple[str, ...]]


def fe_revisions(records: Sequence[CaseRecord], out: Path) -> dict[str, tuple[str, ...]]:
    """The revision that solved each record's FE result, read from its FE folder's record.

    Parameters
    ----------
    records
        The cases' records (their ``fe_output`` relative to ``out/cases/<name>``).
    out
        The report folder.

    Returns
    -------
    dict[str, tuple[str, ...]]
        Revision -> the cases it solved ("unknown" for a folder without a readable record, or
        one its manifest does not vouch for).
    """
    found: dict[str, list[str]] = {}
    for r in records:
        folder = r.fe_folder(out / "cases" / r.name)
        if folder is None:
            continue
        revision = "unknown"
        if (folder / RECORD).is_file():
            try:
                check_manifest(folder, r.name, whole=True)  # a record its manifest vouches for
                revision = str(read_record(folder)["provenance"].get("revision", "unknown"))
            except (OSError, ValueError, KeyError, TypeError, AttributeError):
                revision = "unknown"
        found.setdefault(revision, []).append(r.name)
    return {k: tuple(v) for k, v in found.items()}


def read_revisions(report: str, records: Sequence[CaseRecord], out: Path) -> Revisions:
    """The report's revision against the checkout's (``code_revision``) and the FE results'.

    Parameters
    ----------
    report
        The revision writing the report (its stamp).
    records
        The cases' records.
    out
        The report folder.

    Returns
    -------
    Revisions
        The three.
    """
    return Revisions(report, code_revision(), fe_revisions(records, out))


def _same(a: str, b: str) -> bool:
    return a == b and not a.endswith("-dirty")


def revision_lines(
    rev: Revisions,
    behind: Callable[[str], int | None] = commits_between,
    fe_changed: Callable[[str], bool | None] = lambda r: changed_between(r, FE_SOURCES),
) -> list[str]:
    """The report's and the FE results' revisions in sentences, flagged (``FLAG``) where the
    report is not the checkout's clean revision, or where FE results are of FE code (``FE_SOURCES``)
    that changed since, may have (unknown) or had uncommitted changes.

    Parameters
    ----------
    rev
        The revisions.
    behind
        Revision -> how many commits the checkout is ahead of it (None: unknown).
    fe_changed
        Revision -> whether the FE code (``FE_SOURCES``) changed between it and the checkout.

    Returns
    -------
    list[str]
        One sentence for the report, one per FE revision.
    """
    lines = []
    report = f"Report written by revision {short(rev.report)}"
    if _same(rev.report, rev.checkout):
        lines.append(report + " (the checkout's).")
    elif rev.report.removesuffix("-dirty") == rev.checkout.removesuffix("-dirty"):
        lines.append(f"{FLAG} {report}: the checkout with uncommitted changes.")
    else:
        lines.append(f"{FLAG} {report}, not the checkout's {short(rev.checkout)}.")
    checkout = rev.checkout.removesuffix("-dirty")
    for revision, cases in rev.fe.items():
        what = (
            f"FE results of {len(cases)} case{'s' * (len(cases) != 1)} solved by {short(revision)}"
        )
        if _same(revision, rev.checkout) or revision == checkout:
            lines.append(what + " (the checkout's).")
            continue
        if revision == "unknown":
            lines.append(f"{FLAG} {what}: the revision is not recorded.")
            continue
        n = behind(revision)
        ahead = f"{n} commit{'s' * (n != 1)} before" if n is not None else "not"
        changed = fe_changed(revision)
        code = {
            True: "the FE code (fem, meshes, the FE runner) changed since: solve again to "
            "check the current code",
            False: "the FE code (fem, meshes, the FE runner) is unchanged since",
            None: "whether the FE code changed since is unknown",
        }[changed]
        # flagged unless the FE code is known to be the same: an FE result is always solved
        # before the commit that stores it
        flag = f"{FLAG} " if changed is not False or revision.endswith("-dirty") else ""
        lines.append(f"{flag}{what}, {ahead} the checkout's {short(rev.checkout)}; {code}.")
    return lines
