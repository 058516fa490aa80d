"""The report's mesh pictures: the FE mesh of one representative case per configuration.

For three-point bending and for the cantilever, the suite's case with the fewest cells
(``meshes.resolution.estimated_cells``; the first in suite order on a tie) is meshed with
gmsh (seconds) and drawn by ``meshes.plot.mesh_figure``: cells by layer, axes in mm, the
supports and load point, or the clamp and the cantilever's load. The caption names the case and
its element sizes.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from analytic.configurations import is_cantilever
from verify.cases.case_file import Case

from .tables import inline_png

PREFIX = "mesh_"  # the pictures' files in the report folder: mesh_<group>.png
GROUPS = ("three-point", "cantilever")  # a picture each, when the suite has such a case
INTRO = (
    "The FE mesh of the suite's smallest case of each configuration (every case of a "
    "configuration is meshed the same way, with its own lengths and sizes; the [mesh] table "
    "of its case file). The thickness is drawn stretched (the factor on the y axis)."
)


@dataclass(frozen=True)
class MeshPicture:
    """A mesh picture in the report folder and what it shows."""

    file: str  # relative to the report folder
    case: str  # the case whose mesh it is
    configuration: str  # the case's (``analytic.configurations.CONFIGURATIONS``)
    n_layers: int
    element_length: float  # mm, along x away from the refined zones
    fine_length: float  # mm, at the load point and support (the cantilever: root and tip)
    elements_per_layer: int
    order: int
    full_model: bool
    cells: int

    @property
    def caption(self) -> str:
        """What the picture shows: the case, its configuration and its element sizes."""
        ends = "root and tip" if is_cantilever(self.configuration) else "load point and support"
        model = "the full length" if self.full_model else "the half model (x >= 0)"
        return (
            f"Mesh of {self.case} ({self.configuration}, {self.n_layers} layers; {model}): "
            f"element length {self.element_length:g} mm, {self.fine_length:g} mm at the "
            f"{ends}, {self.elements_per_layer} element(s) per layer, "
            f"{'Q2 (9-node)' if self.order == 2 else 'Q1 (4-node)'} quadrilaterals, "
            f"{self.cells} cells."
        )


def group_of(case: Case) -> str:
    """The picture a case may stand for.

    Parameters
    ----------
    case
        A case of the suite.

    Returns
    -------
    str
        ``"cantilever"`` (either load) or ``"three-point"``: one of ``GROUPS``.
    """
    return "cantilever" if is_cantilever(case.configuration.type) else "three-point"


def representatives(cases: Sequence[Case]) -> dict[str, Case]:
    """Each group's (``GROUPS``) case with the fewest estimated cells (the first on a tie).

    Parameters
    ----------
    cases
        The suite's cases, in suite order.

    Returns
    -------
    dict[str, Case]
        Group -> its representative, for the groups the suite has.
    """
    from meshes.resolution import Resolution, estimated_cells

    chosen: dict[str, tuple[float, Case]] = {}
    for case in cases:
        size = estimated_cells(case.specimen, Resolution(**case.mesh))
        group = group_of(case)
        if group not in chosen or size < chosen[group][0]:
            chosen[group] = (size, case)
    return {g: chosen[g][1] for g in GROUPS if g in chosen}


def write_mesh_pictures(out: Path, cases: Sequence[Case]) -> list[MeshPicture]:
    """Mesh each group's representative (``representatives``) and write its picture into
    ``out``; an earlier run's picture of a group the suite lacks is removed.

    Parameters
    ----------
    out
        The report folder.
    cases
        The suite's cases.

    Returns
    -------
    list[MeshPicture]
        The pictures written, in ``GROUPS`` order.
    """
    from mpi4py import MPI

    import meshes
    from meshes.plot import plot_mesh

    chosen = representatives(cases)
    pictures = []
    for group in GROUPS:
        path = out / f"{PREFIX}{group}.png"
        if group not in chosen:
            path.unlink(missing_ok=True)  # no stale picture of an earlier suite
            continue
        case = chosen[group]
        resolution = meshes.Resolution(**case.mesh)
        stack = meshes.build_stack(case.specimen, resolution, comm=MPI.COMM_SELF)
        plot_mesh(stack, path, configuration=case.configuration.type)
        pictures.append(
            MeshPicture(
                file=path.name,
                case=case.name,
                configuration=case.configuration.type,
                n_layers=case.specimen.n_layers,
                element_length=resolution.element_length,
                fine_length=resolution.fine_length,
                elements_per_layer=resolution.elements_per_layer,
                order=resolution.order,
                full_model=resolution.full_model,
                cells=int(stack.mesh.topology.index_map(2).size_local),
            )
        )
    return pictures


def markdown_meshes(pictures: Sequence[MeshPicture], out: Path) -> list[str]:
    """The pictures as Markdown: a link to each PNG and its caption.

    Parameters
    ----------
    pictures
        ``write_mesh_pictures``'s (those no longer on disk are left out).
    out
        The report folder.

    Returns
    -------
    list[str]
        The lines (none without a picture).
    """
    shown = [p for p in pictures if (out / p.file).is_file()]
    if not shown:
        return []
    lines = [INTRO, ""]
    for p in shown:
        lines += [f"![mesh of {p.case}]({p.file})", "", f"*{p.caption}*", ""]
    return lines


def html_meshes(pictures: Sequence[MeshPicture], out: Path) -> list[str]:
    """The pictures inlined (``inline_png``), each with its caption.

    Parameters
    ----------
    pictures
        ``write_mesh_pictures``'s (those no longer on disk are left out).
    out
        The report folder.

    Returns
    -------
    list[str]
        The HTML parts (none without a picture).
    """
    shown = [p for p in pictures if (out / p.file).is_file()]
    if not shown:
        return []
    parts = [f"<p>{html.escape(INTRO)}</p>"]
    for p in shown:
        parts.append(
            f"<figure>{inline_png(out / p.file, f'mesh of {p.case}')}"
            f"<figcaption>{html.escape(p.caption)}</figcaption></figure>"
        )
    return parts
