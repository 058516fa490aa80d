"""Verification cases: one TOML file per study, read and checked into frozen descriptions.

``load_case`` reads a file's claim, specimen, mesh, solver settings and path and its checks, and
raises a ``CaseError`` naming the file, the table and the key for anything outside the schema,
when the file is loaded (before any solve). The format, with an example: docs/case-files.md.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from analytic import Cantilever
from analytic.configurations import (
    CONFIGURATIONS,
    THREE_POINT,
    ConfigurationError,
    cantilever_of,
    cantilever_specimen,
    check_configuration,
    is_cantilever,
)
from analytic.domain import CASE, check_domain
from analytic.files import InputFileError, read_input_text
from analytic.specimen import DEFAULT_W_MAX, Specimen, SpecimenError, preset
from fem.settings import SettingsError, SolverSettings
from fem.supports import DEFAULT_SUPPORT, Support, SupportError, support_of
from fem.vacuum import DEFAULT_VACUUM, VacuumError, VacuumModel, vacuum_model
from layerjam.order import natural_sorted
from verify.compare.metrics import METRICS, UNIFORM_LOAD_METRICS, Check

CHECKOUT = Path(__file__).resolve().parents[2]  # analytic/, meshes/, fem/, verify/, cases/
CASES_DIR = CHECKOUT / "cases"
# the stored FE references, the studies and their report, beside the case files in a checkout
REFERENCE_DIR = CHECKOUT / "reference"
SUITES = ("quick", "paper")
EXPECT = ("pass", "finding", "fail")
# the tables of a case file and the keys of [case] and [[check]]
TABLES = ("case", "specimen", "mesh", "solver", "support", "configuration", "check")
CASE_KEYS = ("name", "study", "claim", "suites", "sweep")
CHECK_KEYS = ("metric", "against", "rtol", "atol", "minimum", "w", "expect", "reason")
# a case name is a folder name under --out and reference/: no separators, no "..", no spaces,
# short enough for a file name with the prefixes and suffixes the outputs add
MAX_NAME = 100
NAME_PATTERN = re.compile(rf"[A-Za-z0-9._-]{{1,{MAX_NAME}}}")
MAX_FILE_BYTES = 1_000_000  # a case or comparison file: a few kB
# Specimen fields a study may vary. A case's ``sweep`` names one; the report groups it with every
# case whose specimen and path differ from its own in that field only (``verify.studies.sweeps``).
SWEEPS = ("n_layers", "pressure", "friction", "overhang")
# [solver] keys that describe the load path (``CasePath``); the others are fem settings
PATH_KEYS = ("w_max", "unload", "field_deflections")
# [solver] keys of the model rather than the solver: the vacuum load model (``fem.vacuum``)
MODEL_KEYS = ("vacuum",)
# [support] keys (``fem.supports``): point | roller, the roller radius [mm] and friction, the
# loading nose's radius [mm]
SUPPORT_KEYS = ("type", "radius", "friction", "nose_radius")
# [configuration] keys (``analytic.configurations``): three-point | cantilever-tip |
# cantilever-uniform, the cantilever's length L_c [mm] (span 2 L_c, no overhang), the uniform
# load's peak pressure, its first and largest increment and the pressures at which the
# interface fields are kept [MPa]
CONFIGURATION_KEYS = ("type", "length", "q_max", "increment", "field_pressures")


class CaseError(ValueError):
    """A case file is malformed; the message names the file and the key."""


@dataclass(frozen=True)
class CasePath:
    """The load path of a case: load to ``w_max`` [mm], keep the interface fields at
    ``field_deflections`` (each in (0, w_max) mm) and, if ``unload``, unload to zero load."""

    w_max: float = DEFAULT_W_MAX
    unload: bool = True
    field_deflections: tuple[float, ...] = ()

    @classmethod
    def from_table(cls, table: Mapping[str, Any], where: str) -> CasePath:
        """The path keys of a ``[solver]`` table, checked (``CaseError`` naming the key).

        Parameters
        ----------
        table
            The ``[solver]`` table as read: ``w_max`` [mm], ``unload``, ``field_deflections`` [mm].
        where
            The file's name, for the messages.

        Returns
        -------
        CasePath
            The checked path (defaults for the keys absent).

        Raises
        ------
        CaseError
            For a w_max not > 0, a non-boolean unload or a field deflection outside (0, w_max).
        """
        w_max = table.get("w_max", DEFAULT_W_MAX)
        if not (_is_number(w_max) and math.isfinite(w_max) and w_max > 0):
            raise CaseError(
                f"{where}: [solver] w_max must be a finite number > 0 mm, got {w_max!r}"
            )
        unload = table.get("unload", True)
        if not isinstance(unload, bool):
            raise CaseError(f"{where}: [solver] unload must be true or false, got {unload!r}")
        fields_at = table.get("field_deflections", [])
        if not isinstance(fields_at, list | tuple) or not all(map(_is_number, fields_at)):
            raise CaseError(
                f"{where}: [solver] field_deflections must be a list of deflections [mm], "
                f"got {fields_at!r}"
            )
        bad = [w for w in fields_at if not 0 < w < w_max]
        if bad:
            raise CaseError(
                f"{where}: [solver] field_deflections must each be in (0, w_max = {w_max:g}) mm, "
                f"got {bad}"
            )
        return cls(float(w_max), unload, tuple(float(w) for w in fields_at))


def _is_number(x: object) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def solver_settings(table: Mapping[str, Any], where: str) -> SolverSettings:
    """The fem settings of a ``[solver]`` table (its keys but the path's), checked.

    Parameters
    ----------
    table
        The ``[solver]`` table as read (flat ``fem.settings`` names; the path keys and
        ``vacuum`` are left out).
    where
        The file's name, for the messages.

    Returns
    -------
    SolverSettings
        The defaults with the table's values.

    Raises
    ------
    CaseError
        Naming the key, for an unknown setting, a bad value or a bad combination.
    """
    flat = {k: v for k, v in table.items() if k not in PATH_KEYS + MODEL_KEYS}
    for key, value in flat.items():  # one by one, so that the message names the key
        try:
            SolverSettings.from_flat(**{key: value})
        except SettingsError as err:
            raise CaseError(f"{where}: [solver] {key}: {err}") from None
    try:
        return SolverSettings.from_flat(**flat)
    except SettingsError as err:  # a combination (e.g. min_increment > max_increment)
        raise CaseError(f"{where}: [solver] {err}") from None


@dataclass(frozen=True)
class CaseConfiguration:
    """The ``[configuration]`` of a case, checked: its ``type`` (``CONFIGURATIONS``), the
    cantilever's length L_c [mm] (None: three-point bending), the uniform load's peak
    pressure ``q_max`` and first increment [MPa] (None: none, or ``fem``'s default q_max / 20)
    and the pressures in (0, q_max) at which its interface fields are kept [MPa] (the uniform
    load's ``field_deflections``)."""

    type: str = THREE_POINT
    length: float | None = None
    q_max: float | None = None
    increment: float | None = None
    field_pressures: tuple[float, ...] = ()


@dataclass(frozen=True)
class Case:
    """A verification case. ``mesh`` and ``solver`` are the tables as written (the FE inputs
    and cache key are made of them); ``load_path`` and ``settings`` are their checked forms."""

    name: str
    study: str
    claim: str
    suites: tuple[str, ...]
    specimen: Specimen
    mesh: dict[str, Any]
    solver: dict[str, Any]
    checks: tuple[Check, ...]
    path: Path | None = field(default=None, compare=False)  # the case file
    sweep: str | None = None  # the study's varied Specimen field; not an FE input (not in key())
    load_path: CasePath = CasePath()
    settings: SolverSettings = field(default_factory=SolverSettings)
    vacuum: VacuumModel = DEFAULT_VACUUM  # [solver] vacuum; in key() as the table writes it
    # [support] as written ({}: none, the point supports), in inputs() and key() as written
    support_table: dict[str, Any] = field(default_factory=dict)
    support: Support = DEFAULT_SUPPORT
    # [configuration] as written ({}: none, three-point bending), in inputs() and key() if given
    configuration_table: dict[str, Any] = field(default_factory=dict)
    configuration: CaseConfiguration = CaseConfiguration()

    @property
    def model(self) -> Specimen | Cantilever:
        """The analytical model the checks compare with: the specimen (three-point bending) or
        its cantilever (``analytic.configurations.cantilever_of``)."""
        if is_cantilever(self.configuration.type):
            return cantilever_of(self.specimen, self.configuration.type)
        return self.specimen

    @property
    def w_max(self) -> float:
        return self.load_path.w_max

    @property
    def peak_deflection(self) -> float | None:
        """The deflection [mm] the loading must reach for a whole result: ``w_max``; None
        under the uniform load (load-controlled to ``[configuration] q_max``, its deflection
        is the outcome)."""
        return None if self.configuration.q_max is not None else self.load_path.w_max

    @property
    def unload(self) -> bool:
        return self.load_path.unload

    @property
    def field_deflections(self) -> tuple[float, ...]:
        return self.load_path.field_deflections

    def inputs(self) -> dict[str, Any]:
        """What determines the FE result (the cache key is made of it): the specimen and the
        [mesh], [solver], [support] and [configuration] tables as written ({} for one the file
        leaves out).

        Returns
        -------
        dict[str, Any]
            ``specimen`` (mm, MPa), ``mesh``, ``solver``, ``support`` and ``configuration`` as
            written.
        """
        return {
            "specimen": self.specimen.as_dict(),
            "mesh": self.mesh,
            "solver": self.solver,
            "support": self.support_table,
            "configuration": self.configuration_table,
        }

    def key(self) -> str:
        """The FE cache key of the case: a hash of ``inputs()``.

        Returns
        -------
        str
            16 hexadecimal digits of a SHA-256 of the sorted JSON of ``inputs()``.
        """
        blob = json.dumps(self.inputs(), sort_keys=True).encode()
        return hashlib.sha256(blob).hexdigest()[:16]


def read_toml(path: Path, tables: tuple[str, ...]) -> dict[str, Any]:
    """A TOML file's tables, none but ``tables``; ``CaseError`` naming the file otherwise.

    Parameters
    ----------
    path
        The TOML file.
    tables
        The top-level tables it may have.

    Returns
    -------
    dict[str, Any]
        The parsed file.

    Raises
    ------
    CaseError
        If the file cannot be read, is not TOML or has another table.
    """
    where = str(path)
    try:  # a regular file of bounded size: not a FIFO, /dev/zero or a huge file
        text = read_input_text(path, MAX_FILE_BYTES)
    except InputFileError as err:
        raise CaseError(str(err)) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"{where}: not valid TOML: {err}") from None
    except RecursionError:  # arrays or tables nested thousands deep
        raise CaseError(f"{where}: not valid TOML: nested too deeply") from None
    _known(data, tables, where, "", "table")
    return data


def _shown(text: str, limit: int = 60) -> str:
    """``text`` as a repr, cut to ``limit`` characters (a one-line message)."""
    return repr(text) if len(text) <= limit else f"{text[:limit]!r}... ({len(text)} characters)"


def load_case(path: str | Path) -> Case:
    """Read and check a case file; ``CaseError`` naming the file, the table and the key.

    Parameters
    ----------
    path
        A case file (``cases/*.toml``).

    Returns
    -------
    Case
        The case: its specimen (mm, MPa), mesh and solver tables, checked path and settings,
        vacuum model, support and checks.

    Raises
    ------
    CaseError
        For any missing, unknown or out-of-range entry, or w_max above the span.
    """
    path = Path(path)
    where = str(path)
    data = read_toml(path, TABLES)
    head = _table(data, "case", where)
    _known(head, CASE_KEYS, where, "[case] ", "key")
    for key in ("name", "claim"):
        if not isinstance(head.get(key), str) or not head[key].strip():
            raise CaseError(f"{where}: [case] {key}: needs a non-empty string")
    name = head["name"]
    if not NAME_PATTERN.fullmatch(name) or name in (".", ".."):
        raise CaseError(
            f"{where}: [case] name: only letters, digits and . _ - (a folder name), at most "
            f"{MAX_NAME} characters, got {_shown(name)}"
        )
    study = head.get("study", "")
    if not isinstance(study, str):
        raise CaseError(f"{where}: [case] study: must be a string, got {study!r}")
    raw_suites = head.get("suites", ())
    if not isinstance(raw_suites, list) or not all(isinstance(x, str) for x in raw_suites):
        raise CaseError(f"{where}: [case] suites: must be a list of strings, got {raw_suites!r}")
    suites = tuple(raw_suites)
    bad = [s for s in suites if s not in SUITES]
    if not suites or bad:
        raise CaseError(
            f"{where}: [case] suites: must be a non-empty subset of {SUITES}, got {suites}"
        )
    sweep = head.get("sweep")
    if sweep is not None and sweep not in SWEEPS:
        raise CaseError(f"{where}: [case] sweep: must be one of {SWEEPS}, got {sweep!r}")
    specimen = _specimen(_optional_table(data, "specimen", where), where)
    configuration_table = dict(_optional_table(data, "configuration", where))
    configuration = _configuration(configuration_table, where)
    if configuration.length is not None:  # the cantilever's mesh: span 2 L_c, no overhang
        specimen = cantilever_specimen(specimen, configuration.length)
    mesh = _mesh(_optional_table(data, "mesh", where), specimen, where)
    solver = dict(_optional_table(data, "solver", where))
    if configuration.q_max is not None:
        given = [k for k in ("w_max", "field_deflections") if k in solver]
        if given:
            raise CaseError(
                f"{where}: [solver] {given[0]}: not with the uniform load (its peak is "
                "[configuration] q_max)"
            )
    load_path = CasePath.from_table(solver, where)
    _check_domain(specimen, configuration, load_path, where)  # the specimen's bounds first
    if configuration.q_max is None and load_path.w_max > specimen.span:
        raise CaseError(
            f"{where}: [solver] w_max: must be <= the span L = {specimen.span:g} mm (a small-"
            f"deflection model), got {load_path.w_max:g}"
        )
    settings = solver_settings(solver, where)
    try:
        vacuum = vacuum_model(solver.get("vacuum", DEFAULT_VACUUM), f"{where}: [solver] vacuum")
    except VacuumError as err:
        raise CaseError(str(err)) from None
    support_table = dict(_optional_table(data, "support", where))
    support = _support(support_table, where)
    if is_cantilever(configuration.type) and support.kind != DEFAULT_SUPPORT.kind:
        raise CaseError(
            f"{where}: [support] type: {support.kind!r} supports are three-point bending's; a "
            f"{configuration.type} case is clamped (leave [support] out)"
        )
    _check_fe_bounds(specimen, mesh, settings, support, configuration, load_path, where)
    raw_checks = data.get("check", [])
    if not isinstance(raw_checks, list) or not all(isinstance(c, dict) for c in raw_checks):
        raise CaseError(f"{where}: check: must be an array of tables [[check]]")
    checks = tuple(
        _check(raw, f"{where}: [[check]] #{i + 1}", load_path) for i, raw in enumerate(raw_checks)
    )
    if not checks:
        raise CaseError(f"{where}: [[check]]: a case needs at least one")
    if configuration.type == "cantilever-uniform":
        for i, c in enumerate(checks):
            if c.metric not in UNIFORM_LOAD_METRICS:
                raise CaseError(
                    f"{where}: [[check]] #{i + 1}: metric: the uniform load's model gives "
                    f"{', '.join(UNIFORM_LOAD_METRICS)} only, got {c.metric!r}"
                )
    return Case(
        name=name,
        study=study,
        claim=head["claim"],
        suites=suites,
        specimen=specimen,
        mesh=mesh,
        solver=solver,
        checks=checks,
        path=path,
        sweep=sweep,
        load_path=load_path,
        settings=settings,
        vacuum=vacuum,
        support_table=support_table,
        support=support,
        configuration_table=configuration_table,
        configuration=configuration,
    )


def _check_domain(
    specimen: Specimen, configuration: CaseConfiguration, load_path: CasePath, where: str
) -> None:
    """The model's domain (``analytic.domain``), strictly: a case's checks compare with it."""
    from dataclasses import fields as dc_fields

    names = {f.name: f"[specimen] {f.name}" for f in dc_fields(Specimen)}
    if configuration.length is not None:
        names["span"] = "[configuration] length"
    uniform = configuration.q_max is not None
    try:
        check_domain(
            specimen,
            None if uniform else load_path.w_max,
            whose=CASE,
            names=names,
            deflection="[solver] w_max",
        )
    except SpecimenError as err:
        raise CaseError(f"{where}: {err}") from None


def _check_fe_bounds(
    specimen: Specimen,
    mesh: dict[str, Any],
    settings: SolverSettings,
    support: Support,
    configuration: CaseConfiguration,
    load_path: CasePath,
    where: str,
) -> None:
    """What the FE can resolve and afford (``fem.bounds``): penalties, rollers, steps."""
    from fem.bounds import check_penalties, check_steps, check_support_resolved
    from meshes.resolution import Resolution

    solver = {k: f"[solver] {k}" for k in ("k_normal", "k_tangent", "max_increment")}
    solver["initial_increment"] = "[solver] initial_increment"
    fixture = {
        "radius": "[support] radius",
        "nose_radius": "[support] nose_radius",
        "refined_length": "[mesh] refined_length (or element_length)",
    }
    try:
        check_penalties(settings, specimen, solver)
        check_support_resolved(support, specimen, Resolution(**mesh), fixture)
        if configuration.q_max is None:
            check_steps(load_path.w_max, settings.path, solver)
        else:
            q = configuration.q_max
            dq = q / 20.0 if configuration.increment is None else configuration.increment
            names = {"max_increment": "[configuration] increment"}
            check_steps(q, settings.path, names, first=dq, largest=dq, unit="MPa")
    except (SettingsError, SupportError) as err:
        raise CaseError(f"{where}: {err}") from None


def _configuration(table: dict[str, Any], where: str) -> CaseConfiguration:
    """The [configuration] table checked; {}: three-point bending."""
    _known(table, CONFIGURATION_KEYS, where, "[configuration] ", "key")
    at = f"{where}: [configuration]"
    try:
        kind = check_configuration(table.get("type", THREE_POINT), f"{at} type")
    except ConfigurationError as err:
        raise CaseError(str(err)) from None
    cantilever = is_cantilever(kind)
    if "length" in table and not cantilever:
        raise CaseError(f"{at} length: only for a cantilever ({', '.join(CONFIGURATIONS[1:])})")
    if cantilever and "length" not in table:
        raise CaseError(f"{at} length: a {kind} case needs its length L_c [mm]")
    for key in ("q_max", "increment", "field_pressures"):
        if key in table and kind != "cantilever-uniform":
            raise CaseError(
                f"{at} {key}: a distributed load is the cantilever's (type = "
                f'"cantilever-uniform"), not {kind}\'s'
            )
    if kind == "cantilever-uniform" and "q_max" not in table:
        raise CaseError(f"{at} q_max: the uniform load needs its peak pressure [MPa]")
    values: dict[str, float | None] = {}
    for key in ("length", "q_max", "increment"):
        value = table.get(key)
        if value is not None and not (_is_number(value) and math.isfinite(value) and value > 0):
            unit = "mm" if key == "length" else "MPa"
            raise CaseError(f"{at} {key}: must be a finite number > 0 {unit}, got {value!r}")
        values[key] = None if value is None else float(value)
    return CaseConfiguration(
        kind,
        values["length"],
        values["q_max"],
        values["increment"],
        _field_pressures(table.get("field_pressures", []), values["q_max"], at),
    )


def _field_pressures(given: object, q_max: float | None, at: str) -> tuple[float, ...]:
    """The uniform load's field pressures, each a number in (0, q_max) MPa."""
    if not isinstance(given, list | tuple) or not all(map(_is_number, given)):
        raise CaseError(f"{at} field_pressures: must be a list of pressures [MPa], got {given!r}")
    bad = [q for q in given if not (math.isfinite(q) and 0 < q < (q_max or 0.0))]
    if bad:
        raise CaseError(
            f"{at} field_pressures: must each be in (0, q_max = {q_max:g}) MPa, got {bad}"
        )
    return tuple(float(q) for q in given)


def _support(table: dict[str, Any], where: str) -> Support:
    """The [support] table checked (``fem.supports.support_of``); {}: point supports."""
    _known(table, SUPPORT_KEYS, where, "[support] ", "key")
    names = {"kind": "type", "radius": "radius", "friction": "friction"}
    names = {
        k: f"{where}: [support] {v}" for k, v in (names | {"nose_radius": "nose_radius"}).items()
    }
    try:
        return support_of(
            table.get("type", DEFAULT_SUPPORT.kind),
            table.get("radius"),
            table.get("friction"),
            names,
            table.get("nose_radius"),
        )
    except SupportError as err:
        raise CaseError(str(err)) from None


def _known(
    table: Mapping[str, Any], known: tuple[str, ...], where: str, at: str, kind: str
) -> None:
    unknown = [k for k in table if k not in known]
    if unknown:
        shown = f"[{unknown[0]}]" if kind == "table" else unknown[0]
        raise CaseError(f"{where}: {at}unknown {kind} {shown}; known: {', '.join(known)}")


def _table(data: dict[str, Any], name: str, where: str) -> dict[str, Any]:
    table = data.get(name)
    if not isinstance(table, dict):
        raise CaseError(f"{where}: missing table [{name}]")
    return table


def _optional_table(data: dict[str, Any], name: str, where: str) -> dict[str, Any]:
    table = data.get(name, {})
    if not isinstance(table, dict):
        raise CaseError(f"{where}: {name}: must be a table [{name}], got {table!r}")
    return table


def _specimen(table: dict[str, Any], where: str) -> Specimen:
    from dataclasses import fields as dc_fields

    known = ("preset", *(f.name for f in dc_fields(Specimen)))
    _known(table, known, where, "[specimen] ", "key")
    data = dict(table)
    if not isinstance(data.get("preset", ""), str):
        raise CaseError(f"{where}: [specimen] preset: must be a name, got {data['preset']!r}")
    try:
        base = preset(data.pop("preset")) if "preset" in data else Specimen()
    except SpecimenError as err:
        raise CaseError(f"{where}: [specimen] preset: {err}") from None
    for key, value in data.items():  # one by one, so that the message names the key
        try:
            base.with_(**{key: value})
        except SpecimenError as err:
            raise CaseError(f"{where}: [specimen] {key}: {err}") from None
    try:
        return base.with_(**data) if data else base
    except SpecimenError as err:
        raise CaseError(f"{where}: [specimen] {err}") from None


def _mesh(table: dict[str, Any], specimen: Specimen, where: str) -> dict[str, Any]:
    """The [mesh] table as written, checked as a ``meshes.Resolution`` against the specimen."""
    from dataclasses import fields as dc_fields

    from meshes.resolution import MeshError, Resolution, check_against, check_mesh_size

    _known(table, tuple(f.name for f in dc_fields(Resolution)), where, "[mesh] ", "key")
    for key, value in table.items():
        if isinstance(value, bool) != (key == "full_model") or not isinstance(
            value, int | float | bool
        ):
            want = "true or false" if key == "full_model" else "a number"
            raise CaseError(f"{where}: [mesh] {key}: must be {want}, got {value!r}")
        one: dict[str, Any] = {key: value}
        try:
            Resolution(**one)
        except MeshError as err:
            raise CaseError(f"{where}: [mesh] {key}: {err}") from None
    try:
        resolution = Resolution(**table)
        check_against(specimen, resolution)
        check_mesh_size(specimen, resolution)
    except MeshError as err:
        raise CaseError(f"{where}: [mesh] {err}") from None
    return dict(table)


def _check(raw: dict[str, Any], where: str, load_path: CasePath) -> Check:
    _known(raw, CHECK_KEYS, where, "", "key")
    metric = raw.get("metric")
    if not isinstance(metric, str) or metric not in METRICS:
        raise CaseError(
            f"{where}: metric: unknown metric {metric!r}; known: {', '.join(sorted(METRICS))}"
        )
    against = raw.get("against", "clamped")
    if against not in ("clamped", "simply_supported"):
        raise CaseError(f"{where}: against: must be clamped or simply_supported, got {against!r}")
    expect = raw.get("expect", "pass")
    if expect not in EXPECT:
        raise CaseError(f"{where}: expect: must be one of {EXPECT}, got {expect!r}")
    reason = raw.get("reason", "")
    if not isinstance(reason, str):
        raise CaseError(f"{where}: reason: must be a string, got {reason!r}")
    if expect == "fail" and not reason.strip():
        raise CaseError(f'{where}: reason: expect = "fail" needs a reason (why it fails)')
    if expect == "pass" and reason:
        raise CaseError(f'{where}: reason: only for expect = "fail" or "finding"')
    kinds = [k for k in ("rtol", "atol", "minimum") if k in raw]
    if len(kinds) != 1:
        raise CaseError(
            f"{where}: {'/'.join(kinds) or 'rtol'}: give exactly one tolerance "
            f"(rtol, atol or minimum), got {len(kinds)}"
        )
    for key in (*kinds, "w"):
        if key not in raw:
            continue
        value = raw[key]
        if not (_is_number(value) and math.isfinite(value)):
            raise CaseError(f"{where}: {key}: must be a finite number, got {value!r}")
        if key in ("rtol", "atol") and value <= 0:
            raise CaseError(f"{where}: {key}: must be > 0, got {value!r}")
        if key == "w" and not 0 < value <= load_path.w_max:
            raise CaseError(
                f"{where}: w: must be in (0, w_max = {load_path.w_max:g}] mm, got {value!r}"
            )
    if METRICS[metric].needs_w and "w" not in raw:
        raise CaseError(f"{where}: w: metric {metric} needs w (deflection in mm)")
    if not METRICS[metric].needs_w and "w" in raw:
        raise CaseError(f"{where}: w: metric {metric} takes no w")
    number = {k: float(raw[k]) for k in (*kinds, "w") if k in raw}
    return Check(metric=metric, against=against, expect=expect, reason=reason, **number)


def not_installed(option: str, folder: Path, default: Path) -> str:
    """The error for a missing data folder; for the default one, where it is expected: the
    case files and stored references live in a source checkout, next to ``verify/``, and a
    non-editable ``pip install .`` copies the code only.

    Parameters
    ----------
    option
        The command-line option naming the folder (``--cases-dir``, ``--reference-dir``).
    folder
        The folder given.
    default
        The option's default folder (in the source checkout).

    Returns
    -------
    str
        The message; for the default folder with how to run from a checkout.
    """
    message = f"{option}: no such folder: {folder}"
    if folder != default:
        return message
    return (
        f"{message}. The case files (cases/) and stored FE references (reference/) are not "
        "installed with the package (`pip install .` copies the code only): they are expected "
        f"next to the code, as in a source checkout ({default}). Run from a checkout "
        "(`pip install -e <checkout>`) or point at one: --cases-dir <checkout>/cases (and "
        "--reference-dir <checkout>/reference)"
    )


def load_suite(suite: str, cases_dir: Path = CASES_DIR) -> list[Case]:
    """All cases of a suite, in file-name order (stable across ranks and runs); ``CaseError``
    if the folder does not exist or holds no case of the suite.

    Parameters
    ----------
    suite
        One of ``SUITES`` (``quick``, ``paper``).
    cases_dir
        The folder of case files (default: the checkout's ``cases/``).

    Returns
    -------
    list[Case]
        The cases whose ``suites`` list it, in natural order of their names
        (``layerjam.order``: n8 before n12).

    Raises
    ------
    CaseError
        For an unknown suite, a missing folder, no case of the suite, a bad case file or
        duplicate case names.
    """
    if suite not in SUITES:
        raise CaseError(f"unknown suite {suite!r}; known: {SUITES}")
    if not cases_dir.is_dir():
        raise CaseError(not_installed("--cases-dir", cases_dir, CASES_DIR))
    cases = [load_case(p) for p in sorted(cases_dir.glob("*.toml"))]
    selected = [c for c in cases if suite in c.suites]
    if not selected:
        raise CaseError(f"--cases-dir: no case of the {suite} suite in {cases_dir}")
    names = [c.name for c in selected]
    dupes = {n for n in names if names.count(n) > 1}
    if dupes:
        raise CaseError(f"duplicate case names in {cases_dir}: {sorted(dupes)}")
    return natural_sorted(selected, lambda c: c.name)
