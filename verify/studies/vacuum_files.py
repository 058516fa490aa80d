"""The vacuum-model study's stored files: writing them, reading them back checked.

``reference/vacuum_models/`` (written by ``verify.studies.vacuum_study``) holds
``vacuum_models.csv``, one row per model, specimen and checkpoint deflection (``COLUMNS``:
n_layers, pressure_kPa, model, w_mm, F_N, top_rise_mm), and its record ``vacuum_models.json``
(its schema version ``SCHEMA``, provenance, per-run status, and the CSV's sha256 under
``checksums``), and last the folder's ``manifest.json`` (``study_files.seal_study``: the case
``vacuum_models``, the hash of the record's ``INPUTS``, its revision and every file's sha256). A
damaged study (no manifest or one that does not vouch for a file, a file unreadable or not
listed, a record of another schema version or of none, a checksum that does not match, a column
missing, a value not a finite number, a model unknown) is never used: ``read_study`` returns a
``Damaged`` (``verify.store.integrity``) naming the file and why. The report's section:
``verify.report.vacuum``.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from analytic.files import sha256_of
from analytic.specimen import Specimen, preset
from verify.store.integrity import (
    Damaged,
    DamagedFile,
    Found,
    StoredStudy,
    read_table,
    why,
)
from verify.store.manifest import MANIFEST
from verify.store.study_folder import write_sealed_study
from verify.studies.study_files import checked_study, seal_study, study_record

SCHEMA = 2  # the form of vacuum_models.json (``analytic.schema``; docs/output-files.md)
CSV_NAME = "vacuum_models.csv"
JSON_NAME = "vacuum_models.json"
FOLDER = "vacuum_models"  # under the reference folder
MODELS = ("follower", "dead_end_tension", "dead")  # fem.vacuum.NAMES, the follower first
PER_LAYER = "dead_end_tension_per_layer"  # the control: the dead load on every layer's faces
KNOWN = (*MODELS, PER_LAYER)
COLUMNS = ("n_layers", "pressure_kPa", "model", "w_mm", "F_N", "top_rise_mm")
NUMBERS = ("pressure_kPa", "w_mm", "F_N", "top_rise_mm")
# the record's fields that determine the study's result (its manifest's inputs hash)
INPUTS = ("models", "specimen", "mesh", "settings", "series")


@dataclass(frozen=True)
class Point:
    n_layers: int
    pressure_kpa: float
    model: str
    w: float
    force: float
    top_rise: float


def write_study(
    folder: Path,
    rows: Sequence[Mapping[str, Any]],
    runs: Sequence[Mapping[str, Any]],
    provenance: Mapping[str, Any],
) -> None:
    """Write the CSV (the ``COLUMNS`` of ``rows``), then its record: its schema,
    ``provenance`` (with ``revision`` and ``created``), the
    ``runs`` (n_layers, pressure_kPa, model, completed, stopped, cost) and the CSV's sha256;
    last the folder's manifest (``seal``): ``write_sealed_study``.

    Parameters
    ----------
    folder
        The study's folder (created).
    rows
        The rows, with the ``COLUMNS``.
    runs
        One status record per run.
    provenance
        The study's provenance (``revision``, ``created``).
    """
    record = {**provenance, "runs": list(runs)}
    write_sealed_study(Path(folder), {CSV_NAME: (COLUMNS, rows)}, JSON_NAME, SCHEMA, record, seal)


def seal(folder: Path) -> Path:
    """Write the manifest of the study in ``folder`` from its present bytes (its writer's last
    step; for a study stored before manifests), refused (``DamagedFile``) unless the record is
    of its form and its checksum holds.

    Parameters
    ----------
    folder
        The study's folder.

    Returns
    -------
    Path
        The manifest written.
    """
    return seal_study(Path(folder), FOLDER, _record(Path(folder) / JSON_NAME), INPUTS)


def specimen_of(n_layers: int, pressure_kpa: float) -> Specimen:
    """The study's specimen: the paper's (``paper-n20``) with n layers at p [kPa].

    Parameters
    ----------
    n_layers
        The number of layers.
    pressure_kpa
        The vacuum pressure [kPa].

    Returns
    -------
    Specimen
        The specimen (its pressure in MPa).
    """
    return preset("paper-n20").with_(n_layers=n_layers, pressure=pressure_kpa / 1e3)


def read_study(folder: Path) -> Found[StoredStudy[Point]]:
    """The study in ``folder``; None without its CSV, ``Damaged`` if a file is unusable.

    Parameters
    ----------
    folder
        The study's folder (``reference/vacuum_models``).

    Returns
    -------
    Found[StoredStudy[Point]]
        The study, ``Damaged`` naming the file and why, or None.
    """
    folder = Path(folder)
    path = folder / CSV_NAME
    if not path.is_file() and not (folder / MANIFEST).exists():
        return None
    record = checked_study(folder, FOLDER, JSON_NAME, INPUTS, _record)
    if isinstance(record, Damaged):
        return record
    try:
        want = record["checksums"].get(CSV_NAME)
        if want != sha256_of(path):
            raise DamagedFile("its sha256 is not the one its record holds")
        points = read_points(path)
    except (OSError, UnicodeDecodeError, csv.Error, DamagedFile) as err:
        return Damaged(CSV_NAME, why(err))
    return StoredStudy(points, tuple(record["runs"]), record["revision"], record["created"])


def _record(path: Path) -> dict[str, Any]:
    return study_record(
        path, SCHEMA, _run_ok, "{n_layers, pressure_kPa, model, completed}", "the CSV's checksum"
    )


def _run_ok(r: object) -> bool:
    return (
        isinstance(r, dict)
        and isinstance(r.get("n_layers"), int)
        and isinstance(r.get("pressure_kPa"), int | float)
        and r.get("model") in KNOWN
        and isinstance(r.get("completed"), bool)
    )


def read_points(path: Path) -> tuple[Point, ...]:
    """The CSV's rows; ``DamagedFile`` naming the first problem.

    Parameters
    ----------
    path
        The CSV file.

    Returns
    -------
    tuple[Point, ...]
        One point per row, in the file's order (every specimen with a follower curve).
    """
    table = read_table(path, COLUMNS)
    points = tuple(_point(i + 2, r) for i, r in enumerate(table))  # line 1 is the header
    keys = [(p.n_layers, p.pressure_kpa, p.model, p.w) for p in points]
    if len(set(keys)) != len(keys):
        raise DamagedFile("a point appears twice")
    for n, p in {(q.n_layers, q.pressure_kpa) for q in points}:
        if not any(q.model == MODELS[0] for q in points if (q.n_layers, q.pressure_kpa) == (n, p)):
            raise DamagedFile(f"n = {n}, p = {p:g} kPa: no follower curve to compare with")
    return points


def _point(line: int, r: Mapping[str, Any]) -> Point:
    def number(col: str) -> float:
        text = (r.get(col) or "").strip()
        try:
            x = float(text)
        except ValueError:
            raise DamagedFile(f"line {line}: {col} = {text!r} is not a number") from None
        if not math.isfinite(x):
            raise DamagedFile(f"line {line}: {col} = {text!r} is not finite")
        return x

    model = (r.get("model") or "").strip()
    if model not in KNOWN:
        raise DamagedFile(f"line {line}: model = {model!r} is not one of {', '.join(KNOWN)}")
    text = (r.get("n_layers") or "").strip()
    if not text.isdigit() or int(text) < 2:
        raise DamagedFile(f"line {line}: n_layers = {text!r} is not a stack (an integer >= 2)")
    x = {c: number(c) for c in NUMBERS}
    if x["w_mm"] <= 0 or x["pressure_kPa"] <= 0:
        raise DamagedFile(f"line {line}: w_mm and pressure_kPa must be > 0")
    return Point(int(text), x["pressure_kPa"], model, x["w_mm"], x["F_N"], x["top_rise_mm"])
