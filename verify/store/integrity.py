"""What the stored files share: checksums, the error a damaged file raises, what a reader of a
stored study finds, reading a CSV with its required columns, and the one-line reason a reader
reports.

The stored studies of the reference folder (``verify.studies.roller_files``,
``verify.studies.vacuum_files``) and the strategy comparison (``verify.report.strategies``) read
into a ``StoredStudy`` (or their own record) or, when a file cannot be used, a ``Damaged``
naming it: ``Found[T]`` is one of the two or None (nothing stored).
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Generic, TypeAlias, TypeVar


class DamagedFile(ValueError):
    """A stored file cannot be used (the message says why)."""


@dataclass(frozen=True)
class Damaged:
    """A stored file that cannot be used: its name and why (``why``), as a reader reports it."""

    name: str
    reason: str


T = TypeVar("T")
Found: TypeAlias = T | Damaged | None  # None: nothing stored (no section)

P = TypeVar("P")


@dataclass(frozen=True)
class StoredStudy(Generic[P]):
    """A study of FE runs stored under the reference folder, read back checked: its points (one
    per run and checkpoint deflection), the runs' status records (completed, stopped, cost),
    the revision that solved it and when; ``fields``: a second table of field points, for a
    study that stores one (the roller study's contact pressures); ``revisions``: every revision
    its runs were solved at, for a study resumed across revisions (the roller study's)."""

    points: tuple[P, ...]
    runs: tuple[dict[str, Any], ...]
    revision: str = ""
    created: str = ""
    fields: tuple[Any, ...] = ()
    revisions: tuple[str, ...] = ()


def read_table(path: Path, columns: Sequence[str]) -> list[dict[str, str]]:
    """The CSV's rows as dicts; ``DamagedFile`` if it has none or lacks one of ``columns``.

    Parameters
    ----------
    path
        The CSV file.
    columns
        The columns it must have.

    Returns
    -------
    list[dict[str, str]]
        One dict per row, column name -> text.
    """
    try:
        with open(path, newline="") as f:
            table = list(csv.DictReader(f))
    except csv.Error as err:  # a field past the csv module's limit, a NUL byte
        raise DamagedFile(f"not a CSV table ({err})") from None
    if not table:
        raise DamagedFile("no rows")
    missing = [c for c in columns if c not in table[0]]
    if missing:
        raise DamagedFile(f"missing column{'s' * (len(missing) > 1)} {', '.join(missing)}")
    return table


def why(err: Exception) -> str:
    """The reason of a failed read in one line (a ``DamagedFile``'s message as it is).

    Parameters
    ----------
    err
        The exception the read raised.

    Returns
    -------
    str
        The reason.
    """
    return str(err) if isinstance(err, DamagedFile) else f"{type(err).__name__}: {err}"
