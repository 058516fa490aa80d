"""The paper's Section 4 FE rebuilt on DOLFINx 0.5: a layer stack in three-point bending.

Continuous Q2 displacement in each layer (total-Lagrangian Saint Venant-Kirchhoff, plane
strain), vacuum as a follower pressure on every face of every layer, penalty contact with
Coulomb friction on coincident node pairs between layers (``fem.interface``), Newton with line
search (``fem.solver``), adaptive displacement-controlled load-unload path (``fem.path``).

Forces: the model is plane strain per unit width; reported loads are the total load
F = 2 x reaction x b [N], comparable with the analytical model.

Known limits (measured, see the tests and benchmarks/fem_benchmark.py):

- serial only (the interface assembly is numpy on one process);
- deep in the slip regime of short stiff-ish stacks (n = 8, L = 40 mm, p = 6.8 kPa, at ~16 w0)
  tens of pairs switch stick/slip per 1e-5 mm and the increments collapse (ConvergenceError);
  the paper's specimens (L = 100 mm, 68 kPa) run 0 -> 8 mm -> unload for n = 4 ... 20;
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
