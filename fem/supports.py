"""The test's supports as an input: point supports (the default) or rigid rollers.

``support_of(kind, radius, friction, names)`` checks the three values of ``layerjam solve
--support/--roller-radius/--roller-friction`` or of a case file's ``[support]`` table and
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
# the caller's names of the three parameters (a CLI's options, a case file's keys)
CLI_NAMES = {"kind": "--support", "radius": "--roller-radius", "friction": "--roller-friction"}


class SupportError(ValueError):
    """A support parameter is out of its range; the message names the parameter."""


@dataclass(frozen=True)
class Support:
    """Point supports, or rollers of ``radius`` [mm] with roller ``friction`` (mu)."""

    kind: str = POINT
    radius: float = DEFAULT_RADIUS
    friction: float = 0.0

    @property
    def is_roller(self) -> bool:
        return self.kind == ROLLER

    def configuration(self, specimen: Any) -> RollerBending | None:
        """The configuration of ``solve_cycle`` (None: the default point supports)."""
        if not self.is_roller:
            return None
        return RollerBending(specimen, radius=self.radius, friction=self.friction)

    def as_dict(self) -> dict[str, Any]:
        if not self.is_roller:
            return {"kind": POINT}
        return {"kind": ROLLER, "radius_mm": self.radius, "friction": self.friction}


DEFAULT_SUPPORT = Support()


def support_of(
    kind: object = POINT,
    radius: object = None,
    friction: object = None,
    names: Mapping[str, str] = CLI_NAMES,
) -> Support:
    """The checked support; ``radius``/``friction`` None: the defaults (5 mm, 0). Rollers'
    parameters with point supports are refused (they would be silently unused)."""
    if not isinstance(kind, str) or kind not in KINDS:
        raise SupportError(f"{names['kind']} must be one of {', '.join(KINDS)}, got {kind!r}")
    given = [k for k, v in (("radius", radius), ("friction", friction)) if v is not None]
    if kind == POINT and given:
        raise SupportError(f"{names[given[0]]} applies to roller supports only ({names['kind']})")
    r = DEFAULT_RADIUS if radius is None else _number(radius, names["radius"])
    mu = 0.0 if friction is None else _number(friction, names["friction"])
    if not r > 0:
        raise SupportError(f"{names['radius']} must be a finite radius > 0 [mm], got {r:g}")
    if not mu >= 0:
        raise SupportError(f"{names['friction']} must be a finite friction >= 0, got {mu:g}")
    return Support(kind, float(r), float(mu))


def _number(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise SupportError(f"{name} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise SupportError(f"{name} must be finite, got {value}")
    return float(value)
