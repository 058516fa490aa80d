"""The code revision a result was computed with: the checkout's git HEAD (standard library).

In ``layerjam`` so that ``fem`` (a run's ``run.json``) and ``verify`` (a stored record's
provenance) name the revision alike without one importing the other.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]  # the checkout: analytic/, meshes/, fem/, verify/
PACKAGES = ("analytic", "meshes", "fem", "verify")
UNKNOWN = "unknown"  # not a git checkout (an installed copy), or no git


def code_revision(root: Path = ROOT) -> str:
    """git HEAD of the checkout ``root``, "-dirty" if its packages are modified, or "unknown"."""
    try:
        rev = subprocess.run(
            ["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=True, cwd=root
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", *PACKAGES],
            capture_output=True,
            text=True,
            cwd=root,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return UNKNOWN
    return rev + ("-dirty" if dirty else "")


def short(revision: str) -> str:
    """A revision as printed: 7 hex digits, its "-dirty" kept (``unknown`` as it is)."""
    head, dirty = revision.removesuffix("-dirty"), revision.endswith("-dirty")
    return (head[:7] if head != UNKNOWN else head) + ("-dirty" if dirty else "")


def commits_between(old: str, new: str = "HEAD", root: Path = ROOT) -> int | None:
    """How many commits ``new`` is ahead of ``old`` (None if git cannot tell)."""
    try:
        out = subprocess.run(
            ["git", "rev-list", "--count", f"{old.removesuffix('-dirty')}..{new}"],
            capture_output=True,
            text=True,
            check=True,
            cwd=root,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    return int(out) if out.isdigit() else None


def changed_between(
    old: str, paths: tuple[str, ...], new: str = "HEAD", root: Path = ROOT
) -> bool | None:
    """Whether any of ``paths`` differs between the revisions ``old`` and ``new`` (None if git
    cannot tell)."""
    try:
        done = subprocess.run(
            ["git", "diff", "--quiet", old.removesuffix("-dirty"), new, "--", *paths],
            capture_output=True,
            cwd=root,
        )
    except OSError:
        return None
    return {0: False, 1: True}.get(done.returncode)
