"""What the report's first screen says before any table: what was checked, the verdict with
its count, the revisions (flagged where not the checkout's) and the overview figure."""

from __future__ import annotations

import html

from .revisions import FLAG
from .verdict import Tally

PAPER = (
    'Caruso et al., "Layer jamming: Modeling and experimental validation" (2023): an n-layer '
    "stack in three-point bending, held together by vacuum pressure p and friction mu"
)
MODELS = (
    "clamped (the paper's model: after a slip the overhangs hold the blocks' ends level, "
    "Eq. 5 with 192; the paper's upper bound) and simply supported (its predecessor, ref. [71]: "
    "the overhangs play no part, 48; the paper's lower bound)"
)


def what_checked(suite: str, cases: int, comparisons: int = 0) -> str:
    """The paragraph naming the paper, both hypotheses of its model and the suite.

    Parameters
    ----------
    suite
        The suite's name ("" if unknown).
    cases
        How many cases the report holds.
    comparisons
        How many measured-curve comparisons.

    Returns
    -------
    str
        The paragraph.
    """
    which = f"the {suite} suite, " if suite else ""
    extra = (
        f" and {comparisons} measured curve{'s' * (comparisons != 1)} against both models"
        if comparisons
        else ""
    )
    return (
        f"What was checked: the analytical model of {PAPER}, under both of its hypotheses, "
        f"{MODELS}, against plane-strain finite elements (FE, DOLFINx): {which}{cases} "
        f"case{'s' * (cases != 1)}{extra}. Units mm, N, MPa."
    )


def markdown_verdict(t: Tally) -> str:
    """The verdict as a Markdown line (bold, a heading's weight).

    Parameters
    ----------
    t
        The count.

    Returns
    -------
    str
        ``### Verdict: PASS: ...``.
    """
    return f"### Verdict: {t.sentence()}"


def html_verdict(t: Tally) -> str:
    """The verdict as a framed HTML block: its word large, the count beside it.

    Parameters
    ----------
    t
        The count.

    Returns
    -------
    str
        The ``<div class='verdict ...'>`` element.
    """
    word, _, count = t.sentence().partition(": ")
    return (
        f"<div class='verdict {'pass' if t.ok else 'FAIL'}'><span class='word'>{word}</span> "
        f"{html.escape(count)}</div>"
    )


def html_flagged(lines: list[str]) -> str:
    """Revision sentences as HTML, each flagged one marked.

    Parameters
    ----------
    lines
        The sentences (``verify.report.revisions.revision_lines``).

    Returns
    -------
    str
        A ``<ul class='revisions'>``, a flagged line with class ``flag``.
    """
    items = "".join(
        f"<li class='{'flag' if line.startswith(FLAG) else ''}'>{html.escape(line)}</li>"
        for line in lines
    )
    return f"<ul class='revisions'>{items}</ul>"
