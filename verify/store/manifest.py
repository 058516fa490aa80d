"""The manifest of a stored entry: which case it is, of which inputs, from which code, and the
sha256 of every file in it.

Every folder a result is read back from (an FE result in ``reference/<case>/`` or in the run
cache, a case's folder of a report, the reference folder's strategy comparison) carries a
``manifest.json`` written last: ``schema``, the ``case`` it belongs to, the ``specimen`` hash (a
canonical sha256 of the inputs record: specimen, mesh, solver, support, configuration), the
``revision`` of the code that produced it, and ``files``: each file's path in the folder and its
sha256, the records included. ``check_manifest`` is the one test a reader applies before it
reads anything: the manifest is whole and of this schema, belongs to the case (and inputs) the
reader asks for, every listed file has its bytes and (for a folder entry) no file is left
unlisted; otherwise ``DamagedFile`` naming the file: "damaged, not used".
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from analytic import schema
from analytic.files import sha256_of

from .integrity import DamagedFile
from .io import read_json, write_json

MANIFEST = "manifest.json"
SCHEMA = 1  # the form of a manifest (docs/output-files.md)
# What determines a result (``Case.inputs``): the specimen record's fields, {} for one left out
INPUT_KEYS = ("specimen", "mesh", "solver", "support", "configuration")
# Never part of an entry: the lock a run holds while it looks at a cache entry
UNLISTED = (".lock",)


class DamagedEntry(DamagedFile):
    """A file of an entry that its manifest does not vouch for; ``path`` names it."""

    def __init__(self, path: Path, reason: str) -> None:
        super().__init__(f"{path}: damaged, not used: {reason}")
        self.path = path
        self.reason = reason


@dataclass(frozen=True)
class Identity:
    """What an entry is: its case's name, the hash of its inputs (``specimen_hash``) and the
    code revision that produced it."""

    case: str
    specimen: str
    revision: str


@dataclass(frozen=True)
class Manifest:
    """A checked manifest: the entry's identity and its files (path -> ``sha256:<hex>``)."""

    identity: Identity
    files: Mapping[str, str]


def specimen_hash(inputs: Mapping[str, Any]) -> str:
    """The canonical hash of a specimen / configuration record (``Case.inputs`` or the inputs
    a stored provenance repeats): sorted compact JSON of its ``INPUT_KEYS``, {} for one absent.

    Parameters
    ----------
    inputs
        A mapping holding (some of) ``INPUT_KEYS``; other keys are ignored.

    Returns
    -------
    str
        ``sha256:<hex>``.
    """
    canonical = {k: inputs.get(k) or {} for k in INPUT_KEYS}
    blob = json.dumps(canonical, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return "sha256:" + hashlib.sha256(blob.encode()).hexdigest()


def entry_files(folder: Path, manifest: str = MANIFEST) -> list[str]:
    """Every file below ``folder`` (relative POSIX paths, sorted), but the manifest and
    ``UNLISTED``.

    Parameters
    ----------
    folder
        The entry's folder.
    manifest
        The manifest's file name.

    Returns
    -------
    list[str]
        The paths.
    """
    skip = {manifest, *UNLISTED}
    return sorted(
        p.relative_to(folder).as_posix()
        for p in folder.rglob("*")
        if (p.is_file() or p.is_symlink()) and p.relative_to(folder).as_posix() not in skip
    )


def write_manifest(
    folder: str | Path,
    identity: Identity,
    names: Sequence[str] | None = None,
    manifest: str = MANIFEST,
) -> Path:
    """Write the manifest of ``folder`` (atomically; after every file it lists).

    Parameters
    ----------
    folder
        The entry's folder.
    identity
        Its case, inputs hash and code revision.
    names
        The files it covers (paths relative to ``folder``); None: every file of the folder
        (``entry_files``), which ``check_manifest`` then requires to be all there is.
    manifest
        The manifest's file name.

    Returns
    -------
    Path
        The manifest written.
    """
    folder = Path(folder)
    listed = entry_files(folder, manifest) if names is None else sorted(names)
    record = {
        schema.KEY: SCHEMA,
        "case": identity.case,
        "specimen": identity.specimen,
        "revision": identity.revision,
        "whole_folder": names is None,
        "files": {name: sha256_of(folder / name) for name in listed},
    }
    return write_json(folder / manifest, record)


def check_manifest(
    folder: str | Path,
    case: str | None = None,
    specimen: str | None = None,
    manifest: str = MANIFEST,
    reads: Sequence[str] = (),
    whole: bool = False,
) -> Manifest:
    """The manifest of ``folder``, checked: of schema ``SCHEMA``, of ``case`` and ``specimen``
    (if given), each listed file with its bytes, (for a whole-folder manifest) no file
    unlisted, every file of ``reads`` that is there listed, and (if ``whole``) of the whole
    folder; ``DamagedFile`` naming the file otherwise. A reader reads only listed files: it
    names those it reads (``reads``), or asks for a whole-folder manifest (``whole``).

    Parameters
    ----------
    folder
        The entry's folder.
    case
        The case the reader asks for (None: any).
    specimen
        The inputs hash the reader asks for (``specimen_hash``; None: any).
    manifest
        The manifest's file name.
    reads
        The files the reader reads if they are there (paths relative to ``folder``): each must
        be listed.
    whole
        Whether the reader reads any file of the folder: the manifest must cover it whole.

    Returns
    -------
    Manifest
        The entry's identity and files.
    """
    folder = Path(folder)
    path = folder / manifest
    if not path.is_file():
        raise DamagedEntry(path, "no manifest (the entry is not whole)")
    record = read_json(path)  # DamagedFile naming the file
    wrong = schema.mismatch(record, SCHEMA)
    if wrong is not None:
        raise DamagedEntry(path, wrong)
    ident = [record.get(k) for k in ("case", "specimen", "revision")]
    files = record.get("files")
    if not (
        all(isinstance(x, str) for x in ident)
        and isinstance(files, dict)
        and all(isinstance(v, str) for v in files.values())
        and isinstance(record.get("whole_folder"), bool)
    ):
        raise DamagedEntry(path, "not a manifest")
    identity = Identity(*ident)
    if case is not None and identity.case != case:
        raise DamagedEntry(path, f"the entry of case {identity.case!r}, not {case!r}")
    if specimen is not None and identity.specimen != specimen:
        raise DamagedEntry(
            path,
            f"the entry of other inputs than the case's (specimen {identity.specimen[:19]}..., "
            f"the case's {specimen[:19]}...)",
        )
    for name, expected in sorted(files.items()):
        file = folder / name
        if ".." in Path(name).parts or Path(name).is_absolute():
            raise DamagedEntry(path, f"a file outside the entry ({name})")
        if not file.is_file():
            raise DamagedEntry(file, "missing (the manifest lists it)")
        if sha256_of(file) != expected:
            raise DamagedEntry(file, "its sha256 differs from the manifest's")
    if whole and not record["whole_folder"]:
        raise DamagedEntry(path, "not the manifest of the whole folder")
    if record["whole_folder"]:
        extra = [n for n in entry_files(folder, manifest) if n not in files]
        if extra:
            raise DamagedEntry(folder / extra[0], "not in the manifest")
    unlisted = [n for n in reads if n not in files and (folder / n).exists()]
    if unlisted:
        raise DamagedEntry(folder / unlisted[0], f"not in {manifest} (its reader reads it)")
    return Manifest(identity, dict(files))
