"""Fixtures shared by all parts of the suite (units: mm, N, MPa)."""

from __future__ import annotations

import os
import shutil

import pytest

from analytic.specimen import Specimen

MPIRUN = shutil.which("mpirun")
MPI_ENV = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


@pytest.fixture
def paper_specimen() -> Specimen:
    """The paper's 20-layer specimen at 68 kPa (Section 5.1)."""
    return Specimen()


@pytest.fixture
def small_specimen() -> Specimen:
    """Four layers on a short span with a weak vacuum: slips at small deflection, small mesh.

    w0 = mu p L^3 / (3 E_bar h^2 n^2) = 0.72 mm, first-slip load 2 F0 = 2.39 N (b = 60 mm).
    """
    return Specimen(n_layers=4, span=20.0, overhang=2.0, pressure=0.068 * 2.0)


@pytest.fixture
def mpi_env() -> dict[str, str]:
    """Environment that lets Open MPI run as root (CI runs as root)."""
    if MPIRUN is None:
        pytest.skip("mpirun not found")
    return MPI_ENV
