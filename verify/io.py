"""Files that survive a killed run: every write goes to a temporary name, then is renamed.

Files are written with mode 0666 less the umask (0644 under the usual umask 022), as ``open``
would: a report in a shared folder or a Docker volume is readable to others. The checks of
output paths (``check_output_dir``, ``check_output_file``) let a command refuse a bad ``--out``
or ``--png`` before any work, with one line naming the option.
"""

from __future__ import annotations

import csv
import json
import os
import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (readers never see half a file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes 0600
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


class OutputPathError(ValueError):
    """An output path that cannot be written; the message names the option."""


def check_output_dir(path: str | Path, option: str = "--out") -> Path:
    """Raise ``OutputPathError`` naming ``option`` unless ``path`` is (or can be made) a writable
    folder: not an existing file, not under a file, its first existing ancestor writable."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputPathError(f"{option}: {path} exists and is not a folder")
    _check_parents(path if path.is_dir() else path.parent, option, path)
    return path


def check_output_file(path: str | Path, option: str) -> Path:
    """Raise ``OutputPathError`` naming ``option`` unless a file can be written at ``path``."""
    path = Path(path)
    if path.is_dir():
        raise OutputPathError(f"{option}: {path} is a folder, not a file")
    if path.exists() and not os.access(path, os.W_OK):
        raise OutputPathError(f"{option}: {path} is not writable")
    _check_parents(path.parent, option, path)
    return path


def _check_parents(folder: Path, option: str, path: Path) -> None:
    probe = folder
    while not probe.exists():
        if probe.is_symlink():  # a dangling link
            raise OutputPathError(f"{option}: {path}: {probe} is a broken link")
        probe = probe.parent
    if not probe.is_dir():
        raise OutputPathError(f"{option}: {path} is under {probe}, which is a file")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputPathError(f"{option}: {path}: {probe} is not writable")


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8, line ends as given) to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def write_json(path: str | Path, data: Any) -> Path:
    return atomic_write_text(
        path, json.dumps(data, indent=2, sort_keys=False, default=_plain) + "\n"
    )


def write_csv(
    path: str | Path,
    columns: Mapping[str, Any] | None = None,
    rows: Iterable[Mapping[str, Any]] | None = None,
) -> Path:
    """CSV that pandas reads: either column arrays of equal length or a list of row dicts."""
    if (columns is None) == (rows is None):
        raise ValueError("give exactly one of columns or rows")
    import io

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    if columns is not None:
        names = list(columns)
        lengths = {len(columns[k]) for k in names}
        if len(lengths) > 1:
            raise ValueError(f"columns of unequal length: { {k: len(columns[k]) for k in names} }")
        writer.writerow(names)
        for values in zip(*(columns[k] for k in names), strict=True):
            writer.writerow([_cell(v) for v in values])
    else:
        rows = list(rows or [])
        names = list(dict.fromkeys(k for r in rows for k in r))
        writer.writerow(names)
        for r in rows:
            writer.writerow([_cell(r.get(k, "")) for k in names])
    return atomic_write_text(path, buf.getvalue())


def _cell(v: Any) -> Any:
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, tuple | list):
        return " ".join(str(x) for x in v)
    return v


def _plain(obj: Any) -> Any:
    import numpy as np

    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    if hasattr(obj, "__dataclass_fields__"):
        from dataclasses import asdict

        return asdict(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")
