"""The checksums of a run folder: ``run.json`` vouches for every file the run wrote.

``run.json``, written last, holds ``files``: the sha256 of each file the run wrote (paths
relative to the folder, POSIX), and ``record_sha256``: the sha256 of its own content without
that field (sorted compact JSON), so that an edit of the record itself is found too. A reader
checks the record (``check_record``) and then the files it reads (``check_files``) before it
reads a byte of them: a file the record does not list, one that is missing or one whose bytes
changed is "damaged, not used" (``RunRecordError`` naming the file).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from analytic.files import sha256_of

FILES = "files"  # path -> "sha256:<hex>" of each file the run wrote
RECORD_HASH = "record_sha256"  # "sha256:<hex>" of the record without this field


class RunRecordError(ValueError):
    """A run.json that cannot be used (unreadable, of another schema, its own content or a
    file it lists changed); names the file."""


def record_hash(record: Mapping[str, Any]) -> str:
    """The sha256 of ``record`` without ``RECORD_HASH``: sorted compact JSON, ASCII only."""
    content = {k: v for k, v in record.items() if k != RECORD_HASH}
    blob = json.dumps(content, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return "sha256:" + hashlib.sha256(blob.encode()).hexdigest()


def sealed(record: Mapping[str, Any], folder: Path, names: Iterable[str]) -> dict[str, Any]:
    """``record`` with ``FILES`` (the sha256 of each of ``names`` in ``folder``) and, last,
    its own ``RECORD_HASH``; the record as JSON reads it back (so the hash is of that)."""
    files = {name: sha256_of(folder / name) for name in sorted(names)}
    out: dict[str, Any] = json.loads(json.dumps({**record, FILES: files}))
    out.pop(RECORD_HASH, None)
    out[RECORD_HASH] = record_hash(out)
    return out


def check_record(record: Mapping[str, Any], path: Path) -> None:
    """``RunRecordError`` naming ``path`` unless ``record`` lists its files and its content
    matches its ``RECORD_HASH``."""
    stored = record.get(RECORD_HASH)
    if not isinstance(stored, str):
        raise RunRecordError(f"{path}: damaged, not used: it has no {RECORD_HASH}")
    if stored != record_hash(record):
        raise RunRecordError(
            f"{path}: damaged, not used: its content does not match its {RECORD_HASH}"
        )
    files = record.get(FILES)
    if not isinstance(files, dict) or not all(isinstance(v, str) for v in files.values()):
        raise RunRecordError(f"{path}: damaged, not used: {FILES} is not a list of checksums")
    outside = next((name for name in files if not _inside(name)), None)
    if outside is not None:
        raise RunRecordError(f"{path}: damaged, not used: it lists {outside!r}, not in its folder")


def _inside(name: str) -> bool:
    """Whether ``name`` is a relative POSIX path below its folder (no ``..``, not absolute)."""
    parts = name.split("/")
    return bool(name) and not name.startswith("/") and all(p not in ("", ".", "..") for p in parts)


def check_files(
    folder: Path, record: Mapping[str, Any], names: Iterable[str] | None = None
) -> None:
    """``RunRecordError`` naming the first of ``names`` (None: every file the record lists)
    that the record does not list, that is missing or whose bytes do not match its sha256.
    ``record``: a run.json that passed ``check_record``."""
    files: Mapping[str, str] = record[FILES]
    for name in sorted(files) if names is None else names:
        path = folder / name
        if name not in files:
            raise RunRecordError(f"{path}: damaged, not used: not listed in {folder / 'run.json'}")
        if not path.is_file():
            raise RunRecordError(f"{path}: damaged, not used: missing (listed in run.json)")
        if sha256_of(path) != files[name]:
            raise RunRecordError(
                f"{path}: damaged, not used: its bytes do not match its sha256 in run.json"
            )
