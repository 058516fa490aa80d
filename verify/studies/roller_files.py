"""The roller study's stored files: what a run is, writing them, reading them back checked.

``reference/rollers/`` (written by ``verify.studies.roller_study``) holds ``rollers.csv``, one row
per run and checkpoint deflection (``COLUMNS``: n_layers, support, radius_mm, roller_friction, w_mm,
F_N, reaction_y_N, contact_length_mm, centre_mm), ``roller_fields.csv``, at w_max the contact
pressure along x of each interface (face_from_top = j) and of the roller on the bottom face
(face_from_top = n, the nodes in contact) (``FIELD_COLUMNS``), and the record ``rollers.json``
(its schema version ``SCHEMA``, provenance, per-run status, both CSVs' sha256 under
``checksums``), and last the folder's ``manifest.json`` (``study_files.seal_study``: the case
``rollers``, the hash of the record's ``INPUTS``, its revision and every file's sha256). A
damaged study (no manifest or one that does not vouch for a file, a file unreadable or not
listed, a record of another schema version or of none, a checksum that does not match, a column
missing, a value not a finite number, a support unknown, a point twice) is never used:
``read_study`` returns a ``Damaged`` (``verify.store.integrity``) naming the file and why. The
report's section: ``verify.report.rollers``.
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
from fem.supports import POINT, ROLLER, Support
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

SCHEMA = 2  # the form of rollers.json (``analytic.schema``; docs/output-files.md)
CSV_NAME = "rollers.csv"
FIELDS_NAME = "roller_fields.csv"
JSON_NAME = "rollers.json"
FOLDER = "rollers"  # under the reference folder
PRESSURE_KPA = 68.0
W_MAX = 8.0  # mm
ELEMENT_LENGTH = 2.0  # mm, far from the load point and the support (0.5 mm there)
LABELS = ("n_layers", "support", "radius_mm", "roller_friction")
COLUMNS = (*LABELS, "w_mm", "F_N", "reaction_y_N", "contact_length_mm", "centre_mm")
FIELD_COLUMNS = (*LABELS, "face_from_top", "x_mm", "pressure_MPa")
# the record's fields that determine the study's result (its manifest's inputs hash)
INPUTS = (
    "w_max_mm",
    "pressure_kPa",
    "specimen",
    "mesh",
    "settings",
    "roller_k_normal_N_per_mm3",
    "planned",
)


def specimen_of(n_layers: int) -> Specimen:
    """The study's specimen: the paper's (``paper-n20``) with n layers at 68 kPa.

    Parameters
    ----------
    n_layers
        The number of layers.

    Returns
    -------
    Specimen
        The specimen (p = 0.068 MPa).
    """
    return preset("paper-n20").with_(n_layers=n_layers, pressure=PRESSURE_KPA / 1e3)


@dataclass(frozen=True)
class Run:
    """One run: n layers on point supports (radius 0) or rollers of ``radius`` [mm] with
    roller ``friction``."""

    n_layers: int
    radius: float = 0.0
    friction: float = 0.0

    @property
    def is_roller(self) -> bool:
        return self.radius > 0

    @property
    def support(self) -> Support:
        if not self.is_roller:
            return Support()
        return Support(ROLLER, self.radius, self.friction)

    @property
    def specimen(self) -> Specimen:
        return specimen_of(self.n_layers)

    @property
    def half_span(self) -> float:
        return 0.5 * self.specimen.span

    @property
    def label(self) -> str:
        if not self.is_roller:
            return f"n = {self.n_layers}, point supports"
        return f"n = {self.n_layers}, rollers R = {self.radius:g} mm, mu_r = {self.friction:g}"

    def labels(self) -> dict[str, Any]:
        """The run's label columns of the CSVs (``LABELS``).

        Returns
        -------
        dict[str, Any]
            ``n_layers``, ``support`` (point or roller), ``radius_mm`` and ``roller_friction``.
        """
        kind = ROLLER if self.is_roller else POINT
        return {
            "n_layers": self.n_layers,
            "support": kind,
            "radius_mm": self.radius,
            "roller_friction": self.friction,
        }


@dataclass(frozen=True)
class Point:
    run: Run
    w: float
    force: float
    reaction: float
    contact_length: float
    centre: float


@dataclass(frozen=True)
class FieldPoint:
    run: Run
    face: int  # interface j from the top (1 .. n-1), or n: the roller on the bottom face
    x: float
    pressure: float


def run_curve(study: StoredStudy[Point], run: Run) -> dict[float, Point]:
    """A run's points by deflection.

    Parameters
    ----------
    study
        The stored roller study.
    run
        The run.

    Returns
    -------
    dict[float, Point]
        Deflection [mm] -> point.
    """
    return {p.w: p for p in study.points if p.run == run}


def run_status(study: StoredStudy[Point], run: Run) -> dict[str, Any]:
    """A run's status record ({} if the study has none).

    Parameters
    ----------
    study
        The stored roller study.
    run
        The run.

    Returns
    -------
    dict[str, Any]
        The record (labels, completed, stopped, cost).
    """
    for r in study.runs:
        if _run_of(r) == run:
            return r
    return {}


def write_study(
    folder: Path,
    rows: Sequence[Mapping[str, Any]],
    fields: Sequence[Mapping[str, Any]],
    runs: Sequence[Mapping[str, Any]],
    provenance: Mapping[str, Any],
) -> None:
    """Write both CSVs, then the record: its schema, ``provenance`` (with ``revision``,
    ``created`` and ``revisions``), the ``runs`` (their labels, completed, stopped, cost) and
    the CSVs' sha256; last the folder's manifest (``seal``): ``write_sealed_study``.

    Parameters
    ----------
    folder
        The study's folder (created).
    rows
        The curve rows, with the ``COLUMNS``.
    fields
        The field rows at w_max, with the ``FIELD_COLUMNS``.
    runs
        One status record per run.
    provenance
        The study's provenance (``revision``, ``created``, ``revisions``).
    """
    tables = {CSV_NAME: (COLUMNS, rows), FIELDS_NAME: (FIELD_COLUMNS, fields)}
    record = {**provenance, "runs": list(runs)}
    write_sealed_study(Path(folder), tables, JSON_NAME, SCHEMA, record, seal)


def seal(folder: Path) -> Path:
    """Write the manifest of the study in ``folder`` from its present bytes (its writer's last
    step; for a study stored before manifests), refused (``DamagedFile``) unless the record is
    of its form and its checksums hold.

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


def read_study(folder: Path) -> Found[StoredStudy[Point]]:
    """The study in ``folder``; None without its CSV, ``Damaged`` if a file is unusable.

    Parameters
    ----------
    folder
        The study's folder (``reference/rollers``).

    Returns
    -------
    Found[StoredStudy[Point]]
        The study (its points and field points), ``Damaged`` naming the file and why, or None.
    """
    folder = Path(folder)
    if not (folder / CSV_NAME).is_file() and not (folder / MANIFEST).exists():
        return None
    record = checked_study(folder, FOLDER, JSON_NAME, INPUTS, _record)
    if isinstance(record, Damaged):
        return record
    tables = {}
    for name, columns in ((CSV_NAME, COLUMNS), (FIELDS_NAME, FIELD_COLUMNS)):
        try:
            path = folder / name
            if not path.is_file():
                raise DamagedFile("missing")
            if record["checksums"].get(name) != sha256_of(path):
                raise DamagedFile("its sha256 is not the one its record holds")
            tables[name] = read_table(path, columns)
        except (OSError, UnicodeDecodeError, csv.Error, DamagedFile) as err:
            return Damaged(name, why(err))
    try:
        points = tuple(_point(i + 2, r) for i, r in enumerate(tables[CSV_NAME]))
        _unique([(p.run, p.w) for p in points], "a point appears twice")
    except DamagedFile as err:
        return Damaged(CSV_NAME, str(err))
    try:
        fields = tuple(_field(i + 2, r) for i, r in enumerate(tables[FIELDS_NAME]))
    except DamagedFile as err:
        return Damaged(FIELDS_NAME, str(err))
    runs, revisions = tuple(record["runs"]), tuple(record["revisions"])
    return StoredStudy(
        points, runs, record["revision"], record["created"], fields=fields, revisions=revisions
    )


def _record(path: Path) -> dict[str, Any]:
    data = study_record(
        path,
        SCHEMA,
        _run_ok,
        "{n_layers, support, radius_mm, completed, ...}",
        "the CSVs' checksums",
    )
    revisions = data.get("revisions")
    if not isinstance(revisions, list) or not all(isinstance(r, str) for r in revisions):
        raise DamagedFile("revisions must be a list of strings")
    return data


def _run_ok(r: object) -> bool:
    try:
        return isinstance(r, dict) and isinstance(r.get("completed"), bool) and bool(_run_of(r))
    except DamagedFile:
        return False


def _run_of(r: Mapping[str, Any]) -> Run:
    support = r.get("support")
    n, radius, mu = r.get("n_layers"), r.get("radius_mm"), r.get("roller_friction")
    if support not in (POINT, ROLLER):
        raise DamagedFile(f"support = {support!r} is not one of {POINT}, {ROLLER}")
    if not (isinstance(n, int) and n >= 2):
        raise DamagedFile(f"n_layers = {n!r} is not a stack (an integer >= 2)")
    r_mm, mu_r = _length("radius_mm", radius), _length("roller_friction", mu)
    if (support == ROLLER) != (r_mm > 0):
        raise DamagedFile(f"support = {support} with radius_mm = {radius!r}")
    return Run(n, r_mm, mu_r)


def _length(name: str, v: object) -> float:
    """``v`` as a finite number >= 0 (a radius or a friction), else ``DamagedFile``."""
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v < 0:
        raise DamagedFile(f"{name} = {v!r} is not a finite number >= 0")
    return float(v)


def _parsed(line: int, r: Mapping[str, Any], numbers: Sequence[str]) -> tuple[Run, dict]:
    def number(col: str) -> float:
        text = (r.get(col) or "").strip()
        try:
            x = float(text)
        except ValueError:
            raise DamagedFile(f"line {line}: {col} = {text!r} is not a number") from None
        if not math.isfinite(x):
            raise DamagedFile(f"line {line}: {col} = {text!r} is not finite")
        return x

    labels: dict[str, Any] = {"support": (r.get("support") or "").strip()}
    text = (r.get("n_layers") or "").strip()
    labels["n_layers"] = int(text) if text.isdigit() else text
    labels["radius_mm"] = number("radius_mm")
    labels["roller_friction"] = number("roller_friction")
    try:
        run = _run_of(labels)
    except DamagedFile as err:
        raise DamagedFile(f"line {line}: {err}") from None
    return run, {c: number(c) for c in numbers}


def _point(line: int, r: Mapping[str, Any]) -> Point:
    run, x = _parsed(line, r, COLUMNS[len(LABELS) :])
    if x["w_mm"] <= 0:
        raise DamagedFile(f"line {line}: w_mm must be > 0")
    values = (x[c] for c in ("w_mm", "F_N", "reaction_y_N", "contact_length_mm", "centre_mm"))
    return Point(run, *values)


def _field(line: int, r: Mapping[str, Any]) -> FieldPoint:
    run, x = _parsed(line, r, FIELD_COLUMNS[len(LABELS) :])
    face = x["face_from_top"]
    if face != int(face) or not 1 <= face <= run.n_layers:
        raise DamagedFile(f"line {line}: face_from_top = {face:g} is not 1 .. n")
    return FieldPoint(run, int(face), x["x_mm"], x["pressure_MPa"])


def _unique(keys: Sequence[Any], message: str) -> None:
    if len(set(keys)) != len(keys):
        raise DamagedFile(message)
