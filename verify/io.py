"""Files that survive a killed run: every write goes to a temporary name, then is renamed."""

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
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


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
