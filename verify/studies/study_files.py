"""What the stored studies share (``roller_files``, ``vacuum_files``): the entry's manifest
(``verify.store.manifest``) and the checks of a record's form, before its data files are
checked against its checksums.

A study's folder carries a whole-folder ``manifest.json``, written last by its writer
(``seal_study``): as its case the study's name, as its specimen the hash of the
study's inputs (``inputs_hash``: the record's fields that determine the result, not its
outcome, software or time) and the revision of the record. ``checked_study`` checks it
before anything of the folder is read: every file with its bytes and none unlisted, then the
record's form, then that the manifest's inputs hash and revision are the record's; ``Damaged``
naming the file otherwise."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from analytic import schema
from analytic.files import sha256_of
from verify.store.integrity import Damaged, DamagedFile, why
from verify.store.manifest import (
    MANIFEST,
    DamagedEntry,
    Identity,
    Manifest,
    check_manifest,
    write_manifest,
)


def inputs_hash(record: Mapping[str, Any], keys: Sequence[str]) -> str:
    """The canonical hash of a study's inputs: sorted compact JSON of the record's ``keys``
    (null for one absent).

    Parameters
    ----------
    record
        The study's record.
    keys
        The fields that determine its result (``roller_files.INPUTS``, ``vacuum_files.INPUTS``).

    Returns
    -------
    str
        ``sha256:<hex>``.
    """
    canonical = {k: record.get(k) for k in keys}
    blob = json.dumps(canonical, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return "sha256:" + hashlib.sha256(blob.encode()).hexdigest()


def seal_study(folder: Path, case: str, record: Mapping[str, Any], keys: Sequence[str]) -> Path:
    """Write the manifest of a study's folder (every file in it; after them all), after checking
    that the record's checksums hold: its case the study's name, its inputs hash of ``keys``
    and the record's revision.

    Parameters
    ----------
    folder
        The study's folder, holding its data files and record.
    case
        The study's name (``roller_files.FOLDER``, ``vacuum_files.FOLDER``).
    record
        The record (its ``checksums`` and ``revision``).
    keys
        The record's input fields.

    Returns
    -------
    Path
        The manifest written.
    """
    folder = Path(folder)
    for name, expected in record["checksums"].items():
        if sha256_of(folder / name) != expected:
            raise DamagedFile(f"{folder / name}: its sha256 is not the one its record holds")
    identity = Identity(case, inputs_hash(record, keys), str(record["revision"]))
    return write_manifest(folder, identity)


def checked_study(
    folder: Path,
    case: str,
    json_name: str,
    keys: Sequence[str],
    record_of: Callable[[Path], dict[str, Any]],
) -> dict[str, Any] | Damaged:
    """A study's record, once its folder's manifest holds (``check_manifest`` of the study's
    name: every file's bytes, none unlisted), the record is of its form (``record_of``) and the
    manifest names the record's inputs hash and revision; ``Damaged`` naming the file
    otherwise.

    Parameters
    ----------
    folder
        The study's folder.
    case
        The study's name.
    json_name
        Its record's file name.
    keys
        The record's input fields.
    record_of
        The study's check of the record's form (``DamagedFile`` if not).

    Returns
    -------
    dict[str, Any] | Damaged
        The record, or what is damaged and why.
    """
    try:
        manifest: Manifest = check_manifest(folder, case, whole=True)
    except DamagedEntry as err:
        return Damaged(err.path.name, err.reason)
    except DamagedFile as err:  # an unreadable manifest
        return Damaged(MANIFEST, why(err))
    try:
        record = record_of(folder / json_name)
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as err:
        return Damaged(json_name, why(err))
    ident = manifest.identity
    if ident.specimen != inputs_hash(record, keys):
        return Damaged(MANIFEST, f"the manifest of other inputs than {json_name}'s")
    if ident.revision != record["revision"]:
        return Damaged(MANIFEST, f"revision {ident.revision}, not {json_name}'s")
    return record


def study_record(
    path: Path, version: int, run_ok: Callable[[object], bool], runs_form: str, holds: str
) -> dict[str, Any]:
    """A stored study's JSON record, checked for its form; ``DamagedFile`` saying why not.

    Parameters
    ----------
    path
        The record file.
    version
        The schema version it must have.
    run_ok
        Whether one entry of its ``runs`` list is well formed.
    runs_form
        The form of a run, for the message (``{n_layers, ...}``).
    holds
        What the record holds the checksums of, for the message when it is missing.

    Returns
    -------
    dict[str, Any]
        The record, with its ``checksums`` a dict, ``runs`` a list of well-formed runs and
        ``revision`` and ``created`` strings.
    """
    if not path.is_file():
        raise DamagedFile(f"missing (it holds {holds})")
    data = json.loads(path.read_text())
    if not isinstance(data, dict):
        raise DamagedFile("not a JSON object")
    wrong = schema.mismatch(data, version)
    if wrong is not None:
        raise DamagedFile(wrong)
    if not isinstance(data.get("checksums"), dict):
        raise DamagedFile("no checksums")
    runs = data.get("runs")
    if not isinstance(runs, list) or not all(run_ok(r) for r in runs):
        raise DamagedFile(f"runs must be a list of {runs_form}")
    for key in ("revision", "created"):
        if not isinstance(data.get(key), str):
            raise DamagedFile(f"{key} must be a string")
    return data
