"""The paper's Section 4 FE rebuilt on DOLFINx 0.5: a layer stack in three-point bending.

Continuous Q2 displacement in each layer (total-Lagrangian Saint Venant-Kirchhoff, plane
strain), vacuum as a follower pressure on every face of every layer, penalty contact with
Coulomb friction on coincident node pairs between layers (``fem.interface``), Newton with line
search (``fem.solver``), adaptive displacement-controlled load-unload path (``fem.path``).

Forces: the model is plane strain per unit width; reported loads are the total load
F = 2 x reaction x b [N], comparable with the analytical model.

Known limits (measured, see the tests and benchmarks/fem_benchmark.py):

- serial only (the interface assembly is numpy on one process);
- deep in the slip regime (n = 8, L = 40 mm, p = 6.8 kPa at ~16 w0; n = 20 at 24 kPa past
  5 mm) tens of pairs around the support switch stick/slip from one Newton iteration to the
  next and the increments fall to ~1 um: the default k_T = 1e4 gets there in 6081 iterations
  (n = 8), k_T = 3e3 in 564 (see ``SolverSettings.k_tangent``);
- within a step a stick/slip front advances about one node per Newton iteration, so a step in
  which a whole interface starts to slip (uniform shear in three-point bending) takes 10-25
  iterations whatever its length: the median is 6-8 iterations per step on the paper's
  specimens, and the LU of the thin strip (MUMPS with OpenBLAS, ~60% of the time, cost
  ~ n^1.2 per iteration) dominates; tried and not kept (measured on n = 20): a critical-point
  line search on R.dx (0 -> 2.5 mm: 342 iterations against 209), the Coulomb limit lagged to
  the last step (Tresca per step) and the slip tangent without its normal-pressure coupling
  (each unfinished after 7x the baseline's time); a softer k_N (1e5) saves 8% of
  the iterations in fewer, harder steps (median 8), a stiffer one (1e7) costs 2.4x;
- the AL (Uzawa) option costs 3-5x the penalty iterations and converges slowly for soft k_T.
"""

from fem.output import write_result
from fem.path import LoadPath, Step, solve_cycle
from fem.problem import Loading, StackProblem
from fem.result import FEResult
from fem.settings import ConvergenceError, SolverSettings

__all__ = [
    "ConvergenceError",
    "FEResult",
    "LoadPath",
    "Loading",
    "SolverSettings",
    "StackProblem",
    "Step",
    "solve_cycle",
    "write_result",
]
