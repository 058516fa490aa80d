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
  iterations whatever its length: the median is 6-7 iterations per step on the paper's
  specimens, and the LU of the thin strip (MUMPS with OpenBLAS, ~70% of the time, cost
  ~ n^1.2 per iteration) dominates; tried and not kept (measured on n = 20): a critical-point
  line search on R.dx (0 -> 2.5 mm: 342 iterations against 209), the Coulomb limit lagged to
  the last step (Tresca per step) and the slip tangent without its normal-pressure coupling
  (each unfinished after 7x the baseline's time); a softer k_N (1e5) saves 8% of
  the iterations in fewer, harder steps (median 8), a stiffer one (1e7) costs 2.4x; growing the
  increment only after steps of <= 6 iterations (default 10): 827 against 800 iterations, the
  same median; giving an attempt up after 8 / 12 iterations above 1e-5 (``stall_iterations``):
  1408 / 911 against 787; putting on the slip branch, in the predictor's tangent, the pairs
  whose traction ratio extrapolated from the last two steps reaches the limit (~19 pairs per
  step): 1135 against 848 iterations (initial increment 0.05 mm), more cuts; a non-monotone
  line search (sufficient decrease against the largest of the last 3 residuals): 1047 against
  787 iterations; a secant predictor (start each step from u_n + r (u_n - u_n-1), r the ratio
  of the increments, capped at 1 or 2) lowers the median to 4-5.5 but fails more steps from
  its extrapolated stick/slip state: 1141-1177 against 800 iterations, 43-67 cuts against 29,
  and no better used only after easy steps (1044) or with a retry from u_n before a cut (1166);
  a maximum increment of 0.25 mm instead of 0.5 (the 0.5 mm attempts mostly fail): 764
  against 800 iterations, median still 6; no grading at the load point and the support: the
  same iterations (850 against 829 at 1 mm), so the stick/slip fronts crossing the refined
  zones are not what costs; an increment control aiming at a number of iterations per step
  (dw <- dw sqrt(N_target / N), within x0.5-x2, in place of doubling after easy steps) buys the
  median: N_target = 6 gives a median of 5 in 917 iterations (9 cuts), 6 with a 1 mm ceiling
  869 (7 cuts), 10 gives 805 and a median of 6, against 800 (29 cuts): the total, not the
  median, is what costs, so doubling stays; the attempts that fail (29 cuts, 233 of the 800
  iterations) mostly open a few pairs by 1e-8 - 1e-6 mm in an iterate (the vacuum presses them
  to -6.8e-8 mm), whose zero normal tangent then frees the layers (|dx| up to 24 mm): keeping
  pairs open by less than 1e-6 mm in the tangent's contact turns those 3-iteration divergences
  into 25-iteration crawls that fail all the same (slower; converged states have no open pair);
- the active set, not the Newton loop around it, sets the count: resolving the stick/slip set
  of each linearised problem exactly before the line search (an inner primal-dual active-set
  loop, prototype on n = 20, 2 mm, 0 -> 3 mm) cuts the Newton iterations of converged steps to
  a median of 3 but needs 8.9 inner linear solves per step against 8.8 Newton iterations of the
  plain method, and the inner loop cycles in 14 of 48 attempts (a fallback to the plain
  direction then made it slower still). Only a cheaper inner solve could pay: a MUMPS
  back-solve costs 1/15 of a refactorisation here (1/65 per column in blocks of 50), so
  low-rank (Woodbury) updates of the factorisation for the flipped pairs; at the ~100 pairs
  that flip within a hard Newton iteration that is ~0.1 s of back-solves against a 0.1 s
  iteration (n = 20, 2 mm): at most ~20% to gain, not the 2x that the targets ask;
- the NCP (Alart-Curnier) form with a tunable constant c, suggested for this, changes nothing
  with a penalty law: the traction equation is local and explicit, and condensed pair by pair
  it picks the return mapping's branch for any c > 0, so Newton's iterates do not change (c
  matters with Lagrange multipliers, where the tractions are global unknowns);
- the count follows the slip events the path resolves: by 8 mm 7, 11 and 17 interfaces of the
  12-, 16- and 20-layer paper stacks have slipped over half their length (n^1.7; the analytical
  model has 7, 11, 15), the iterations grow as n^1.15 (444, 651, 800 at 2 mm): the iterations
  per slip fall as n^-0.6 (63, 59, 47); with the LU's n^1.2 per iteration a cost linear in n
  would need them to fall as n^-1.9. The cycle costs n^2.4 (``benchmarks/fem_benchmark.py``
  prints both fits);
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
