"""What an FE run can resolve and afford, checked at input against its specimen and mesh.

The FE-only options of ``layerjam solve`` and of a case file's ``[solver]`` and ``[support]``
tables pass their own ranges (``fem.settings``, ``fem.supports``); these are the bounds that
need the specimen or the mesh beside them, each refused in one line naming the option and
what it needs, before any mesh is built:

- **Penalties** (``check_penalties``): k h / E <= 1e5 (``MAX_PENALTY_RATIO``) for k_N and
  k_T, the penalty against a layer's through-thickness stiffness E / h: the LU's rounding
  grows with that ratio until Newton cannot reach its relative tolerance 1e-8 (measured, two
  layers to 0.5 mm: converged at 1.8e5, "no convergence" at 5.9e5 and 1e6; the default k_N
  gives 59 for the paper's sheets; ``--k-normal 1e308`` ended so); p / (k_N h) and
  mu p / (k_T h) <= 0.01 (``MAX_PENALTY_GAP``): the vacuum's interpenetration and the elastic
  slip at the Coulomb limit are under 1% of a layer, else the penalty is no contact.
- **Rollers and the loading nose** (``check_support_resolved``): a rigid circle touches the
  face at its nodes only, so between two nodes s apart the face sinks s^2 / (8 R) into it;
  beyond a tenth of a layer (``MAX_SINK``) the roller pokes into the layer between the nodes
  instead of supporting it, and below R = s / 2 it slips through them and holds nothing
  (``--roller-radius 1e-3`` gave F = 1e-11 N): R >= s^2 / (8 MAX_SINK h). And R < L / 2: two
  rollers L apart, larger, would overlap.
- **Steps** (``fewest_steps``, ``check_steps``): the stepping starts at ``initial_increment``,
  grows by at most ``grow_factor`` a step and never beyond ``max_increment``, so loading to
  w_max takes at least that many steps; more than ``MAX_STEPS`` (hours of solving) is refused
  with the figure (``--max-increment 1e-5`` to 8 mm: 800,000).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from analytic.specimen import Specimen
from fem.settings import PathSettings, SettingsError, SolverSettings
from fem.supports import Support, SupportError
from meshes.resolution import Resolution

MAX_PENALTY_RATIO = 1e5  # k h / E
MAX_PENALTY_GAP = 1e-2  # p / (k_N h), mu p / (k_T h)
MAX_SINK = 0.1  # s^2 / (8 R h): the face's sag into a roller between two nodes, per layer
# the most steps a run may take: ~3 h at the 20-layer paper mesh's ~1 s a step
MAX_STEPS = 10_000

PENALTY_NAMES = {"k_normal": "--k-normal", "k_tangent": "--k-tangent"}


def check_penalties(
    settings: SolverSettings, specimen: Specimen, names: Mapping[str, str] = PENALTY_NAMES
) -> None:
    """``SettingsError`` naming the penalty (``names[field]``) outside its scaled range.

    Parameters
    ----------
    settings
        The run's settings (``contact.k_normal``, ``contact.k_tangent`` in N/mm^3).
    specimen
        The specimen (E, h, p, mu).
    names
        Field -> how the caller spells it.

    Raises
    ------
    SettingsError
        With the value the specimen allows.
    """
    stiffness = specimen.youngs_modulus / specimen.thickness  # E / h [N/mm^3]
    contact = settings.contact
    for field, k in (("k_normal", contact.k_normal), ("k_tangent", contact.k_tangent)):
        if k / stiffness > MAX_PENALTY_RATIO:
            raise SettingsError(
                f"{names[field]}: k h / E = {k / stiffness:.3g}, above {MAX_PENALTY_RATIO:g} "
                f"(Newton cannot converge against the rounding): at most "
                f"{MAX_PENALTY_RATIO * stiffness:.3g} N/mm^3 for E = {specimen.youngs_modulus:g} "
                f"MPa, h = {specimen.thickness:g} mm"
            )
    traction = {"k_normal": specimen.pressure, "k_tangent": specimen.slip_stress}
    what = {"k_normal": "the vacuum's interpenetration", "k_tangent": "the elastic slip"}
    for field, k in (("k_normal", contact.k_normal), ("k_tangent", contact.k_tangent)):
        gap = traction[field] / k
        if gap > MAX_PENALTY_GAP * specimen.thickness:
            raise SettingsError(
                f"{names[field]}: {what[field]} {gap:.3g} mm is more than {MAX_PENALTY_GAP:g} "
                f"of a layer (h = {specimen.thickness:g} mm): at least "
                f"{traction[field] / (MAX_PENALTY_GAP * specimen.thickness):.3g} N/mm^3"
            )


SUPPORT_NAMES = {
    "radius": "--roller-radius",
    "nose_radius": "--nose-radius",
    "refined_length": "--refined-length",
}


def check_support_resolved(
    support: Support,
    specimen: Specimen,
    resolution: Resolution,
    names: Mapping[str, str] = SUPPORT_NAMES,
) -> None:
    """``SupportError`` naming the roller's (or nose's) radius if the mesh cannot resolve it.

    Parameters
    ----------
    support
        The checked support (point supports pass).
    specimen
        The specimen (span, layer thickness).
    resolution
        The mesh: its element length at the load point and the support, and its order.
    names
        ``radius``, ``nose_radius``, ``refined_length`` -> how the caller spells them.

    Raises
    ------
    SupportError
        For a radius of at least L/2 or one the nodes at the support (load point) are too far
        apart for: with the element length it needs.
    """
    if not support.is_roller:
        return
    spacing = resolution.fine_length / resolution.order  # nodes along the face [mm]
    sag = MAX_SINK * specimen.thickness  # the most the face may sink between two nodes [mm]
    for field, radius in (("radius", support.radius), ("nose_radius", support.nose_radius)):
        if radius is None:
            continue
        if not radius < 0.5 * specimen.span:
            raise SupportError(
                f"{names[field]} must be < L/2 = {0.5 * specimen.span:g} mm (two rollers L apart "
                f"would overlap), got {radius:g}"
            )
        sink = spacing**2 / (8.0 * radius)
        if sink > sag:
            needed = resolution.order * math.sqrt(8.0 * sag * radius)
            raise SupportError(
                f"{names[field]} {radius:g} mm is smaller than the mesh resolves: its nodes "
                f"{spacing:.3g} mm apart let the face sink {sink:.3g} mm into it (more than "
                f"{MAX_SINK:g} h = {sag:.3g} mm); it needs an element length <= {needed:.3g} "
                f"mm there ({names['refined_length']}), or a radius >= "
                f"{spacing**2 / (8.0 * sag):.3g} mm"
            )


def fewest_steps(span: float, first: float, largest: float, grow: float) -> int:
    """The fewest steps that cover ``span`` starting at ``first``, growing by ``grow`` a step
    and never beyond ``largest`` (every step easy); ``MAX_STEPS + 1`` for "more than the
    bound" (the count is not carried further).

    Parameters
    ----------
    span
        The path's length (a deflection [mm] or a pressure [MPa]).
    first, largest
        The first and the largest increment.
    grow
        The largest growth of an increment from one step to the next (>= 1).

    Returns
    -------
    int
        The steps, at most ``MAX_STEPS + 1``.
    """
    done, dw, steps = 0.0, min(first, largest), 0
    while done < span * (1 - 1e-12):
        if dw >= largest or grow <= 1.0:  # the rest at a constant increment
            rest = math.ceil((span - done) / dw - 1e-9)
            return min(steps + rest, MAX_STEPS + 1)
        done += dw
        dw = min(dw * grow, largest)
        steps += 1
        if steps > MAX_STEPS:
            return MAX_STEPS + 1
    return steps


def check_steps(
    span: float,
    path: PathSettings,
    names: Mapping[str, str],
    *,
    first: float | None = None,
    largest: float | None = None,
    unit: str = "mm",
) -> int:
    """The fewest loading steps, or ``SettingsError`` naming the option beyond ``MAX_STEPS``.

    Parameters
    ----------
    span
        w_max [mm] (or q_max [MPa] under load control).
    path
        The path settings (``initial_increment``, ``max_increment``, ``grow_factor``).
    names
        ``max_increment`` (and ``initial_increment``, ``grow_factor``) -> how the caller spells
        them; the one that limits the steps is named.
    first, largest
        The first and largest increment, if not the path settings' (load control's).
    unit
        The unit of ``span``.

    Returns
    -------
    int
        The fewest steps loading takes.

    Raises
    ------
    SettingsError
        With the figure and the bound.
    """
    first = path.initial_increment if first is None else first
    largest = path.max_increment if largest is None else largest
    grow = path.grow_factor
    steps = fewest_steps(span, first, largest, grow)
    if steps <= MAX_STEPS:
        return steps
    if first < largest and (grow <= 1.0 or fewest_steps(span, largest, largest, 1.0) <= MAX_STEPS):
        limiting = names.get("initial_increment", names["max_increment"])
    else:
        limiting = names["max_increment"]
    shown = f"{span / (largest if grow > 1.0 else min(first, largest)):.3g}"
    raise SettingsError(
        f"{limiting}: loading to {span:g} {unit} takes at least {shown} steps (at most "
        f"{largest:g} {unit} each, growing by {grow:g} from {first:g}), more than the "
        f"{MAX_STEPS} a run takes"
    )
