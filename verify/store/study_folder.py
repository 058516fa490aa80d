"""A stored study's folder written whole: its tables, then its record, last its manifest.

The roller and vacuum studies (``verify.studies.roller_files``, ``vacuum_files``) rewrite their
folder after each run, so that a study stopped part way is stored up to its last run. While it
is rewritten the folder has no ``manifest.json`` (``verify.store.manifest``): a study killed
mid-write reads as damaged, never as whole. The record holds the tables' sha256 under
``checksums``; the manifest, written last, every file's.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from analytic import schema
from analytic.files import sha256_of

from .io import write_csv, write_json
from .manifest import MANIFEST


def write_sealed_study(
    folder: Path,
    tables: Mapping[str, tuple[Sequence[str], Sequence[Mapping[str, Any]]]],
    record_name: str,
    version: int,
    record: Mapping[str, Any],
    seal: Callable[[Path], Path],
) -> Path:
    """Write a study's tables, then its record (``record`` with the tables' sha256 under
    ``checksums``, stamped with schema ``version``), last its manifest (``seal``), the old
    manifest removed first.

    Parameters
    ----------
    folder
        The study's folder (created).
    tables
        CSV file name -> (its columns, its rows, each holding at least those columns).
    record_name
        The record's file name.
    version
        The record's schema version (``analytic.schema``).
    record
        The record's fields before ``checksums`` (provenance, runs).
    seal
        The study's sealing of its folder (checks the record, writes the manifest).

    Returns
    -------
    Path
        The manifest written.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / MANIFEST).unlink(missing_ok=True)  # until the new manifest: not a whole study
    for name, (columns, rows) in tables.items():
        write_csv(folder / name, rows=[{c: r[c] for c in columns} for r in rows])
    sums = {name: sha256_of(folder / name) for name in tables}
    write_json(folder / record_name, schema.stamped(version, {**record, "checksums": sums}))
    return seal(folder)
