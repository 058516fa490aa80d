"""The results page ``docs/results.md``, written from the stored references in ``reference/``.

Every figure of the page is read from a stored file (the report's ``overview.csv``, the cases'
``case.json``, the studies' ``table.csv``, the roller and vacuum studies, the strategy
agreement, the measured comparison) and printed to 3 significant digits, so that no figure is
copied by hand::

    python -m verify.report.results_page            # write docs/results.md (and the README's table)
    python -m verify.report.results_page --check    # exit 1, naming the first difference, if stale

The README's headline table, between its ``<!-- results ... -->`` markers, is written from the
same files.

The stored files are read with pandas, json and their readers (``verify.store.fe_store``,
``verify.store.records``: the schema version checked); nothing of the FE stack is imported.
Each file is read only once its manifest vouches for it: the report's tables (the overview,
the studies' tables, the measured metrics and fits: ``verify.report.report_manifest``, of the
paper suite's report), the report's case folders (``verify.suite.run.seal_case_dir``), the FE
references (``fe_store.load_fe``), the strategy comparison and the roller and vacuum studies
(their readers). A file it does not vouch
for ends the run with exit 2 and one line naming the file, ``--check`` too.
"""

from __future__ import annotations

import argparse
import difflib
import functools
import json
import math
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path

import pandas as pd

from layerjam.order import natural_sorted
from verify.cases.case_file import CaseError, load_suite
from verify.report.report_manifest import check_report
from verify.report.strategies import MANIFEST_NAME, read_strategies
from verify.report.tables import markdown_table
from verify.report.verdict import Tally, tally
from verify.store.fe_store import DamagedResult, load_fe, read_record
from verify.store.format import number
from verify.store.integrity import Damaged, DamagedFile
from verify.store.io import read_json
from verify.store.manifest import MANIFEST, check_manifest, specimen_hash
from verify.store.records import CaseRecord
from verify.store.reference_index import check_indexed
from verify.studies import roller_files, vacuum_files

# the stored files the page is written from, relative to the reference folder
INPUTS = (
    "report/overview.csv",
    "report/cases/*/case.json",
    "report/studies/*/table.csv",
    "report/measured/*/metrics.csv",
    "report/measured/*/fit.csv",
    "*/fe_record.json",
    "strategy_agreement.csv",
    "strategy_agreement.json",
    "rollers/rollers.csv",
    "vacuum_models/vacuum_models.csv",
    "index.json",
)
SUITE = "paper"  # the suite whose report the page is read from
ROLLER_CASES = {12: "fig4b-n12", 16: "fig4b-n16", 20: "fig4b-n20"}  # the clamped model's F(w_max)
STUDY_PARAMETERS = {  # the swept column of a study's table.csv (``Axis.column``)
    "n_layers": "n",
    "pressure_kPa": "p [kPa]",
    "friction": "mu",
    "overhang_mm": "L_h [mm]",
}


def repository_root() -> Path:
    """The checkout holding this module: the first parent with ``pyproject.toml`` and
    ``reference/`` (the module may live one package deeper after a move).

    Returns
    -------
    Path
        The checkout's root folder; ``FileNotFoundError`` if there is none.
    """
    start = Path(__file__).resolve()
    for parent in start.parents:
        if (parent / "pyproject.toml").is_file() and (parent / "reference").is_dir():
            return parent
    raise FileNotFoundError(f"no checkout with reference/ above {start}")


def g(x: object, digits: int = 3) -> str:
    """A number to ``digits`` significant digits; '' for a missing one (NaN, None).

    Parameters
    ----------
    x
        The value (a non-number is shown with ``str``).
    digits
        Significant digits.

    Returns
    -------
    str
        The text; an integral value without decimals.
    """
    if isinstance(x, int | float) and not isinstance(x, bool) and float(x).is_integer():
        return str(int(x))
    return number(x, f"#.{digits}g", missing="").rstrip(".")  # "490." after rounding is 490


def percent(ratio_minus_one: float) -> str:
    """A relative difference as a signed percentage to 3 significant digits.

    Parameters
    ----------
    ratio_minus_one
        The relative difference, e.g. F_FE / F_model - 1.

    Returns
    -------
    str
        e.g. ``+1.23%``; "" for NaN.
    """
    return "" if math.isnan(ratio_minus_one) else f"{100 * ratio_minus_one:+#.3g}%"


def table(header: Sequence[str], rows: Iterable[Sequence[object]]) -> list[str]:
    """A Markdown table; numbers through ``g``.

    Parameters
    ----------
    header
        The column headings.
    rows
        The rows (text as it is, numbers through ``g``).

    Returns
    -------
    list[str]
        The header line, the separator and one line per row.
    """
    return markdown_table(
        header, [[c if isinstance(c, str) else g(c) for c in row] for row in rows]
    )


def triple(a: float, b: float, c: float) -> str:
    """Three numbers through ``g``, joined by " / " (FE / clamped / simply supported).

    Parameters
    ----------
    a
        The first (the FE's).
    b
        The second (the clamped model's).
    c
        The third (the simply supported model's).

    Returns
    -------
    str
        e.g. ``1.23 / 1.20 / 0.800``.
    """
    return " / ".join(g(x) for x in (a, b, c))


def provenance(reference: Path) -> list[str]:
    """The FE code and dates of the stored curves.

    Parameters
    ----------
    reference
        The reference folder (its ``*/fe_record.json``).

    Returns
    -------
    list[str]
        A sentence naming the FE code revisions (with case counts) and the dates stored, and a blank
        line.
    """
    revisions: dict[str, list[str]] = {}
    created = []
    for record in sorted(reference.glob("*/fe_record.json")):
        # DamagedResult naming the file its manifest (or the folder's index) does not vouch for
        load_fe(record.parent, reference=True)
        prov = read_record(record.parent)["provenance"]
        revisions.setdefault(str(prov["revision"])[:7], []).append(record.parent.name)
        created.append(str(prov["created"])[:10])
    parts = [f"FE code {rev} ({len(cases)} cases)" for rev, cases in sorted(revisions.items())]
    dates = sorted(d for d in created if d)
    when = f", stored {dates[0]}" if dates and dates[0] == dates[-1] else ""
    if dates and dates[0] != dates[-1]:
        when = f", stored {dates[0]} to {dates[-1]}"
    return [f"The stored FE curves: {', '.join(parts)}{when}.", ""]


def stored_records(reference: Path) -> list[CaseRecord]:
    """The stored report's case records, in natural order of the names, each read once its
    folder's manifest (of the whole folder, of its case and of the inputs the case file gives
    it: ``specimen_hash`` of ``Case.inputs``) vouches for it.

    Parameters
    ----------
    reference
        The reference folder (its ``report/cases/*/case.json`` and their ``manifest.json``).

    Returns
    -------
    list[CaseRecord]
        The records; ``DamagedFile`` (or ``CaseError``) naming a file that is damaged.
    """
    paths = natural_sorted(
        (reference / "report" / "cases").glob("*/case.json"), lambda p: p.parent.name
    )
    inputs = suite_inputs()
    records = []
    for path in paths:
        name = path.parent.name
        if name not in inputs:
            raise DamagedFile(f"{path.parent}: damaged, not used: not a case of the {SUITE} suite")
        check_manifest(path.parent, name, inputs[name], whole=True)  # DamagedFile naming it
        data = read_json(path)
        try:
            record = CaseRecord.from_json(data, where=str(path))
        except (AttributeError, KeyError, TypeError) as err:
            raise DamagedFile(f"{path}: damaged: not a case record ({err})") from None
        if record.name != name:
            raise DamagedFile(f"{path}: damaged, not used: the record of case {record.name!r}")
        records.append(record)
    return records


@functools.cache
def suite_inputs() -> dict[str, str]:
    """The inputs hash of each case of the page's suite (``SUITE``), from the checkout's case
    files: what a stored case folder's manifest must name.

    Returns
    -------
    dict[str, str]
        Case name -> ``specimen_hash`` of its ``Case.inputs``.
    """
    return {c.name: specimen_hash(c.inputs()) for c in load_suite(SUITE)}


def _vouched(found: object, folder: Path) -> None:
    """Raise ``DamagedFile`` naming the file if a stored study's reader found it damaged."""
    if isinstance(found, Damaged):
        raise DamagedFile(f"{folder / found.name}: damaged, not used: {found.reason}")


def stored_tally(reference: Path) -> Tally:
    """The verdict's count of the stored report's records (``verify.report.verdict``).

    Parameters
    ----------
    reference
        The reference folder (its ``report/cases/*/case.json``).

    Returns
    -------
    Tally
        The count.
    """
    return tally(stored_records(reference))


def paper_suite(reference: Path) -> list[str]:
    """The overview: one row per paper case.

    Parameters
    ----------
    reference
        The reference folder (its ``report/overview.csv``).

    Returns
    -------
    list[str]
        The section's lines: heading, intro, table and the total cost of the solves.
    """
    o = pd.read_csv(reference / "report" / "overview.csv")
    counted = stored_tally(reference)
    o = o.iloc[[i for i, _ in natural_sorted(enumerate(o["case"]), lambda ic: str(ic[1]))]]
    out = [
        "## The paper suite",
        "",
        f"{counted.sentence()} (`reference/report/cases/*/case.json`). Ratios FE / model; "
        "the loads at w_max and the loop energies FE / clamped / simply supported; the last "
        "columns the solve's Newton iterations (median per step) and seconds.",
        "",
    ]
    header = (
        "case",
        "status",
        "pre-slip K",
        "first slip F / 2F0",
        "w / w0",
        "F(w_max) [N]",
        "loop energy [N mm]",
        "max FE / clamped - 1",
        "Newton its (median)",
        "FE [s]",
    )
    rows = [
        (
            r.case,
            r.status,
            r.pre_slip_K_ratio,
            r.first_slip_F_ratio,
            r.first_slip_w_ratio,
            triple(r.fe_load_N, r.clamped_load_N, r.simply_supported_load_N),
            triple(r.fe_energy_Nmm, r.clamped_energy_Nmm, r.simply_supported_energy_Nmm),
            percent(r.max_excess_over_clamped),
            f"{g(r.newton_iterations)} ({g(r.median_iterations)})",
            r.fe_seconds,
        )
        for r in o.itertuples()
    ]
    total = f"Solves: {g(o['fe_seconds'].sum())} s, {int(o['newton_iterations'].sum())} "
    total += "Newton iterations in accepted steps."
    return out + table(header, rows) + ["", total, ""]


def declared_checks(reference: Path) -> list[str]:
    """The checks that do not hold as the paper claims: known disagreements and findings.

    Parameters
    ----------
    reference
        The reference folder (its ``report/cases/*/case.json``).

    Returns
    -------
    list[str]
        The section's lines; none if every check holds.
    """
    rows = []
    for case in stored_records(reference):
        for c in case.checks:
            if c.status in ("known-disagreement", "finding", "FAIL", "unexpected-pass"):
                rows.append((case.name, c.label, c.fe, c.model, c.error, c.tolerance))
    if not rows:
        return []
    out = [
        "## Where the paper's claims do not hold",
        "",
        'Checks declared as known disagreements (`expect = "fail"` with its reason) or findings '
        "in the case files, with their numbers (`reference/report/cases/<case>/case.json`):",
        "",
    ]
    header = ("case", "check", "FE", "model", "error", "tolerance")
    return out + table(header, rows) + [""]


def studies(reference: Path) -> list[str]:
    """The parameter studies of Fig. 4b-f and 5a.

    Parameters
    ----------
    reference
        The reference folder (its ``report/studies/*/table.csv``).

    Returns
    -------
    list[str]
        The section's lines, a table per study.
    """
    out = ["## Studies", ""]
    for path in sorted((reference / "report" / "studies").glob("*/table.csv")):
        t = pd.read_csv(path)
        column = next(c for c in STUDY_PARAMETERS if c in t.columns)
        out += [f"### {path.parent.name.replace('_', ' ')}", ""]
        header = (
            STUDY_PARAMETERS[column],
            "w_max [mm]",
            "F(w_max) FE / clamped / SS [N]",
            "loop energy FE / clamped / SS [N mm]",
            "curve error clamped / SS",
        )
        rows = [
            (
                r[column],
                r["w_max_mm"],
                triple(r["fe_load_N"], r["clamped_load_N"], r["simply_supported_load_N"]),
                triple(
                    r["fe_energy_Nmm"], r["clamped_energy_Nmm"], r["simply_supported_energy_Nmm"]
                ),
                f"{g(r['clamped_curve_error'])} / {g(r['simply_supported_curve_error'])}",
            )
            for _, r in t.iterrows()
        ]
        out += table(header, rows) + [""]
    return out


def strategies(reference: Path) -> list[str]:
    """The stored references against the second solution strategy.

    Parameters
    ----------
    reference
        The reference folder (its ``strategy_agreement.csv`` and ``.json``).

    Returns
    -------
    list[str]
        The section's lines; none without the CSV.
    """
    path = reference / "strategy_agreement.csv"
    found = read_strategies(reference)  # its manifest checked
    if found is None:
        return []
    _vouched(found, reference)
    check_indexed(reference, MANIFEST_NAME)  # the manifest the index lists
    s = pd.read_csv(path)
    labels = json.loads((reference / "strategy_agreement.json").read_text())
    out = [
        "## Solution strategies",
        "",
        f"The stored references ({labels['reference']}) against {labels['candidate']} "
        "(`reference/strategy_agreement.csv`): deviations relative to F_max.",
        "",
    ]
    header = ("case", "loading", "unloading", "F(w_max)", "loop energy", "iterations ref / cand.")
    rows = [
        (
            r.case,
            r.loading_dev,
            r.unloading_dev,
            r.F_wmax_rel,
            r.loop_energy_rel,
            f"{g(r.ref_iterations)} / {g(r.cand_iterations)}",
        )
        for r in s.itertuples()
    ]
    worst = (
        f"Largest: loading {g(s['loading_dev'].max())}, unloading {g(s['unloading_dev'].max())}, "
        f"loop energy {g(s['loop_energy_rel'].abs().max())}; iterations "
        f"{int(s['ref_iterations'].sum())} against {int(s['cand_iterations'].sum())}."
    )
    return out + table(header, rows) + ["", worst, ""]


def vacuum_models(reference: Path) -> list[str]:
    """Each vacuum model's load against the follower model's at their largest common w.

    Parameters
    ----------
    reference
        The reference folder (its ``vacuum_models/vacuum_models.csv``).

    Returns
    -------
    list[str]
        The section's lines; none without the CSV.
    """
    path = reference / vacuum_files.FOLDER / vacuum_files.CSV_NAME
    found = vacuum_files.read_study(path.parent)  # its manifest checked
    if found is None:
        return []
    _vouched(found, path.parent)
    check_indexed(reference, f"{vacuum_files.FOLDER}/{MANIFEST}")  # the manifest the index lists
    v = pd.read_csv(path)
    out = [
        "## Vacuum load models",
        "",
        "F of each dead-load model / F of the follower model at the largest deflection both "
        "reached (`reference/vacuum_models/vacuum_models.csv`, loading only, 2 mm elements).",
        "",
    ]
    rows = []
    for (n, p), group in v.groupby(["n_layers", "pressure_kPa"], sort=True):
        follower = group[group.model == "follower"].set_index("w_mm")["F_N"]
        for model, curve in group[group.model != "follower"].groupby("model", sort=True):
            common = curve.set_index("w_mm")["F_N"].reindex(follower.index).dropna()
            if common.empty:
                continue
            w = float(common.index.max())
            rows.append((n, p, model, w, common[w] / follower[w]))
    header = ("n", "p [kPa]", "model", "w [mm]", "F / F_follower")
    return out + table(header, rows) + [""]


def rollers(reference: Path) -> list[str]:
    """F(w_max) on point supports and on rollers, against the points and the clamped model.

    Parameters
    ----------
    reference
        The reference folder (its ``rollers/rollers.csv`` and ``report/overview.csv``).

    Returns
    -------
    list[str]
        The section's lines; none without the CSV.
    """
    path = reference / roller_files.FOLDER / roller_files.CSV_NAME
    found = roller_files.read_study(path.parent)  # its manifest checked
    if found is None:
        return []
    _vouched(found, path.parent)
    check_indexed(reference, f"{roller_files.FOLDER}/{MANIFEST}")  # the manifest the index lists
    r = pd.read_csv(path)
    overview = pd.read_csv(reference / "report" / "overview.csv", index_col="case")
    w_max = float(r["w_mm"].max())
    at_max = r[r.w_mm == w_max]
    out = [
        "## Roller supports",
        "",
        f"F({g(w_max)} mm) of the paper's stacks at 68 kPa on point supports and on rigid rollers "
        "of radius R and friction mu_r (`reference/rollers/rollers.csv`, 2 mm elements, "
        "loading only), against the point supports and the clamped model.",
        "",
    ]
    rows = []
    for _, row in at_max.sort_values(
        ["n_layers", "support", "roller_friction", "radius_mm"]
    ).iterrows():
        n = int(row.n_layers)
        point = at_max[(at_max.n_layers == n) & (at_max.support == "point")]["F_N"].iloc[0]
        clamped = overview.loc[ROLLER_CASES[n], "clamped_load_N"] if n in ROLLER_CASES else math.nan
        support = (
            "point"
            if row.support == "point"
            else f"R = {g(row.radius_mm)} mm, mu_r = {g(row.roller_friction)}"
        )
        versus_points = "" if row.support == "point" else percent(row.F_N / point - 1)
        rows.append((n, support, row.F_N, versus_points, percent(row.F_N / clamped - 1)))
    header = ("n", "support", "F [N]", "vs points", "vs clamped")
    return out + table(header, rows) + [""]


def measured(reference: Path) -> list[str]:
    """The measured comparisons: metrics against both models and the FE, and the mu fit.

    Parameters
    ----------
    reference
        The reference folder (its ``report/measured/*/metrics.csv`` and ``fit.csv``).

    Returns
    -------
    list[str]
        A section per measured comparison.
    """
    out: list[str] = []
    for folder in sorted((reference / "report" / "measured").glob("*/")):
        if not (folder / "metrics.csv").is_file():
            continue
        m = pd.read_csv(folder / "metrics.csv")
        out += [f"## Measured curve: {folder.name}", ""]
        header = ("metric", "unit", "measured", "clamped", "simply supported", "FE")
        rows = [
            (r.metric, r.unit, r.measured, r.clamped, r.simply_supported, r.fe)
            for r in m.itertuples()
        ]
        out += table(header, rows) + [""]
        if (folder / "fit.csv").is_file():
            f = pd.read_csv(folder / "fit.csv")
            header = ("hypothesis", "mu", "95% interval", "true mu", "bias", "covered")
            rows = [
                (
                    r.hypothesis,
                    r.friction,
                    f"[{g(r.friction_lo, 4)}, {g(r.friction_hi, 4)}]",
                    r.friction_true,
                    percent(r.friction_bias),
                    "yes" if str(r.friction_covered) == "True" else "no",
                )
                for r in f.itertuples()
            ]
            out += ["Friction identified on the analytic model:", ""] + table(header, rows) + [""]
    return out


def headline(reference: Path) -> list[str]:
    """The README's one table: today's headline figures, ranges over the paper suite.

    Parameters
    ----------
    reference
        The reference folder (its ``report/overview.csv``).

    Returns
    -------
    list[str]
        The table's lines.
    """
    check_report(reference / "report", SUITE)  # DamagedFile naming a table it does not vouch for
    o = pd.read_csv(reference / "report" / "overview.csv", index_col="case")
    slipping = o[o["first_slip_F_ratio"].notna()]
    fig4 = slipping[slipping.index.str.startswith("fig4")]
    lossy = o[o["clamped_energy_Nmm"] > 0]
    energy = lossy["fe_energy_Nmm"] / lossy["clamped_energy_Nmm"] - 1

    def span(values: pd.Series, signed: bool = False) -> str:
        lo, hi = values.min(), values.max()
        return f"{percent(lo)} to {percent(hi)}" if signed else f"{g(lo)} to {g(hi)}"

    rows = [
        ("cases", stored_tally(reference).sentence(), "the paper suite"),
        ("pre-slip stiffness FE / 48 E_bar I / L^3", span(o["pre_slip_K_ratio"]), "all"),
        ("first slip load FE / 2 F0 (Eq. 8)", span(slipping["first_slip_F_ratio"]), "slipping"),
        (
            "largest F FE / clamped model - 1",
            span(fig4["max_excess_over_clamped"], signed=True),
            "Fig. 4, slipping",
        ),
        ("loop energy FE / Masing (clamped) - 1", span(energy, signed=True), "with a loop"),
        (
            "FE solves (Newton iterations, median per step)",
            f"{g(o['fe_seconds'].sum())} s ({int(o['newton_iterations'].sum())}, "
            f"<= {g(o['median_iterations'].max())})",
            "all, serial",
        ),
    ]
    return table(("quantity", "value", "cases"), rows)


README_BEGIN = "<!-- results: written by python -m verify.report.results_page -->"
README_END = "<!-- /results -->"


def with_headline(readme: str, reference: Path) -> str:
    """``readme`` with the lines between its results markers replaced by ``headline``.

    Parameters
    ----------
    readme
        The README's text (with both markers).
    reference
        The reference folder.

    Returns
    -------
    str
        The README's new text.
    """
    start, end = readme.index(README_BEGIN), readme.index(README_END)
    body = "\n".join(headline(reference))
    return readme[: start + len(README_BEGIN)] + "\n" + body + "\n" + readme[end:]


def render(reference: Path) -> str:
    """The whole page.

    Parameters
    ----------
    reference
        The reference folder.

    Returns
    -------
    str
        ``docs/results.md``'s text, ending in a newline.
    """
    check_report(reference / "report", SUITE)  # DamagedFile naming a table it does not vouch for
    lines = [
        "# Results",
        "",
        "<!-- Generated by `python -m verify.report.results_page` from reference/: "
        "do not edit. -->",
        "",
        "Today's results of layerjam against the analytical model of Caruso et al. (2023), read "
        "from the stored references in `reference/` (units mm, N, MPa; energies in N mm; 3 "
        "significant digits). `python -m verify.report.results_page` rewrites this page and "
        "`--check` fails when it is stale; `layerjam verify --suite paper --use-reference` "
        "rebuilds the report it is read from.",
        "",
        *provenance(reference),
        *paper_suite(reference),
        *declared_checks(reference),
        *studies(reference),
        *strategies(reference),
        *vacuum_models(reference),
        *rollers(reference),
        *measured(reference),
    ]
    while lines and lines[-1] == "":
        lines.pop()
    return "\n".join(lines) + "\n"


def difference(stored: str, fresh: str, name: str) -> str:
    """The first lines of a unified diff from the stored page to the fresh one.

    Parameters
    ----------
    stored
        The page as stored.
    fresh
        The page written now.
    name
        The page's file name, in the diff's headers.

    Returns
    -------
    str
        At most 20 lines of the diff.
    """
    diff = difflib.unified_diff(
        stored.splitlines(),
        fresh.splitlines(),
        f"{name} (stored)",
        f"{name} (from reference/)",
        lineterm="",
        n=1,
    )
    return "\n".join(list(diff)[:20])


def main(argv: Sequence[str] | None = None) -> int:
    """Write (or, with ``--check``, check) the results page and the README's headline table.

    Parameters
    ----------
    argv
        The command-line arguments; None for ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: 2 if a stored file is damaged (its manifest does not vouch for it),
        1 if ``--check`` found a stale page, else 0.
    """
    root = repository_root()
    parser = argparse.ArgumentParser(
        prog="python -m verify.report.results_page", description=__doc__
    )
    parser.add_argument("--check", action="store_true", help="exit 1 if a page is stale")
    parser.add_argument("--reference", type=Path, default=root / "reference")
    parser.add_argument("--out", type=Path, default=root / "docs" / "results.md")
    parser.add_argument("--readme", type=Path, default=root / "README.md")
    args = parser.parse_args(argv)
    readme = args.readme.read_text() if args.readme.is_file() else ""
    try:
        pages = [(args.out, render(args.reference))]
        if README_BEGIN in readme:
            pages.append((args.readme, with_headline(readme, args.reference)))
    except (DamagedFile, DamagedResult, CaseError) as err:  # a stored file, named
        print(f"{parser.prog}: error: {' '.join(str(err).split())}", file=sys.stderr)
        return 2
    stale = 0
    for path, fresh in pages:
        stored = path.read_text() if path.is_file() else ""
        if stored == fresh:
            print(f"{path} is current")
        elif args.check:
            print(f"{path} is stale; run python -m verify.report.results_page", file=sys.stderr)
            print(difference(stored, fresh, path.name), file=sys.stderr)
            stale += 1
        else:
            path.write_text(fresh)
            print(f"wrote {path}")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
