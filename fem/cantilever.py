"""The cantilever: the stack clamped at one end, loaded at the tip or by a pressure on top.

The three-point half model's mesh with its symmetry edge x = 0 as the clamp (every layer's
root held) and no support; the tip load drives the top layer's tip node, the distributed load
is a follower pressure on the top face under load control (``fem.load_control``). The choices,
their reasons and the lengths and pressures for a small-rotation test: docs/cantilever.md.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from mpi4py import MPI

from analytic.specimen import Specimen
from fem.configuration import BoundaryDofs, nearest_node
from fem.records import Step
from fem.settings import DEFAULT_SETTINGS, SolverSettings
from fem.surface_load import SurfaceLoad
from fem.vacuum import DEFAULT_LOADING, Loading

if TYPE_CHECKING:
    from fem.result import FEResult

CANTILEVER_LOADS = ("tip", "distributed")


@dataclass(frozen=True)
class Cantilever:
    """The stack clamped at x = 0 and loaded at its tip x = L_c = L/2 + L_h, per unit width.

    u_x = u_y = 0 on the edge x = 0 of every layer (the clamp). ``load="tip"``: u_y = -w at
    the top layer's tip node (L_c, n h), the reported load F = reaction x b;
    ``load="distributed"``: a follower pressure on the top face (``surface_load``), stepped by
    a load-controlled path, w the tip node's deflection. Slip fractions count every pair
    but the clamp's (the whole length is loaded).
    """

    specimen: Specimen
    load: str = "tip"

    def __post_init__(self) -> None:
        if self.load not in CANTILEVER_LOADS:
            raise ValueError(
                f"cantilever load must be one of {', '.join(CANTILEVER_LOADS)}, got {self.load!r}"
            )

    @property
    def name(self) -> str:
        return f"cantilever_{self.load}"

    @property
    def length(self) -> float:
        """L_c = L/2 + L_h: the mesh's length from the clamp to the tip [mm]."""
        return 0.5 * self.specimen.span + self.specimen.overhang

    @property
    def tip_point(self) -> tuple[float, float]:
        """The top layer's node at the tip, (L_c, n h): driven, or watched for w."""
        return (self.length, self.specimen.n_layers * self.specimen.thickness)

    @property
    def force_scale(self) -> float:
        return self.specimen.width  # the whole cantilever per unit width -> the whole width

    @property
    def surface_load(self) -> SurfaceLoad | None:
        """The distributed load's pressure on the top face (None for the tip load)."""
        return SurfaceLoad() if self.load == "distributed" else None

    def boundary_dofs(self, V: Any, coords: np.ndarray, facet_tags: Any) -> BoundaryDofs:
        """The held dofs (the clamp) and the driven one (the tip node's u_y; none under the
        distributed load).

        Parameters
        ----------
        V
            The displacement function space (vector Lagrange on the stack mesh).
        coords
            Its dof coordinates [mm], (num_nodes, 2).
        facet_tags
            The stack mesh's facet tags (``meshes.tags``).

        Returns
        -------
        BoundaryDofs
            Held: u_x and u_y of every node on x = 0; driven: the tip node's u_y (``load="tip"``)
            or None.

        Raises
        ------
        ValueError
            If no node lies at the tip point (L_c, n h).
        """
        held = clamp_dofs(V, facet_tags).astype(np.int32)
        if self.load != "tip":
            return BoundaryDofs(held, None)
        return BoundaryDofs(held, self.tip_dof(coords))

    def tip_dof(self, coords: np.ndarray) -> int:
        """The u_y dof of the tip node (L_c, n h).

        Parameters
        ----------
        coords
            The dof coordinates [mm], (num_nodes, 2).

        Returns
        -------
        int
            2 i + 1 for the tip node i.

        Raises
        ------
        ValueError
            If no node lies at the tip point.
        """
        tol = 1e-6 * self.specimen.thickness
        return 2 * nearest_node(coords, self.tip_point, tol) + 1

    def span_mask(self, x: np.ndarray) -> np.ndarray:
        """The pairs that count for an interface's slip fraction: all but the clamp's.

        The clamp holds both nodes of a pair at x = 0: they cannot move relative to each
        other, so their stick/slip status says nothing of the interface.

        Parameters
        ----------
        x
            Reference abscissae of the pairs [mm].

        Returns
        -------
        np.ndarray
            True where 0 < x <= L_c.
        """
        tol = 1e-9 * self.length
        return (x > tol) & (x <= self.length + tol)

    def fixture_contact(self, V: Any, coords: np.ndarray, facet_tags: Any, degree: int) -> None:
        """None: the clamp holds dofs.

        Parameters
        ----------
        V
            The displacement function space (vector Lagrange on the stack mesh).
        coords
            Its dof coordinates [mm], (num_nodes, 2).
        facet_tags
            The stack mesh's facet tags (``meshes.tags``).
        degree
            The space's degree.
        """
        return None

    def loading_nose(self, V: Any, coords: np.ndarray, facet_tags: Any, degree: int) -> None:
        """None: the tip load is the driven node (or the surface load).

        Parameters
        ----------
        V
            The displacement function space (vector Lagrange on the stack mesh).
        coords
            Its dof coordinates [mm], (num_nodes, 2).
        facet_tags
            The stack mesh's facet tags (``meshes.tags``).
        degree
            The space's degree.
        """
        return None


def clamp_dofs(V: Any, facet_tags: Any) -> np.ndarray:
    """Both dofs (u_x, u_y) of every node on the edge x = 0 of every layer (int64)."""
    from dolfinx import fem

    from meshes import tags

    nodes = np.asarray(
        fem.locate_dofs_topological(V, 1, facet_tags.find(tags.SYMMETRY)), dtype=np.int64
    )
    return np.sort(np.concatenate([2 * nodes, 2 * nodes + 1]))


def solve_cantilever_cycle(
    stack: Any,
    load: str = "tip",
    w_max: float | None = None,
    q_max: float | None = None,
    settings: SolverSettings = DEFAULT_SETTINGS,
    fields_at: Sequence[float] = (),
    unload: bool = True,
    friction: float | None = None,
    pressure: float | None = None,
    loading: Loading = DEFAULT_LOADING,
    keep_every: int = 0,
    increment: float | None = None,
    progress: Callable[[Step], None] | None = None,
    lu_comm: MPI.Comm = MPI.COMM_SELF,
) -> FEResult:
    """Vacuum, load, unload of the stack as a cantilever (``Cantilever``).

    Parameters
    ----------
    stack
        The ``meshes.StackMesh`` of the specimen (its length L/2 + L_h is the cantilever's).
    load
        ``"tip"``: the tip node driven down to ``w_max`` and back to zero load
        (``fem.path.solve_cycle``); ``"distributed"``: the top face's pressure up to ``q_max``
        and back to 0 (``fem.load_control.solve_pressure_cycle``).
    w_max
        The largest tip deflection [mm] (``load="tip"``, required there).
    q_max
        The largest pressure on the top face [MPa] (``load="distributed"``, required there).
    settings
        Contact law, Newton and path settings.
    fields_at
        Loading deflections [mm] (tip) or pressures [MPa] (distributed) at which the fields
        and the displacement are kept (also at the peak and at the end).
    unload
        Unload after the peak (False: stop there).
    friction, pressure
        Override the specimen's friction coefficient and vacuum pressure [MPa].
    loading
        The vacuum model (``fem.vacuum.Loading``).
    keep_every
        k > 0: also keep fields and displacement at every k-th converged step.
    increment
        The distributed load's first and largest pressure increment [MPa] (None: q_max / 20;
        the tip load's increments are the path settings').
    progress
        Called with each accepted ``fem.records.Step`` (None: silent).
    lu_comm
        The ranks that share each LU, every one of them calling this with the same arguments
        (one process by default; ``mpirun -n N layerjam solve``).

    Returns
    -------
    FEResult
        The converged path: w the tip's deflection [mm], F the tip load or the pressure's
        resultant q L_c b [N]; metadata with ``configuration`` and ``load``.

    Raises
    ------
    ValueError
        For an unknown load, or without the peak (``w_max`` or ``q_max``) it needs.
    ConvergenceError
        If a step cannot be converged.
    """
    config = Cantilever(stack.specimen, load)
    meta = {"configuration": config.name, "load": load, "length": config.length}
    if load == "tip":
        from fem.path import solve_cycle

        if w_max is None:
            raise ValueError("a tip-loaded cantilever needs w_max [mm]")
        result = solve_cycle(
            stack,
            settings,
            w_max,
            progress=progress,
            field_deflections=fields_at,
            unload=unload,
            friction=friction,
            pressure=pressure,
            loading=loading,
            keep_every=keep_every,
            configuration=config,
            lu_comm=lu_comm,
        )
    else:
        from fem.load_control import solve_pressure_cycle

        surface = config.surface_load
        assert surface is not None  # (load="distributed")
        if q_max is None:
            raise ValueError("a cantilever under a distributed load needs q_max [MPa]")
        result = solve_pressure_cycle(
            stack,
            config,
            surface,
            config.tip_point,
            q_max,
            settings,
            increment=increment,
            field_loads=fields_at,
            unload=unload,
            friction=friction,
            pressure=pressure,
            loading=loading,
            keep_every=keep_every,
            progress=progress,
            lu_comm=lu_comm,
        )
    result.metadata.update(meta)
    return result
