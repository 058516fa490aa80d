"""Comparison files: a measured curve, its specimen, the fit and the scatter, as one TOML file.

A comparison file says in a file what ``layerjam compare`` takes as options (one key per
option), so that a measurement's comparison is kept, re-run and reported like a case:
``layerjam compare --case FILE`` runs one; ``layerjam verify`` runs those of its suite found in
``cases/measured/`` and the report shows them. ``load_comparison`` checks the whole file when
it is read (before the curve is read or anything written) and raises a ``CaseError`` naming the
file, the table and the key. The format, with an example: docs/case-files.md.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from analytic import HYPOTHESES, Specimen
from analytic.identify import FIT_ALIASES, IdentificationError, parse_parameters
from analytic.slip import Hypothesis
from analytic.specimen_options import check_deflection
from analytic.uncertainty import MAX_SAMPLES, Scatter, ScatterError, parse_scatter
from layerjam.order import natural_sorted
from verify.cases.case_file import (
    CASES_DIR,
    MAX_NAME,
    NAME_PATTERN,
    SUITES,
    CaseError,
    _is_number,
    _known,
    _optional_table,
    _shown,
    _specimen,
    _table,
    read_toml,
)

from .curve import F_UNITS, W_UNITS, MeasuredCurve
from .fe_refine import DEFAULT_ELEMENT_LENGTH

if TYPE_CHECKING:
    from verify.compare.metrics import FECurve

COMPARISONS_DIR = CASES_DIR / "measured"
TABLES = ("comparison", "measured", "specimen", "fit", "scatter", "truth")
COMPARISON_KEYS = ("name", "claim", "suites", "hypothesis", "seed")
MEASURED_KEYS = ("file", "w_unit", "f_unit", "at_w", "fe_reference")
FIT_KEYS = ("parameters", "w_max", "bootstrap", "refine_fe", "fe_element_length")
SCATTER_SETTINGS = ("samples",)  # the other [scatter] keys are parameters: mu, E, p, h
MAX_BOOTSTRAP = 10_000
MAX_SEED = 2**63 - 1  # numpy's generators take any integer >= 0; this bound keeps it an int64


@dataclass(frozen=True)
class Comparison:
    """A measured curve against the model (both hypotheses or one) and optionally a stored FE
    curve of the same specimen, with the fit of ``fit`` (Specimen fields) and the Monte Carlo
    bands of ``scatter``. ``truth``: the values that made a synthetic curve (Specimen field ->
    value), which the report sets the fit against. Units: mm, N, MPa."""

    measured: Path
    specimen: Specimen
    w_unit: str | None = None
    f_unit: str | None = None
    fe_reference: Path | None = None
    at_w: tuple[float, ...] | None = None  # None: half the measured peak and the peak
    fit: tuple[str, ...] = ()
    fit_w_max: float | None = None
    bootstrap: int = 200
    scatter: tuple[Scatter, ...] = ()
    samples: int = 10_000
    seed: int = 0
    hypotheses: tuple[Hypothesis, ...] = HYPOTHESES
    refine_fe: bool = False  # mu refined on FE curves (``verify.measured.fe_refine``)
    fe_element_length: float = DEFAULT_ELEMENT_LENGTH  # [mm] the refinement's mesh
    truth: Mapping[str, float] = field(default_factory=dict)
    name: str = ""
    claim: str = ""
    suites: tuple[str, ...] = ()
    source: Path | None = None  # the comparison file


# the name of each checked value, per origin: a command-line option or a file's table and key
OPTION_NAMES = {
    "at_w": "--at-w",
    "fit_w_max": "--fit-w-max",
    "bootstrap": "--bootstrap",
    "samples": "--samples",
    "seed": "--seed",
    "fe_reference": "--fe-reference",
    "specimen": "the specimen",
    "refine_fe": "--refine-fe",
    "fe_element_length": "--fe-element-length",
    "fit": "--fit",
    "scatter": "--scatter",
    "hypotheses": "--hypothesis",
}
FILE_NAMES = {
    "at_w": "[measured] at_w",
    "fit_w_max": "[fit] w_max",
    "bootstrap": "[fit] bootstrap",
    "samples": "[scatter] samples",
    "seed": "[comparison] seed",
    "fe_reference": "[measured] fe_reference",
    "specimen": "[specimen]",
    "refine_fe": "[fit] refine_fe",
    "fe_element_length": "[fit] fe_element_length",
    "fit": "[fit] parameters",
    "scatter": "[scatter] (a parameter's distribution)",
    "hypotheses": "[comparison] hypothesis",
}


def check_used(c: Comparison, given: Collection[str], names: Mapping[str, str]) -> None:
    """``ValueError`` naming the first value in ``given`` (Comparison fields the user set)
    that nothing would use, and what it needs: the fit's window and bootstrap without a fit,
    the samples without scatter, the hypothesis without a fit or scatter, the seed without
    scatter or a bootstrap (its only random draws).

    Parameters
    ----------
    c
        The comparison.
    given
        The fields given by the user (not defaults): ``fit_w_max``, ``bootstrap``,
        ``samples``, ``seed``, ``hypotheses``.
    names
        The option or key of each field, for the message (``OPTION_NAMES``, ``FILE_NAMES``).
    """
    fit, scatter = names["fit"], names["scatter"]
    needs = {
        "fit_w_max": (bool(c.fit), fit),
        "bootstrap": (bool(c.fit), fit),
        "samples": (bool(c.scatter), scatter),
        "hypotheses": (bool(c.fit or c.scatter), f"{fit} or {scatter}"),
        "seed": (
            bool(c.scatter or (c.fit and c.bootstrap > 0)),
            f"{scatter} or {fit} with a bootstrap > 0",
        ),
    }
    for key, (used, what) in needs.items():
        if key in given and not used:
            raise ValueError(f"{names[key]}: only with {what} (it would be unused)")


def check_comparison(c: Comparison, names: Mapping[str, str]) -> None:
    """``ValueError`` naming the option or key (``names``) of the first value that cannot be
    used: a deflection past the span, a bootstrap or sample count out of range, a specimen
    without interfaces or friction, a missing FE folder."""
    spec = c.specimen
    for w in c.at_w or ():
        check_deflection(spec, w, names["at_w"])
    if c.at_w is not None and not c.at_w:
        raise ValueError(f"{names['at_w']}: no deflection given")
    if c.fit_w_max is not None:
        check_deflection(spec, c.fit_w_max, names["fit_w_max"])
    if not 0 <= c.bootstrap <= MAX_BOOTSTRAP:
        raise ValueError(f"{names['bootstrap']} must be in [0, {MAX_BOOTSTRAP}], got {c.bootstrap}")
    if not 1 <= c.samples <= MAX_SAMPLES:
        raise ValueError(f"{names['samples']} must be in [1, {MAX_SAMPLES}], got {c.samples}")
    if not 0 <= c.seed <= MAX_SEED:
        raise ValueError(f"{names['seed']} must be an integer in [0, 2**63), got {c.seed}")
    if spec.slip_stress <= 0 or spec.n_layers < 2:
        raise ValueError(
            f"{names['specimen']}: the comparison needs n_layers >= 2 and friction * pressure > 0"
        )
    if c.refine_fe and c.fit != ("friction",):
        raise ValueError(f"{names['refine_fe']}: refines mu alone: needs the fit of mu only")
    h = c.fe_element_length
    if not (isinstance(h, int | float) and math.isfinite(h) and 0 < h <= spec.span):
        raise ValueError(
            f"{names['fe_element_length']} must be an element length in (0, L] mm, got {h!r}"
        )
    if c.refine_fe:  # the refinement's mesh, checked as the FE runs check theirs
        from meshes.resolution import MeshError, Resolution, check_against, check_mesh_size

        try:
            resolution = Resolution(element_length=h)
            check_against(spec, resolution)
            check_mesh_size(spec, resolution)
        except MeshError as err:
            raise ValueError(f"{names['fe_element_length']}: {err}") from None
    if c.fe_reference is not None:
        check_fe_reference(c.fe_reference, spec, names["fe_reference"])


def check_fe_reference(folder: Path, spec: Specimen, name: str) -> None:
    """``ValueError`` naming ``name`` (the option or key) unless ``folder`` holds an FE result
    of ``spec`` in three-point bending: its record (``fe_record.json``, read by
    ``verify.store.fe_store.read_record``) states the specimen it was solved for
    (``provenance.specimen``), and each of its fields equals the compared specimen's (to a
    relative 1e-9); the configuration, if the record names one, is three-point bending.

    Parameters
    ----------
    folder
        The stored FE result (``reference/<case>/`` or a cache entry).
    spec
        The compared specimen.
    name
        The option or key that gave ``folder``, for the message.
    """
    from verify.store.fe_store import RECORD, DamagedResult, load_fe, read_record

    if not folder.is_dir():
        raise ValueError(f"{name}: {folder}: no such folder")
    try:
        load_fe(folder)  # its manifest first: no byte of the entry read before it
        record = read_record(folder)
    except DamagedResult as err:
        raise ValueError(f"{name}: {err}") from None
    provenance = record["provenance"]
    stated = provenance.get("specimen")
    if not isinstance(stated, dict):
        raise ValueError(
            f"{name}: {folder / RECORD} states no specimen (provenance.specimen): it cannot be "
            "checked against the compared one"
        )
    mine = spec.as_dict()
    wrong = [
        f"{key} {stated.get(key)!r} in the reference, {value!r} in the compared specimen"
        for key, value in mine.items()
        if not _same(stated.get(key), value)
    ]
    if wrong:
        raise ValueError(
            f"{name}: {folder} is an FE result of another specimen: {'; '.join(wrong)}"
        )
    configuration = provenance.get("configuration") or {}
    kind = configuration.get("type", "three-point") if isinstance(configuration, dict) else None
    if kind != "three-point":
        raise ValueError(
            f"{name}: {folder} is an FE result of the configuration {kind!r}: compare is for "
            "three-point bending"
        )


def _same(stated: Any, value: float) -> bool:
    """Whether a record's specimen field equals the compared specimen's (relative 1e-9)."""
    if isinstance(stated, bool) or not isinstance(stated, int | float):
        return False
    return math.isclose(float(stated), float(value), rel_tol=1e-9, abs_tol=0.0)


def value_names(c: Comparison) -> dict[str, str]:
    """The name of each checked value of ``c`` as its user gave it.

    Parameters
    ----------
    c
        The comparison.

    Returns
    -------
    dict[str, str]
        Field -> the option (``OPTION_NAMES``) or, for a comparison file, the file and its
        table and key (``FILE_NAMES``).
    """
    if c.source is None:
        return dict(OPTION_NAMES)
    return {k: f"{c.source}: {v}" for k, v in FILE_NAMES.items()}


def check_against_curve(c: Comparison, meas: MeasuredCurve, fe: FECurve | None) -> None:
    """``ValueError`` naming the file, option or key of what the measured curve (read) and the
    FE curve (loaded) cannot serve: a peak deflection past the span, an "F at w" deflection
    outside the loading branch, a fit window with too few points, an FE curve that stops
    before the measured peak (its load there would be extrapolated). Nothing is written yet.

    Parameters
    ----------
    c
        The comparison.
    meas
        Its measured curve [mm, N].
    fe
        Its stored FE curve, or None.
    """
    names = value_names(c)
    wl, _ = meas.loading
    peak = meas.w_max
    if peak > c.specimen.span:
        raise ValueError(
            f"{meas.source}: the measured peak deflection {peak:g} mm exceeds the span "
            f"{c.specimen.span:g} mm of {names['specimen']}"
        )
    for w in c.at_w or ():
        if not wl.min() <= w <= peak * (1 + 1e-9):
            raise ValueError(
                f"{names['at_w']}: {w:g} mm is outside the measured loading branch "
                f"[{wl.min():g}, {peak:g}] mm of {meas.source}"
            )
    if c.fit and c.fit_w_max is not None:
        inside = int(np.count_nonzero(wl <= c.fit_w_max))
        if inside < len(c.fit) + 2:
            raise ValueError(
                f"{names['fit_w_max']}: {inside} loading point(s) of {meas.source} up to "
                f"{c.fit_w_max:g} mm: the fit of {', '.join(c.fit)} needs {len(c.fit) + 2}"
            )
    if fe is not None:
        reach = float(fe.loading[0].max())
        if reach < peak * (1 - 1e-6):
            raise ValueError(
                f"{names['fe_reference']}: {c.fe_reference}: the FE curve stops at {reach:g} mm, "
                f"before the measured peak {peak:g} mm of {meas.source}"
            )


def check_in_reference(folder: Path, name: str) -> None:
    """``ValueError`` naming ``name`` (the key) unless the entry ``folder`` of a reference
    folder (its parent) has a manifest that the folder's index lists
    (``verify.store.reference_index.check_indexed``; an entry without a manifest is left to
    ``check_fe_reference``).

    Parameters
    ----------
    folder
        The entry (``<reference_dir>/<case>``).
    name
        The key that named it, for the message.
    """
    from verify.store.integrity import DamagedFile
    from verify.store.manifest import MANIFEST
    from verify.store.reference_index import check_indexed

    if not (folder / MANIFEST).is_file():
        return
    try:
        check_indexed(folder.parent, f"{folder.name}/{MANIFEST}")
    except DamagedFile as err:
        raise ValueError(f"{name}: {err}") from None


def load_comparison(path: str | Path, reference_dir: Path) -> Comparison:
    """Read and check a comparison file (``fe_reference`` names a stored case under
    ``reference_dir``, or is a folder relative to the file); ``CaseError`` naming the key.

    Parameters
    ----------
    path
        The comparison file (TOML).
    reference_dir
        The stored FE references (``reference/``).

    Returns
    -------
    Comparison
        What to compare: the measured file and its units, the specimen (mm, MPa), the
        deflections [mm], fits, scatter and FE reference.

    Raises
    ------
    CaseError
        Naming the file, the table and the key.
    """
    path = Path(path)
    where = str(path)
    data = read_toml(path, TABLES)
    # read in the file's order, so that the first bad key is the one named
    head = _head_table(data, where)
    measured = _measured_table(data, where)
    specimen = _specimen(_optional_table(data, "specimen", where), where)
    fit = _fit_table(data, where)
    scatter = _scatter_table(data, where)
    truth = _truth_table(data, where)
    file, fe_reference = measured.pop("file"), measured.pop("fe_reference")
    folder = None
    if fe_reference is not None:
        named = "/" not in fe_reference and "\\" not in fe_reference
        folder = reference_dir / fe_reference if named else path.parent / fe_reference
    comparison = Comparison(
        measured=path.parent / file,
        specimen=specimen,
        fe_reference=folder,
        **measured,
        **head,
        **fit,
        **scatter,
        truth=truth,
        source=path,
    )
    tables: dict[str, dict[str, Any]] = {
        t: data[t] if isinstance(data.get(t), dict) else {} for t in TABLES
    }
    keys = {
        "fit_w_max": ("fit", "w_max"),
        "bootstrap": ("fit", "bootstrap"),
        "samples": ("scatter", "samples"),
        "seed": ("comparison", "seed"),
        "hypotheses": ("comparison", "hypothesis"),
    }
    given = {field for field, (t, key) in keys.items() if key in tables[t]}
    try:
        names = {k: f"{where}: {v}" for k, v in FILE_NAMES.items()}
        if folder is not None and named:  # an entry of the reference folder: in its index
            check_in_reference(folder, names["fe_reference"])
        check_comparison(comparison, names)
        check_used(comparison, given, names)
    except ValueError as err:
        raise CaseError(str(err)) from None
    if not comparison.measured.is_file():
        why = "not a regular file" if comparison.measured.exists() else "no such file"
        raise CaseError(f"{where}: [measured] file: {comparison.measured}: {why}")
    return comparison


def _head_table(data: dict[str, Any], where: str) -> dict[str, Any]:
    """[comparison]: name, claim, suites, the hypotheses and the seed, checked."""
    head = _table(data, "comparison", where)
    _known(head, COMPARISON_KEYS, where, "[comparison] ", "key")
    name = head.get("name")
    if not isinstance(name, str) or not NAME_PATTERN.fullmatch(name) or name in (".", ".."):
        raise CaseError(
            f"{where}: [comparison] name: only letters, digits and . _ - (a folder name), "
            f"at most {MAX_NAME} characters, got "
            f"{_shown(name) if isinstance(name, str) else repr(name)}"
        )
    claim = head.get("claim", "")
    if not isinstance(claim, str):
        raise CaseError(f"{where}: [comparison] claim: must be a string, got {claim!r}")
    suites = head.get("suites", [])
    if not isinstance(suites, list) or not all(s in SUITES for s in suites):
        raise CaseError(
            f"{where}: [comparison] suites: must be a subset of {SUITES}, got {suites!r}"
        )
    hypothesis = head.get("hypothesis", "both")
    if hypothesis not in (*HYPOTHESES, "both"):
        raise CaseError(
            f"{where}: [comparison] hypothesis: must be one of {(*HYPOTHESES, 'both')}, "
            f"got {hypothesis!r}"
        )
    return {
        "name": name,
        "claim": claim,
        "suites": tuple(suites),
        "hypotheses": HYPOTHESES if hypothesis == "both" else (hypothesis,),
        "seed": _integer(head, "seed", 0, f"{where}: [comparison] seed"),
    }


def _measured_table(data: dict[str, Any], where: str) -> dict[str, Any]:
    """[measured]: the file and fe_reference as written, the units and at_w, checked."""
    measured = _table(data, "measured", where)
    _known(measured, MEASURED_KEYS, where, "[measured] ", "key")
    file = measured.get("file")
    if not isinstance(file, str) or not file.strip():
        raise CaseError(f"{where}: [measured] file: needs the path of the measured curve")
    out: dict[str, Any] = {"file": file}
    for key, table in (("w_unit", W_UNITS), ("f_unit", F_UNITS)):
        unit = measured.get(key)
        if unit is not None and unit not in table:
            raise CaseError(
                f"{where}: [measured] {key}: must be one of {', '.join(table)}, got {unit!r}"
            )
        out[key] = unit
    at_w = measured.get("at_w")
    if at_w is not None and (
        not isinstance(at_w, list) or not all(_is_number(w) and math.isfinite(w) for w in at_w)
    ):
        raise CaseError(
            f"{where}: [measured] at_w: must be a list of deflections [mm], got {at_w!r}"
        )
    out["at_w"] = tuple(float(w) for w in at_w) if at_w is not None else None
    fe_reference = measured.get("fe_reference")
    if fe_reference is not None and (not isinstance(fe_reference, str) or not fe_reference):
        raise CaseError(
            f"{where}: [measured] fe_reference: must be a stored case's name or a folder, "
            f"got {fe_reference!r}"
        )
    return out | {"fe_reference": fe_reference}


def _fit_table(data: dict[str, Any], where: str) -> dict[str, Any]:
    """[fit]: the parameters (Specimen fields), w_max, bootstrap and the FE refinement."""
    fit_table = _optional_table(data, "fit", where)
    _known(fit_table, FIT_KEYS, where, "[fit] ", "key")
    params: tuple[str, ...] = ()
    if fit_table:
        names = fit_table.get("parameters")
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            raise CaseError(
                f'{where}: [fit] parameters: must be a list such as ["mu"], got {names!r}'
            )
        try:
            params = parse_parameters(names)
        except IdentificationError as err:
            raise CaseError(f"{where}: [fit] parameters: {err}") from None
    fit_w_max = fit_table.get("w_max")
    if fit_w_max is not None and not _is_number(fit_w_max):
        raise CaseError(f"{where}: [fit] w_max: must be a deflection [mm], got {fit_w_max!r}")
    refine_fe = fit_table.get("refine_fe", False)
    if not isinstance(refine_fe, bool):
        raise CaseError(f"{where}: [fit] refine_fe: must be true or false, got {refine_fe!r}")
    if "fe_element_length" in fit_table and not refine_fe:
        raise CaseError(
            f"{where}: [fit] fe_element_length: only with refine_fe = true (it would be unused)"
        )
    fe_element_length = fit_table.get("fe_element_length", DEFAULT_ELEMENT_LENGTH)
    if not _is_number(fe_element_length):
        raise CaseError(
            f"{where}: [fit] fe_element_length: must be a length [mm], got {fe_element_length!r}"
        )
    return {
        "fit": params,
        "fit_w_max": float(fit_w_max) if fit_w_max is not None else None,
        "bootstrap": _integer(fit_table, "bootstrap", 200, f"{where}: [fit] bootstrap"),
        "refine_fe": refine_fe,
        "fe_element_length": float(fe_element_length),
    }


def _scatter_table(data: dict[str, Any], where: str) -> dict[str, Any]:
    """[scatter]: the parameters' distributions (as ``--scatter`` items) and the samples."""
    table = _optional_table(data, "scatter", where)
    samples = _integer(table, "samples", 10_000, f"{where}: [scatter] samples")
    items = {k: v for k, v in table.items() if k not in SCATTER_SETTINGS}
    for key, value in items.items():  # one by one, so that the message names the key
        if not isinstance(value, str):
            raise CaseError(
                f'{where}: [scatter] {key}: must be "DIST:WIDTH[:abs]" such as "normal:0.05", '
                f"got {value!r}"
            )
        try:
            parse_scatter([f"{key}={value}"])
        except ScatterError as err:
            raise CaseError(f"{where}: [scatter] {key}: {err}") from None
    scatter = parse_scatter([f"{k}={v}" for k, v in items.items()]) if items else ()
    return {"scatter": scatter, "samples": samples}


def _truth_table(data: dict[str, Any], where: str) -> dict[str, float]:
    """[truth]: the values that made a synthetic curve, by Specimen field."""
    truth: dict[str, float] = {}
    for key, value in _optional_table(data, "truth", where).items():
        if key not in FIT_ALIASES:
            raise CaseError(f"{where}: [truth] unknown key {key}; known: {', '.join(FIT_ALIASES)}")
        if not (_is_number(value) and math.isfinite(value) and value > 0):
            raise CaseError(f"{where}: [truth] {key}: must be a number > 0, got {value!r}")
        truth[FIT_ALIASES[key]] = float(value)
    return truth


def shown(path: Path | None) -> str:
    """A path as the report shows it: relative to the checkout when inside it ("" for None).

    Parameters
    ----------
    path
        A path, or None.

    Returns
    -------
    str
        The path relative to the checkout if inside it, else as given.
    """
    if path is None:
        return ""
    resolved = path.resolve()
    root = CASES_DIR.parent
    return str(resolved.relative_to(root)) if resolved.is_relative_to(root) else str(path)


def _integer(table: Mapping[str, Any], key: str, default: int, where: str) -> int:
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int):
        raise CaseError(f"{where}: must be an integer, got {value!r}")
    return value


def load_comparisons(suite: str, folder: Path, reference_dir: Path) -> list[Comparison]:
    """The comparison files of ``suite`` in ``folder`` (none if it does not exist), in file-name
    order; ``CaseError`` for a malformed one or a name given twice.

    Parameters
    ----------
    suite
        The suite (``quick``, ``paper``).
    folder
        The folder of comparison files.
    reference_dir
        The stored FE references (``reference/``).

    Returns
    -------
    list[Comparison]
        The comparisons whose ``suites`` list ``suite``.

    Raises
    ------
    CaseError
        For a malformed file or a comparison name given twice.
    """
    if not folder.is_dir():
        return []
    found = [load_comparison(p, reference_dir) for p in sorted(folder.glob("*.toml"))]
    names = [c.name for c in found]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise CaseError(f"duplicate comparison names in {folder}: {dupes}")
    return natural_sorted((c for c in found if suite in c.suites), lambda c: c.name)
