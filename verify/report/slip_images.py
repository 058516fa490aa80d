"""The report's slip images, drawn at report time from each case's fields at w_max.

The fields are the stored ``reference/<case>/slip_fields_wmax.csv.gz`` or, for a solved or
cached case, its run's ``fe/fields_stepNNNN.csv`` at the loading's peak. Every case of a study
(``scale_group``: its sweep, else ``Case.study``) is drawn on one scale: |slip| up to the
largest of the study's cases, one x range, the thickness x ``fem.images.EXAGGERATION``, so that
an 8- and a 20-layer case compare by eye. Slip below the study's noise floor (the largest of
its cases' mu p_max / k_T, ``fem.images.noise_floor``) is drawn as "no slip". Per case, into
``cases/<case>/``:

* ``fe-slip_wmax.png``: the stack (reference configuration) coloured by |slip|, over the slip
  along x per interface (``fem.slip_map.slip_map_figure``);
* ``fe-slip_wmax_along_x.png``: s_j(x) of every interface overlaid, the interfaces the model
  predicts to have slipped at that w marked (``fem.slip_map.slip_overlay_figure``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import analytic
from analytic.cantilever import HYPOTHESIS_LABELS
from analytic.configurations import is_cantilever
from fem.fields import read_fields_csv
from fem.images import SlipScale, noise_floor, slip_scale
from fem.slip_map import StackOutline, plot_slip_map, plot_slip_overlay, x_window
from verify.cases.case_file import Case
from verify.store.fe_store import SLIP_FIELDS, has_fe, load_fe, peak_step, run_file
from verify.store.manifest import MANIFEST, check_manifest, write_manifest

MAP = "fe-slip_wmax.png"
OVERLAY = "fe-slip_wmax_along_x.png"
STALE = "fe-*.png"  # the case folder's FE images of an earlier report (copied run images)


@dataclass(frozen=True)
class CaseSlip:
    """A case's per-pair fields at the deflection ``w`` [mm] and their noise floor [mm]."""

    case: Case
    table: Mapping[str, np.ndarray]
    w: float
    floor: float


def read_case_slip(case: Case, folder: Path) -> CaseSlip | None:
    """The case's fields at w_max from its FE folder: the stored ``SLIP_FIELDS`` of a reference
    (at its record's w_max) or the run's fields at the loading's peak; None without either.
    An entry is read only once its manifest vouches for it (``DamagedResult`` otherwise).

    Parameters
    ----------
    case
        The case (its friction and k_T give the noise floor).
    folder
        Its FE folder (``reference/<case>`` or the cache entry, with the run in ``fe/``).

    Returns
    -------
    CaseSlip | None
        The fields, their w and noise floor.
    """
    from fem.output import read_run

    if (folder / SLIP_FIELDS).is_file():
        curve = load_fe(folder, case.name)  # the manifest first: it vouches for what is read
        table = read_fields_csv(folder / SLIP_FIELDS)
        # the fields of the loading's peak: w_max, or a load-controlled case's deflection there
        meta = curve.meta  # its record's, read once with the curve
        w = float(meta["w_max"]) if "w_max" in meta else float(np.max(curve.loading[0]))
    elif (folder / "fe" / "run.json").is_file():
        if has_fe(folder):  # a cache entry: its manifest vouches for its run's files
            load_fe(folder, case.name)
        run = read_run(folder / "fe")
        i = peak_step(run)
        path = run_file(folder / "fe", run, f"fields_step{i:04d}.csv")
        if path is None:
            return None
        table = read_fields_csv(path)
        w = float(run["steps"]["w_mm"][i])
    else:
        return None
    floor = noise_floor(table, case.specimen.friction, case.settings.contact.k_tangent)
    return CaseSlip(case, table, w, floor)


def scale_group(case: Case) -> str:
    """The study a case's images share a scale with: the sweep its case file declares (the
    paper's figure: n_layers holds Fig. 4b's n = 8 .. 20, whose ``study`` strings differ),
    else its ``study``.

    Parameters
    ----------
    case
        The case.

    Returns
    -------
    str
        e.g. "the n_layers sweep", or the case's study.
    """
    return f"the {case.sweep} sweep" if case.sweep else case.study


def study_scales(slips: Sequence[CaseSlip]) -> dict[str, SlipScale]:
    """One scale per study (``scale_group``): the largest |slip| and the largest noise floor
    of its cases.

    Parameters
    ----------
    slips
        The cases' fields.

    Returns
    -------
    dict[str, SlipScale]
        Study -> its scale, the note naming how many of its cases it spans.
    """
    scales = {}
    for group in dict.fromkeys(scale_group(s.case) for s in slips):
        members = [s for s in slips if scale_group(s.case) == group]
        count = f"{len(members)} case{'s' * (len(members) != 1)}"
        scales[group] = SlipScale(
            slip_scale([s.table for s in members]),
            max(s.floor for s in members),
            f"one scale for the {count} of {group}",
        )
    return scales


# a study's stacks share one x range if their lengths differ by at most this factor (the
# overhang sweep, 50 to 90 mm); beyond it (the cantilevers, L_c = 25 n h: 5 to 50 mm) a shared
# range would leave the short stacks a corner of the image, so each case gets its own
SHARED_WINDOW_RATIO = 2.0


def x_windows(slips: Sequence[CaseSlip]) -> dict[str, tuple[float, float]]:
    """The x range [mm] of each case's slip images: its study's longest stack, if the study's
    lengths are within ``SHARED_WINDOW_RATIO`` of each other, else its own.

    Parameters
    ----------
    slips
        The report's cases with fields.

    Returns
    -------
    dict[str, tuple[float, float]]
        Case name -> x range [mm].
    """
    lengths: dict[str, list[float]] = {}
    for s in slips:
        lengths.setdefault(scale_group(s.case), []).append(outline(s.case).length)
    out = {}
    for s in slips:
        group = lengths[scale_group(s.case)]
        own = outline(s.case).length
        shared = max(group) <= SHARED_WINDOW_RATIO * min(group)
        out[s.case.name] = x_window(max(group) if shared else own)
    return out


def predicted_slipped(case: Case, w: float) -> dict[str, tuple[int, ...]]:
    """The interfaces (from the top) the model predicts to have slipped on the loading path
    at the deflection ``w`` [mm], per hypothesis (the paper's clamped one first); {} for a
    model without a slip sequence (a cantilever under a uniform load).

    Parameters
    ----------
    case
        The case (its model: three-point bending or a tip-loaded cantilever).
    w
        The deflection [mm] (of the load point, or of the tip).

    Returns
    -------
    dict[str, tuple[int, ...]]
        Model label -> slipped interfaces, sorted.
    """
    model = case.model
    out: dict[str, tuple[int, ...]] = {}
    if isinstance(model, analytic.Cantilever):
        if model.load != "tip":
            return out
        for hyp in ("simply_supported", "clamped"):
            tip = analytic.tip_slip_sequence(model, hyp)  # type: ignore[arg-type]
            slipped = _union(e.interfaces for e in tip.events if e.deflection <= w)
            out[f"model: {HYPOTHESIS_LABELS[hyp]}"] = slipped
        return out
    for hyp, label in (("clamped", "clamped"), ("simply_supported", "simply supported")):
        seq = analytic.slip_sequence(model, hyp)  # type: ignore[arg-type]
        out[f"model ({label})"] = _union(e.interfaces for e in seq.events if e.deflection <= w)
    return out


def _union(groups: Iterable[tuple[int, ...]]) -> tuple[int, ...]:
    return tuple(sorted({j for g in groups for j in g}))


def outline(case: Case) -> StackOutline:
    """The specimen's outline of a case (a cantilever's x = 0 is its clamp).

    Parameters
    ----------
    case
        The case.

    Returns
    -------
    StackOutline
        Its n, h, L and L_h [mm], and whether it is a cantilever.
    """
    spec = case.specimen
    cantilever = is_cantilever(case.configuration.type)
    return StackOutline(spec.n_layers, spec.thickness, spec.span, spec.overhang, cantilever)


def title_of(slip: CaseSlip) -> str:
    """The images' title: the case, n, p, mu, L_h and w.

    Parameters
    ----------
    slip
        The case's fields.

    Returns
    -------
    str
        One line.
    """
    spec = slip.case.specimen
    return (
        f"{slip.case.name}: n = {spec.n_layers}, p = {spec.pressure * 1e3:g} kPa, "
        f"mu = {spec.friction:g}, L_h = {spec.overhang:g} mm; slip at w = {slip.w:g} mm"
    )


def write_slip_images(
    out: Path,
    cases: Sequence[Case],
    fe_dirs: Mapping[str, Path],
    progress: Callable[[str], None] = print,
) -> list[Path]:
    """Draw every case's slip images into ``<out>/cases/<case>/``, one scale per study.

    A case folder's FE images of an earlier report are removed first; a case without fields
    (failed, or a run without them) gets none. A sealed case folder (``verify.store.manifest``)
    is checked before and sealed again after, with its identity, so that its manifest vouches
    for the images too.

    Parameters
    ----------
    out
        The report folder.
    cases
        The report's cases.
    fe_dirs
        Case name -> its FE folder (``verify.cli.verify.fe_dirs``).
    progress
        Gets a line per case whose fields cannot be read.

    Returns
    -------
    list[Path]
        The images written.
    """
    slips = []
    sealed = {}
    for case in cases:
        folder = out / "cases" / case.name
        if (folder / MANIFEST).is_file():  # DamagedFile naming the file if it is not whole
            sealed[folder] = check_manifest(folder, case.name).identity
        for stale in folder.glob(STALE):
            stale.unlink()
        if case.name not in fe_dirs:
            continue
        try:
            slip = read_case_slip(case, fe_dirs[case.name])
        except (OSError, ValueError, EOFError) as err:
            progress(f"[{case.name}] slip images not drawn: {err}")
            continue
        if slip is not None and folder.is_dir():
            slips.append(slip)
    scales = study_scales(slips)
    windows = x_windows(slips)
    written = []
    for slip in slips:
        folder = out / "cases" / slip.case.name
        group = scale_group(slip.case)
        stack, title = outline(slip.case), title_of(slip)
        scale, xlim = scales[group], windows[slip.case.name]
        written.append(plot_slip_map(slip.table, folder / MAP, stack, scale, title, xlim))
        predicted = predicted_slipped(slip.case, slip.w)
        written.append(
            plot_slip_overlay(slip.table, folder / OVERLAY, stack, scale, title, predicted, xlim)
        )
    for folder, identity in sealed.items():
        write_manifest(folder, identity)
    return written
