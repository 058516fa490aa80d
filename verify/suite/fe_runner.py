"""Run a case's FE model: mesh (meshes), load-unload solve (fem), and its curve for comparison.

The only place where ``verify`` drives the FE packages; everything downstream sees an
``FECurve``. Interfaces are renumbered from the mesh's (k = 0 .. n-2 from the bottom) to the
model's (j = 1 .. n-1 from the top): j = n - 1 - k.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from analytic.configurations import CANTILEVER_LOADS, is_cantilever
from verify.cases.case_file import Case
from verify.compare.metrics import FECurve


def slip_onset(
    w: np.ndarray, loading: np.ndarray, slip_fraction: np.ndarray, fraction: float
) -> dict[int, float]:
    """Deflection at which each interface first slips over ``fraction`` of its length between
    load point and support (the case's ``PathSettings.onset_fraction``, whose crossing the
    solver locates).

    ``slip_fraction`` is (steps, n-1) in mesh order (from the bottom); the result is keyed by
    interface from the top. The crossing of ``fraction`` is interpolated linearly between the
    two loading steps that bracket it.

    Parameters
    ----------
    w
        Load-point deflection of every step [mm].
    loading
        True at the loading steps, as ``w``.
    slip_fraction
        Share of each interface's pairs between load point and support that slip, (steps, n-1).
    fraction
        The share that counts as the interface's onset, in (0, 1].

    Returns
    -------
    dict[int, float]
        Interface (1 .. n-1 from the top) -> deflection of its onset [mm]; interfaces that
        never reach ``fraction`` are left out.
    """
    n_int = slip_fraction.shape[1]
    steps = np.flatnonzero(loading)
    onset = {}
    for k in range(n_int):
        frac = slip_fraction[steps, k]
        hit = np.flatnonzero(frac >= fraction)
        if not hit.size:
            continue
        i = hit[0]
        w_on = float(w[steps[i]])
        if i > 0 and frac[i] > frac[i - 1]:
            t = (fraction - frac[i - 1]) / (frac[i] - frac[i - 1])
            w_on = float(w[steps[i - 1]] + t * (w[steps[i]] - w[steps[i - 1]]))
        onset[n_int - k] = w_on
    return onset


def fe_curve(result: Any, onset_fraction: float) -> FECurve:
    """The comparison's view of a ``fem.FEResult``; slip onsets at ``onset_fraction``.

    Parameters
    ----------
    result
        A ``fem.FEResult`` (w [mm], total F [N], phases, slip fractions, energies).
    onset_fraction
        The share of an interface that counts as its slip onset (``slip_onset``).

    Returns
    -------
    FECurve
        w [mm], F [N], the unloading flags, slip onsets [mm] and meta data (steps, Newton
        iterations, cuts, dissipation and energy balance error [N mm], the run's metadata).
    """
    phase = np.asarray(result.phase)
    unloading = phase == "unload"
    loading = phase == "load"
    meta = {
        "steps": int(result.w.size),
        "newton_iterations": int(np.sum(result.iterations)),
        "median_iterations": float(np.median(result.iterations)) if result.iterations.size else 0,
        "cuts": int(np.sum(result.cuts)),
        "dissipation_N_mm": float(result.dissipation[-1]) if result.dissipation.size else 0.0,
        "max_energy_balance_error_N_mm": float(np.max(np.abs(result.energy_balance_error()))),
        **{k: v for k, v in result.metadata.items() if k not in ("specimen", "settings")},
    }
    return FECurve(
        np.asarray(result.w, dtype=float),
        np.asarray(result.F, dtype=float),
        unloading,
        slip_onset(np.asarray(result.w), loading, np.asarray(result.slip_fraction), onset_fraction),
        meta,
    )


def solve_case(case: Case, work: Path, progress: Callable[[str], None] = print) -> FECurve:
    """Mesh and solve ``case`` on this process alone (MPI.COMM_SELF); outputs go to ``work``.

    Writes the FE result (``fem.output.write_result``, with images) into ``work/fe``.

    Parameters
    ----------
    case
        The case: specimen, ``[mesh]`` resolution, settings, path, vacuum model, support,
        configuration (three-point bending or the cantilever, ``fem.cantilever``).
    work
        The case's FE folder.
    progress
        Gets the solver's lines (mesh size, one per step).

    Returns
    -------
    FECurve
        The case's load-unload curve [mm, N], slip onsets at the settings' onset fraction.

    Raises
    ------
    ConvergenceError
        If a step of the path cannot be converged.
    """
    from mpi4py import MPI

    import fem.output
    import fem.path
    import meshes
    from fem.records import FinalSteps
    from fem.vacuum import Loading

    resolution = meshes.Resolution(**case.mesh)
    settings = case.settings  # the [solver] table but the path, checked when it was loaded
    stack = meshes.build_stack(case.specimen, resolution, comm=MPI.COMM_SELF)
    progress(f"[{case.name}] mesh: {stack.mesh.topology.index_map(2).size_local} cells")

    def report(step: Any) -> None:
        q = "" if step.q is None else f"q = {step.q:9.4g} MPa, "  # under load control
        progress(
            f"[{case.name}] {step.phase:>6} step {step.index:4d}: {q}w = {step.w:8.4f} mm, "
            f"F = {step.F:9.4g} N, {step.iterations:2d} its, {step.cuts} cuts"
        )

    def trial(step: Any) -> None:
        progress(
            f"[{case.name}] {step.phase:>6} trial     : w = {step.w:8.4f} mm, "
            f"F = {step.F:9.4g} N, past zero load: re-taken by the zero-load search"
        )

    steps = FinalSteps(report, trial)  # each step once, under its index in curve.csv
    config = case.configuration
    if is_cantilever(config.type):  # clamped at the mesh's x = 0 (fem.cantilever)
        from fem.cantilever import solve_cantilever_cycle

        load = CANTILEVER_LOADS[config.type]
        result = solve_cantilever_cycle(
            stack,
            load,
            w_max=case.w_max if load == "tip" else None,
            q_max=config.q_max,
            settings=settings,
            fields_at=case.field_deflections if load == "tip" else config.field_pressures,
            unload=case.unload,
            loading=Loading.of(case.vacuum),
            increment=config.increment,
            progress=steps,
        )
    else:
        result = fem.path.solve_cycle(
            stack,
            settings,
            w_max=case.w_max,
            progress=steps,
            field_deflections=case.field_deflections,
            unload=case.unload,
            loading=Loading.of(case.vacuum),
            configuration=case.support.configuration(case.specimen),
        )
    steps.finish()
    result.metadata["vacuum"] = case.vacuum.value
    result.metadata["support"] = case.support.as_dict()
    fem.output.write_result(result, work / "fe", images=True)
    return fe_curve(result, settings.path.onset_fraction)
