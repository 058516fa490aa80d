"""The index of a reference folder: the sha256 of each stored entry's manifest.

A manifest (``verify.store.manifest``) vouches for an entry's bytes, case, inputs and revision,
but a whole entry copied from an earlier commit of the reference folder (of the same inputs,
another revision) is as self-consistent as the present one. ``index.json`` at the top of the
reference folder lists, for every entry stored there (``<case>/manifest.json``, the studies'
``rollers/manifest.json`` and ``vacuum_models/manifest.json``, the strategy comparison's
``strategy_agreement.manifest.json``), the sha256 of its manifest; a writer of an entry adds
its line (``update_index``, under an ``fcntl`` lock of the folder, so that two runs cannot lose
each other's line), and a reader checks it (``check_indexed``) before it uses the entry: a
manifest the index does not list, or an entry of a reference folder without an index, is
"damaged, not used".
"""

from __future__ import annotations

import fcntl
import os
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

from analytic import schema
from analytic.files import sha256_of

from .integrity import Damaged, Found
from .io import read_json, write_json
from .manifest import MANIFEST, DamagedEntry

INDEX = "index.json"
SCHEMA = 1  # the form of index.json (docs/output-files.md)
KEY = "manifests"  # record key: manifest path in the reference folder -> "sha256:<hex>"

T = TypeVar("T")


@contextmanager
def index_lock(reference_dir: Path) -> Iterator[None]:
    """An exclusive ``fcntl.flock`` of the reference folder itself (no lock file is left in it),
    held while a writer reads, changes and writes the index.

    Parameters
    ----------
    reference_dir
        The reference folder.

    Yields
    ------
    None
        With the lock held.
    """
    fd = os.open(reference_dir, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)


def read_index(reference_dir: Path) -> dict[str, str] | None:
    """The index of ``reference_dir`` (manifest path -> sha256), None if it has none;
    ``DamagedEntry`` naming the index if it is not one of this schema.

    Parameters
    ----------
    reference_dir
        The reference folder.

    Returns
    -------
    dict[str, str] | None
        Its lines, or None without an index.
    """
    path = Path(reference_dir) / INDEX
    if not path.exists():
        return None
    record = read_json(path)  # DamagedFile naming the file
    wrong = schema.mismatch(record, SCHEMA)
    if wrong is not None:
        raise DamagedEntry(path, wrong)
    lines = record.get(KEY)
    if not (
        isinstance(lines, dict)
        and all(isinstance(k, str) and isinstance(v, str) for k, v in lines.items())
    ):
        raise DamagedEntry(path, "not a reference index")
    return dict(lines)


def update_index(reference_dir: str | Path, manifests: Iterable[str]) -> Path:
    """Set the lines of ``manifests`` (paths relative to ``reference_dir``) in its index to
    their present sha256, keeping every other line; under ``index_lock``, written atomically.

    Parameters
    ----------
    reference_dir
        The reference folder.
    manifests
        The manifests just written (``<case>/manifest.json``, ...).

    Returns
    -------
    Path
        The index.
    """
    reference_dir = Path(reference_dir)
    with index_lock(reference_dir):
        lines = read_index(reference_dir) or {}
        for name in manifests:
            lines[name] = sha256_of(reference_dir / name)
        record = {schema.KEY: SCHEMA, KEY: dict(sorted(lines.items()))}
        return write_json(reference_dir / INDEX, record)


def index_if_reference(folder: str | Path) -> Path | None:
    """Update the line of the entry ``folder`` (its ``manifest.json``) in the index of the
    folder above, if that folder has one (a writer of a study that may be writing into a
    reference folder).

    Parameters
    ----------
    folder
        The entry just written (its manifest last).

    Returns
    -------
    Path | None
        The index updated; None if the folder above has none.
    """
    folder = Path(folder).resolve()
    if not (folder.parent / INDEX).exists():
        return None
    return update_index(folder.parent, [f"{folder.name}/{MANIFEST}"])


def check_indexed(reference_dir: str | Path, manifest: str, required: bool = True) -> None:
    """``DamagedEntry`` naming the file unless the manifest ``manifest`` (its path relative to
    ``reference_dir``) is the one the folder's index lists: no index (if ``required``; else no
    check without one), no line, or another sha256 (the entry of another commit?).

    Parameters
    ----------
    reference_dir
        The reference folder.
    manifest
        The entry's manifest, relative to ``reference_dir``.
    required
        Whether the folder must have an index (a reference folder; False: a folder that may
        be one, e.g. the parent of a folder given as an FE reference).
    """
    reference_dir = Path(reference_dir)
    index = reference_dir / INDEX
    lines = read_index(reference_dir)
    if lines is None:
        if required:
            raise DamagedEntry(index, "missing (a reference folder lists its entries' manifests)")
        return
    path = reference_dir / manifest
    expected = lines.get(manifest)
    if expected is None:
        raise DamagedEntry(path, f"not in {index} (an entry stored without it?)")
    if not path.is_file() or sha256_of(path) != expected:
        raise DamagedEntry(
            path, f"{manifest} is not the manifest {index} lists (an entry of another commit?)"
        )


def read_indexed(
    read: Callable[[Path], Found[T]], reference_dir: Path, entry: str, manifest: str
) -> Found[T]:
    """What ``read`` finds in the entry ``reference_dir / entry``, once its manifest is the one
    the folder's index lists (``check_indexed``); ``Damaged`` naming the file otherwise.

    Parameters
    ----------
    read
        The entry's reader (``roller_files.read_study``, ...): None if nothing is stored.
    reference_dir
        The reference folder.
    entry
        The path ``read`` is given, relative to ``reference_dir`` ("" for the folder itself).
    manifest
        The entry's manifest, relative to ``reference_dir``.

    Returns
    -------
    Found[T]
        What ``read`` found, or ``Damaged``.
    """
    found = read(Path(reference_dir) / entry)
    if found is None or isinstance(found, Damaged):
        return found
    try:
        check_indexed(reference_dir, manifest)
    except DamagedEntry as err:
        return Damaged(err.path.name, err.reason)
    return found


def read_study_indexed(study: Any, reference_dir: Path) -> Found[Any]:
    """A stored study of the reference folder (``roller_files``, ``vacuum_files``: its
    ``read_study`` of its ``FOLDER``), once the folder's index lists its manifest;
    ``Damaged`` naming the file otherwise.

    Parameters
    ----------
    study
        The study's module.
    reference_dir
        The reference folder.

    Returns
    -------
    Found[Any]
        The study, ``Damaged`` or None (none stored).
    """
    manifest = f"{study.FOLDER}/{MANIFEST}"
    return read_indexed(study.read_study, reference_dir, study.FOLDER, manifest)
