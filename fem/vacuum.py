"""The vacuum load models by name: the choice a CLI option or a case file makes.

Pure Python (no DOLFINx), so that options and case files are checked before any FE import;
``fem.problem.Loading.of`` turns a model into the loads of the forms. Mechanics and the
measured consequences: docs/formulation.md ("Vacuum load models").
"""

from __future__ import annotations

from enum import StrEnum


class VacuumError(ValueError):
    """An unknown vacuum model; the message names the option or key."""


class VacuumModel(StrEnum):
    """How the bag's pressure p is applied to the stack."""

    FOLLOWER = "follower"
    DEAD_END_TENSION = "dead_end_tension"
    DEAD = "dead"

    @property
    def description(self) -> str:
        return DESCRIPTIONS[self]


DESCRIPTIONS = {
    VacuumModel.FOLLOWER: "follower pressure (deformed normal and area) on every face of every "
    "layer: the physical model and the default",
    VacuumModel.DEAD_END_TENSION: "fixed-direction pressure (reference normal and area) on the "
    "stack's top and bottom, a fixed-direction axial tension p on the free ends (cancels the "
    "geometric softening of the through-thickness stress -p before slip)",
    VacuumModel.DEAD: "fixed-direction pressure on the stack's top, bottom and free ends "
    "(no end tension: softened by the geometric stiffness of the stress -p I)",
}
DEFAULT_VACUUM = VacuumModel.FOLLOWER  # the physical model: it leaves a body's stiffness unchanged
NAMES = tuple(m.value for m in VacuumModel)


def vacuum_model(value: object, name: str = "vacuum") -> VacuumModel:
    """The model ``value`` names; ``VacuumError`` naming ``name`` (option or key) otherwise."""
    if isinstance(value, VacuumModel):
        return value
    if isinstance(value, str) and value in NAMES:
        return VacuumModel(value)
    raise VacuumError(f"{name} must be one of {', '.join(NAMES)}, got {value!r}")
