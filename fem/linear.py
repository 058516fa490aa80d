"""The linear solve of each Newton iteration: MUMPS' LU of the assembled Jacobian.

On one process the Jacobian is factorised as assembled. Over the ranks of a communicator
every rank holds the same serial problem (the interface assembly is serial): each gives MUMPS
its share of the rows, MUMPS factorises over all ranks, and every rank receives the whole
correction, so that all of them take the same Newton path. Measured: docs/solver.md.
"""

from __future__ import annotations

import hashlib

import numpy as np
from mpi4py import MPI
from petsc4py import PETSc


class RanksDivergedError(RuntimeError):
    """The ranks sharing an LU hold different systems: their solves are no longer one."""


class LinearSolver:
    """x = A^-1 b by MUMPS' LU (``scaling``: its ICNTL(8)); the pattern of A is fixed, so the
    symbolic analysis runs once."""

    def __init__(self, n: int, scaling: int, comm: MPI.Comm = MPI.COMM_SELF) -> None:
        self.n, self.scaling, self.comm = n, scaling, comm
        self.ksp = PETSc.KSP().create(comm)
        self.ksp.setType("preonly")
        pc = self.ksp.getPC()
        pc.setType("lu")
        pc.setFactorSolverType("mumps")
        self._factor_set = False
        # rows [lo, hi) of the system are this rank's share
        self.lo, self.hi = n * comm.rank // comm.size, n * (comm.rank + 1) // comm.size
        self._A: PETSc.Mat | None = None  # the shared matrix (several ranks)
        self._rows = self._cols = np.empty(0, dtype=PETSc.IntType)  # its CSR pattern
        if comm.size == 1:
            self._x = PETSc.Vec().createSeq(n)
        else:
            self._b = PETSc.Vec().createMPI((self.hi - self.lo, n), comm=comm)
            self._x = self._b.duplicate()
            self._gather, self._x_all = PETSc.Scatter.toAll(self._x)

    def solve(self, A: PETSc.Mat, b: PETSc.Vec) -> np.ndarray:
        """The solution of the serial system A x = b (the same on every rank)."""
        if self.comm.size == 1:
            self._set_operator(A)
            self.ksp.solve(b, self._x)
            return self._x.array.copy()
        self._check_same(b.array)
        indptr, indices, values = A.getValuesCSR()
        lo, hi = self.lo, self.hi
        vals = values[indptr[lo] : indptr[hi]]
        if self._A is None:  # this rank's rows, in the serial pattern (fixed from now on)
            self._rows = indptr[lo : hi + 1] - indptr[lo]
            self._cols = indices[indptr[lo] : indptr[hi]]
            self._A = PETSc.Mat().createAIJ(
                ((hi - lo, self.n), (hi - lo, self.n)),
                csr=(self._rows, self._cols, vals),
                comm=self.comm,
            )
        else:
            self._A.setValuesCSR(self._rows, self._cols, vals)
        self._A.assemble()
        self._set_operator(self._A)
        self._b.array[:] = b.array[lo:hi]
        self.ksp.solve(self._b, self._x)
        self._gather.scatter(self._x, self._x_all, False, PETSc.ScatterMode.FORWARD)
        return self._x_all.array.copy()

    def _set_operator(self, A: PETSc.Mat) -> None:
        self.ksp.setOperators(A)
        if not self._factor_set:  # the factor exists once the operator is set
            pc = self.ksp.getPC()
            pc.setFactorSetUpSolverType()
            pc.getFactorMatrix().setMumpsIcntl(8, self.scaling)
            self._factor_set = True

    def factor(self) -> PETSc.Mat:
        """MUMPS' factor (its controls and statistics)."""
        return self.ksp.getPC().getFactorMatrix()

    def _check_same(self, b: np.ndarray) -> None:
        """Every rank must hold the same system: a right-hand side that differs from rank 0's
        by a bit (its hash) means their meshes or their paths have parted."""
        mine = hashlib.sha1(np.ascontiguousarray(b).tobytes()).hexdigest()
        first = self.comm.bcast(mine if self.comm.rank == 0 else None, root=0)
        differs = self.comm.allreduce(int(mine != first), op=MPI.MAX)
        if differs:
            raise RanksDivergedError(
                "the ranks sharing the LU hold different systems (their Newton paths parted)"
            )
