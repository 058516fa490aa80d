"""Numpy-style docstrings on the public API: every public function or method of the modules
listed here that takes more than two parameters (``self`` / ``cls`` not counted) or returns
something has a ``Parameters``, ``Returns`` or ``Yields`` section; so does a class whose own
``__init__`` takes more than two (in the class docstring, numpy style, or in ``__init__``'s).

The API walked: the names that ``analytic``, ``meshes`` and ``fem`` export (``__all__``; an
exported module, such as ``meshes.tags``, with its public functions), and the public names
defined in the listed modules of verify's sub-packages. Dataclass fields are documented where
they are declared, so a dataclass's generated ``__init__`` is not checked; properties are not
checked either. ``PLAIN`` names the few whose meaning is plain from name, signature and a
one-line docstring (they must have that line).
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import re
import types
from collections.abc import Callable, Iterator
from typing import Any

import pytest

PACKAGES = ("analytic", "meshes", "fem")

# The modules whose exported names are documented, by package.
DOCUMENTED = {
    "analytic": (
        "analytic.cantilever",
        "analytic.closed_form",
        "analytic.curve",
        "analytic.design",
        "analytic.identify",
        "analytic.scaling",
        "analytic.slip",
        "analytic.specimen",
        "analytic.uncertainty",
    ),
    "meshes": (
        "meshes.interfaces",
        "meshes.io",
        "meshes.plot",
        "meshes.resolution",
        "meshes.stack",
        "meshes.summary",
        "meshes.tags",
    ),
    "fem": (
        "fem.cantilever",
        "fem.configuration",
        "fem.contact",
        "fem.laws",
        "fem.load_control",
        "fem.path",
        "fem.penalty",
        "fem.problem",
        "fem.records",
        "fem.result",
        "fem.rollers",
        "fem.settings",
        "fem.surface_load",
        "fem.vacuum",
    ),
}
# Exported from a module this check leaves out (``fem.output``: ``write_result``).
NOT_DOCUMENTED = ("fem.output",)

# verify: the modules of the sub-packages whose public names are documented.
VERIFY_MODULES = (
    "verify.cases.case_file",
    "verify.compare.metrics",
    "verify.suite.run",
    "verify.report.report_manifest",
    "verify.suite.fe_runner",
    "verify.measured.curve",
    "verify.measured.comparison_file",
    "verify.measured.engine",
    "verify.measured.fe_refine",
    "verify.measured.magnitude",
    "verify.measured.runs",
    "verify.measured.work",
    "verify.store.fe_store",
    "verify.store.manifest",
    "verify.store.reference_index",
    "verify.store.records",
    "verify.store.provenance",
    "verify.store.io",
    "verify.store.integrity",
    "verify.store.format",
    "verify.store.plots",
    "verify.store.case_figure",
    "verify.store.study_folder",
    "verify.report.page",
    "verify.report.overview",
    "verify.report.findings",
    "verify.report.strategies",
    "verify.report.vacuum",
    "verify.report.rollers",
    "verify.report.measured",
    "verify.report.cantilever",
    "verify.report.tables",
    "verify.report.results_page",
    "verify.report.verdict",
    "verify.report.revisions",
    "verify.report.first_screen",
    "verify.report.legend",
    "verify.report.overview_figure",
    "verify.report.slip_images",
    "verify.report.mesh_pictures",
    "verify.studies.sweeps",
    "verify.studies.roller_study",
    "verify.studies.roller_files",
    "verify.studies.vacuum_study",
    "verify.studies.vacuum_files",
    "verify.studies.study_files",
    "verify.cli.guards",
)

# Plain from name, signature and one line (``module:qualname``).
PLAIN = frozenset(
    {
        "analytic.specimen:Specimen.with_",
        "analytic.specimen:Specimen.as_dict",
        "analytic.design:DesignPoint.as_dict",
        "analytic.identify:Identification.summary",
        "analytic.uncertainty:Scatter.text",
        "meshes.tags:layer",
        "meshes.tags:interface_lower",
        "meshes.tags:interface_upper",
        "meshes.tags:name",
        "fem.settings:SolverSettings.from_flat",
        "fem.settings:SolverSettings.with_",
        "fem.settings:SolverSettings.flat",
        "fem.settings:SolverSettings.as_dict",
    }
)

SECTION = re.compile(r"^(Parameters|Returns|Yields)\n-{3,}$", re.MULTILINE)


def has_section(obj: Any) -> bool:
    """Whether the docstring of ``obj`` has a numpy-style Parameters / Returns / Yields section."""
    return bool(SECTION.search(inspect.getdoc(obj) or ""))


def parameter_count(function: Callable[..., Any]) -> int:
    """Parameters of ``function`` but ``self`` and ``cls``."""
    names = inspect.signature(function).parameters
    return sum(1 for name in names if name not in ("self", "cls"))


def returns_something(function: Callable[..., Any]) -> bool:
    """Whether the return annotation is anything but None (none at all counts as something)."""
    annotation = inspect.signature(function).return_annotation
    return annotation not in (None, "None")


def needs_section(function: Callable[..., Any]) -> bool:
    return parameter_count(function) > 2 or returns_something(function)


def methods(cls: type) -> Iterator[tuple[str, Callable[..., Any]]]:
    """The public methods ``cls`` defines itself (static and class methods too; no properties)."""
    for name, value in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(value, staticmethod | classmethod):
            value = value.__func__
        if inspect.isfunction(value):
            yield name, value


def members(module_name: str, obj: Any, name: str) -> Iterator[tuple[str, Any, bool]]:
    """(``module:qualname``, object, whether it needs a section) of a public object."""
    where = f"{module_name}:{name}"
    if inspect.ismodule(obj):
        for key, value in vars(obj).items():
            if not key.startswith("_") and inspect.isfunction(value):
                if value.__module__ == obj.__name__:
                    yield from members(obj.__name__, value, key)
    elif inspect.isclass(obj):
        init = vars(obj).get("__init__")
        if init is not None and not dataclasses.is_dataclass(obj) and inspect.isfunction(init):
            # numpy style: the constructor's parameters in the class docstring
            documented = obj if has_section(obj) else init
            yield where, documented, parameter_count(init) > 2
        for key, method in methods(obj):
            yield f"{where}.{key}", method, needs_section(method)
    elif inspect.isfunction(obj):
        yield where, obj, needs_section(inspect.unwrap(obj))


def source_module(obj: Any) -> str:
    return obj.__name__ if inspect.ismodule(obj) else obj.__module__


def exported(package: str) -> Iterator[tuple[str, Any]]:
    """(defining module, object) of every name ``package`` exports."""
    module = importlib.import_module(package)
    for name in module.__all__:
        obj = getattr(module, name)
        if inspect.isfunction(obj) or inspect.isclass(obj) or inspect.ismodule(obj):
            yield name, obj


def public_api() -> Iterator[tuple[str, Any, bool]]:
    for package in PACKAGES:
        for name, obj in exported(package):
            module = source_module(obj)
            if module in NOT_DOCUMENTED:
                continue
            yield from members(module, obj, name.rsplit(".", 1)[-1])
    for module_name in VERIFY_MODULES:
        module = importlib.import_module(module_name)
        for name, obj in vars(module).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != module_name:
                continue
            if inspect.isfunction(obj) or inspect.isclass(obj):
                yield from members(module_name, obj, name)


def missing_sections(api: Iterator[tuple[str, Any, bool]]) -> list[str]:
    """The names that need a section and have none (a PLAIN one needs its one line)."""
    missing = []
    for where, obj, needed in api:
        if where in PLAIN:
            if not (inspect.getdoc(obj) or "").strip():
                missing.append(f"{where} (plain, but no docstring)")
        elif needed and not has_section(obj):
            missing.append(where)
    return missing


@pytest.mark.parametrize("package", PACKAGES)
def test_exports_come_from_the_listed_modules(package: str) -> None:
    """A new exported module must be listed here (documented or left out by name)."""
    allowed = set(DOCUMENTED[package]) | set(NOT_DOCUMENTED)
    unlisted = {source_module(obj) for _, obj in exported(package)} - allowed
    assert not unlisted, f"{package} exports names from modules not listed here: {unlisted}"


def test_public_api_has_numpy_sections() -> None:
    api = list(public_api())
    assert len(api) > 150  # the walk reaches the API (not an empty list by mistake)
    missing = missing_sections(iter(api))
    assert not missing, "no Parameters/Returns section:\n  " + "\n  ".join(missing)


def test_plain_names_exist() -> None:
    """Every PLAIN entry names a member of the API walked (no stale exemption)."""
    walked = {where for where, _, _ in public_api()}
    assert PLAIN <= walked, sorted(PLAIN - walked)


def _planted_module() -> types.ModuleType:
    """A module as a helper might add to it: documented and undocumented functions."""
    source = '''
def scale(spec, w_max, hypothesis="clamped"):
    """Three parameters, a one-line docstring: needs a section."""

def load(w) -> float:
    """Returns a value, a one-line docstring: needs a section."""

def write(path, text) -> None:
    """Two parameters, returns None: one line is enough."""

def peak(spec, w_max, hypothesis="clamped") -> float:
    """The peak load.

    Parameters
    ----------
    spec
        The specimen.
    w_max
        Peak deflection [mm].
    hypothesis
        The model.

    Returns
    -------
    float
        Load [N].
    """

class Solver:
    """No section."""

    def __init__(self, stack, settings, loading):
        pass

    def step(self, u, state, tangent) -> None:
        """Three parameters besides self."""

    def size(self) -> int:
        """Returns a value."""
'''
    module = types.ModuleType("planted")
    exec(compile(source, "planted", "exec"), module.__dict__)
    for value in vars(module).values():
        if inspect.isfunction(value) or inspect.isclass(value):
            value.__module__ = "planted"
    return module


def test_check_finds_a_planted_undocumented_function() -> None:
    module = _planted_module()
    api = [
        member
        for name, obj in vars(module).items()
        if not name.startswith("_") and getattr(obj, "__module__", None) == "planted"
        for member in members("planted", obj, name)
    ]
    assert sorted(missing_sections(iter(api))) == [
        "planted:Solver",
        "planted:Solver.size",
        "planted:Solver.step",
        "planted:load",
        "planted:scale",
    ]
