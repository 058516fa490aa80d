"""The test's supports as an input: point supports (the default) or rigid rollers.

``support_of(kind, radius, friction, names, nose_radius)`` checks the values of ``layerjam
solve --support/--roller-radius/--roller-friction/--nose-radius`` or of a case file's
``[support]`` table and
returns a ``Support``; ``SupportError`` (a ``ValueError``) names the parameter as the caller
spells it (``names``). ``Support.configuration(specimen)`` is the ``fem.path.solve_cycle``
configuration: None for point supports (``ThreePointBending``, today's behaviour), a
``fem.rollers.RollerBending`` for rollers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from fem.rollers import DEFAULT_RADIUS, RollerBending

KINDS = ("point", "roller")
POINT, ROLLER = KINDS
# the caller's names of the parameters (a CLI's options, a case file's keys)
CLI_NAMES = {
    "kind": "--support",
    "radius": "--roller-radius",
    "friction": "--roller-friction",
    "nose_radius": "--nose-radius",
}


class SupportError(ValueError):
    """A support parameter is out of its range; the message names the parameter."""


@dataclass(frozen=True)
class Support:
    """Point supports, or rollers of ``radius`` [mm] with roller ``friction`` (mu), loaded
    at the top node or, with ``nose_radius`` [mm], through a frictionless loading nose."""

    kind: str = POINT
    radius: float = DEFAULT_RADIUS
    friction: float = 0.0
    nose_radius: float | None = None

    @property
    def is_roller(self) -> bool:
        return self.kind == ROLLER

    def configuration(self, specimen: Any) -> RollerBending | None:
        """The configuration of ``solve_cycle`` (None: the default point supports)."""
        if not self.is_roller:
            return None
        return RollerBending(
            specimen, radius=self.radius, friction=self.friction, nose_radius=self.nose_radius
        )

    def as_dict(self) -> dict[str, Any]:
        if not self.is_roller:
            return {"kind": POINT}
        out = {"kind": ROLLER, "radius_mm": self.radius, "friction": self.friction}
        return out | ({"nose_radius_mm": self.nose_radius} if self.nose_radius is not None else {})


DEFAULT_SUPPORT = Support()


def support_of(
    kind: object = POINT,
    radius: object = None,
    friction: object = None,
    names: Mapping[str, str] = CLI_NAMES,
    nose_radius: object = None,
) -> Support:
    """The checked support; ``radius``/``friction`` None: the defaults (5 mm, 0);
    ``nose_radius`` None: no nose. Rollers' parameters (the nose's too) with point supports
    are refused (they would be silently unused)."""
    if not isinstance(kind, str) or kind not in KINDS:
        raise SupportError(f"{names['kind']} must be one of {', '.join(KINDS)}, got {kind!r}")
    values = (("radius", radius), ("friction", friction), ("nose_radius", nose_radius))
    given = [k for k, v in values if v is not None]
    if kind == POINT and given:
        raise SupportError(f"{names[given[0]]} applies to roller supports only ({names['kind']})")
    r = DEFAULT_RADIUS if radius is None else _number(radius, names["radius"])
    mu = 0.0 if friction is None else _number(friction, names["friction"])
    if not r > 0:
        raise SupportError(f"{names['radius']} must be a finite radius > 0 [mm], got {r:g}")
    if not mu >= 0:
        raise SupportError(f"{names['friction']} must be a finite friction >= 0, got {mu:g}")
    nose = None if nose_radius is None else _number(nose_radius, names["nose_radius"])
    if nose is not None and not nose > 0:
        raise SupportError(f"{names['nose_radius']} must be a finite radius > 0 [mm], got {nose:g}")
    return Support(kind, float(r), float(mu), nose)


def _number(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise SupportError(f"{name} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise SupportError(f"{name} must be finite, got {value}")
    return float(value)
