"""Solver settings: one frozen description of every numerical choice of the FE model.

Three groups, each field documented once: the interface law (``ContactSettings``), Newton's
method (``NewtonSettings``) and the displacement-controlled load path (``PathSettings``).
Case files and the command line give them as one flat table (``SolverSettings.from_flat``);
field names are unique across the groups. Units: mm, N, MPa; penalties are tractions per unit
gap (N/mm^3 = MPa/mm). Why each default is what it is: ``docs/solver.md``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any


class ConvergenceError(RuntimeError):
    """Newton did not converge after the allowed number of increment cuts.

    The message names the step and the deflection it failed at; no unconverged curve is ever
    returned.
    """


class SettingsError(ValueError):
    """A solver setting is out of its range; the message names the setting."""


# the contact laws ``fem.laws.CONTACT_LAWS`` registers, checked here before any work is done
CONTACT_LAW_NAMES = ("penalty", "augmented_lagrange")
# how each step's first Newton iteration predicts the prescribed increment (``PathSettings``)
PREDICTORS = ("slip_rate", "tangent")
# MUMPS' scalings (ICNTL(8)): automatic, none, diagonal, column, row and column (3 variants)
LU_SCALINGS = (-2, -1, 0, 1, 3, 4, 7, 8, 77)
# the residual of Saint Venant-Kirchhoff on Q2 elements (P = F S against a test gradient) is a
# polynomial of degree at most 8 in each direction: degree 8 integrates it exactly, more points
# only cost (1000 asked for ~250,000 points a cell and 469 GiB)
MAX_QUADRATURE_DEGREE = 8


@dataclass(frozen=True)
class ContactSettings:
    """The frictional interface law between adjacent layers."""

    law: str = "penalty"  # a key of ``fem.laws.CONTACT_LAWS``
    k_normal: float = 1.0e6  # normal penalty k_N [N/mm^3]: gap -6.8e-8 mm under 68 kPa
    # tangential penalty k_T [N/mm^3]: elastic slip 3.7e-6 mm at the Coulomb limit of the
    # paper's 68 kPa; deep-slip cases set 3e3 (docs/solver.md)
    k_tangent: float = 1.0e4
    # rho in (0, 1]: the Alart-Curnier constants of Newton's branch test are c = rho k (the
    # same share of both penalties; 1 is the return mapping's trial test). It changes the
    # iterates, not the solution: 0.01 halves the 20-layer cycle's iterations and completes
    # the deep-slip cases where 1 crawls
    complementarity_ratio: float = 0.01
    # law "augmented_lagrange": its Uzawa multipliers are converged when an update changes
    # none by more than this share of the largest contact pressure; 1e-4 leaves F(w)
    # independent of k_N, k_T to ~1e-5 (docs/solver.md)
    augmentation_tolerance: float = 1.0e-4
    max_augmentations: int = 30  # Uzawa updates per step before the increment is cut

    def __post_init__(self) -> None:
        if self.law not in CONTACT_LAW_NAMES:
            raise SettingsError(
                f"unknown contact law {self.law!r}; known: {sorted(CONTACT_LAW_NAMES)}"
            )
        _positive(self, "k_normal", "k_tangent", "augmentation_tolerance", "max_augmentations")
        if not 0.0 < self.complementarity_ratio <= 1.0:
            raise SettingsError(
                f"complementarity_ratio must be in (0, 1], got {self.complementarity_ratio!r}"
            )


@dataclass(frozen=True)
class NewtonSettings:
    """Newton-Raphson with a backtracking line search on the residual norm."""

    # residual tolerance relative to the problem's force scale: F and the dissipation no longer
    # move at it (1e-6 gives them to 4e-9), while 1e-5 costs steps started from inexact states
    rtol: float = 1.0e-8
    utol: float = 1.0e-10  # [mm] a correction this small with |R| < 100 rtol is converged too
    max_iterations: int = 25  # per attempt, before the increment is cut (hard steps need ~20)
    # an attempt whose residual exceeds this multiple of the smallest it reached after the
    # predictor is cut at once (0: never): a runaway attempt would spend every iteration
    divergence_ratio: float = 1.0e3
    line_search: bool = True  # backtracking on |R|: the stick/slip switches need damping
    line_search_max_halvings: int = 8
    # MUMPS' scaling of each LU (its ICNTL(8)): 0 none, 77 MUMPS' automatic choice. None
    # takes 3-7% off an iteration of the 20-layer cycle and moves no curve (docs/solver.md)
    lu_scaling: int = 0
    # also accepted once a Newton correction (scaled to the share the line search took) changes
    # the load F by at most ``load_change`` x |F| with |R_free| <= ``load_residual`` x |F|
    # (0: off): the last iterations of a hard step advance a stick/slip front that no longer
    # moves F (20-layer cycle 540 -> 361 iterations, F_max within 1.2e-6); not for laws with
    # multipliers, whose Uzawa loop needs Newton tight
    load_change: float = 1.0e-3
    load_residual: float = 0.1

    def __post_init__(self) -> None:
        _positive(self, "rtol", "utol", "max_iterations")
        _non_negative(
            self, "divergence_ratio", "line_search_max_halvings", "load_change", "load_residual"
        )
        if self.lu_scaling not in LU_SCALINGS:
            raise SettingsError(
                f"lu_scaling must be one of MUMPS' ICNTL(8) values {LU_SCALINGS}, "
                f"got {self.lu_scaling!r}"
            )


@dataclass(frozen=True)
class PathSettings:
    """Adaptive increments of the prescribed deflection [mm]."""

    # the first iteration of a step: "slip_rate", the elastic predictor with each pair that
    # slipped in the last step held to its slip going on at that rate (the tangent of a slipped
    # stack leaves its rotation about the support free, and predicted the overhang's slip
    # reversed); "tangent", the tangent of the last step, pairs at the Coulomb limit slipping
    # on. At a reversal both are the elastic predictor.
    predictor: str = "slip_rate"
    # the slip-rate predictor's spring on a slipping pair, as a share of k_T: holds the soft
    # rotation, and lets the structure correct a rate that changes (1: p24 crawled)
    slip_rate_stiffness: float = 0.01
    # a pair whose slip over the last step is within this share of the step before's (scaled
    # to the increment) is held at k_T instead: its rate is steady (0: never)
    steady_rate_tolerance: float = 0.1
    # and a pair that stuck but whose traction ratio, extrapolated at its last rate, reaches the
    # Coulomb limit in the step is held by this share of k_T to no slip: the stick/slip front
    # expected to run over it, which Newton otherwise advances a node per iteration (0: off)
    front_stiffness: float = 0.01
    initial_increment: float = 0.05  # first deflection increment [mm], well before slip
    min_increment: float = 1.0e-5  # smallest increment before giving up [mm]
    max_increment: float = 0.5  # [mm]: longer steps mostly fail in the slip regime
    grow_factor: float = 2.0  # increment growth after an easy step (back up fast after a cut)
    # a step converged in at most ``easy_iterations`` without a cut grows the next increment;
    # one that took more than ``hard_iterations`` halves it (not below ``onset_resolution``):
    # in slip a step's iterations grow faster than its length (p24's 0.5 mm steps took 9-21,
    # its 0.125 mm steps 4), so short steps there cost no more per mm
    easy_iterations: int = 3
    hard_iterations: int = 6
    max_cuts: int = 12  # bisections allowed within one step (0.5 mm -> 1.2e-4 mm)
    # the first loading step in which an interface slips over ``onset_fraction`` of its length
    # between load point and support is re-taken with halved increments until it is at most
    # ``onset_resolution`` [mm] long (0: off), locating the first slip to that resolution
    onset_fraction: float = 0.5
    onset_resolution: float = 0.01
    # the curve control's shortest chord is at most this share of the first slip's deflection
    # (and ``onset_resolution``): a 4-layer stack at 6.8 kPa first slips at 0.03 mm, and its
    # knees spanned by 0.01 mm chords were missed by 4e-3 of F_max
    knee_resolution: float = 0.1
    # the curve's resolution: the next increment is at most sqrt(8 tol F_max / |F''|) (F''
    # from the last three points), so that a straight line between points misses the curve by
    # <= tol x the largest |F| so far (0: off); at the slip knees the steps of the faster
    # branch test would otherwise miss it by 0.6% of F_max
    curve_tolerance: float = 1.0e-3

    def __post_init__(self) -> None:
        if self.predictor not in PREDICTORS:
            raise SettingsError(
                f"unknown predictor {self.predictor!r}; known: {sorted(PREDICTORS)}"
            )
        _positive(self, "initial_increment", "min_increment", "max_increment", "max_cuts")
        _non_negative(
            self, "onset_resolution", "curve_tolerance", "steady_rate_tolerance", "knee_resolution"
        )
        if not 0.0 < self.slip_rate_stiffness <= 1.0:
            raise SettingsError(
                f"slip_rate_stiffness must be in (0, 1], got {self.slip_rate_stiffness!r}"
            )
        if not 0.0 <= self.front_stiffness <= 1.0:
            raise SettingsError(f"front_stiffness must be in [0, 1], got {self.front_stiffness!r}")
        if not self.grow_factor >= 1.0:
            raise SettingsError(f"grow_factor must be >= 1, got {self.grow_factor!r}")
        if not (isinstance(self.easy_iterations, int) and self.easy_iterations >= 0):
            raise SettingsError(
                f"easy_iterations must be an int >= 0, got {self.easy_iterations!r}"
            )
        if not (
            isinstance(self.hard_iterations, int) and self.hard_iterations >= self.easy_iterations
        ):
            raise SettingsError(
                f"hard_iterations must be an int >= easy_iterations ({self.easy_iterations}), "
                f"got {self.hard_iterations!r}"
            )
        if not 0.0 < self.onset_fraction <= 1.0:
            raise SettingsError(f"onset_fraction must be in (0, 1], got {self.onset_fraction!r}")
        if self.min_increment > self.max_increment:
            raise SettingsError(
                f"min_increment ({self.min_increment}) must not exceed max_increment "
                f"({self.max_increment})"
            )


@dataclass(frozen=True)
class SolverSettings:
    """Numerical settings of the layer-stack FE model (mm, N, MPa)."""

    contact: ContactSettings = field(default_factory=ContactSettings)
    newton: NewtonSettings = field(default_factory=NewtonSettings)
    path: PathSettings = field(default_factory=PathSettings)
    quadrature_degree: int = 4  # of the bulk and vacuum forms (exact for the Q2 energy's terms)

    def __post_init__(self) -> None:
        _positive(self, "quadrature_degree")
        if self.quadrature_degree > MAX_QUADRATURE_DEGREE:
            raise SettingsError(
                f"quadrature_degree must be <= {MAX_QUADRATURE_DEGREE} (exact for the Q2 "
                f"residual), got {self.quadrature_degree!r}"
            )

    @classmethod
    def from_flat(cls, **values: Any) -> SolverSettings:
        """Settings from one flat table (a case file's ``[solver]``, the command line)."""
        return DEFAULT_SETTINGS.with_(**values)

    def with_(self, **changes: Any) -> SolverSettings:
        """A copy with the named fields (flat names, any group) changed."""
        groups: dict[str, dict[str, Any]] = {name: {} for name in GROUPS}
        top: dict[str, Any] = {}
        for key, value in changes.items():
            group = FIELD_GROUP.get(key)
            if group is None:
                raise SettingsError(f"unknown solver setting {key!r}; known: {sorted(FIELD_GROUP)}")
            _check_type(key, value)
            (top if group == "" else groups[group])[key] = value
        new = {g: replace(getattr(self, g), **v) for g, v in groups.items() if v}
        return replace(self, **new, **top)

    def flat(self) -> dict[str, Any]:
        """Every field under its flat name."""
        out: dict[str, Any] = {}
        for name in GROUPS:
            out.update(asdict(getattr(self, name)))
        out["quadrature_degree"] = self.quadrature_degree
        return out

    def as_dict(self) -> dict[str, Any]:
        """The grouped form, for records (JSON)."""
        return asdict(self)


GROUPS = ("contact", "newton", "path")
_GROUP_TYPES = {"contact": ContactSettings, "newton": NewtonSettings, "path": PathSettings}
FIELD_GROUP: dict[str, str] = {
    f.name: group for group, kind in _GROUP_TYPES.items() for f in fields(kind)
} | {"quadrature_degree": ""}
_FIELD_TYPE: dict[str, Any] = {
    f.name: f.type for kind in _GROUP_TYPES.values() for f in fields(kind)
} | {"quadrature_degree": "int"}


def _check_type(key: str, value: Any) -> None:
    kind = _FIELD_TYPE[key]
    ok = {
        "float": isinstance(value, int | float) and not isinstance(value, bool),
        "int": isinstance(value, int) and not isinstance(value, bool),
        "bool": isinstance(value, bool),
        "str": isinstance(value, str),
    }[kind]
    if not ok:
        raise SettingsError(f"solver setting {key} must be a {kind}, got {value!r}")


def _positive(obj: Any, *names: str) -> None:
    for name in names:
        v = getattr(obj, name)
        if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
            raise SettingsError(f"{name} must be a finite number > 0, got {v!r}")


def _non_negative(obj: Any, *names: str) -> None:
    for name in names:
        v = getattr(obj, name)
        if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
            raise SettingsError(f"{name} must be a finite number >= 0, got {v!r}")


DEFAULT_SETTINGS = SolverSettings()
