"""meshes/__init__ imports lazily: the pure-Python parts load without DOLFINx, gmsh or PETSc."""

from __future__ import annotations

import ast
import importlib
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import meshes

REPO = Path(__file__).resolve().parents[2]
HEAVY = ("dolfinx", "gmsh", "petsc4py", "mpi4py", "ufl", "basix")

SCRIPT = textwrap.dedent(
    """
    import json, sys

    import meshes.grading, meshes.resolution, meshes.summary, meshes.tags
    from meshes import MeshError, Resolution, tags
    from meshes.summary import format_summary
    from analytic.specimen import Specimen

    heavy = {heavy!r}
    res = Resolution(element_length=2.0)
    nodes = meshes.grading.x_nodes(Specimen(), res)
    summary = {{
        "layers": 2, "order": 2, "cells": 4, "nodes": 45, "dofs_vector_q2": 90,
        "elements_along_x": 2, "element_length_min": 1.0, "element_length_max": 1.0,
        "cells_per_tag": {{"layer_0": 2, "layer_1": 2}}, "facets_per_tag": {{"top": 2}},
    }}
    text = format_summary(summary)
    pure = {{
        "loaded": sorted(m for m in heavy if m in sys.modules),
        "names": [tags.name(tags.layer(3)), type(MeshError("x")).__name__, len(nodes) > 2],
        "summary": text.splitlines()[2],
    }}
    from meshes import build_stack

    stack = build_stack(Specimen(n_layers=2, span=4.0, overhang=0.0), res)
    print("RESULT " + json.dumps({{
        "pure": pure,
        "cells": stack.mesh.topology.index_map(2).size_global,
        "loaded_after_build": sorted(m for m in heavy if m in sys.modules),
    }}))
    """
)


def test_pure_modules_import_without_dolfinx_gmsh_petsc(tmp_path: Path) -> None:
    """tags, resolution, grading and format_summary: none of DOLFINx, gmsh, PETSc, MPI, UFL.

    The same process then imports ``build_stack`` through the package and meshes a stack, which
    loads them (so the check above would see them).
    """
    script = tmp_path / "pure.py"
    script.write_text(SCRIPT.format(heavy=HEAVY))
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    done = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, env=env, timeout=120
    )
    assert done.returncode == 0, done.stderr[-3000:]
    line = next(x for x in done.stdout.splitlines() if x.startswith("RESULT "))
    result = json.loads(line[len("RESULT ") :])
    assert result["pure"]["loaded"] == []
    assert result["pure"]["names"] == ["layer_3", "MeshError", True]
    assert result["pure"]["summary"] == "cells: layer (each of 2) 2"
    assert result["cells"] > 0
    assert {"dolfinx", "gmsh", "petsc4py"} <= set(result["loaded_after_build"])


@pytest.mark.parametrize("name", meshes.__all__)
def test_every_public_name_is_its_submodules_object(name: str) -> None:
    source = importlib.import_module(meshes._SOURCES[name])
    expected = source if source.__name__ == f"meshes.{name}" else getattr(source, name)
    assert getattr(meshes, name) is expected
    assert name in dir(meshes)


def test_unknown_names_raise_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'nothing_here'"):
        _ = meshes.nothing_here


def test_type_checking_imports_match_the_lazy_table() -> None:
    """What mypy sees (the TYPE_CHECKING imports) is what __getattr__ returns, for __all__."""
    tree = ast.parse((REPO / "meshes" / "__init__.py").read_text())
    block = next(
        node
        for node in tree.body
        if isinstance(node, ast.If) and ast.unparse(node.test).endswith("TYPE_CHECKING")
    )
    seen = {}
    for node in block.body:
        assert isinstance(node, ast.ImportFrom)
        for alias in node.names:
            module = f"{node.module}.{alias.name}" if node.module == "meshes" else node.module
            seen[alias.asname or alias.name] = module
    assert seen == meshes._SOURCES
    assert sorted(meshes.__all__) == sorted(meshes._SOURCES)
