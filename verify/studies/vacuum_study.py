"""The vacuum-model study: the paper's specimen under each vacuum model, solved and stored.

``python -m verify.studies.vacuum_study --out reference/vacuum_models`` solves every series of
``SERIES`` (n layers, vacuum p, w_max) under each model of ``MODELS`` (loading only, 2 mm
elements, one process) and writes ``verify.report.vacuum.CSV_NAME`` (one row per checkpoint
deflection: the load and the rise of the top face, from which the tangential dead load's
resultant p * rise follows) and its record ``JSON_NAME`` (provenance, per-run status and
cost, the CSV's sha256). Every model is solved at the same checkpoints, so the curves compare
point by point. A series that stops (no convergence, or over ``--series-seconds``) is stored
up to where it got, with the reason. The report reads the files: ``verify.report.vacuum``.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from analytic.specimen import Specimen, preset
from verify.store.reference_index import index_if_reference

from .vacuum_files import MODELS, PER_LAYER, write_study

ELEMENT_LENGTH = 2.0  # mm: the study compares models on one mesh; 1 mm costs ~2x


@dataclass(frozen=True)
class Series:
    """One specimen of the study: the paper's (``paper-n20``) with n layers at p [kPa]."""

    n_layers: int
    pressure_kpa: float
    w_max: float
    models: tuple[str, ...] = MODELS

    @property
    def specimen(self) -> Specimen:
        return preset("paper-n20").with_(n_layers=self.n_layers, pressure=self.pressure_kpa / 1e3)

    def checkpoints(self) -> list[float]:
        """0.05, 0.1, 0.15, then every 0.25 mm to w_max.

        Returns
        -------
        list[float]
            The checkpoint deflections [mm].
        """
        steps = np.arange(0.25, self.w_max + 1e-9, 0.25)
        return [0.05, 0.1, 0.15, *(float(w) for w in steps)]


# slip onsets w0 = 2 F0 / K0: n = 4: 4.5 mm at 6.8 kPa (45 at 68), n = 8: 1.1 (11), n = 20:
# 0.18 (1.8); the 68 kPa stacks of 4 and 8 layers stay stuck: the pre-slip check
SERIES = (
    Series(20, 68.0, 4.0, (*MODELS, PER_LAYER)),
    Series(20, 6.8, 4.0),
    Series(8, 6.8, 6.0),
    Series(4, 6.8, 8.0),
    Series(4, 68.0, 4.0),
    Series(8, 68.0, 4.0),
)


class _OutOfTime(Exception):
    pass


def loading_of(model: str) -> Any:
    """The ``fem.problem.Loading`` of a study model (the named ones and ``PER_LAYER``).

    Parameters
    ----------
    model
        A name of ``fem.vacuum.NAMES`` or ``PER_LAYER``.

    Returns
    -------
    Any
        The loading.
    """
    from fem.vacuum import Loading

    if model == PER_LAYER:  # the dead load on each layer's faces, each layer's end tension
        return Loading(follower=False, end_tension=True)
    return Loading.of(model)


def top_rise(path: Any) -> float:
    """Height of the deformed top face's free end over its load-point end [mm]: the
    tangential dead load on that face sums to p times it (int p sin(theta) ds = p dy).

    Parameters
    ----------
    path
        The ``fem.path.LoadPath``, at the step.

    Returns
    -------
    float
        dy [mm].
    """
    from dolfinx import fem

    from meshes import tags

    P = path.problem
    dofs = fem.locate_dofs_topological(P.V, 1, P.stack.facet_tags.find(tags.TOP))
    X = P.coords[dofs]
    y = X[:, 1] + path.u[2 * dofs + 1]
    return float(y[np.argmax(X[:, 0])] - y[np.argmin(X[:, 0])])


def solve_series(s: Series, model: str, limit: float) -> tuple[list[dict[str, Any]], dict]:
    """The rows of one model's curve and its status (completed, or where and why it stopped).

    Parameters
    ----------
    s
        The series (specimen and w_max).
    model
        The vacuum model.
    limit
        Seconds after which the curve stops (stored up to where it got).

    Returns
    -------
    tuple[list[dict[str, Any]], dict]
        The rows at the checkpoints reached, and the status: completed, stopped (the reason),
        seconds, steps, Newton iterations, points.
    """
    from fem.path import LoadPath
    from fem.settings import ConvergenceError, SolverSettings
    from meshes import Resolution, build_stack

    t0 = time.perf_counter()

    def watch(step: Any) -> None:
        if time.perf_counter() - t0 > limit:
            raise _OutOfTime(f"over {limit:g} s at w = {step.w:.4g} mm")

    stack = build_stack(s.specimen, Resolution(element_length=ELEMENT_LENGTH))
    path = LoadPath(stack, SolverSettings(), loading=loading_of(model), progress=watch)
    rows: list[dict[str, Any]] = []
    status = {"completed": True, "stopped": ""}
    try:
        path.pressurise()
        for w in s.checkpoints():
            path.advance(w, "load")
            rows.append(
                {
                    "n_layers": s.n_layers,
                    "pressure_kPa": s.pressure_kpa,
                    "model": model,
                    "w_mm": w,
                    "F_N": path.F,
                    "top_rise_mm": top_rise(path),
                }
            )
    except (ConvergenceError, _OutOfTime) as err:
        status = {"completed": False, "stopped": str(err).splitlines()[0][:200]}
    status |= {
        "seconds": round(time.perf_counter() - t0, 1),
        "steps": len(path.records),
        "newton_iterations": int(sum(r.iterations for r in path.records)),
        "points": len(rows),
    }
    return rows, status


def run(out: Path, series: Sequence[Series], limit: float, echo: Any = print) -> None:
    """Solve every series under each of its models and write the study into ``out``
    (``vacuum_files.write_study``).

    Parameters
    ----------
    out
        The study's folder.
    series
        The series.
    limit
        Seconds after which a model's curve stops.
    echo
        Prints each curve's status (``print``'s signature).
    """
    from fem.settings import SolverSettings
    from fem.versions import software_versions
    from verify.store.provenance import code_revision, provenance_time

    revision = code_revision()  # the code that solves, read before it does
    rows: list[dict[str, Any]] = []
    runs = []
    for s in series:
        for model in s.models:
            got, status = solve_series(s, model, limit)
            rows += got
            runs.append({"n_layers": s.n_layers, "pressure_kPa": s.pressure_kpa, "model": model})
            runs[-1] |= status
            echo(f"n = {s.n_layers}, p = {s.pressure_kpa:g} kPa, {model}: {status}")
    provenance = {
        "what": "the paper's specimen (paper-n20 with n and p varied) under each vacuum model, "
        "loading only, at common checkpoint deflections",
        "models": [*MODELS, PER_LAYER],
        "specimen": preset("paper-n20").as_dict(),
        "mesh": {"element_length": ELEMENT_LENGTH, "elements_per_layer": 1},
        "settings": SolverSettings().as_dict(),
        "series": [
            {"n_layers": s.n_layers, "pressure_kPa": s.pressure_kpa, "w_max": s.w_max}
            for s in series
        ],
        "software": software_versions(),
        "revision": revision,
        "created": provenance_time(),
    }
    write_study(out, rows, runs, provenance)
    index_if_reference(out)  # in a reference folder: the index lists its new manifest


def main(argv: Sequence[str] | None = None) -> int:
    """The command line: solve the vacuum-model study into ``--out``.

    Parameters
    ----------
    argv
        The command-line arguments; None for ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: 0, or 2 for a limit that is not > 0.
    """
    parser = argparse.ArgumentParser(
        prog="python -m verify.studies.vacuum_study", description=__doc__
    )
    parser.add_argument("--out", required=True, type=Path, help="output folder")
    parser.add_argument(
        "--series-seconds",
        type=float,
        default=200.0,
        help="stop a model's curve after this many seconds (default %(default)g)",
    )
    parser.add_argument("--only", type=int, nargs="*", help="indices into SERIES (default all)")
    args = parser.parse_args(argv)
    if not args.series_seconds > 0:
        print("vacuum_study: error: --series-seconds must be > 0", file=sys.stderr)
        return 2
    chosen = SERIES if not args.only else tuple(SERIES[i] for i in args.only)
    run(args.out, chosen, args.series_seconds)
    return 0


if __name__ == "__main__":
    sys.exit(main())
