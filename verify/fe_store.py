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
from .io import atomic_write_bytes, write_csv, write_json

CURVE = "fe_curve.csv"
RECORD = "fe_record.json"
SLIP_FIELDS = "slip_fields_wmax.csv.gz"  # per-interface fields at w_max (pandas reads .gz)
SLIP_IMAGE = "slip_wmax.png"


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


def peak_step(run: dict[str, Any]) -> int:
    """Index of the loading step at the largest deflection in a ``fem`` run.json."""
    steps = run["steps"]
    w, phase = np.asarray(steps["w_mm"], dtype=float), np.asarray(steps["phase"])
    loading = np.flatnonzero(phase == "load")
    return int(loading[np.argmax(w[loading])])


def save_slip_fields(fe_output: str | Path, folder: str | Path, digits: int = 6) -> list[Path]:
    """Keep the interface fields and the slip image of an FE run at w_max, for reference.

    ``fe_output`` is the folder ``fem.write_result`` wrote (run.json, fields_stepNNNN.csv,
    slip_stepNNNN.png). The fields are rounded to ``digits`` significant digits and gzipped:
    per pair, its interface, x and the slip, traction ratio, pressure and stick/slip status.
    """
    import gzip

    src, folder = Path(fe_output), Path(folder)
    i = peak_step(json.loads((src / "run.json").read_text()))
    fields, image = src / f"fields_step{i:04d}.csv", src / f"slip_step{i:04d}.png"
    written = []
    if fields.is_file():
        with open(fields, newline="") as f:
            rows = list(csv.reader(f))
        text = "".join(
            ",".join(row if k == 0 else [_round(v, digits) for v in row]) + "\n"
            for k, row in enumerate(rows)
        )
        data = gzip.compress(text.encode(), compresslevel=9, mtime=0)  # reproducible bytes
        written.append(atomic_write_bytes(folder / SLIP_FIELDS, data))
    if image.is_file():
        written.append(atomic_write_bytes(folder / SLIP_IMAGE, image.read_bytes()))
    return written


def _round(value: str, digits: int) -> str:
    try:
        return format(float(value), f".{digits}g")
    except ValueError:
        return value
