"""The report's "Vacuum load models" section: the stored study of what the vacuum model does.

Reads ``reference/vacuum_models/`` (written by ``verify.vacuum_study``): ``vacuum_models.csv``,
one row per model, specimen and checkpoint deflection (n_layers, pressure_kPa, model, w_mm,
F_N, top_rise_mm), and its record ``vacuum_models.json`` (provenance, per-run status, and the
CSV's sha256 under ``checksums``). A damaged study (a file unreadable, a checksum that does not
match, a column missing, a value not a finite number, a model unknown) is never used: the
section then says in one line which file is damaged and why.

Per specimen the section compares each model's load with the follower model's at the same
deflections: before the first slip (w <= W_PRE x w0, w0 = 2 F0 / K0 of Eq. 8) and after it.
The tangential part of a dead load on the rotated top and bottom faces sums to p times the
top face's rise (int p sin(theta) ds = p dy); at full slip it adds to the friction's moment
as if mu grew by dy H / (l (H - h)) (l = L/2 + L_h, H = n h), which ``estimate`` gives as a
share of the friction-borne load F_follower - K_free w.
"""

from __future__ import annotations

import csv
import hashlib
import html
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from analytic.specimen import Specimen, preset

from .io import write_csv

CSV_NAME = "vacuum_models.csv"
JSON_NAME = "vacuum_models.json"
FOLDER = "vacuum_models"  # under the reference folder
MODELS = ("follower", "dead_end_tension", "dead")  # fem.vacuum.NAMES, the follower first
PER_LAYER = "dead_end_tension_per_layer"  # the control: the dead load on every layer's faces
KNOWN = (*MODELS, PER_LAYER)
COLUMNS = ("n_layers", "pressure_kPa", "model", "w_mm", "F_N", "top_rise_mm")
NUMBERS = ("pressure_kPa", "w_mm", "F_N", "top_rise_mm")
W_PRE = 0.5  # the pre-slip comparison: checkpoints at w <= W_PRE w0
ANCHOR = "vacuum-load-models"
TITLE = "Vacuum load models"


class DamagedFile(ValueError):
    """A file of the study cannot be used (the message says why)."""


@dataclass(frozen=True)
class Point:
    n_layers: int
    pressure_kpa: float
    model: str
    w: float
    force: float
    top_rise: float


@dataclass(frozen=True)
class Comparison:
    """One model against the follower model on one specimen, at their common deflections."""

    n_layers: int
    pressure_kpa: float
    model: str
    w0: float  # 2 F0 / K0 [mm]
    pre_slip: float | None  # max |F / F_follower - 1| at w <= W_PRE w0 (None: no such point)
    w_last: float  # the largest common deflection [mm]
    ratio_last: float  # F / F_follower there
    estimate_last: float | None  # 1 + the tangential-load estimate there (dead_end_tension)
    completed: bool  # the model's run reached its w_max
    stopped: str = ""


@dataclass(frozen=True)
class Study:
    points: tuple[Point, ...]
    runs: tuple[dict[str, Any], ...]
    revision: str = ""


@dataclass(frozen=True)
class Damaged:
    name: str
    reason: str


Found = Study | Damaged | None  # None: no study stored, no section


def write_rows(path: Path, rows: Sequence[Mapping[str, Any]]) -> str:
    """Write the study's CSV; its sha256 for the record."""
    write_csv(path, rows=[{c: r[c] for c in COLUMNS} for r in rows])
    return _sha256(path)


def _sha256(path: Path) -> str:
    return "sha256:" + hashlib.sha256(path.read_bytes()).hexdigest()
