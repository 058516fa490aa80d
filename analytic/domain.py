"""The model's domain: the bounds a specimen (and its test's deflection) must lie in for the
layered-beam model, and for the FE beside it, to mean something.

``BOUNDS`` states them once as plain data in dimensionless groups and material ranges;
``check_domain`` refuses a specimen outside them (naming the parameters) and returns the
warnings of what only the analytic model cannot vouch for; ``domain_text`` is the paragraph
every command's ``--help`` shows. Each bound's reason and what was measured for it: docs/
formulation.md, "The model's domain".
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from analytic.specimen import Specimen, SpecimenError

MIN_SLENDERNESS = 4.0  # L/(n h), the model's
MIN_SLENDERNESS_FE = 1.0  # L/(n h), the FE's
MAX_DEFLECTION_RATIO = 0.1  # w_max / L
MAX_BENDING_STRAIN = 0.02  # 6 h w_max / L^2
MAX_SQUEEZE = 1e-2  # p / E
MIN_SQUEEZE_FE = 1e-8  # p / E, the FE's: a vacuum to hold a layer that lifts off
MAX_PRESSURE = 0.1013  # MPa, one atmosphere
MAX_FRICTION = 5.0
MAX_YOUNGS_MODULUS = 1.2e6  # MPa

# whose domain a command checks: the analytic model's (``analytic``: what it cannot vouch for is
# warned of), the FE's (``solve``, ``mesh``: the FE runs where only the model's beam
# assumptions fail, with a warning) or a case's (a case file compares the FE with the model:
# the model's domain, every bound refused)
MODEL, FE, CASE = "model", "fe", "case"


@dataclass(frozen=True)
class Bound:
    """One bound of the domain, as ``--help`` and the docs state it."""

    group: str  # the quantity, in symbols
    bound: str  # its range
    reason: str  # why, in a few words


BOUNDS: tuple[Bound, ...] = (
    Bound(
        "L/(n h)",
        f">= {MIN_SLENDERNESS:g} (solve, mesh: >= {MIN_SLENDERNESS_FE:g}, a warning below "
        f"{MIN_SLENDERNESS:g})",
        "a slender beam",
    ),
    Bound(
        "w_max/L",
        f"<= {MAX_DEFLECTION_RATIO:g} (beyond: a warning; a case file's: refused)",
        "small deflection",
    ),
    Bound("6 h w_max/L^2", f"<= {MAX_BENDING_STRAIN:g} (likewise)", "elastic sheets"),
    Bound(
        "p/E",
        f"<= {MAX_SQUEEZE:g} (solve, mesh, case files: also >= {MIN_SQUEEZE_FE:g}, a vacuum "
        "that holds every layer)",
        "sheets bent, not crushed",
    ),
    Bound("p", f"<= {MAX_PRESSURE:g} MPa", "one atmosphere"),
    Bound("mu", f"<= {MAX_FRICTION:g}", "dry friction"),
    Bound("E", f"<= {MAX_YOUNGS_MODULUS:.2g} MPa", "diamond's"),
)


def domain_text() -> str:
    """The domain in one paragraph, for a command's ``--help`` epilog."""
    bounds = "; ".join(f"{b.group} {b.bound} ({b.reason})" for b in BOUNDS)
    return (
        f"The model's domain (analytic.domain, docs/formulation.md), checked before any work: "
        f"{bounds}."
    )


def cli_names() -> dict[str, str]:
    """Each specimen field's command-line option (``span`` -> ``--span``)."""
    from dataclasses import fields

    return {f.name: "--" + f.name.replace("_", "-") for f in fields(Specimen)}


def check_domain(
    spec: Specimen,
    w_max: float | None = None,
    *,
    whose: str = MODEL,
    names: Mapping[str, str] | None = None,
    deflection: str = "--w-max",
) -> tuple[str, ...]:
    """Refuse a specimen (and deflection) outside the domain; the warnings of what is allowed.

    Parameters
    ----------
    spec
        The specimen (mm, MPa).
    w_max
        The test's largest deflection [mm] (None: no deflection, e.g. a mesh or a uniform load).
    whose
        ``MODEL`` (``analytic``), ``FE`` (``solve``, ``mesh``) or ``CASE`` (case files): see
        ``MODEL``'s comment.
    names
        Field -> how the caller spells it (default: the command-line options).
    deflection
        How the caller spells w_max.

    Returns
    -------
    tuple[str, ...]
        One sentence per bound exceeded that is only warned of (empty: none).

    Raises
    ------
    SpecimenError
        Naming the parameters, for a specimen outside the domain.
    """
    name = dict(cli_names() if names is None else names)
    geometry = f"{name['span']} / {name['n_layers']} / {name['thickness']}"
    slenderness = spec.span / spec.stack_thickness
    floor = MIN_SLENDERNESS_FE if whose == FE else MIN_SLENDERNESS
    warnings: list[str] = []
    if not slenderness >= floor:
        raise SpecimenError(
            f"{geometry}: L/(n h) = {slenderness:.3g}, below the "
            f"{'FE' if whose == FE else 'model'}'s {floor:g} (a beam, not a block: "
            "a longer span or fewer or thinner layers)"
        )
    if slenderness < MIN_SLENDERNESS:
        warnings.append(
            f"L/(n h) = {slenderness:.3g} < {MIN_SLENDERNESS:g}: a deep beam, the analytic model "
            "does not apply (shear); the FE does"
        )
    material = (
        (
            "pressure",
            spec.pressure,
            MAX_PRESSURE,
            "MPa (one atmosphere: a vacuum presses no harder)",
        ),
        ("friction", spec.friction, MAX_FRICTION, "(no dry friction of sheets is higher)"),
        ("youngs_modulus", spec.youngs_modulus, MAX_YOUNGS_MODULUS, "MPa (diamond's)"),
    )
    for field, value, high, why in material:
        if value > high:
            raise SpecimenError(f"{name[field]} must be <= {high:g} {why}, got {value:g}")
    squeeze = spec.pressure / spec.youngs_modulus
    if squeeze > MAX_SQUEEZE:
        raise SpecimenError(
            f"{name['pressure']} / {name['youngs_modulus']}: p/E = {squeeze:.3g}, above "
            f"{MAX_SQUEEZE:g} (the vacuum would crush the sheets, not press them together)"
        )
    if whose in (FE, CASE) and not squeeze >= MIN_SQUEEZE_FE:
        floor_p = MIN_SQUEEZE_FE * spec.youngs_modulus
        raise SpecimenError(
            f"{name['pressure']}: p/E = {squeeze:.3g}, below the FE's {MIN_SQUEEZE_FE:g} (the "
            f"vacuum is all that holds a layer that lifts off): at least {floor_p:.3g} MPa for "
            f"E = {spec.youngs_modulus:g} MPa"
        )
    if w_max is None or not 0 < w_max <= spec.span:  # (beyond the span: refused by the caller)
        return tuple(warnings)
    ratio = w_max / spec.span
    if ratio > MAX_DEFLECTION_RATIO:
        text = (
            f"w_max/L = {ratio:.3g} > {MAX_DEFLECTION_RATIO:g}: beyond the analytic model's small "
            "deflection"
        )
        if whose == CASE:
            raise SpecimenError(f"{deflection}: {text} (a case compares the FE with the model)")
        warnings.append(text + ("; the FE applies (finite rotations)" if whose == FE else ""))
    strain = 6.0 * spec.thickness * w_max / spec.span**2
    if strain > MAX_BENDING_STRAIN:
        text = (
            f"bending strain 6 h w_max/L^2 = {strain:.3g} > {MAX_BENDING_STRAIN:g}: beyond "
            "elastic sheets"
        )
        if whose == CASE:
            raise SpecimenError(f"{deflection}: {text}")
        warnings.append(text)
    return tuple(warnings)


def warning_line(command: str, warnings: tuple[str, ...]) -> str | None:
    """The warnings as the one line a command prints on stderr (None: no warning)."""
    if not warnings:
        return None
    return f"layerjam {command}: warning: " + "; ".join(warnings)
