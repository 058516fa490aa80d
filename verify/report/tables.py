"""The report sections' building blocks: Markdown and HTML tables of text cells, inline PNGs."""

from __future__ import annotations

import base64
import html
import os
from collections.abc import Sequence
from pathlib import Path

from layerjam.revision import ROOT as CHECKOUT


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    """A Markdown table's lines, a cell's bars escaped.

    Parameters
    ----------
    header
        The column headings.
    rows
        The rows of text cells.

    Returns
    -------
    list[str]
        The header line, the separator and one line per row.
    """
    out = ["| " + " | ".join(h.replace("|", "\\|") for h in header) + " |"]
    out += ["|" + "---|" * len(header)]
    return out + ["| " + " | ".join(c.replace("|", "\\|") for c in r) + " |" for r in rows]


def html_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    """An HTML table's elements, every cell escaped.

    Parameters
    ----------
    header
        The column headings.
    rows
        The rows of text cells.

    Returns
    -------
    list[str]
        ``<table>``, one ``<tr>`` per row, ``</table>``.
    """
    e = html.escape
    out = ["<table><tr>" + "".join(f"<th>{e(h)}</th>" for h in header) + "</tr>"]
    out += ["<tr>" + "".join(f"<td>{e(c)}</td>" for c in r) + "</tr>" for r in rows]
    return out + ["</table>"]


def shown_path(path: str | Path, report_dir: Path, checkout: Path = CHECKOUT) -> str:
    """A path as the report prints it: relative to the report folder if inside it, else to the
    checkout if inside that (``reference/fig4b-n20``), else relative to the report folder.

    Parameters
    ----------
    path
        The path (absolute, or relative to the working folder).
    report_dir
        The report folder.
    checkout
        The checkout's root folder.

    Returns
    -------
    str
        The relative path, POSIX separators; never a machine's absolute path.
    """
    target, report = Path(path).resolve(), Path(report_dir).resolve()
    for base in (report, Path(checkout).resolve()):
        if target.is_relative_to(base):
            return target.relative_to(base).as_posix() or "."
    return Path(os.path.relpath(target, report)).as_posix()


def inline_png(path: Path, alt: str | None = None) -> str:
    """An <img> holding the PNG at ``path`` (a self-contained page); "" if there is none.

    Parameters
    ----------
    path
        The PNG file.
    alt
        The image's alternative text; None for the file's name.

    Returns
    -------
    str
        The ``<img>`` element with the PNG as a base64 data URI, or "".
    """
    if not path.is_file():
        return ""
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<img alt="{html.escape(alt or path.name)}" src="data:image/png;base64,{data}">'
