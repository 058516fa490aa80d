"""The paper's Section 4 FE rebuilt on DOLFINx 0.5: a layer stack in three-point bending.

Continuous Q2 displacement in each layer (total-Lagrangian Saint Venant-Kirchhoff, plane
strain), vacuum as a follower pressure on every face of every layer, penalty contact with
Coulomb friction on coincident node pairs between layers (``fem.interface``), Newton with line
search (``fem.solver``), adaptive displacement-controlled load-unload path (``fem.path``).

Forces: the model is plane strain per unit width; reported loads are the total load
F = 2 x reaction x b [N], comparable with the analytical model.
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
