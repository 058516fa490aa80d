"""A measured curve's scale: long curves read in bulk (plain rows) to the same values as line by
line, with progress where lines are still read one by one, and a curve whose loads are far off
the model's (a wrong force unit) warned about on the standard error and in the record."""

from __future__ import annotations

import importlib.util
import random
import sys
from pathlib import Path

import numpy as np
import pytest

from verify.measured import curve
from verify.measured.curve import MeasuredCurve, MeasuredError

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "data" / "measured" / "synthetic-paper-n20.csv"


def _fuzz():
    spec = importlib.util.spec_from_file_location("layerjam_fuzz", ROOT / "scripts" / "fuzz.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(spec.name, module)  # its dataclasses look their module up
    spec.loader.exec_module(sys.modules[spec.name])
    return sys.modules[spec.name]


def _corpus() -> dict[str, str]:
    """The shipped curve, every damaged form the fuzz script makes of it, and the formats of the
    reader's tests (units rows, comments, delimiters, flags, quotes, latin-1, odd numbers)."""
    texts = {"shipped": SHIPPED.read_text()}
    fuzz = _fuzz()
    for seed in range(80):
        how, data, _ = fuzz.measured_text(random.Random(seed))
        texts.setdefault(how, data.decode("utf-8", errors="replace"))
    rows = ["0,0", "1,1", "2,2", "3,2.5", "2,1.5", "1,0.2"]
    table = {
        "plain": ["w_mm,F_N", *rows],
        "flags": ["w_mm,F_N,unloading", "0,0,0", "1,1,0", "2,2,0", "1.5,1,1", "1,0.5,1"],
        "loading flags": ["w_mm,F_N,loading", "0,0,1", "1,1,1", "2,2,1", "1.5,1,0", "1,0.5,0"],
        "text flags": ["w [mm];F [N];Phase", "0;0;load", "1;1;load", "2;2;up", "1;0.5;unload"],
        "flag 2": ["w_mm,F_N,unloading", "0,0,0", "1,1,0", "2,2,2", "1,0.5,1"],
        "flag after": ["w_mm,F_N,unloading", "0,0,0", "1,1,1", "2,2,0", "1,0.5,1"],
        "units row": ['"Time","Extension","Load"', '"(s)","(mm)","(kN)"', "0,0,0", "1,1,0.001",
                      "2,2,0.002", "3,1,0.001"],
        "semicolons": ["Crosshead [in];Load [lbf]", "0;0", "0.04;1", "0.08;2", "0.04;1"],
        "tabs": ["w_mm\tF_N", "0\t0", "1\t1", "2\t2", "1\t0.5"],
        "spaces": ["w_mm F_N", "0 0", "1 1", "2 2", "1 0.5"],
        "tabs and spaces": ["w_mm F_N", "0\t0", "1 1", "2\t2", "1  0.5"],
        "quoted rows": ["w_mm,F_N", '"0","0"', '"1","1"', '"2","2"', '"1","0.5"'],
        "comments and blanks": ["# a note", "w_mm,F_N", "", "0,0", "# mid", "1,1", "", "2,2"],
        "spaced cells": ["w_mm,F_N", "0, 0", "1 ,1", " 2,2 ", "1,0.5"],
        "odd numbers": ["w_mm,F_N", "+0.,-.0", "1e0,1E0", "2.,2e+0", "1,5e-1", "1_0,1"],
        "bad numbers": ["w_mm,F_N", "0,0", "1e,1", "2,2"],
        "double sign": ["w_mm,F_N", "0,0", "--1,1", "2,2"],
        "overflow": ["w_mm,F_N", "0,0", "1,1e999", "2,2"],
        "inf": ["w_mm,F_N", "0,0", "1,inf", "2,2"],
        "short row": ["w_mm,F_N,unloading", "0,0,0", "1,1", "2,2,0"],
        "mixed widths": ["w_mm,F_N", "0,0", "1,1,7", "2,2", "3,2.5,1,1", "2,1"],
        "another delimiter": ["w_mm,F_N", "0,0", "1;1", "2,2"],
        "headerless": ["0 0", "1 1", "2 2", "1 0.5"],
        "headerless three": ["0,0,0", "1,1,0", "2,2,0", "1,0.5,1"],
        "no numbers": ["w_mm,F_N", "a,b"],
        "reversed": ["w_mm,F_N", "5,0.1", "6,1", "8,3", "4,2", "0,0"],
        "latin-1": ["Rät,x", "w_mm,F_N", *rows],
        "carriage returns": ["w_mm,F_N\r0,0\r1,1\r2,2\r1,0.5"],
        "form feed": ["w_mm,F_N", "0,0\x0c1,1", "2,2", "1,0.5"],
    }  # fmt: skip
    for name, lines in table.items():
        texts[name] = "\n".join(lines) + "\n"
    return texts


def _outcome(text: str, fast: bool, **units: str | None) -> MeasuredCurve | str:
    try:
        return curve._parse(text, "x.csv", units.get("w"), units.get("f"), fast=fast)
    except MeasuredError as err:
        return f"MeasuredError: {err}"


@pytest.mark.parametrize("name, text", sorted(_corpus().items()))
def test_the_bulk_read_gives_the_line_by_line_values_bit_for_bit(name, text):
    """Every file of the corpus: the same arrays (bytes and dtype), units, columns and notes,
    or the same refusal, read in bulk and line by line."""
    for units in ({}, {"w": "mm", "f": "N"}):
        fast, careful = _outcome(text, True, **units), _outcome(text, False, **units)
        if isinstance(careful, str) or isinstance(fast, str):
            assert fast == careful, name
            continue
        for a in ("w", "force", "unloading"):
            x, y = getattr(fast, a), getattr(careful, a)
            assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), (name, a)
        same = ("units", "columns", "notes")
        assert [getattr(fast, a) for a in same] == [getattr(careful, a) for a in same], name


def _long_export(rows: int, quoted: bool = False) -> str:
    w = np.linspace(0.0, 8.0, rows)
    f = 0.01 * w + 1e-4 * np.sin(w)
    head = ['"Time","Extension","Load"', '"(s)","(mm)","(kN)"']
    fmt = '"{:.2f}","{:.6f}","{:.9f}"' if quoted else "{:.2f},{:.6f},{:.9f}"
    body = [fmt.format(k * 0.1, a, b) for k, (a, b) in enumerate(zip(w, f, strict=True))]
    return "\n".join(head + body) + "\n"


def test_plain_rows_are_read_in_bulk_not_line_by_line(tmp_path, monkeypatch):
    """1e6 rows took 8-24 s through the line-by-line path (every line split five times); plain
    rows are read in bulk: only the header's lines go through ``_cells``."""
    path = tmp_path / "long.csv"
    path.write_text(_long_export(20_000))
    calls = []
    cells = curve._cells
    monkeypatch.setattr(curve, "_cells", lambda *a: calls.append(a) or cells(*a))
    m = curve.read_measured(path)
    assert m.w.size == 20_000 and m.units == ("mm", "kN")
    assert len(calls) < 20, len(calls)


def test_a_long_read_line_by_line_tells_its_progress(tmp_path, monkeypatch):
    """Quoted rows are read one by one: the reader calls its progress as it goes, to the end."""
    path = tmp_path / "quoted.csv"
    path.write_text(_long_export(3_000, quoted=True))
    monkeypatch.setattr(curve, "PROGRESS_LINES", 500)
    seen: list[tuple[int, int]] = []
    m = curve.read_measured(path, progress=lambda done, total: seen.append((done, total)))
    assert m.w.size == 3_000
    assert len(seen) >= 10 and len({t for _, t in seen}) == 1
    assert [d for d, _ in seen] == sorted(d for d, _ in seen) and seen[-1][0] < seen[-1][1]


def test_metrics_tell_the_progress_of_their_knee_fits():
    """1e6 rows take about 20 s a knee fit: the metrics count the fits' grid points."""
    from analytic import preset
    from verify.measured.engine import metrics

    m = curve._parse(SHIPPED.read_text(), "x", None, None)
    told: list[tuple[int, int]] = []
    metrics(m, preset("paper-n20"), None, [4.0], progress=lambda d, t: told.append((d, t)))
    assert {t for _, t in told} == {3 * 201} and [d for d, _ in told] == list(range(3 * 201))


# --- a curve far off the model: a wrong force unit -------------------------------------------
def _compare(tmp_path, text, *extra):
    from verify.cli import main

    path = tmp_path / "m.csv"
    path.write_text(text)
    out = tmp_path / "out"
    argv = ["compare", "--measured", str(path), "--preset", "paper-n20", "--out", str(out)]
    return main([*argv, "--no-plot", *extra]), out


def test_kn_values_under_a_units_row_of_n_warn_naming_the_factor(tmp_path, capsys):
    """The shipped export (kN) with its units row saying (N): read as N, as the file states,
    1000x below the model; one warning line on stderr, kept in the record and metrics.md."""
    import json

    text = SHIPPED.read_text().replace('"(s)","(mm)","(kN)"', '"(s)","(mm)","(N)"')
    rc, out = _compare(tmp_path, text)
    err = capsys.readouterr().err
    assert rc == 0 and err.count("\n") == 1, err
    assert err.startswith(f"layerjam compare: warning: {tmp_path / 'm.csv'}: the measured load")
    assert "842x below the model's" in err and "the file states N" in err
    assert "more than 10x off both" in err
    record = json.loads((out / "comparison.json").read_text())
    assert record["warnings"] == [err.removeprefix("layerjam compare: warning: ").strip()]
    assert "**Warning**: " + record["warnings"][0] in (out / "metrics.md").read_text()


def test_a_load_unit_given_too_large_warns_the_other_way(tmp_path, capsys):
    """Values in N given as kN (--f-unit on a file with no unit): 1000x above the model."""
    rows = [r.split(",") for r in SHIPPED.read_text().splitlines()[6:]]  # time, w, load [kN]
    body = "".join(f"{w},{float(load) * 1e3!r}\n" for _, w, load in rows)
    body = "w_mm,Load\n" + body  # the load in N, with no unit
    rc, _ = _compare(tmp_path, body, "--f-unit", "kN")
    err = capsys.readouterr().err
    assert rc == 0 and "x above the model's" in err and "is given as kN" in err, err


def test_the_shipped_comparison_does_not_warn(tmp_path, capsys):
    """The repository's own measured example (its comparison file) is within the factor."""
    from verify.cli import main

    case = ROOT / "cases" / "measured" / "synthetic-paper-n20.toml"
    out = tmp_path / "out"
    assert main(["compare", "--case", str(case), "--out", str(out), "--no-plot"]) == 0
    assert "warning" not in capsys.readouterr().err  # (progress lines on a slow machine)
    assert '"warnings": []' in (out / "comparison.json").read_text()


def test_the_report_shows_a_comparisons_warning(tmp_path):
    from verify.measured.runs import ComparisonRecord
    from verify.report.measured import findings, html_comparisons, markdown_comparisons

    data = {
        "name": "c", "claim": "a claim", "source": "", "fe_reference": "", "scatter": [],
        "samples": 0, "fit": [], "fit_parameters": [], "bands": [], "figure": "",
        "measured": {"file": "m.csv", "rows": 3, "unloading_rows": 0, "peak_w_mm": 8.0},
        "specimen": {"n_layers": 20, "pressure": 0.068, "friction": 0.55, "youngs_modulus": 1e3},
        "metrics": [], "warnings": ["m.csv: the measured load ... 842x below the model's"],
    }  # fmt: skip
    rec = ComparisonRecord("c", tmp_path, data)
    assert "**Warning**: m.csv: the measured load ... 842x below" in "\n".join(
        markdown_comparisons([rec])
    )
    assert any("842x below" in part for part in html_comparisons([rec]))
    assert findings([rec]) == ["measured curve c: warning: " + data["warnings"][0]]
    old = ComparisonRecord("c", tmp_path, {k: v for k, v in data.items() if k != "warnings"})
    assert not any("Warning" in line for line in markdown_comparisons([old]))
