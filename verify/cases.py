"""Verification cases: one TOML file per study, read into plain frozen descriptions.

A case states the claim of the paper it checks, the specimen (a preset and overrides, mm N MPa),
the mesh resolution, the solver settings and path (w_max, unloading), and the checks: which
quantity, against which analytical hypothesis, with which tolerance, and whether a violation
fails the run (``expect = "pass"``) or is a known disagreement reported with its size
(``expect = "finding"``, e.g. the underestimated stiffness at high n and p of Section 5.1).

```toml
[case]
name = "n4-short-span"
study = "Fig. 4b"
claim = "pre-slip stiffness 48 E_bar I / L^3; first slip at 2 F0 (Eq. 8)"
suites = ["quick"]
sweep = "n_layers"    # optional: the Specimen field this case's study varies (see SWEEPS)

[specimen]            # analytic.Specimen fields; `preset` first, then overrides
preset = "paper-n20"
n_layers = 4

[mesh]                # meshes.Resolution fields
element_length = 0.5

[solver]              # fem settings (flat names); w_max, unload and field_deflections:
w_max = 2.0           #   the path (default w_max: analytic.specimen.DEFAULT_W_MAX)
unload = true
k_tangent = 3000.0    # fem.settings.SolverSettings.from_flat checks these at load time

[[check]]
metric = "pre_slip_stiffness"   # see verify.compare.METRICS
against = "clamped"             # clamped | simply_supported
rtol = 0.01
```
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from analytic.specimen import DEFAULT_W_MAX, Specimen, SpecimenError, preset
from fem.settings import SettingsError, SolverSettings

CASES_DIR = Path(__file__).resolve().parent.parent / "cases"
SUITES = ("quick", "paper")
EXPECT = ("pass", "finding")
# Specimen fields a study may vary. A case's ``sweep`` names one; the report groups it with every
# case whose specimen and path differ from its own in that field only (``verify.studies``).
SWEEPS = ("n_layers", "pressure", "friction", "overhang")
# [solver] keys that describe the load path (``CasePath``); the others are fem settings
PATH_KEYS = ("w_max", "unload", "field_deflections")


class CaseError(ValueError):
    """A case file is malformed; the message names the file and the key."""


@dataclass(frozen=True)
class Check:
    metric: str
    against: str = "clamped"
    rtol: float | None = None
    atol: float | None = None
    minimum: float | None = None  # for fraction-like metrics: value must be >= minimum
    w: float | None = None  # deflection of load_at [mm]
    expect: str = "pass"

    @property
    def label(self) -> str:
        at = f" @ {self.w:g} mm" if self.w is not None else ""
        return f"{self.metric}{at} vs {self.against}"


@dataclass(frozen=True)
class CasePath:
    """The load path of a case: load to ``w_max`` [mm], keep the interface fields at
    ``field_deflections`` (each in (0, w_max) mm) and, if ``unload``, unload to zero load."""

    w_max: float = DEFAULT_W_MAX
    unload: bool = True
    field_deflections: tuple[float, ...] = ()

    @classmethod
    def from_table(cls, table: Mapping[str, Any], where: str) -> CasePath:
        """The path keys of a ``[solver]`` table, checked (``CaseError`` naming the key)."""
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
    """The fem settings of a ``[solver]`` table (its keys but the path's), checked."""
    flat = {k: v for k, v in table.items() if k not in PATH_KEYS}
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

    @property
    def w_max(self) -> float:
        return self.load_path.w_max

    @property
    def unload(self) -> bool:
        return self.load_path.unload

    @property
    def field_deflections(self) -> tuple[float, ...]:
        return self.load_path.field_deflections

    def inputs(self) -> dict[str, Any]:
        """What determines the FE result (the cache key is made of it)."""
        return {"specimen": self.specimen.as_dict(), "mesh": self.mesh, "solver": self.solver}

    def key(self) -> str:
        blob = json.dumps(self.inputs(), sort_keys=True).encode()
        return hashlib.sha256(blob).hexdigest()[:16]


def load_case(path: str | Path) -> Case:
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"{path}: not valid TOML: {err}") from None
    where = str(path)
    head = _table(data, "case", where)
    for key in ("name", "claim"):
        if not isinstance(head.get(key), str) or not head[key]:
            raise CaseError(f"{where}: [case] needs a non-empty string {key!r}")
    suites = tuple(head.get("suites", ()))
    bad = [s for s in suites if s not in SUITES]
    if not suites or bad:
        raise CaseError(
            f"{where}: [case] suites must be a non-empty subset of {SUITES}, got {suites}"
        )
    sweep = head.get("sweep")
    if sweep is not None and sweep not in SWEEPS:
        raise CaseError(f"{where}: [case] sweep must be one of {SWEEPS}, got {sweep!r}")
    spec_data = dict(data.get("specimen", {}))
    try:
        base = preset(spec_data.pop("preset")) if "preset" in spec_data else Specimen()
        specimen = base.with_(**spec_data) if spec_data else base
    except (SpecimenError, TypeError) as err:
        raise CaseError(f"{where}: [specimen]: {err}") from None
    checks = []
    for i, raw in enumerate(data.get("check", [])):
        try:
            check = Check(**raw)
        except TypeError as err:
            raise CaseError(f"{where}: [[check]] #{i + 1}: {err}") from None
        _validate_check(check, f"{where}: [[check]] #{i + 1}")
        checks.append(check)
    if not checks:
        raise CaseError(f"{where}: a case needs at least one [[check]]")
    solver = dict(data.get("solver", {}))
    load_path = CasePath.from_table(solver, where)
    settings = solver_settings(solver, where)
    return Case(
        name=head["name"],
        study=str(head.get("study", "")),
        claim=head["claim"],
        suites=suites,
        specimen=specimen,
        mesh=dict(data.get("mesh", {})),
        solver=solver,
        checks=tuple(checks),
        path=path,
        sweep=sweep,
        load_path=load_path,
        settings=settings,
    )


def _table(data: dict[str, Any], name: str, where: str) -> dict[str, Any]:
    table = data.get(name)
    if not isinstance(table, dict):
        raise CaseError(f"{where}: missing table [{name}]")
    return table


def _validate_check(check: Check, where: str) -> None:
    from .compare import METRICS

    if check.metric not in METRICS:
        raise CaseError(f"{where}: unknown metric {check.metric!r}; known: {sorted(METRICS)}")
    if check.against not in ("clamped", "simply_supported"):
        raise CaseError(f"{where}: against must be clamped or simply_supported")
    if check.expect not in EXPECT:
        raise CaseError(f"{where}: expect must be one of {EXPECT}, got {check.expect!r}")
    if METRICS[check.metric].needs_w and check.w is None:
        raise CaseError(f"{where}: metric {check.metric} needs w (deflection in mm)")
    if check.rtol is None and check.atol is None and check.minimum is None:
        raise CaseError(f"{where}: give a tolerance (rtol, atol or minimum)")


def load_suite(suite: str, cases_dir: Path = CASES_DIR) -> list[Case]:
    """All cases of a suite, in file-name order (stable across ranks and runs)."""
    if suite not in SUITES:
        raise CaseError(f"unknown suite {suite!r}; known: {SUITES}")
    cases = [load_case(p) for p in sorted(cases_dir.glob("*.toml"))]
    selected = [c for c in cases if suite in c.suites]
    names = [c.name for c in selected]
    dupes = {n for n in names if names.count(n) > 1}
    if dupes:
        raise CaseError(f"duplicate case names in {cases_dir}: {sorted(dupes)}")
    return selected
