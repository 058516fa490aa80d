"""The work of a comparison: estimated before it starts, refused beyond a limit, shown as it runs.

The fit (``analytic.identify``) and the bands (``analytic.uncertainty.bands``) evaluate the
model's curve at many deflections; their cost is the number of these evaluations, estimated
from the measured rows, the parameters, the bootstrap refits, the samples and the hypotheses
before anything is written (``check_work``):

* fit, per hypothesis: rows fitted x (``FIT_EVALUATIONS`` + bootstrap x ``REFIT_EVALUATIONS``),
  each per parameter fitted (counted on model curves with noise: about 92 curves for the
  first fit of mu, 7 for a refit; 98 and 13 for mu and E);
* bands, per hypothesis: samples x ``BAND_POINTS`` x 2 branches.

Beyond ``MAX_EVALUATIONS`` (about a minute on one core: 60-80 ns an evaluation in the fit, 125
in the bands, measured with 2e5 rows and 2e4 samples) the comparison is refused naming the
option and the figure; what is accepted reports its progress (``Progress``) on the standard
error, one line, throttled. Reading and the metrics are bounded by the rows
(``verify.measured.curve.MAX_ROWS``: 1e6 plain rows are read in 2-5 s, the lines read one by
one report their progress; the metrics' knee fits take about 20 s a curve, with progress).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TextIO

import numpy as np

from analytic.identify import SCAN

from .comparison_file import Comparison
from .curve import MeasuredCurve

MAX_EVALUATIONS = 5e8  # model evaluations at one deflection, fit and bands together
FIT_EVALUATIONS = len(SCAN) + 40  # per parameter: the scan of mu, the least squares, J
REFIT_EVALUATIONS = 10  # per parameter: one bootstrap refit from the estimate
BAND_POINTS = 401  # deflections of each branch of the bands (``analytic.uncertainty.bands``)


@dataclass(frozen=True)
class Work:
    """The model evaluations (at one deflection each) a comparison's fit and bands take."""

    rows: int  # measured rows the fit uses
    fit: float  # evaluations of the fit, all hypotheses
    bands: float  # evaluations of the bands, all hypotheses

    @property
    def total(self) -> float:
        """Fit and bands together."""
        return self.fit + self.bands


def fitted_rows(c: Comparison, meas: MeasuredCurve) -> int:
    """The rows the fit uses: every row, or the loading rows up to the fit's ``w_max``.

    Parameters
    ----------
    c
        The comparison.
    meas
        Its measured curve.

    Returns
    -------
    int
        The number of rows (0 without a fit).
    """
    if not c.fit:
        return 0
    if c.fit_w_max is None:
        return int(meas.w.size)
    return int(np.count_nonzero(meas.loading[0] <= c.fit_w_max))


def estimate(c: Comparison, meas: MeasuredCurve) -> Work:
    """The evaluations of ``c``'s fit and bands on ``meas`` (the module doc's counts).

    Parameters
    ----------
    c
        The comparison.
    meas
        Its measured curve.

    Returns
    -------
    Work
        The rows fitted and the evaluations of the fit and of the bands.
    """
    rows, k, hyps = fitted_rows(c, meas), len(c.fit), len(c.hypotheses)
    fit = float(hyps * rows * k * (FIT_EVALUATIONS + c.bootstrap * REFIT_EVALUATIONS))
    bands = float(hyps * c.samples * BAND_POINTS * 2) if c.scatter else 0.0
    return Work(rows, fit, bands)


def check_work(c: Comparison, meas: MeasuredCurve, names: Mapping[str, str]) -> Work:
    """``ValueError`` naming the option (or key) if the fit and bands of ``c`` would take more
    than ``MAX_EVALUATIONS`` model evaluations, with the figure; else the estimate.

    Parameters
    ----------
    c
        The comparison.
    meas
        Its measured curve.
    names
        The option or key of each field (``verify.measured.comparison_file.value_names``).

    Returns
    -------
    Work
        The estimate, within the limit.
    """
    work = estimate(c, meas)
    if work.total <= MAX_EVALUATIONS:
        return work
    hyps = len(c.hypotheses)
    fewer = "one hypothesis, " if hyps > 1 else ""
    limit = f"beyond the limit {_figure(MAX_EVALUATIONS)} (about a minute)"
    if work.fit >= work.bands:
        both = f"; {_figure(work.total)} with the bands" if work.bands else ""
        raise ValueError(
            f"{names['fit']}: the fit would take about {_figure(work.fit)} model evaluations "
            f"({work.rows} rows x {len(c.fit)} parameter(s) x ({FIT_EVALUATIONS} + "
            f"{c.bootstrap} bootstrap refits x {REFIT_EVALUATIONS}) x {hyps} hypotheses{both}), "
            f"{limit}: {fewer}fewer bootstrap refits, a fit window or a thinner curve"
        )
    both = f"; {_figure(work.total)} with the fit" if work.fit else ""
    raise ValueError(
        f"{names['samples']}: the bands would take about {_figure(work.bands)} model "
        f"evaluations ({c.samples} samples x {BAND_POINTS} deflections x 2 branches x {hyps} "
        f"hypotheses{both}), {limit}: {fewer}fewer samples"
    )


def _figure(x: float) -> str:
    """A count to 2 significant digits, as 4.2e9."""
    return f"{x:.2g}".replace("e+0", "e").replace("e+", "e")


class Progress:
    """A one-line progress report of a long loop on the standard error, throttled.

    Nothing for the first ``delay`` seconds (a quick loop says nothing); then the line
    ``layerjam compare: <what>: <done>/<total> (<s> s, about <s> s left)``, rewritten in
    place at most every ``every`` seconds on a terminal (and cleared at the end), or as a new
    line at most every ``every_log`` seconds into a file or pipe. A stream that cannot be
    written is left alone (the work goes on). Called with (done, total).

    Parameters
    ----------
    what
        What is counted, as the line names it.
    delay
        Seconds of silence first [s].
    every
        Least interval between two updates on a terminal [s].
    every_log
        Least interval between two lines into a file or pipe [s].
    stream
        Gives the stream at each write (the standard error; None: closed).
    clock
        Seconds, monotonic.
    """

    def __init__(
        self,
        what: str,
        delay: float = 2.0,
        every: float = 0.5,
        every_log: float = 10.0,
        stream: Callable[[], TextIO | None] = lambda: sys.stderr,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.what, self.delay, self.clock, self.stream = what, delay, clock, stream
        self.start = clock()
        self.last = -float("inf")
        self.shown = False
        out = stream()
        self.tty = bool(out is not None and getattr(out, "isatty", lambda: False)())
        self.every = every if self.tty else every_log

    def __call__(self, done: int, total: int) -> None:
        now = self.clock()
        elapsed = now - self.start
        if elapsed < self.delay or now - self.last < self.every:
            return
        self.last = now
        left = elapsed * (total - done) / done if done else float("nan")
        line = (
            f"layerjam compare: {self.what}: {done}/{total} ({elapsed:.0f} s, about "
            f"{left:.0f} s left)"
        )
        self._write("\r" + line + "\x1b[K" if self.tty else line + "\n")

    def close(self) -> None:
        """Clear the terminal's line if one was shown."""
        if self.tty and self.shown:
            self._write("\r\x1b[K")

    def _write(self, text: str) -> None:
        out = self.stream()
        if out is None:
            return
        try:
            out.write(text)
            out.flush()
        except (OSError, ValueError):  # a closed or full stream: the progress is not the work
            self.stream = lambda: None
            return
        self.shown = True
