"""Measured load-unload curves: read a test machine's export into w [mm] and F [N], refuse a
curve that is not physically plausible (``check_plausible``), and compute a case's metrics
(knee, pre-slip stiffness, F at w, loop energy, curve RMS) with the same estimators on the
measured, the model's and the FE's curves.

The formats read, the plausibility bounds and the estimators are in docs/case-files.md
("Measured curves"); bad input raises ``MeasuredError`` naming the file and the line.
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections import Counter, deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from analytic.files import InputFileError, read_input_bytes

W_UNITS: dict[str, float] = {"mm": 1.0, "m": 1000.0, "in": 25.4}  # -> mm
F_UNITS: dict[str, float] = {"N": 1.0, "kN": 1000.0, "lbf": 4.4482216152605}  # -> N
_UNIT_SPELLINGS = {
    "mm": "mm",
    "m": "m",
    "in": "in",
    "inch": "in",
    "inches": "in",
    "n": "N",
    "kn": "kN",
    "lbf": "lbf",
}
W_NAMES = ("deflection", "extension", "displacement", "position", "crosshead", "stroke")
F_NAMES = ("load", "force")
FLAG_NAMES = ("unloading", "loading", "branch", "phase", "direction", "segment")
FLAG_TEXT = {"load": 0, "loading": 0, "l": 0, "up": 0}
FLAG_TEXT |= {"unload": 1, "unloading": 1, "u": 1, "down": 1}

PRE_SLIP_FRACTION = 0.5
LOCAL_WINDOW = 0.03
SMOOTH_POINTS = 5
MAX_BYTES = 200_000_000
MAX_NOTE = 500  # characters of a header or comment line kept in ``MeasuredCurve.notes``
# plausibility bounds of a measured curve (docs/case-files.md, "Measured curves")
MAX_ROWS = 1_000_000  # a 1 kHz record of a 15-minute cycle
MAX_DEFLECTION = 1000.0  # [mm]
MAX_LOAD = 1e6  # [N]
NEGATIVE_LOAD_FRACTION = 0.1  # of the loading branch's peak load
START_DEFLECTION_FRACTION = 0.1  # the loading branch's first w, of its peak w
MAX_HEADER_LINES = 10_000  # lines besides the rows: header, comments, blank lines


class MeasuredError(ValueError):
    """A measured curve that cannot be read; the message names the file and the problem."""


@dataclass(frozen=True)
class MeasuredCurve:
    """A measured cycle in mm and N; ``unloading`` marks the unloading branch."""

    w: np.ndarray
    force: np.ndarray
    unloading: np.ndarray
    source: str = ""
    units: tuple[str, str] = ("mm", "N")  # as stated in the file (or given)
    columns: tuple[str, str] = ("w", "F")  # the file's names of the columns used
    notes: tuple[str, ...] = field(default_factory=tuple)  # header and comment lines

    @property
    def loading(self) -> tuple[np.ndarray, np.ndarray]:
        keep = ~self.unloading
        return self.w[keep], self.force[keep]

    @property
    def w_max(self) -> float:
        return float(self.loading[0].max())


# --- reading ----------------------------------------------------------------------------
def _number(text: str) -> float | None:
    try:
        return float(text.strip())
    except ValueError:
        return None


def _split_unit(name: str) -> tuple[str, str | None]:
    """('Load (kN)' | 'Load [kN]' | 'F_kN' | 'Load kN') -> ('load', 'kN'); unit as written."""
    text = name.strip().strip('"').strip()
    m = re.match(r"^(.*?)\s*[\(\[]\s*([^\)\]]*?)\s*[\)\]]\s*$", text)
    if m:
        return m.group(1).strip().lower(), m.group(2)
    m = re.match(r"^(.*?)[_\s]+([A-Za-z]+)$", text)
    if m and m.group(2).lower() in _UNIT_SPELLINGS:
        return m.group(1).strip().lower(), m.group(2)
    return text.lower(), None


def _kind(base: str) -> str | None:
    tokens = [t for t in re.split(r"[^a-z0-9]+", base) if t]
    if not tokens:
        return None
    if base in ("w", "u", "delta") or any(t in W_NAMES for t in tokens):
        return "w"
    if base in ("f", "p") or any(t in F_NAMES for t in tokens):
        return "f"
    if any(t in FLAG_NAMES for t in tokens):
        return "flag"
    return None


# A plain row: two or more numbers (as ``float`` reads them, of the characters below: no
# spaces, quotes, inf or nan) separated by one delimiter; its cells are what ``_cells`` gives,
# each a number, so ``_parse`` reads such rows in bulk and every other line one by one.
_PLAIN = re.compile(r"[-+.0-9eE]+([,;\t])[-+.0-9eE]+(?:\1[-+.0-9eE]+)*")
PROGRESS_LINES = 4096  # lines read one by one between two calls of the progress


def _plain(lines: Sequence[str]) -> list[str | None]:
    """Per line: the delimiter of a plain row, else None."""
    match = _PLAIN.fullmatch
    plain = [m.group(1) if (m := match(line)) else None for line in lines]
    present = set(plain)
    for delim in (d for d in ",;\t" if d in present):
        rows = [line for line, p in zip(lines, plain, strict=True) if p == delim]
        try:  # every cell a number: the usual case, checked in bulk
            deque(map(float, delim.join(rows).split(delim)), maxlen=0)
        except ValueError:  # one is not ("1e", "--1"): the rows checked one by one
            for k, line in enumerate(lines):
                if plain[k] == delim and any(_number(c) is None for c in line.split(delim)):
                    plain[k] = None
    return plain


def _rows(
    lines: Sequence[str], plain: Sequence[str | None], progress: Callable[[int, int], None]
) -> tuple[str | None, int]:
    """The delimiter that gives the most rows of >= 2 numbers (the first of ``,;``, tab,
    whitespace on a tie), and the lines split by each delimiter to find it (not blank, not a
    comment, not a plain row: a plain row counts for its delimiter, and a tab's for
    whitespace)."""
    careful = [
        i
        for i, line in enumerate(lines)
        if plain[i] is None and line.strip() and not line.lstrip().startswith("#")
    ]
    plain_count = Counter(plain)
    best: tuple[int, str | None] = (-1, None)
    for pass_no, delim in enumerate((",", ";", "\t", None)):
        count = plain_count.get(delim if delim is not None else "\t", 0)
        for done, i in enumerate(careful):
            if done and done % PROGRESS_LINES == 0:
                progress(pass_no * len(careful) + done, 5 * len(careful))
            cells = _cells(lines[i], delim, i + 1)
            if sum(_number(c) is not None for c in cells) >= 2:
                count += 1
        if count > best[0]:
            best = (count, delim)
    return best[1], len(careful)


def _cells(line: str, delim: str | None, line_no: int) -> list[str]:
    if line.lstrip().startswith("#"):  # a comment: kept whole, never split
        return [line]
    if delim is None:
        return line.split()
    if '"' not in line:  # what the csv module gives for a line without quotes, 10x faster
        return line.split(delim) if line else []
    try:
        return next(csv.reader(io.StringIO(line), delimiter=delim), [])
    except csv.Error as err:  # a field past the csv module's limit (131072 characters)
        raise MeasuredError(f"line {line_no}: not a row of a table ({err})") from None


def _unit(stated: str | None, given: str | None, table: dict[str, float], what: str) -> str:
    """The canonical unit of a column from the file (``stated``) and the option (``given``)."""
    known = ", ".join(table)
    canon = None
    if stated is not None and stated.strip():
        canon = _UNIT_SPELLINGS.get(stated.strip().lower())
        if canon not in table:
            raise MeasuredError(f"unknown unit {stated.strip()!r} of {what}; known: {known}")
    if given is not None:
        if given not in table:
            raise MeasuredError(f"unknown unit {given!r} for {what}; known: {known}")
        if canon is not None and canon != given:
            raise MeasuredError(f"{what}: the file states {canon}, the option says {given}")
        return given
    if canon is None:
        option = "--w-unit" if table is W_UNITS else "--f-unit"
        raise MeasuredError(f"no unit for {what}: state it in the header or give {option}")
    return canon


def read_measured(
    path: str | Path,
    w_unit: str | None = None,
    f_unit: str | None = None,
    progress: Callable[[int, int], None] = lambda done, total: None,
) -> MeasuredCurve:
    """Read a measured load-unload curve into w in mm and F in N (the formats:
    docs/case-files.md, "Measured curves").

    Plain rows (numbers and one delimiter, nothing else) are read in bulk, every other line
    one by one, to the same values (``MAX_ROWS`` plain rows take about 2 s).

    Parameters
    ----------
    path
        The text export of the test machine.
    w_unit
        The deflection's unit (``mm``, ``m``, ``in``) if the file does not state it.
    f_unit
        The load's unit (``N``, ``kN``, ``lbf``) if the file does not state it.
    progress
        Called with (done, total) now and then while lines are read one by one.

    Returns
    -------
    MeasuredCurve
        w [mm], F [N], the unloading flags, the units and columns read, the header lines.

    Raises
    ------
    MeasuredError
        Naming the problem (and the line): unreadable file, no numeric rows, a missing,
        unknown or contradicting unit, NaN, w not increasing on loading, ...
    """
    path = Path(path)
    try:  # a regular file of bounded size: not a FIFO or /dev/zero (whose size reads 0)
        text = read_input_bytes(path, MAX_BYTES).decode("utf-8-sig", errors="replace")
    except InputFileError as err:
        raise MeasuredError(str(err)) from None
    lines = text.count("\n")
    if lines > MAX_ROWS + MAX_HEADER_LINES:  # before the parse: a bound on the work
        raise MeasuredError(
            f"{path}: {lines} lines: a measured curve has at most {MAX_ROWS} rows (thin it out)"
        )
    try:
        return _parse(text, str(path), w_unit, f_unit, progress=progress)
    except MeasuredError as err:
        raise MeasuredError(f"{path}: {err}") from None


def _parse(
    text: str,
    source: str,
    w_unit: str | None,
    f_unit: str | None,
    fast: bool = True,
    progress: Callable[[int, int], None] = lambda done, total: None,
) -> MeasuredCurve:
    """The curve in ``text``; ``fast``: plain rows in bulk (the same values as without)."""
    lines = text.splitlines()
    plain = _plain(lines) if fast else [None] * len(lines)
    delim, split = _rows(lines, plain, progress)
    bulk = "\t" if delim is None else delim  # the plain rows whose cells are ``_cells``'
    first = None
    for k, line in enumerate(lines):
        if plain[k] == bulk:
            first = k
            break
        cells = _cells(line, delim, k + 1)
        if cells and cells[0].lstrip().startswith("#"):
            continue
        if sum(_number(c) is not None for c in cells) >= 2:
            first = k
            break
    if first is None:
        raise MeasuredError("no numeric rows (a row of at least two numbers)")
    head = [_cells(line, delim, k + 1) for k, line in enumerate(lines[:first])]
    width = len(_cells(lines[first], delim, first + 1))
    header = [
        cells
        for cells in head
        if any(c.strip() for c in cells) and not cells[0].lstrip().startswith("#")
    ]
    notes = tuple(
        _clip(", ".join(c.strip() for c in cells if c.strip())) for cells in head if cells
    )
    names_row: list[str] | None = None
    units_row: list[str] | None = None
    if header and len(header[-1]) == width:
        last = header[-1]
        if all(_is_unit_cell(c) for c in last) and any(c.strip() for c in last):
            units_row = last
            if len(header) >= 2 and len(header[-2]) == width:
                names_row = header[-2]
        else:
            names_row = last
    cols = _columns(names_row, units_row, width)
    wi, fi, flag_i = cols["w"], cols["f"], cols.get("flag")
    w_canon = _unit(cols["w_unit"], w_unit, W_UNITS, f"the deflection column {cols['w_name']!r}")
    f_canon = _unit(cols["f_unit"], f_unit, F_UNITS, f"the load column {cols['f_name']!r}")
    flag_loading = cols.get("flag_name", "").lower().startswith("loading")
    rows = range(first, len(lines))
    bulk_rows = _bulk_rows(lines, plain, rows, bulk, (wi, fi, flag_i), flag_loading)
    w_list: list[float] = []
    f_list: list[float] = []
    flags: list[int] = []
    line_of: list[int] = []
    left = np.ones(len(lines), dtype=bool)
    left[bulk_rows[0]] = False
    careful = [int(k) for k in np.flatnonzero(left[first:]) + first]
    for done, k in enumerate(careful):
        if done and done % PROGRESS_LINES == 0:
            progress(4 * split + min(done, split), 5 * split)
        line_no, cells = k + 1, _cells(lines[k], delim, k + 1)
        if not any(c.strip() for c in cells) or cells[0].lstrip().startswith("#"):
            continue
        values = [_number(cells[j]) if j < len(cells) else None for j in (wi, fi)]
        if values[0] is None or values[1] is None:
            raise MeasuredError(f"line {line_no}: not a row of numbers: {','.join(cells)!r}")
        if not (math.isfinite(values[0]) and math.isfinite(values[1])):
            raise MeasuredError(f"line {line_no}: NaN or infinite value")
        w_list.append(values[0])
        f_list.append(values[1])
        line_of.append(k)
        if flag_i is not None:
            flags.append(_flag(cells[flag_i] if flag_i < len(cells) else "", line_no, flag_loading))
    index = np.concatenate([bulk_rows[0], np.array(line_of, dtype=np.int64)])
    order = np.argsort(index, kind="stable")
    w_read = np.concatenate([bulk_rows[1], np.array(w_list, dtype=float)])[order]
    f_read = np.concatenate([bulk_rows[2], np.array(f_list, dtype=float)])[order]
    line_of = (index[order] + 1).tolist()
    if w_read.size > MAX_ROWS:
        raise MeasuredError(f"{w_read.size} rows: at most {MAX_ROWS} (thin the curve out)")
    with np.errstate(over="ignore"):
        w = w_read * W_UNITS[w_canon]
        force = f_read * F_UNITS[f_canon]
    for values, read, unit, what in ((w, w_read, w_canon, "w"), (force, f_read, f_canon, "F")):
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            k = int(bad[0])
            raise MeasuredError(
                f"line {line_of[k]}: {what} = {float(read[k]):g} {unit} overflows to infinity in "
                f"{'mm' if what == 'w' else 'N'}"
            )
    if w.size < 3:
        raise MeasuredError(f"{w.size} numeric row(s): at least 3 needed")
    if flag_i is not None:
        unl = np.concatenate([bulk_rows[3], np.array(flags, dtype=np.int64)])[order] == 1
        first_unl = int(np.argmax(unl)) if unl.any() else unl.size
        if (~unl[first_unl:]).any():
            k = first_unl + int(np.argmax(~unl[first_unl:]))
            raise MeasuredError(f"line {line_of[k]}: a loading row after the unloading began")
    else:
        peak = int(np.argmax(w))
        unl = np.arange(w.size) > peak
    _check_monotonic(w, unl, line_of)
    check_plausible(w, force, unl, line_of)
    return MeasuredCurve(
        w=w,
        force=force,
        unloading=unl,
        source=source,
        units=(w_canon, f_canon),
        columns=(cols["w_name"], cols["f_name"]),
        notes=notes,
    )


def _bulk_rows(
    lines: Sequence[str],
    plain: Sequence[str | None],
    rows: range,
    delim: str,
    columns: tuple[int, int, int | None],
    flag_loading: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The plain rows among ``rows`` (line indices) read in bulk: their indices, w, F and
    flags as read. Left to the line-by-line path: a row too short for the columns, a value
    that overflows to infinity, a flag other than 0 or 1 (each refused there, naming it)."""
    wi, fi, flag_i = columns
    need = max(wi, fi, -1 if flag_i is None else flag_i)
    ks = np.array([k for k in rows if plain[k] == delim], dtype=np.int64)
    widths = np.array([lines[k].count(delim) + 1 for k in map(int, ks)], dtype=np.int64)
    parts: list[tuple[np.ndarray, ...]] = []
    for width in map(int, np.unique(widths[widths > need])):
        group = ks[widths == width]
        cells = delim.join([lines[k] for k in map(int, group)]).split(delim)
        n = group.size
        w = np.fromiter(map(float, cells[wi::width]), dtype=np.float64, count=n)
        f = np.fromiter(map(float, cells[fi::width]), dtype=np.float64, count=n)
        keep = np.isfinite(w) & np.isfinite(f)
        flag = np.zeros(n, dtype=np.int64)
        if flag_i is not None:
            value = np.fromiter(map(float, cells[flag_i::width]), dtype=np.float64, count=n)
            keep &= (value == 0.0) | (value == 1.0)
            flag = (value == (0.0 if flag_loading else 1.0)).astype(np.int64)
        parts.append((group[keep], w[keep], f[keep], flag[keep]))
    if not parts:
        empty = np.zeros(0)
        return np.zeros(0, dtype=np.int64), empty, empty, np.zeros(0, dtype=np.int64)
    return tuple(np.concatenate(column) for column in zip(*parts, strict=True))  # type: ignore[return-value]


def _clip(note: str, limit: int = MAX_NOTE) -> str:
    """A header or comment line as kept in the record: at most ``limit`` characters."""
    return note if len(note) <= limit else note[: limit - 3] + "..."


_OTHER_UNITS = ("s", "sec", "min", "ms", "%", "-", "mpa", "kpa", "pa", "mm/mm", "c", "degc")


def _canonical(unit: str) -> str:
    """A unit as spelt in ``_UNIT_SPELLINGS`` ('kn' -> 'kN'), else as written, lower case."""
    return _UNIT_SPELLINGS.get(unit.strip().lower(), unit.strip().lower())


def _is_unit_cell(cell: str) -> bool:
    """An empty or bracketed cell ('(s)', '[kN]') or a bare unit ('kN', 's')."""
    text = cell.strip().strip('"').strip()
    c = text.strip("()[]").strip().lower()
    bracketed = text[:1] in "([" and text[-1:] in ")]" if text else False
    return _number(cell) is None and (
        c == "" or bracketed or c in _UNIT_SPELLINGS or c in _OTHER_UNITS
    )


def _columns(names: list[str] | None, units: list[str] | None, width: int) -> dict[str, Any]:
    found: dict[str, Any] = {}
    if names is not None:
        for j, name in enumerate(names):
            base, unit = _split_unit(name)
            kind = _kind(base)
            if kind is None or kind in found:
                continue
            found[kind] = j
            found[f"{kind}_name"] = name.strip()
            if units is not None and units[j].strip().strip("()[]").strip():
                row_unit = units[j].strip().strip("()[]").strip()
                if unit is not None and _canonical(unit) != _canonical(row_unit):
                    raise MeasuredError(
                        f"the column {name.strip()!r} states {unit} in the header and "
                        f"{units[j].strip()} in the units row below it: which is it?"
                    )
                unit = row_unit
            found[f"{kind}_unit"] = unit
    if "w" not in found or "f" not in found:
        if names is not None and width > 3:
            missing = "deflection" if "w" not in found else "load"
            raise MeasuredError(
                f"no {missing} column among {[n.strip() for n in names]} (names: "
                f"{'w, ' + ', '.join(W_NAMES) if missing == 'deflection' else 'F, load, force'})"
            )
        if width not in (2, 3):
            raise MeasuredError(f"cannot tell the w and F columns among {width} unnamed columns")
        found = {"w": 0, "f": 1, "w_name": "column 1", "f_name": "column 2"}
        for k, kind in ((0, "w"), (1, "f")):
            found[f"{kind}_unit"] = (
                units[k].strip().strip("()[]").strip() if units is not None else None
            )
        if width == 3:
            found.update({"flag": 2, "flag_name": "unloading"})
    return found


def _flag(cell: str, line_no: int, loading_means_one: bool) -> int:
    text = cell.strip().lower()
    value = _number(text)
    if value is not None and value in (0.0, 1.0):
        flag = int(value)
        return 1 - flag if loading_means_one else flag
    if text in FLAG_TEXT:
        return FLAG_TEXT[text]
    raise MeasuredError(f"line {line_no}: branch flag {cell!r} is not 0/1 or load/unload")


def _check_monotonic(w: np.ndarray, unl: np.ndarray, line_of: Sequence[int]) -> None:
    wl = w[~unl]
    if wl.size < 3:
        raise MeasuredError(f"{wl.size} loading row(s): at least 3 needed")
    back = np.flatnonzero(np.diff(wl) < 0)
    if back.size:
        k = int(back[0]) + 1
        raise MeasuredError(
            f"line {line_of[k]}: w is not increasing on loading ({wl[k]:g} mm after "
            f"{wl[k - 1]:g} mm)"
        )
    idx = np.flatnonzero(unl)
    if idx.size:
        wu = w[idx]
        fwd = np.flatnonzero(np.diff(np.concatenate([[wl[-1]], wu])) > 0)
        if fwd.size:
            k = int(idx[fwd[0]])
            raise MeasuredError(
                f"line {line_of[k]}: w increases on the unloading branch (one cycle only)"
            )


def check_plausible(
    w: np.ndarray, force: np.ndarray, unloading: np.ndarray, line_of: Sequence[int]
) -> None:
    """Raise ``MeasuredError`` naming the line unless a cycle is physically plausible.

    The bounds (docs/case-files.md): |w| <= ``MAX_DEFLECTION``, |F| <= ``MAX_LOAD``, the loading
    branch over a deflection range > 0 to a peak w > 0, starting at most
    ``START_DEFLECTION_FRACTION`` x that peak (at the unloaded stack), loads positive in
    compression (the loading peak > 0, none on loading below -``NEGATIVE_LOAD_FRACTION`` x the
    peak, none on unloading beyond +-(1 + ``NEGATIVE_LOAD_FRACTION``) x the peak), no isolated
    spike at the largest load. (Finite values and the branches' monotone deflection are checked
    before.)

    Parameters
    ----------
    w
        Deflection [mm], in the file's order.
    force
        Load [N], as ``w``.
    unloading
        True on the unloading branch, as ``w``.
    line_of
        The file's line number of each row.
    """
    for values, bound, unit, what in ((w, MAX_DEFLECTION, "mm", "w"), (force, MAX_LOAD, "N", "F")):
        far = np.flatnonzero(np.abs(values) > bound)
        if far.size:
            k = int(far[0])
            raise MeasuredError(
                f"line {line_of[k]}: {what} = {values[k]:g} {unit} is beyond the bound "
                f"+-{bound:g} {unit} of a measured curve"
            )
    load = np.flatnonzero(~unloading)
    wl, fl = w[load], force[load]
    if not wl.max() > max(wl.min(), 0.0):
        raise MeasuredError(
            f"the loading branch does not deflect (w from {wl.min():g} to {wl.max():g} mm): "
            "w is positive downwards, increasing on loading"
        )
    start, top_w = float(wl[0]), float(wl.max())
    if start > START_DEFLECTION_FRACTION * top_w:
        raise MeasuredError(
            f"line {line_of[int(load[0])]}: the loading branch starts at w = {start:g} mm, beyond "
            f"{START_DEFLECTION_FRACTION:g} x its peak {top_w:g} mm: a cycle starts at the "
            "unloaded stack (rows in reverse order, or the loading cut off?)"
        )
    peak = float(fl.max())
    if not peak > 0:
        raise MeasuredError(
            f"the loads of the loading branch are not positive (largest {peak:g} N): F is "
            "positive in compression (negate the column)"
        )
    floor = -NEGATIVE_LOAD_FRACTION * peak
    low = np.flatnonzero(fl < floor)
    if low.size:
        k = int(load[low[0]])
        raise MeasuredError(
            f"line {line_of[k]}: F = {force[k]:g} N on loading, below -{NEGATIVE_LOAD_FRACTION:g}"
            f" x the peak load {peak:g} N (F is positive in compression)"
        )
    back = np.flatnonzero(unloading & (np.abs(force) > (1 + NEGATIVE_LOAD_FRACTION) * peak))
    if back.size:
        k = int(back[0])
        raise MeasuredError(
            f"line {line_of[k]}: F = {force[k]:g} N on unloading, beyond "
            f"+-{1 + NEGATIVE_LOAD_FRACTION:g} x the loading peak {peak:g} N"
        )
    top = int(load[np.argmax(fl)])
    if 0 < top < force.size - 1:
        rest = np.delete(force, top)
        spread = float(rest.max() - rest.min())
        jumps = force[top] - force[[top - 1, top + 1]]
        if jumps.min() > spread:
            raise MeasuredError(
                f"line {line_of[top]}: F = {force[top]:g} N is an isolated spike (its "
                f"neighbours {force[top - 1]:g} and {force[top + 1]:g} N, the other rows within "
                f"{spread:g} N)"
            )


# --- metrics ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Knee:
    w: float  # breakpoint [mm]
    load: float  # F at the breakpoint [N]
    k1: float  # slope before [N/mm]
    k2: float  # slope after [N/mm]


def knee(
    w: np.ndarray,
    f: np.ndarray,
    progress: Callable[[int, int], None] = lambda done, total: None,
) -> Knee:
    """Continuous two-segment least-squares fit over (w, f) (a loading branch).

    F = a + k1 w + (k2 - k1) max(w - w_b, 0); w_b by a grid over the 2-98% range of w, then
    a bounded scalar minimisation.

    Parameters
    ----------
    w
        Deflection of a loading branch [mm].
    f
        Load [N], as ``w``.
    progress
        Called with (done, total) over the grid's points.

    Returns
    -------
    Knee
        The breakpoint w_b [mm], its load [N], the slopes k1 and k2 [N/mm].
    """
    w, f = np.asarray(w, float), np.asarray(f, float)
    if w.size < 4:
        raise ValueError("the knee fit needs at least 4 loading points")

    def fit(wb: float) -> tuple[float, np.ndarray]:
        a = np.column_stack([np.ones_like(w), w, np.maximum(w - wb, 0.0)])
        c = np.linalg.lstsq(a, f, rcond=None)[0]
        r = a @ c - f
        return float(r @ r), c

    grid = np.linspace(np.quantile(w, 0.02), np.quantile(w, 0.98), 201)
    costs = []
    for done, g in enumerate(grid):
        progress(done, grid.size)
        costs.append(fit(float(g))[0])
    j = int(np.argmin(costs))
    lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]
    from scipy import optimize  # here, not at import (``layerjam --help`` stays quick)

    res = optimize.minimize_scalar(lambda x: fit(float(x))[0], bounds=(lo, hi), method="bounded")
    wb = float(res.x) if res.fun <= costs[j] else float(grid[j])
    c = fit(wb)[1]
    return Knee(wb, float(c[0] + c[1] * wb), float(c[1]), float(c[1] + c[2]))


def pre_slip_stiffness(w: np.ndarray, f: np.ndarray, f_limit: float) -> float:
    """Slope of a least-squares line F = c + k w over the points with F <= f_limit.

    Parameters
    ----------
    w
        Deflection of a loading branch [mm].
    f
        Load [N], as ``w``.
    f_limit
        The largest load of the points fitted [N].

    Returns
    -------
    float
        k [N/mm] (the offset c absorbs a seating preload).
    """
    w, f = np.asarray(w, float), np.asarray(f, float)
    sel = f <= f_limit
    if sel.sum() < 3:
        raise ValueError(f"fewer than 3 loading points below {f_limit:.3g} N for the pre-slip fit")
    return float(np.polyfit(w[sel], f[sel], 1)[0])


def load_at(w: np.ndarray, f: np.ndarray, at: float, window: float) -> float:
    """A local least-squares line over the points within ``window`` of ``at``, at ``at``.

    At least the three nearest points are used; their mean if they share one deflection.

    Parameters
    ----------
    w
        Deflection of a loading branch [mm].
    f
        Load [N], as ``w``.
    at
        The deflection at which the load is read [mm], within the branch.
    window
        Half-width of the points fitted [mm].

    Returns
    -------
    float
        The load at ``at`` [N].

    Raises
    ------
    ValueError
        If ``at`` lies outside the branch.
    """
    w, f = np.asarray(w, float), np.asarray(f, float)
    if at > w.max() * (1 + 1e-9) or at < w.min():
        raise ValueError(f"w = {at:g} mm is outside the loading branch [0, {w.max():g}] mm")
    sel = np.abs(w - at) <= window
    if sel.sum() < 3:
        order = np.argsort(np.abs(w - at))[:3]
        sel = np.zeros(w.size, bool)
        sel[order] = True
    if np.ptp(w[sel]) == 0:
        return float(np.mean(f[sel]))
    k, c = np.polyfit(w[sel], f[sel], 1)
    return float(c + k * at)


def smooth(f: np.ndarray, points: int = SMOOTH_POINTS) -> np.ndarray:
    """Centred moving average of ``points`` (odd) points; the ends keep shorter windows.

    Parameters
    ----------
    f
        Loads [N] along one branch.
    points
        The window, odd (1 or fewer: no smoothing).

    Returns
    -------
    np.ndarray
        The smoothed loads [N], as ``f``.
    """
    f = np.asarray(f, float)
    half = points // 2
    if f.size < points or half == 0:
        return f.copy()
    c = np.concatenate([[0.0], np.cumsum(f)])
    i = np.arange(f.size)
    lo, hi = np.maximum(i - half, 0), np.minimum(i + half + 1, f.size)
    return (c[hi] - c[lo]) / (hi - lo)


def loop_energy(curve: MeasuredCurve, points: int = SMOOTH_POINTS) -> float:
    """Work in minus work back [N mm]: trapezoid rule on the lightly smoothed loop.

    Parameters
    ----------
    curve
        A measured cycle, loading then unloading.
    points
        The moving-average window of each branch (``smooth``).

    Returns
    -------
    float
        The loop's area [N mm].
    """
    if not curve.unloading.any():
        raise ValueError("the measured curve has no unloading branch")
    fl = smooth(curve.force[~curve.unloading], points)
    fu = smooth(curve.force[curve.unloading], points)
    w = np.concatenate([curve.w[~curve.unloading], curve.w[curve.unloading]])
    f = np.concatenate([fl, fu])
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(w)))


# --- a synthetic "measured" export ------------------------------------------------------
def synthetic_export(
    w: np.ndarray,
    force: np.ndarray,
    unloading: np.ndarray,
    source: str,
    step: float = 0.02,
    noise: float = 0.02,
    seed: int = 2026,
    rate: float = 5.0,
) -> str:
    """An MTS-style export (Time (s), Extension (mm), Load (kN)) of an FE curve: the FE points
    linearly interpolated every ``step`` mm along the loading and the unloading branch (rate
    ``rate`` mm/min), normal noise of sd ``noise`` N on the load, loads rounded to 1e-6 kN.

    Parameters
    ----------
    w
        The FE curve's deflection [mm].
    force
        Its total load [N].
    unloading
        True on its unloading branch.
    source
        Where the curve came from, named in a comment line.
    step
        Deflection spacing of the rows [mm].
    noise
        Standard deviation of the noise on the load [N].
    seed
        Seed of the noise.
    rate
        Crosshead rate for the time column [mm/min].

    Returns
    -------
    str
        The file's text: header, column names, units row, rows of time [s], extension [mm]
        and load [kN].
    """
    wl, fl = w[~unloading], force[~unloading]
    wu, fu = w[unloading], force[unloading]
    w_max, w_end = float(wl.max()), float(wu.min())
    grid_l = np.arange(0.0, w_max + 1e-9, step)
    grid_u = np.arange(w_max - step, w_end, -step)
    load = np.interp(grid_l, wl, fl)
    back_w = np.concatenate([[w_max], wu])
    back_f = np.concatenate([[fl[np.argmax(wl)]], fu])
    unload = np.interp(grid_u, back_w[::-1], back_f[::-1])
    ext = np.concatenate([grid_l, grid_u])
    f = np.concatenate([load, unload])
    f = f + np.random.default_rng(seed).normal(0.0, noise, f.size)
    f[0] = 0.0
    time = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(ext)))]) / (rate / 60.0)
    lines = [
        '"Test Method:","Three-point bend, layer jamming (synthetic)"',
        '"Sample:","synthetic-paper-n20"',
        f'"Rate:","{rate:g} mm/min"',
        f"# made by verify.measured.synthetic_export from {source}: the FE curve linearly "
        f"interpolated every {step:g} mm, normal noise sd {noise:g} N (seed {seed}) on the load, "
        "load in kN rounded to 1e-6 kN; not a measurement",
        '"Time","Extension","Load"',
        '"(s)","(mm)","(kN)"',
    ]
    lines += [f"{t:.2f},{e:.4f},{x / 1000.0:.6f}" for t, e, x in zip(time, ext, f, strict=True)]
    return "\n".join(lines) + "\n"
