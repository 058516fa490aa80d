"""Design quantities (Section 5.5) and parameter studies (Figs. 4 and 6) of the model."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .closed_form import first_slip_deflection, first_slip_load
from .curve import dissipated_energy, load_at, loading_curve
from .slip import HYPOTHESES, Hypothesis, slip_sequence
from .specimen import DEFAULT_W_MAX, Specimen, SpecimenError


def jammed_stiffness(spec: Specimen) -> float:
    """Pre-slip stiffness of the cohesive stack, 48 E_bar I / L^3 with I = b (n h)^3 / 12 (Eq. 2).

    Parameters
    ----------
    spec
        The specimen.

    Returns
    -------
    float
        dF/dw [N/mm] of the total load against the mid-span deflection.
    """
    i_stack = spec.width * spec.stack_thickness**3 / 12.0
    return 48.0 * spec.plane_strain_modulus * i_stack / spec.span**3


def unjammed_stiffness(spec: Specimen) -> float:
    """Stiffness of n free layers on simple supports (no vacuum), 48 E_bar n b h^3 / 12 / L^3.

    Parameters
    ----------
    spec
        The specimen.

    Returns
    -------
    float
        dF/dw [N/mm].
    """
    i_free = spec.n_layers * spec.width * spec.thickness**3 / 12.0
    return 48.0 * spec.plane_strain_modulus * i_free / spec.span**3


def stiffness_ratio(spec: Specimen) -> float:
    """Jammed over unjammed stiffness, n^2 (Section 5.5).

    Parameters
    ----------
    spec
        The specimen.

    Returns
    -------
    float
        The dimensionless ratio.
    """
    return jammed_stiffness(spec) / unjammed_stiffness(spec)


@dataclass(frozen=True)
class DesignPoint:
    """What a stack that fills a thickness budget gives."""

    n_layers: int
    stack_thickness: float  # mm
    stiffness_ratio: float
    jammed_stiffness: float  # N/mm
    first_slip_load: float  # N (total load 2 F_0)
    first_slip_deflection: float  # mm

    def as_dict(self) -> dict[str, Any]:
        """The six fields by name (mm, N, N/mm), for a table row."""
        return dict(self.__dict__)


def design_for_thickness(
    budget: float, base: Specimen, thickness: float | None = None
) -> DesignPoint:
    """How many layers of thickness h fit a thickness budget, and what they give (Section 5.5).

    Example of Section 5.5: 100 layers of 0.1 mm in 1 cm give a stiffness ratio of 10^4.

    Parameters
    ----------
    budget
        Allowed stack thickness [mm], > 0.
    base
        The specimen whose other parameters the design takes.
    thickness
        Layer thickness h [mm]; None: ``base.thickness``.

    Returns
    -------
    DesignPoint
        floor(budget / h) layers: stack thickness [mm], stiffness ratio, jammed stiffness
        [N/mm], first-slip load [N] and deflection [mm].

    Raises
    ------
    SpecimenError
        If the budget or h is not > 0, or the budget is thinner than one layer.
    """
    h = base.thickness if thickness is None else thickness
    if not math.isfinite(budget) or budget <= 0:
        raise SpecimenError(f"budget must be > 0 mm, got {budget}")
    if not math.isfinite(h) or h <= 0:
        raise SpecimenError(f"thickness must be > 0 mm, got {h}")
    n = int(math.floor(budget / h * (1 + 1e-12)))
    if n < 1:
        raise SpecimenError(f"budget ({budget} mm) is thinner than one layer ({h} mm)")
    spec = base.with_(n_layers=n, thickness=h)
    return DesignPoint(
        n_layers=n,
        stack_thickness=spec.stack_thickness,
        stiffness_ratio=stiffness_ratio(spec),
        jammed_stiffness=jammed_stiffness(spec),
        first_slip_load=first_slip_load(spec),
        first_slip_deflection=first_slip_deflection(spec),
    )


STUDY_PARAMETERS = ("n_layers", "pressure", "friction", "overhang", "thickness", "span")
# each parameter's column in a study's rows, its unit in the name (a count or a ratio: none),
# and the factor from the Specimen's unit to it: the vacuum pressure in kPa, as the report's
# study tables have it (68 in ``pressure_kPa`` for 0.068 MPa)
STUDY_COLUMNS = {
    "n_layers": ("n_layers", 1.0),
    "pressure": ("pressure_kPa", 1e3),
    "friction": ("friction", 1.0),
    "overhang": ("overhang_mm", 1.0),
    "thickness": ("thickness_mm", 1.0),
    "span": ("span_mm", 1.0),
}


def parameter_study(
    base: Specimen,
    parameter: str,
    values: list[Any] | np.ndarray,
    w_max: float = DEFAULT_W_MAX,
    deflections: tuple[float, ...] = (2.0, 4.0, 6.0, 8.0),
) -> list[dict[str, Any]]:
    """One row per value of a specimen parameter, for both hypotheses (Figs. 4 and 6).

    Parameters
    ----------
    base
        The specimen whose other parameters every row keeps.
    parameter
        The field varied, one of ``STUDY_PARAMETERS``.
    values
        Its values (in the field's unit: mm, MPa, or a count).
    w_max
        Peak deflection of the load-unload cycle whose energy is reported [mm].
    deflections
        Deflections at which the loading curve's load is reported [mm].

    Returns
    -------
    list[dict[str, Any]]
        Plain dicts (``pandas.DataFrame(rows)`` reads them), every physical column's unit
        in its name: the value (``STUDY_COLUMNS``: ``n_layers``, ``pressure_kPa``,
        ``friction``, ``overhang_mm``, ``thickness_mm``, ``span_mm``),
        ``first_slip_load_N``, ``first_slip_deflection_mm``,
        ``jammed_stiffness_N_per_mm``, and per hypothesis (``clamped`` or ``ss``)
        ``load_at_<w>mm_<hyp>_N``, ``full_slip_stiffness_<hyp>_N_per_mm``,
        ``energy_<hyp>_Nmm`` and ``slipped_interfaces_at_<w_max>mm_<hyp>`` (a count).

    Raises
    ------
    ValueError
        If ``parameter`` is not one of ``STUDY_PARAMETERS``.
    """
    if parameter not in STUDY_PARAMETERS:
        raise ValueError(f"parameter must be one of {STUDY_PARAMETERS}, got {parameter!r}")
    rows = []
    for value in values:
        spec = base.with_(**{parameter: value})
        column, scale = STUDY_COLUMNS[parameter]
        # kPa without the product's round-off (0.068 * 1e3 = 68.00000000000001)
        row: dict[str, Any] = {column: float(f"{value * scale:.12g}") if scale != 1.0 else value}
        row["first_slip_load_N"] = first_slip_load(spec)
        row["first_slip_deflection_mm"] = first_slip_deflection(spec)
        row["jammed_stiffness_N_per_mm"] = jammed_stiffness(spec)
        for hyp in HYPOTHESES:
            tag = _short(hyp)
            curve = loading_curve(spec, hyp)
            for w in deflections:
                row[f"load_at_{w:g}mm_{tag}_N"] = float(load_at(curve, w))
            row[f"full_slip_stiffness_{tag}_N_per_mm"] = curve.final_stiffness
            row[f"energy_{tag}_Nmm"] = dissipated_energy(spec, w_max, hyp)
            row[f"slipped_interfaces_at_{w_max:g}mm_{tag}"] = slipped_count(spec, w_max, hyp)
        rows.append(row)
    return rows


def slipped_count(spec: Specimen, w: float, hypothesis: Hypothesis = "clamped") -> int:
    """Number of interfaces that have slipped at a deflection on the loading path.

    Parameters
    ----------
    spec
        The specimen.
    w
        Mid-span deflection [mm].
    hypothesis
        ``"clamped"`` (the paper) or ``"simply_supported"`` (the predecessor model [71]).

    Returns
    -------
    int
        Slipped interfaces, 0 .. n - 1.
    """
    seq = slip_sequence(spec, hypothesis)
    return sum(len(e.interfaces) for e in seq.events if e.deflection <= w)


def _short(hyp: Hypothesis) -> str:
    return "clamped" if hyp == "clamped" else "ss"
