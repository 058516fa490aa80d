"""The software a result was computed with: versions of Python, the numerical stack and BLAS.

Imports only the standard library at module level; each package is imported when asked for
and reported as "unavailable" when it is absent, so any part of layerjam (``verify`` records,
``fem`` run records, benchmarks) can call it.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import platform
from pathlib import Path

UNAVAILABLE = "unavailable"
# imported one by one; each reports its ``__version__``
PACKAGES = (
    "numpy",
    "scipy",
    "dolfinx",
    "ufl",
    "basix",
    "petsc4py",
    "gmsh",
    "mpi4py",
)


# import name -> distribution name, where they differ (Debian's python3-dolfinx is
# "fenics-dolfinx"), for reading a version from the installed metadata
DISTRIBUTIONS = {"dolfinx": "fenics-dolfinx", "ufl": "fenics-ufl", "basix": "fenics-basix"}


def installed_version(name: str) -> str:
    """A package's version from its installed metadata, without importing it (DOLFINx takes
    seconds to import), else from ``__version__`` (gmsh has no metadata), else "unavailable"."""
    try:
        return importlib.metadata.version(DISTRIBUTIONS.get(name, name))
    except importlib.metadata.PackageNotFoundError:
        return _version_of(name)


def software_versions() -> dict[str, str]:
    """Versions by name: python, the packages above, PETSc itself, the platform and BLAS."""
    versions: dict[str, str] = {"python": platform.python_version()}
    for name in PACKAGES:
        versions[name] = _version_of(name)
    versions["petsc"] = petsc_version()
    versions["platform"] = platform.platform()
    versions["blas"] = blas_library()
    return versions


def _version_of(name: str) -> str:
    try:
        return str(importlib.import_module(name).__version__)
    except Exception:  # noqa: BLE001 - absent, broken or without a version: say so
        return UNAVAILABLE


def petsc_version() -> str:
    """The PETSc library's version (petsc4py's own may differ), e.g. "3.18.5"."""
    try:
        from petsc4py import PETSc

        return ".".join(str(v) for v in PETSc.Sys.getVersion())
    except Exception:  # noqa: BLE001 - absent or not initialisable: say so
        return UNAVAILABLE


def blas_library() -> str:
    """The BLAS libraries this process has loaded (from ``/proc/self/maps``), or "unknown".

    Their dense kernels set the speed of the sparse LU factorisation.
    """
    try:
        maps = Path("/proc/self/maps").read_text().splitlines()
    except OSError:
        return "unknown"
    names = {line.split()[-1] for line in maps if "/" in line}
    libs = sorted(p for p in names if p.rsplit("/", 1)[-1].startswith("lib") and "blas" in p)
    return ", ".join("/".join(Path(p).parts[-2:]) for p in libs) or "unknown"
