"""FE curves on disk: a CSV pandas reads (w_mm, F_N, unloading) and a JSON with the rest.

Used for the run cache (``.cache/fe/<case key>/``) and for the reference data committed under
``reference/<case name>/``. Writes are atomic: a killed run leaves either a whole result or none.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np

from .compare import FECurve
from .io import write_csv, write_json

CURVE = "fe_curve.csv"
RECORD = "fe_record.json"


def save_fe(curve: FECurve, folder: str | Path, provenance: dict[str, Any] | None = None) -> Path:
    folder = Path(folder)
    write_csv(
        folder / CURVE,
        columns={"w_mm": curve.w, "F_N": curve.force, "unloading": curve.unloading.astype(int)},
    )
    record = {
        "slip_onset_mm": {str(k): v for k, v in sorted(curve.slip_onset.items())},
        "meta": curve.meta,
        "provenance": provenance or {},
    }
    write_json(folder / RECORD, record)  # written last: its presence marks a complete result
    return folder


def has_fe(folder: str | Path) -> bool:
    folder = Path(folder)
    return (folder / RECORD).is_file() and (folder / CURVE).is_file()


def load_fe(folder: str | Path) -> FECurve:
    folder = Path(folder)
    with open(folder / CURVE, newline="") as f:
        rows = list(csv.DictReader(f))
    w = np.array([float(r["w_mm"]) for r in rows])
    force = np.array([float(r["F_N"]) for r in rows])
    unloading = np.array([r["unloading"] == "1" for r in rows])
    record = json.loads((folder / RECORD).read_text())
    onset = {int(k): float(v) for k, v in record.get("slip_onset_mm", {}).items()}
    return FECurve(w, force, unloading, onset, record.get("meta", {}))
