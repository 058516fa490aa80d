"""The gmsh side: a context that initialises gmsh, and the stack's geometry, tags and mesh.

Layers are separate bodies: every layer has its own points, lines and surface (nothing is
fragmented or shared across an interface), so each interface has two coincident sets of nodes.
Every layer is cut at the same x breakpoints (``grading.x_segments``) into transfinite
rectangles with the same curve divisions, so the two sides' nodes coincide one to one.
Built with the built-in (geo) kernel and the camelCase API of gmsh 4.8, which newer gmsh keeps.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import gmsh

from analytic.specimen import Specimen
from meshes import tags
from meshes.grading import Segment, x_segments
from meshes.resolution import Resolution


@contextmanager
def gmsh_context(model_name: str = "layerjam") -> Iterator[None]:
    """Initialise gmsh (quiet, one thread) with a fresh model; finalise it on exit.

    If gmsh is already initialised (detectable in gmsh >= 4.9 only), the caller's gmsh state is
    kept: a new model is added and removed again on exit.
    """
    owned = not (hasattr(gmsh, "isInitialized") and gmsh.isInitialized())
    if owned:
        with _fltk_home(), _sigint_kept():
            _fltk_preferences_unread()
            gmsh.initialize([], False)  # False: no ~/.gmshrc, ~/.gmsh-options read or written
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.option.setNumber("Geometry.AutoCoherence", 0)
        gmsh.model.add(model_name)
        yield
    finally:
        if owned:
            gmsh.finalize()
        else:
            gmsh.model.remove()


@contextmanager
def _sigint_kept() -> Iterator[None]:
    """Keep Python's Ctrl-C handler: gmsh >= 4.9's ``initialize`` sets SIGINT to its default
    action (``interruptible``), which would kill the process instead of raising
    KeyboardInterrupt (the command's one line and exit 130)."""
    import signal
    import threading

    main = threading.current_thread() is threading.main_thread()
    handler = signal.getsignal(signal.SIGINT) if main else None
    try:
        yield
    finally:
        if main and handler is not None:
            signal.signal(signal.SIGINT, handler)


# FLTK 1.3's ``Fl::option`` state (libfltk.so.1.3, Debian's gmsh links it): the flag "read the
# preferences already" and the options, with the values FLTK gives them without preferences
FLTK_LIBRARY = "libfltk.so.1.3"
FLTK_OPTIONS_READ = "_ZN2Fl13options_read_E"  # static unsigned char Fl::options_read_
FLTK_OPTIONS = "_ZN2Fl8options_E"  # static unsigned char Fl::options_[OPTION_LAST]
# ArrowFocus 0, VisibleFocus 1, DNDText 1, ShowTooltips 1, FNFCUsesGTK 1 (Fl.cxx's defaults)
FLTK_DEFAULTS = (0, 1, 1, 1, 1)


def _fltk_preferences_unread() -> bool:
    """Tell FLTK its options are read, so that it neither reads nor rewrites its preferences.

    gmsh's initialisation sets General.Tooltips through ``Fl::option``, whose first call opens
    the system and the user preferences (``/etc/fltk/fltk.org/fltk.prefs``,
    ``$HOME/.fltk/fltk.org/fltk.prefs``) and, as opening the "options" group marks them changed,
    writes both back: /etc/fltk whenever the process may (as root), at a path fixed in FLTK's
    code. Setting FLTK's ``Fl::options_read_`` (and ``Fl::options_`` to FLTK's own defaults)
    before gmsh starts skips that read and its write; the options are FLTK's defaults, as with
    no preferences, which a mesher without a window never uses. Done only in the FLTK this
    process has loaded (``/proc/self/maps``) and if its symbols are exported (a gmsh built with
    FLTK inside: nothing is done, ``_fltk_home`` keeps the user's file).

    Returns
    -------
    bool
        Whether FLTK's flag was set.
    """
    import ctypes

    try:
        maps = Path("/proc/self/maps").read_text()
    except OSError:
        return False
    loaded = {line.split()[-1] for line in maps.splitlines() if line.endswith(FLTK_LIBRARY)}
    if len(loaded) != 1:
        return False
    try:
        fltk = ctypes.CDLL(loaded.pop())  # the loaded copy (same file: same handle)
        read = ctypes.c_ubyte.in_dll(fltk, FLTK_OPTIONS_READ)
        options = (ctypes.c_ubyte * len(FLTK_DEFAULTS)).in_dll(fltk, FLTK_OPTIONS)
    except (OSError, ValueError):
        return False
    if not read.value:
        options[:] = list(FLTK_DEFAULTS)
        read.value = 1
    return True


@contextmanager
def _fltk_home() -> Iterator[None]:
    """HOME pointed at a throw-away folder while gmsh initialises (for an FLTK whose
    preferences ``_fltk_preferences_unread`` cannot skip).

    gmsh's ``InitOptions`` sets General.Tooltips through FLTK's ``Fl::option``, which reads
    and rewrites FLTK's preferences, ``$HOME/.fltk/fltk.org/fltk.prefs`` (and
    ``/etc/fltk/fltk.org/fltk.prefs`` where the process may write there: as root), whatever
    gmsh's options say (``readConfigFiles=False``, General.SaveOptions and
    General.ConfigFiles concern gmsh's own files only). FLTK reads HOME when it is called, so
    the user's file goes to a folder removed right after; the system one under /etc has a fixed
    path that no option or variable moves (``_fltk_preferences_unread`` skips its write).
    """
    saved = os.environ.get("HOME")
    with tempfile.TemporaryDirectory(prefix="layerjam-gmsh-home-") as home:
        os.environ["HOME"] = home
        try:
            yield
        finally:
            if saved is None:
                os.environ.pop("HOME", None)
            else:
                os.environ["HOME"] = saved


@dataclass
class _Layer:
    """gmsh tags of one layer: points and lines along its bottom and top, verticals, surfaces."""

    bottom_points: list[int] = field(default_factory=list)
    top_points: list[int] = field(default_factory=list)
    bottom_lines: list[int] = field(default_factory=list)
    top_lines: list[int] = field(default_factory=list)
    verticals: list[int] = field(default_factory=list)
    surfaces: list[int] = field(default_factory=list)


def build_model(specimen: Specimen, resolution: Resolution) -> None:
    """Create geometry, physical groups and the mesh of the stack in the current gmsh model."""
    segments = x_segments(specimen, resolution)
    h = specimen.thickness
    layers = [
        _add_layer(segments, k * h, (k + 1) * h, resolution.elements_per_layer)
        for k in range(specimen.n_layers)
    ]
    gmsh.model.geo.synchronize()
    _add_physical_groups(layers, segments, specimen, resolution)
    _generate(resolution.order)


def _add_layer(segments: tuple[Segment, ...], y0: float, y1: float, n_thick: int) -> _Layer:
    geo = gmsh.model.geo
    xs = [s.x0 for s in segments] + [segments[-1].x1]
    layer = _Layer()
    layer.bottom_points = [geo.addPoint(x, y0, 0.0) for x in xs]
    layer.top_points = [geo.addPoint(x, y1, 0.0) for x in xs]
    for j, s in enumerate(segments):
        for points, lines in (
            (layer.bottom_points, layer.bottom_lines),
            (layer.top_points, layer.top_lines),
        ):
            line = geo.addLine(points[j], points[j + 1])
            geo.mesh.setTransfiniteCurve(line, s.n_elements + 1, "Progression", s.coef)
            lines.append(line)
    for bottom, top in zip(layer.bottom_points, layer.top_points, strict=True):
        line = geo.addLine(bottom, top)
        geo.mesh.setTransfiniteCurve(line, n_thick + 1)
        layer.verticals.append(line)
    for j in range(len(segments)):
        loop = geo.addCurveLoop(
            [
                layer.bottom_lines[j],
                layer.verticals[j + 1],
                -layer.top_lines[j],
                -layer.verticals[j],
            ]
        )
        surface = geo.addPlaneSurface([loop])
        geo.mesh.setTransfiniteSurface(surface)
        geo.mesh.setRecombine(2, surface)
        layer.surfaces.append(surface)
    return layer


def _add_physical_groups(
    layers: list[_Layer], segments: tuple[Segment, ...], specimen: Specimen, res: Resolution
) -> None:
    xs = [s.x0 for s in segments] + [segments[-1].x1]
    n = len(layers)
    for k, layer in enumerate(layers):
        _group(2, layer.surfaces, tags.layer(k))
    for k in range(n - 1):
        _group(1, layers[k].top_lines, tags.interface_lower(k))
        _group(1, layers[k + 1].bottom_lines, tags.interface_upper(k))
    _group(1, layers[-1].top_lines, tags.TOP)
    _group(1, layers[0].bottom_lines, tags.BOTTOM)
    free_ends = [layer.verticals[-1] for layer in layers]
    if res.full_model:
        free_ends += [layer.verticals[0] for layer in layers]
    else:
        _group(1, [layer.verticals[0] for layer in layers], tags.SYMMETRY)
    _group(1, free_ends, tags.FREE_END)
    support = 0.5 * specimen.span
    supports = [p for x, p in zip(xs, layers[0].bottom_points, strict=True) if abs(x) == support]
    _group(0, supports, tags.SUPPORT)
    _group(0, [p for x, p in zip(xs, layers[-1].top_points, strict=True) if x == 0.0], tags.LOAD)


def _group(dim: int, entities: list[int], tag: int) -> None:
    gmsh.model.addPhysicalGroup(dim, entities, tag)
    gmsh.model.setPhysicalName(dim, tag, tags.name(tag))


def _generate(order: int) -> None:
    gmsh.option.setNumber("Mesh.SecondOrderIncomplete", 0)
    gmsh.option.setNumber("Mesh.RecombineAll", 1)
    gmsh.model.mesh.generate(2)
    if order > 1:
        gmsh.model.mesh.setOrder(order)
