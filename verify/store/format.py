"""How a number is shown in a table (the report's Markdown and HTML, ``metrics.md``)."""

from __future__ import annotations

import math
from typing import Any


def number(x: Any, fmt: str = ".4g", missing: str = "-") -> str:
    """``x`` formatted with ``fmt`` (``format(x, fmt)``); ``missing`` for None, NaN or an
    infinity; text as it is.

    Parameters
    ----------
    x
        The value: a number, text, None or anything else (shown with ``str``).
    fmt
        The format spec of a finite number.
    missing
        What None, NaN or an infinity shows as.

    Returns
    -------
    str
        The cell's text.
    """
    if isinstance(x, str):
        return x
    if x is None:
        return missing
    if isinstance(x, int | float) and not isinstance(x, bool):
        return format(x, fmt) if math.isfinite(x) else missing
    return str(x)


def number_range(values: Any, fmt: str = ".3g", missing: str = "-") -> str:
    """The range of ``values`` as ``lo to hi`` (each through ``number``), one value if they
    print alike; ``missing`` without a finite value.

    Parameters
    ----------
    values
        The numbers (NaN and None are left out).
    fmt
        The format spec of each end.
    missing
        What no finite value shows as.

    Returns
    -------
    str
        e.g. ``-2.17 to -2.13``; never ``-2.17 - -2.13``.
    """
    finite = [float(x) for x in values if x is not None and math.isfinite(float(x))]
    if not finite:
        return missing
    lo, hi = number(min(finite), fmt), number(max(finite), fmt)
    return lo if lo == hi else f"{lo} to {hi}"
