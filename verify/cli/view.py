"""``layerjam view``: a run's ParaView series (or a stored reference) shown with pyvista.

The deformed layers, the interfaces coloured by one field on a scale shared by all steps, the
load point and the support, the case in the title (``fem.view``). With a display: a window
with a slider over the steps; ``--png`` / ``--movie`` render off-screen. Every value is
checked before anything is read: a bad one exits 2 with one line naming it. A stored entry is
read once its manifest vouches for it (``verify.store.fe_store.damage``), a run folder once
its run.json does (``fem.checksums``): a damaged file exits 2 naming it.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import sys
from pathlib import Path

FIELD_CHOICES = ("slip_mm", "traction_ratio", "status", "pressure_MPa")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "folder",
        metavar="RUN_OR_REFERENCE_DIR",
        help="a run of layerjam solve (stack.pvd), a verify case folder or reference/<case>",
    )
    parser.add_argument(
        "--field",
        choices=FIELD_CHOICES,
        default="slip_mm",
        help="interface field to colour by (default %(default)s)",
    )
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--step", type=int, metavar="N", help="the step to show (default: last)")
    which.add_argument(
        "--w", type=float, metavar="MM", help="the kept step nearest this deflection [mm]"
    )
    parser.add_argument(
        "--exaggeration",
        type=float,
        default=1.0,
        metavar="X",
        help="displacement drawn X times (default %(default)g; the layers' thickness is "
        "drawn thicker, stated in the title)",
    )
    parser.add_argument("--png", metavar="FILE", help="render off-screen into this PNG")
    parser.add_argument(
        "--movie", metavar="FILE", help="render every step off-screen into this animated GIF"
    )


def check(args: argparse.Namespace) -> None:
    """``ValueError`` naming the first bad value (before anything is read)."""
    from fem.view import has_display

    if importlib.util.find_spec("pyvista") is None:
        raise ValueError("layerjam view needs pyvista (the extra 'viz')")
    if not Path(args.folder).is_dir():
        raise ValueError(f"RUN_OR_REFERENCE_DIR: {args.folder} is not a folder")
    if args.step is not None and args.step < 0:
        raise ValueError(f"--step must be >= 0, got {args.step}")
    if args.w is not None and not math.isfinite(args.w):
        raise ValueError(f"--w must be a finite deflection [mm], got {args.w}")
    if not (math.isfinite(args.exaggeration) and args.exaggeration > 0):
        raise ValueError(f"--exaggeration must be a finite factor > 0, got {args.exaggeration}")
    for option, value, suffix in (("--png", args.png, ".png"), ("--movie", args.movie, ".gif")):
        if value is None:
            continue
        path = Path(value)
        if path.suffix.lower() != suffix:
            raise ValueError(f"{option} must name a {suffix} file, got {value}")
        if not path.parent.resolve().is_dir():
            raise ValueError(f"{option}: the folder {path.parent} does not exist")
    if args.png is None and args.movie is None and not has_display():
        raise ValueError("no display for a window: give --png FILE (or --movie FILE.gif)")


def run(args: argparse.Namespace) -> int:
    """0 when shown or written; 2 on a bad value or a folder that lacks what a view needs."""
    try:
        check(args)
    except ValueError as err:
        print(f"layerjam view: error: {err}", file=sys.stderr)
        return 2
    from fem import view
    from verify.store.fe_store import RECORD, damage

    folder = Path(args.folder)
    if (folder / RECORD).is_file():  # a stored reference or a cache entry: checked first
        wrong = damage(folder)
        if wrong is not None:
            print(f"layerjam view: error: {wrong}", file=sys.stderr)
            return 2
    try:
        series = view.read_series(args.folder)
        index = view.frame_index(series, args.step, args.w)
    except view.ViewError as err:
        print(f"layerjam view: error: {' '.join(str(err).split())}", file=sys.stderr)
        return 2
    frame = series.frames[index]
    if args.w is not None:
        print(f"--w {args.w:g}: the nearest kept step is {frame.step} (w = {frame.w:.4g} mm)")
    if args.png:
        view.write_png(series, args.png, args.field, index, args.exaggeration)
        print(f"step {frame.step} ({args.field}) -> {args.png}")
    if args.movie:
        view.write_movie(series, args.movie, args.field, args.exaggeration)
        print(f"{len(series.frames)} steps ({args.field}) -> {args.movie}")
    if not args.png and not args.movie:
        view.show(series, args.field, index, args.exaggeration)
    return 0
