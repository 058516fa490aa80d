"""What the stored tables of the report share (``verify.strategies``, ``verify.vacuum_models``,
``verify.roller_report``): the error a damaged file raises, reading a CSV with its required
columns, and the one-line reason a reader reports."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path


class DamagedFile(ValueError):
    """A stored file cannot be used (the message says why)."""


def read_table(path: Path, columns: Sequence[str]) -> list[dict[str, str]]:
    """The CSV's rows as dicts; ``DamagedFile`` if it has none or lacks one of ``columns``."""
    with open(path, newline="") as f:
        table = list(csv.DictReader(f))
    if not table:
        raise DamagedFile("no rows")
    missing = [c for c in columns if c not in table[0]]
    if missing:
        raise DamagedFile(f"missing column{'s' * (len(missing) > 1)} {', '.join(missing)}")
    return table


def why(err: Exception) -> str:
    """The reason of a failed read in one line (a ``DamagedFile``'s message as it is)."""
    return str(err) if isinstance(err, DamagedFile) else f"{type(err).__name__}: {err}"
