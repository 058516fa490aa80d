"""Where a result comes from: inputs, software versions, code revision, time."""

from __future__ import annotations

import datetime
import hashlib
import platform
import subprocess
from pathlib import Path
from typing import Any

from .cases import Case

_HERE = Path(__file__).resolve().parent


def software_versions() -> dict[str, str]:
    versions: dict[str, str] = {"python": platform.python_version()}
    for mod in ("numpy", "scipy", "dolfinx", "gmsh", "petsc4py", "ufl", "basix"):
        try:
            versions[mod] = str(__import__(mod).__version__)
        except Exception:  # noqa: BLE001 - absent or without a version: say so
            versions[mod] = "unavailable"
    versions["blas"] = blas_library()
    return versions


def blas_library() -> str:
    """The BLAS this process loaded (its dense kernels set the speed of the LU factorisation).

    Debian's reference BLAS (``blas/libblas.so.3``) makes MUMPS 2x slower than OpenBLAS.
    """
    try:
        maps = Path("/proc/self/maps").read_text().splitlines()
    except OSError:
        return "unknown"
    names = {line.split()[-1] for line in maps if "/" in line}
    libs = sorted(p for p in names if p.rsplit("/", 1)[-1].startswith("lib") and "blas" in p)
    return ", ".join("/".join(Path(p).parts[-2:]) for p in libs) or "unknown"


def code_revision() -> str:
    """git HEAD of the checkout this code runs from, "-dirty" if its packages are modified."""
    try:
        rev = subprocess.run(
            ["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=True, cwd=_HERE
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", "analytic", "meshes", "fem", "verify"],
            capture_output=True,
            text=True,
            cwd=_HERE.parent,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return rev + ("-dirty" if dirty else "")


FE_PACKAGES = ("fem", "meshes")


def fe_code_fingerprint() -> str:
    """Hash of the source of the packages that compute an FE result (``fem``, ``meshes``).

    Part of the FE cache key: the case file states only its own settings, the rest are the
    packages' defaults and algorithms, so a change there must not reuse an old solve.
    """
    h = hashlib.sha256()
    for pkg in FE_PACKAGES:
        for path in sorted((_HERE.parent / pkg).rglob("*.py")):
            h.update(path.relative_to(_HERE.parent).as_posix().encode())
            h.update(path.read_bytes())
    return h.hexdigest()[:8]


def provenance(case: Case) -> dict[str, Any]:
    """Parameters, resolution, solver settings, software versions and code revision."""
    return {
        "case": case.name,
        "study": case.study,
        "claim": case.claim,
        **case.inputs(),
        "software": software_versions(),
        "revision": code_revision(),
        "created": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
    }
