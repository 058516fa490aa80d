"""The order in which cases (and anything named like them) are listed: natural order.

Digits in a name count as numbers, so ``fig4b-n8`` comes before ``fig4b-n12`` and ``fig5a-Lh5``
before ``fig5a-Lh10``; ``fig4f-mu0.2`` before ``fig4f-mu0.3`` (a decimal point splits the
number, which keeps equal-length decimals in order). The one sort key of every listing: the
suite's cases, the report's records and tables, the results page.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable
from typing import TypeVar

T = TypeVar("T")
_DIGITS = re.compile(r"(\d+)")


def natural_key(name: str) -> tuple[tuple[int, int | str], ...]:
    """The sort key of a name: its runs of digits as integers, the rest as lower-case text.

    Parameters
    ----------
    name
        The name, e.g. ``fig5a-Lh10``.

    Returns
    -------
    tuple[tuple[int, int | str], ...]
        One (kind, value) per part; kind 0 for text, 1 for a number, so that parts of different
        kinds compare without a TypeError.
    """
    parts = _DIGITS.split(name)
    return tuple((1, int(p)) if p.isdigit() else (0, p.lower()) for p in parts if p)


def natural_sorted(items: Iterable[T], name: Callable[[T], str] = str) -> list[T]:
    """``items`` in the natural order of their names (stable for equal names).

    Parameters
    ----------
    items
        What to sort.
    name
        The name of an item (default: ``str`` of it).

    Returns
    -------
    list[T]
        The items, sorted.
    """
    return sorted(items, key=lambda item: natural_key(name(item)))
