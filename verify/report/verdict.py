"""The verdict of a run with its whole count: cases passed, known disagreements, findings and
failures, stated the same in the report, on the console and on the results page."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from verify.measured.runs import ComparisonRecord
from verify.store.records import CaseRecord

FAILED = ("FAIL", "error", "missing")  # statuses of a case that fails the run


@dataclass(frozen=True)
class Tally:
    """The count behind a verdict.

    ``passed``: cases whose every check held as declared, with no known disagreement;
    ``disagreeing``: cases that pass with a declared known disagreement (``expect = "fail"``);
    ``findings``: checks stated as findings about the model (violated, ``expect = "finding"``)
    and the cases holding them; ``failed``: cases that fail (FAIL, error, missing);
    ``comparisons`` and ``comparison_errors``: the measured-curve comparisons run and failed.
    """

    cases: int
    passed: int
    disagreeing: int
    findings: int
    finding_cases: int
    failed: int
    comparisons: int = 0
    comparison_errors: int = 0

    @property
    def ok(self) -> bool:
        """Every case ran and passed and every comparison ran (False without cases)."""
        return self.cases > 0 and self.failed == 0 and self.comparison_errors == 0

    def sentence(self) -> str:
        """The verdict and its count in one line.

        Returns
        -------
        str
            e.g. ``PASS: 15 cases - 11 passed, 4 known disagreements, 0 failed; 9 findings (in 9
            cases)``, then the comparisons.
        """
        head = f"{'PASS' if self.ok else 'FAIL'}: {self.cases} case{'s' * (self.cases != 1)}"
        text = (
            f"{head} - {self.passed} passed, {self.disagreeing} with a known disagreement, "
            f"{self.failed} failed; {self.findings} finding{'s' * (self.findings != 1)} "
            f"(in {self.finding_cases} case{'s' * (self.finding_cases != 1)})"
        )
        if self.comparisons:
            text += (
                f"; {self.comparisons} measured-curve comparison"
                f"{'s' * (self.comparisons != 1)}, {self.comparison_errors} failed"
            )
        return text


def tally(records: Sequence[CaseRecord], comparisons: Sequence[ComparisonRecord] = ()) -> Tally:
    """Count the records' outcomes (``Tally``).

    Parameters
    ----------
    records
        The cases' records.
    comparisons
        The suite's measured-curve comparisons.

    Returns
    -------
    Tally
        The count.
    """
    failed = [r for r in records if r.status in FAILED]
    disagreeing = [
        r
        for r in records
        if r.status == "pass" and any(c.status == "known-disagreement" for c in r.checks)
    ]
    finding_cases = [r for r in records if any(c.status == "finding" for c in r.checks)]
    return Tally(
        cases=len(records),
        passed=sum(r.status == "pass" for r in records) - len(disagreeing),
        disagreeing=len(disagreeing),
        findings=sum(c.status == "finding" for r in records for c in r.checks),
        finding_cases=len(finding_cases),
        failed=len(failed),
        comparisons=len(comparisons),
        comparison_errors=sum(bool(c.error) for c in comparisons),
    )
