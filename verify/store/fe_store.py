"""FE curves on disk: a CSV pandas reads (w_mm, F_N, unloading) and a JSON with the rest.

Used for the run cache (``.cache/fe/<case key>/``) and for the reference data committed under
``reference/<case name>/``. Writes are atomic: a killed run leaves either a whole result or none.

A result is trusted only when it is whole: the entry's manifest (``manifest.json``, written
last: ``verify.store.manifest``) names its case, the hash of its inputs and the code revision
that solved it, and holds the sha256 of every file of the folder, the record ``fe_record.json``
included; the record holds the sha256 of each data file again (``checksums``). ``load_fe``
checks the record's form, then the manifest (of the whole folder; of the case and inputs asked
for, if given), and
raises ``DamagedResult`` naming the file otherwise (a CSV cut mid-row or at a row, header-only,
with changed values; a garbled or edited record; a record without checksums; a record of
another schema version than ``SCHEMA``, or of none; no manifest; another case's or another
input's entry; a file the manifest does not list). ``save_fe`` refuses a curve
that is not a whole result (``IncompleteResult``: NaN values, nothing past the vacuum step, or
short of ``w_max``), so a failed solve never leaves an entry that reads as complete.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from analytic import schema
from analytic.files import atomic_write_bytes, sha256_of
from verify.compare.metrics import FECurve

from .integrity import DamagedFile
from .io import write_csv, write_json
from .manifest import MANIFEST, Identity, check_manifest, specimen_hash, write_manifest
from .reference_index import check_indexed

CURVE = "fe_curve.csv"
RECORD = "fe_record.json"
SLIP_FIELDS = "slip_fields_wmax.csv.gz"  # per-interface fields at w_max (pandas reads .gz)
SLIP_IMAGE = "slip_wmax.png"
# per-interface fields at the loading steps before the peak that kept them (a case's
# field_pressures), a step's rows after its step, w_mm and F_N: the slip front against the load
LOADING_FIELDS = "slip_fields_loading.csv.gz"


class DamagedResult(ValueError):
    """A stored FE result fails its checksums or its form; the message names the file."""


class IncompleteResult(ValueError):
    """An FE curve that is not a whole result (NaN, nothing past the vacuum, short of w_max)."""


SCHEMA = 2  # the form of fe_record.json (``analytic.schema``; docs/output-files.md)
CHECKSUMS = "checksums"  # record key: data file name -> "sha256:<hex>"
# the record's fields after ``schema``, each an object
FIELDS = ("slip_onset_mm", "meta", "provenance", CHECKSUMS)
DATA_FILES = (
    CURVE,
    SLIP_FIELDS,
    LOADING_FIELDS,
)  # the data files a record vouches for (not the image)


def check_complete(curve: FECurve, w_max: float | None = None) -> None:
    """Raise ``IncompleteResult`` unless ``curve`` is a whole load path (to ``w_max`` if given)."""
    if curve.w.size < 2:
        raise IncompleteResult(f"the FE curve has {curve.w.size} point(s)")
    if not (np.all(np.isfinite(curve.w)) and np.all(np.isfinite(curve.force))):
        raise IncompleteResult("the FE curve has NaN or infinite values")
    wl, _ = curve.loading
    if wl.size < 2 or not wl.max() > 0:
        raise IncompleteResult("the FE curve has no loading step past the vacuum step")
    if w_max is not None and wl.max() < w_max * (1 - 1e-6):
        raise IncompleteResult(f"the FE curve stops at {wl.max():g} mm, before w_max = {w_max:g}")


def save_fe(
    curve: FECurve,
    folder: str | Path,
    provenance: dict[str, Any] | None = None,
    w_max: float | None = None,
) -> Path:
    """Store ``curve`` (checked whole: ``check_complete``), then the record with the checksums
    of the data files in ``folder`` (the curve and any slip fields), and last the manifest of
    every file in ``folder`` (``identity_of`` the provenance: its case, inputs and revision).

    Parameters
    ----------
    curve
        The FE load-unload curve (w [mm], F [N]).
    folder
        The entry's folder (it must exist).
    provenance
        Where the curve comes from (``provenance``), stored in the record; None for none.
    w_max
        The deflection [mm] the loading must reach; None not to check it.

    Returns
    -------
    Path
        ``folder``, now holding the curve, its record and, last, the manifest.
    """
    check_complete(curve, w_max)
    folder = Path(folder)
    (folder / MANIFEST).unlink(missing_ok=True)  # until the new manifest: not a whole entry
    (folder / RECORD).unlink(missing_ok=True)
    write_csv(
        folder / CURVE,
        columns={"w_mm": curve.w, "F_N": curve.force, "unloading": curve.unloading.astype(int)},
    )
    record = {
        schema.KEY: SCHEMA,
        "slip_onset_mm": {str(k): v for k, v in sorted(curve.slip_onset.items())},
        "meta": curve.meta,
        "provenance": provenance or {},
        CHECKSUMS: _checksums(folder),
    }
    write_json(folder / RECORD, record)
    write_manifest(folder, identity_of(provenance or {}))  # last: it marks a whole entry
    return folder


def identity_of(provenance: dict[str, Any]) -> Identity:
    """The identity a stored FE result's manifest gives it, from the record's provenance: the
    case's name, the hash of the inputs it repeats (``specimen_hash``) and the revision.

    Parameters
    ----------
    provenance
        The record's provenance (``verify.store.provenance.provenance``; {} for none).

    Returns
    -------
    Identity
        Case ("" if none), inputs hash and revision ("unknown" if none).
    """
    case, revision = provenance.get("case", ""), provenance.get("revision", "unknown")
    return Identity(str(case), specimen_hash(provenance), str(revision))


def seal_fe(folder: str | Path, case: str, specimen: str) -> Path:
    """Write the manifest of a stored result from its present bytes, without solving: for an
    entry stored before manifests, or whose image was redrawn from its stored fields. Refused
    (``DamagedResult``) unless its record is of this schema, the record's checksums hold and
    its provenance names ``case`` and inputs of hash ``specimen``.

    Parameters
    ----------
    folder
        The entry's folder.
    case
        The case it must belong to.
    specimen
        The hash of the case's inputs (``specimen_hash`` of ``Case.inputs``).

    Returns
    -------
    Path
        The manifest written.
    """
    folder = Path(folder)
    record = read_record(folder)
    for name, expected in record[CHECKSUMS].items():
        if name in DATA_FILES and sha256_of(folder / name) != expected:
            raise DamagedResult(f"{folder / name}: damaged: its sha256 differs from the record's")
    if CURVE not in record[CHECKSUMS]:
        raise DamagedResult(f"{folder / RECORD}: damaged: no checksum of {CURVE}")
    _parse(folder, record)  # a whole curve, finite onsets
    identity = identity_of(record["provenance"])
    if (identity.case, identity.specimen) != (case, specimen):
        raise DamagedResult(
            f"{folder / RECORD}: not sealed: the record of case {identity.case!r} and inputs "
            f"{identity.specimen[:19]}..., not {case!r} and {specimen[:19]}..."
        )
    return write_manifest(folder, identity)


def _checksums(folder: Path) -> dict[str, str]:
    return {name: sha256_of(folder / name) for name in DATA_FILES if (folder / name).is_file()}


def has_fe(folder: str | Path) -> bool:
    """Whether ``folder`` holds an entry (record and curve); ``load_fe`` tells if it is whole.

    Parameters
    ----------
    folder
        The entry's folder.

    Returns
    -------
    bool
        True if it holds a record and a curve.
    """
    folder = Path(folder)
    return (folder / RECORD).is_file() and (folder / CURVE).is_file()


def damage(folder: str | Path, case: str | None = None, specimen: str | None = None) -> str | None:
    """What is wrong with a stored result (the file and why), or None if it is whole.

    Parameters
    ----------
    folder
        The entry's folder.
    case
        The case it must belong to (None: any).
    specimen
        The inputs hash it must have been solved for (``specimen_hash``; None: any).

    Returns
    -------
    str | None
        The file and why it is damaged; None if the result is whole.
    """
    try:
        load_fe(folder, case, specimen)
    except DamagedResult as err:
        return str(err)
    return None


def load_fe(
    folder: str | Path,
    case: str | None = None,
    specimen: str | None = None,
    reference: bool = False,
) -> FECurve:
    """The stored curve, after checking the record's form, the entry's manifest (of the whole
    folder, every file's sha256; of ``case`` and ``specimen`` if given; the one the index of
    the folder above lists, ``verify.store.reference_index``, if it has one or ``reference``)
    and the record's checksums of the data files; ``DamagedResult`` naming the file if one
    fails.

    Parameters
    ----------
    folder
        The entry's folder.
    case
        The case it must belong to (None: any).
    specimen
        The inputs hash it must have been solved for (``specimen_hash`` of ``Case.inputs``;
        None: any).
    reference
        Whether ``folder`` is an entry of a reference folder (its parent), which must then
        have an index; False: the index is checked if the parent has one (a cache entry's has
        none).

    Returns
    -------
    FECurve
        The curve (w [mm], F [N], unloading flags), its slip onsets [mm] and meta.
    """
    folder = Path(folder)
    record = read_record(folder)  # its form (and schema) named first; used only if vouched for
    try:
        listed = check_manifest(folder, case, specimen, whole=True).files
        check_indexed(folder.resolve().parent, f"{folder.resolve().name}/{MANIFEST}", reference)
    except DamagedFile as err:
        raise DamagedResult(str(err)) from None
    if RECORD not in listed or CURVE not in listed:
        raise DamagedResult(f"{folder / MANIFEST}: damaged, not used: no record or curve listed")
    sums = record[CHECKSUMS]
    if CURVE not in sums:
        raise DamagedResult(f"{folder / RECORD}: damaged: no checksum of {CURVE}")
    for name, expected in sums.items():
        path = folder / name
        if name not in DATA_FILES:
            continue
        if not path.is_file():
            raise DamagedResult(f"{path}: damaged: missing (the record has its checksum)")
        if sha256_of(path) != expected:
            raise DamagedResult(f"{path}: damaged: its sha256 differs from the record's")
    return _parse(folder, record)


def read_record(folder: str | Path) -> dict[str, Any]:
    """The record ``fe_record.json`` of ``folder``, of schema ``SCHEMA`` with its ``FIELDS``
    (the data files unchecked: ``load_fe``); ``DamagedResult`` naming the file otherwise.

    Parameters
    ----------
    folder
        The entry's folder.

    Returns
    -------
    dict[str, Any]
        The record: ``schema`` and the objects of ``FIELDS``.
    """
    path = Path(folder) / RECORD
    try:
        record = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as err:
        raise DamagedResult(f"{path}: damaged: not a readable JSON record ({err})") from None
    if not isinstance(record, dict):
        raise DamagedResult(f"{path}: damaged: not an FE record")
    wrong = schema.mismatch(record, SCHEMA)
    if wrong is not None:
        raise DamagedResult(f"{path}: damaged, not used: {wrong}")
    bad = [k for k in FIELDS if not isinstance(record.get(k), dict)]
    if bad:
        raise DamagedResult(f"{path}: damaged: not an FE record (no object {bad[0]})")
    return record


def _parse(folder: Path, record: dict[str, Any]) -> FECurve:
    path = folder / CURVE
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        w = np.array([float(r["w_mm"]) for r in rows])
        force = np.array([float(r["F_N"]) for r in rows])
        unloading = np.array([r["unloading"] == "1" for r in rows], dtype=bool)
        curve = FECurve(w, force, unloading)
        check_complete(curve)
    except (OSError, KeyError, TypeError, ValueError, csv.Error) as err:
        raise DamagedResult(f"{path}: damaged: {err}") from None
    try:
        onset = {int(k): float(v) for k, v in record["slip_onset_mm"].items()}
        meta = record["meta"]
        if not all(map(math.isfinite, onset.values())):
            raise ValueError("slip onsets that are not finite")
    except (TypeError, ValueError) as err:
        raise DamagedResult(f"{folder / RECORD}: damaged: {err}") from None
    return FECurve(w, force, unloading, onset, meta)


def peak_step(run: dict[str, Any]) -> int:
    """Index of the loading step at the largest deflection in a ``fem`` run.json.

    Parameters
    ----------
    run
        The content of the run's ``run.json`` (``fem.output.read_run``).

    Returns
    -------
    int
        The step's index in ``run["steps"]``.
    """
    steps = run["steps"]
    w, phase = np.asarray(steps["w_mm"], dtype=float), np.asarray(steps["phase"])
    loading = np.flatnonzero(phase == "load")
    return int(loading[np.argmax(w[loading])])


def save_slip_fields(
    fe_output: str | Path, folder: str | Path, digits: int = 6, loading: bool = False
) -> list[Path]:
    """Keep the interface fields and the slip image of an FE run at w_max, for reference.

    ``fe_output`` is the folder ``fem.write_result`` wrote (run.json, fields_stepNNNN.csv,
    slip_stepNNNN.png). The fields are rounded to ``digits`` significant digits and gzipped:
    per pair, its interface, x and the slip, traction ratio, pressure and stick/slip status.

    Parameters
    ----------
    fe_output
        The FE run's output folder.
    folder
        The entry's folder the copies go to.
    digits
        Significant digits the field values are rounded to.
    loading
        Also keep the fields of the loading steps before the peak (``LOADING_FIELDS``, if the
        run kept any): a uniform load's ``field_pressures``.

    Returns
    -------
    list[Path]
        The files written (the gzipped fields, the image and the loading steps' fields, each
        if the run has it).
    """
    from fem.output import read_run

    src, folder = Path(fe_output), Path(folder)
    run = read_run(src)
    i = peak_step(run)
    fields, image = (
        run_file(src, run, f"fields_step{i:04d}.csv"),
        run_file(src, run, f"slip_step{i:04d}.png"),
    )
    written = []
    if fields is not None:
        with open(fields, newline="") as f:
            rows = list(csv.reader(f))
        written.append(atomic_write_bytes(folder / SLIP_FIELDS, _gzipped_rows(rows, digits)))
    if image is not None:
        written.append(atomic_write_bytes(folder / SLIP_IMAGE, image.read_bytes()))
    if loading:
        rows = loading_rows(src, run, i)
        if rows:
            written.append(atomic_write_bytes(folder / LOADING_FIELDS, _gzipped_rows(rows, digits)))
    return written


def _gzipped_rows(rows: list[list[str]], digits: int) -> bytes:
    """A CSV's rows (the first the header), values rounded to ``digits``, gzipped."""
    import gzip

    text = "".join(
        ",".join(row if k == 0 else [_round(v, digits) for v in row]) + "\n"
        for k, row in enumerate(rows)
    )
    return gzip.compress(text.encode(), compresslevel=9, mtime=0)  # reproducible bytes


def loading_rows(src: Path, run: dict[str, Any], before: int) -> list[list[str]]:
    """The fields of an FE run's loading steps before step ``before`` that kept them.

    Parameters
    ----------
    src
        The FE run's output folder (``fields_stepNNNN.csv``).
    run
        Its ``run.json`` (``fem.output.read_run``).
    before
        The first step left out (the peak's, or one past it).

    Returns
    -------
    list of list of str
        The header (``step``, ``w_mm``, ``F_N``, then the fields' columns) and each step's
        rows after its step, w and F; [] if none.
    """
    steps = run["steps"]
    out: list[list[str]] = []
    for i, phase in enumerate(steps["phase"][:before]):
        path = run_file(src, run, f"fields_step{i:04d}.csv") if phase == "load" else None
        if path is None:
            continue
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        if not out:
            out.append(["step", "w_mm", "F_N", *rows[0]])
        w, force = repr(float(steps["w_mm"][i])), repr(float(steps["F_N"][i]))
        out.extend([str(i), w, force, *row] for row in rows[1:])
    return out


def run_file(src: Path, run: dict[str, Any], name: str) -> Path | None:
    """A file of an FE run, after checking its sha256 against the run's ``run.json``.

    Parameters
    ----------
    src
        The FE run's output folder.
    run
        Its ``run.json`` (``fem.output.read_run``: whole, of this schema).
    name
        The file's path in ``src``.

    Returns
    -------
    Path | None
        The file; None if the run neither lists nor holds it. ``fem.checksums.RunRecordError``
        naming it if it is listed and missing or changed, or there and not listed.
    """
    from fem.checksums import FILES, check_files

    path = src / name
    if name not in run[FILES] and not path.is_file():
        return None
    check_files(src, run, [name])
    return path


def _round(value: str, digits: int) -> str:
    try:
        return format(float(value), f".{digits}g")
    except ValueError:
        return value
