"""The report's "Solution strategies" section: the stored FE references against a second
solution strategy of the same cases.

Reads ``strategy_agreement.csv`` of the reference folder (written by
``benchmarks/strategy_agreement.py``, one row per case) and its optional sidecar
``strategy_agreement.json`` (``reference`` and ``candidate``: what each strategy is;
``tolerance``: ``{"F": ..., "loop_energy": ...}``) into typed records, and renders them as
Markdown lines and as HTML. "reference" is the strategy that solved the stored references,
"candidate" the other one. A damaged file (unreadable, a column missing, a deviation not a finite
number) is never used: the section then says in one line which file is damaged and why.

Both files are vouched for by ``strategy_agreement.manifest.json`` (``seal_strategies``,
``verify.store.manifest``): their sha256, the revision that wrote them and, as its inputs hash,
a hash of the stored references it compares (``compared_references``: each row's case and the
inputs hash of its entry's manifest). An edited or deleted file, a file without the manifest or
a comparison of other references than those stored is damaged, and not shown.
"""

from __future__ import annotations

import csv
import html
import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from layerjam.order import natural_sorted
from verify.store.format import number
from verify.store.integrity import Damaged, DamagedFile, Found, read_table, why
from verify.store.manifest import (
    MANIFEST,
    DamagedEntry,
    Identity,
    check_manifest,
    write_manifest,
)
from verify.store.reference_index import INDEX, update_index

CSV_NAME = "strategy_agreement.csv"
JSON_NAME = "strategy_agreement.json"
MANIFEST_NAME = "strategy_agreement.manifest.json"
CASE = "strategy_agreement"  # the manifest's case: the comparison of the stored references
DEVIATIONS = ("loading_dev", "unloading_dev", "F_wmax_rel")  # finite numbers
COSTS = ("steps", "iterations", "median", "seconds")  # ref_* and cand_*: a number or empty
COLUMNS = ("case", *DEVIATIONS, "loop_energy_rel") + tuple(
    f"{who}_{cost}" for cost in COSTS for who in ("ref", "cand")
)
GENERIC = ("the strategy of the stored references", "the other strategy")
ANCHOR = "solution-strategies"
TITLE = "Solution strategies"
HEADER = (
    "case",
    "max |dF|/F_max loading [-]",
    "unloading [-]",
    "F(w_max) diff. / F_max [-]",
    "loop energy diff. (rel.) [-]",
    "Newton iterations ref / cand. [-]",
    "median per step ref / cand. [-]",
    "time ref / cand. [s]",
)


@dataclass(frozen=True)
class Tolerance:
    """Largest accepted deviation: F (max of loading and unloading, / F_max) and loop energy
    (|relative difference|)."""

    force: float = 0.003
    loop_energy: float = 0.01


@dataclass(frozen=True)
class Cost:
    """One strategy's cost of a case; None where the CSV has no value."""

    steps: float | None
    iterations: float | None
    median: float | None
    seconds: float | None


@dataclass(frozen=True)
class Agreement:
    """One case: the candidate's deviations from the reference, and the cost of each.
    ``loop_energy_rel`` is NaN for a lossless case (no loop to compare)."""

    case: str
    loading_dev: float
    unloading_dev: float
    f_wmax_rel: float
    loop_energy_rel: float
    ref: Cost
    cand: Cost

    @property
    def force_dev(self) -> float:
        return max(self.loading_dev, self.unloading_dev)

    def within(self, tol: Tolerance) -> bool:
        """F within tol.force and the loop energy within tol.loop_energy (a lossless case:
        F only).

        Parameters
        ----------
        tol
            The tolerances.

        Returns
        -------
        bool
            Whether the case agrees.
        """
        energy_ok = math.isnan(self.loop_energy_rel) or abs(self.loop_energy_rel) <= tol.loop_energy
        return self.force_dev <= tol.force and energy_ok


@dataclass(frozen=True)
class Strategies:
    """The whole comparison: the rows, what each strategy is and the tolerances."""

    rows: tuple[Agreement, ...]
    reference: str = GENERIC[0]
    candidate: str = GENERIC[1]
    tolerance: Tolerance = Tolerance()


def read_strategies(folder: Path) -> Found[Strategies]:
    """The comparison in ``folder``, checked by its manifest; None without a CSV and a
    manifest, ``Damaged`` if a file is unusable (of the wrong form, or not vouched for).

    Parameters
    ----------
    folder
        The reference folder.

    Returns
    -------
    Found[Strategies]
        The comparison, ``Damaged`` naming the unusable file and why, or None.
    """
    folder = Path(folder)
    path, sidecar = folder / CSV_NAME, folder / JSON_NAME
    if not path.is_file() and not (folder / MANIFEST_NAME).exists():
        return None  # nothing stored (a sidecar alone is not a section)
    try:
        rows = read_rows(path)
    except (OSError, UnicodeDecodeError, csv.Error, DamagedFile) as err:
        return Damaged(CSV_NAME, why(err))
    try:  # the CSV and the sidecar are used only if listed
        compared = compared_references(folder, (r.case for r in rows))
        listed = check_manifest(folder, CASE, compared, MANIFEST_NAME, reads=(CSV_NAME, JSON_NAME))
        if CSV_NAME not in listed.files:
            raise DamagedEntry(path, f"not in {MANIFEST_NAME}")
    except DamagedFile as err:  # named from the folder: an entry's file too (<case>/...)
        bad = Path(getattr(err, "path", folder / MANIFEST_NAME))
        return Damaged(
            bad.relative_to(folder).as_posix() if bad.is_relative_to(folder) else bad.name, why(err)
        )
    if not sidecar.is_file():
        return Strategies(rows)
    try:
        return read_sidecar(sidecar, rows)
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as err:
        return Damaged(JSON_NAME, why(err))


def compared_references(folder: Path, rows: Iterable[str]) -> str:
    """The comparison's inputs hash: a sha256 of each row's case and the inputs hash its entry's
    manifest in ``folder`` names ("" for a case without one), so that a re-stored reference makes
    a stored comparison of the old one damaged. Each manifest is checked first
    (``check_manifest`` of its case and of the whole folder): a damaged entry raises
    ``DamagedEntry`` naming the file.

    Parameters
    ----------
    folder
        The reference folder (its ``<case>/manifest.json``).
    rows
        The comparison's cases.

    Returns
    -------
    str
        ``sha256:<hex>``.
    """
    import hashlib

    lines = []
    for case in sorted(rows):
        entry = folder / case
        found = ""
        if (entry / MANIFEST).exists():
            found = check_manifest(entry, case, whole=True).identity.specimen
        lines.append(f"{case} {found}\n")
    return "sha256:" + hashlib.sha256("".join(lines).encode()).hexdigest()


def seal_strategies(folder: Path, revision: str) -> Path:
    """Write the manifest of the comparison in ``folder`` (its CSV and, if there, its sidecar),
    of the stored references its rows name.

    Parameters
    ----------
    folder
        The reference folder.
    revision
        The code revision that wrote the comparison.

    Returns
    -------
    Path
        The manifest written.
    """
    folder = Path(folder)
    cases = [r["case"] for r in read_table(folder / CSV_NAME, ("case",))]  # DamagedFile if none
    names = [n for n in (CSV_NAME, JSON_NAME) if (folder / n).is_file()]
    identity = Identity(CASE, compared_references(folder, cases), revision)
    written = write_manifest(folder, identity, names, MANIFEST_NAME)
    if (folder / INDEX).exists():  # a reference folder: the index lists the new manifest
        update_index(folder, [MANIFEST_NAME])
    return written


def read_rows(path: Path) -> tuple[Agreement, ...]:
    """The CSV's rows; ``DamagedFile`` naming the first problem.

    Parameters
    ----------
    path
        The CSV file.

    Returns
    -------
    tuple[Agreement, ...]
        One agreement per case, in natural order of the names (n8 before n12).
    """
    table = read_table(path, COLUMNS)
    rows = tuple(_row(i + 2, r) for i, r in enumerate(table))  # line 1 is the header
    rows = tuple(natural_sorted(rows, lambda r: r.case))
    cases = [r.case for r in rows]
    if len(set(cases)) != len(cases):
        raise DamagedFile("a case appears twice")
    return rows


def read_sidecar(path: Path, rows: tuple[Agreement, ...]) -> Strategies:
    """The rows with the sidecar's labels and tolerances (defaults for keys it lacks).

    Parameters
    ----------
    path
        The JSON sidecar.
    rows
        The CSV's rows.

    Returns
    -------
    Strategies
        The comparison.
    """
    data = json.loads(path.read_text())
    if not isinstance(data, dict):
        raise DamagedFile("not a JSON object")
    labels = [data.get(k, g) for k, g in zip(("reference", "candidate"), GENERIC, strict=True)]
    if not all(isinstance(x, str) and x.strip() for x in labels):
        raise DamagedFile("reference and candidate must be non-empty strings")
    tol = data.get("tolerance", {})
    if not isinstance(tol, dict):
        raise DamagedFile("tolerance must be an object")
    default = Tolerance()
    values = [tol.get("F", default.force), tol.get("loop_energy", default.loop_energy)]
    if not all(_positive(v) for v in values):
        raise DamagedFile("tolerance F and loop_energy must be positive numbers")
    return Strategies(rows, labels[0], labels[1], Tolerance(float(values[0]), float(values[1])))


def markdown_strategies(found: Found[Strategies]) -> list[str]:
    """The section as Markdown lines ([] without a CSV).

    Parameters
    ----------
    found
        What ``read_strategies`` found.

    Returns
    -------
    list[str]
        The anchor, heading, intro, table and summary; a damaged file's line instead of the table.
    """
    if found is None:
        return []
    out = [f'<a id="{ANCHOR}"></a>', "", f"## {TITLE}", ""]
    if isinstance(found, Damaged):
        return out + [_damaged(found), ""]
    out += [todays_solver(), "", intro(found), "", "| " + " | ".join(_md(h) for h in HEADER) + " |"]
    out += ["|" + "---|" * len(HEADER)]
    out += ["| " + " | ".join(_md(c) for c in _cells(r)) + " |" for r in found.rows]
    return out + ["", summary(found), ""]


def html_strategies(found: Found[Strategies]) -> list[str]:
    """The section as HTML elements ([] without a CSV).

    Parameters
    ----------
    found
        What ``read_strategies`` found.

    Returns
    -------
    list[str]
        The heading, intro, table and summary (classed pass or FAIL); a damaged file's line instead.
    """
    if found is None:
        return []
    e = html.escape
    parts = [f"<h2 id='{ANCHOR}'>{TITLE}</h2>"]
    if isinstance(found, Damaged):
        return parts + [f"<p class='FAIL'>{e(_damaged(found))}</p>"]
    parts += [f"<p>{e(todays_solver())}</p>", f"<p>{e(intro(found))}</p>"]
    parts.append("<table><tr>" + "".join(f"<th>{e(h)}</th>" for h in HEADER) + "</tr>")
    parts += ["<tr>" + "".join(f"<td>{e(c)}</td>" for c in _cells(r)) + "</tr>" for r in found.rows]
    ok = all(r.within(found.tolerance) for r in found.rows)
    return parts + ["</table>", f"<p class='{'pass' if ok else 'FAIL'}'>{e(summary(found))}</p>"]


def todays_solver() -> str:
    """The solver of this checkout, from its defaults (``fem.settings``), in one paragraph; what
    changed, and when, is in docs/changelog.md.

    Returns
    -------
    str
        The paragraph.
    """
    from fem.settings import ContactSettings, NewtonSettings, PathSettings

    c, n, p = ContactSettings(), NewtonSettings(), PathSettings()
    return (
        f"The solver (the defaults of fem.settings): Newton on the {c.law} Coulomb law "
        f"(k_N = {c.k_normal:g} N/mm^3, k_T = {c.k_tangent:g} N/mm^3), each interface pair's "
        "stick/slip/open branch chosen by an Alart-Curnier test on its traction iterates "
        f"(complementarity_ratio = {c.complementarity_ratio:g}); converged at rtol = "
        f"{n.rtol:g}, or once a correction changes F by at most {n.load_change:g} of it, with "
        f"{'a' if n.line_search else 'no'} line search and at most {n.max_iterations} "
        f"iterations per attempt. Each step starts from the {p.predictor} predictor; the "
        f"deflection increment ({p.initial_increment:g} mm first, {p.min_increment:g} to "
        f"{p.max_increment:g} mm) grows x{p.grow_factor:g} after a step of at most "
        f"{p.easy_iterations} iterations and is cut after one of more than {p.hard_iterations}; "
        "a step whose chord leaves the curve by more than curve_tolerance = "
        f"{p.curve_tolerance:g} of F_max is re-taken shorter. Its history: docs/changelog.md."
    )


def intro(s: Strategies) -> str:
    """What the table compares, in one paragraph.

    Parameters
    ----------
    s
        The comparison.

    Returns
    -------
    str
        The paragraph.
    """
    return (
        f"The stored FE references (reference: {s.reference}) against a second solution "
        f"strategy of the same cases (candidate: {s.candidate}). Per case: the largest "
        "deviation of the candidate's F from the reference's on the loading and on the unloading "
        "branch (at the reference's deflections, relative to its F_max), the difference of "
        "F(w_max) relative to F_max, the relative difference of the loop energy (- for a "
        "lossless case), and the Newton iterations (total; median per step) and seconds of "
        f"each. Tolerances: F {number(s.tolerance.force, '.3g')} (max of loading and unloading), "
        f"loop energy {number(s.tolerance.loop_energy, '.3g')}. Table: {CSV_NAME} in the "
        "reference folder."
    )


def summary(s: Strategies) -> str:
    """The largest deviations, the verdict against the tolerances and the total seconds.

    Parameters
    ----------
    s
        The comparison (at least one row).

    Returns
    -------
    str
        The sentence.
    """
    tol, rows = s.tolerance, s.rows
    worst_f = max(rows, key=lambda r: r.force_dev)
    lossy = [r for r in rows if not math.isnan(r.loop_energy_rel)]
    worst_e = max(lossy, key=lambda r: abs(r.loop_energy_rel)) if lossy else None
    outside = [r.case for r in rows if not r.within(tol)]
    largest = f"Largest deviations: F {number(worst_f.force_dev, '.3g')} ({worst_f.case})"
    largest += (
        f", loop energy {number(abs(worst_e.loop_energy_rel), '.3g')} ({worst_e.case})"
        if worst_e is not None
        else ", no loop energy (every case lossless)"
    )
    verdict = (
        f"all {len(rows)} cases within the tolerances"
        if not outside
        else f"{len(outside)} of {len(rows)} cases outside the tolerances: {', '.join(outside)}"
    )
    return (
        f"{largest}; {verdict} (F {number(tol.force, '.3g')}, "
        f"loop energy {number(tol.loop_energy, '.3g')}). "
        f"Total seconds: reference {_total(r.ref for r in rows)}, "
        f"candidate {_total(r.cand for r in rows)}."
    )


def _row(line: int, r: Mapping[str, Any]) -> Agreement:
    case = (r.get("case") or "").strip()
    if not case:
        raise DamagedFile(f"line {line}: no case name")

    def number(col: str, nan_ok: bool = False) -> float:
        text = (r.get(col) or "").strip()
        try:
            x = float(text)
        except ValueError:
            raise DamagedFile(f"line {line} ({case}): {col} = {text!r} is not a number") from None
        if not (math.isfinite(x) or (nan_ok and math.isnan(x))):
            raise DamagedFile(f"line {line} ({case}): {col} = {text!r} is not finite")
        return x

    def cost(who: str) -> Cost:
        values = [
            None if (r.get(c) or "").strip().lower() in ("", "nan") else number(c)
            for c in (f"{who}_{k}" for k in COSTS)
        ]
        return Cost(*values)

    return Agreement(
        case,
        loading_dev=number("loading_dev"),
        unloading_dev=number("unloading_dev"),
        f_wmax_rel=number("F_wmax_rel"),
        loop_energy_rel=number("loop_energy_rel", nan_ok=True),
        ref=cost("ref"),
        cand=cost("cand"),
    )


def _cells(r: Agreement) -> list[str]:
    def pair(a: float | None, b: float | None) -> str:
        return f"{number(a, '.4g')} / {number(b, '.4g')}"

    energy = "-" if math.isnan(r.loop_energy_rel) else number(r.loop_energy_rel, ".3g")
    return [
        r.case,
        number(r.loading_dev, ".3g"),
        number(r.unloading_dev, ".3g"),
        number(r.f_wmax_rel, ".3g"),
        energy,
        pair(r.ref.iterations, r.cand.iterations),
        pair(r.ref.median, r.cand.median),
        pair(r.ref.seconds, r.cand.seconds),
    ]


def _total(costs: Iterable[Cost]) -> str:
    seconds = [c.seconds for c in costs]
    known = [x for x in seconds if x is not None]
    lacking = len(seconds) - len(known)
    return f"{sum(known):.1f}" + (f" ({lacking} without a time)" if lacking else "")


def _md(text: str) -> str:
    return text.replace("|", "\\|")


def _positive(x: object) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and 0 < x < math.inf


def _damaged(d: Damaged) -> str:
    return f"{d.name} (reference folder) is damaged and not used: {d.reason}."
