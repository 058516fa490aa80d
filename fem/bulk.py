"""The layers' bulk: total-Lagrangian hyperelastic plane strain and the follower vacuum pressure.

Plane strain per unit width (b = 1): forces from these forms are N per mm of width.

Material: Saint Venant-Kirchhoff, S = lambda tr(E) I + 2 mu E, E = (F^T F - I) / 2, with the
Lame constants of (E, nu) of the specimen; in plane strain its small-strain bending modulus is
E_bar = E / (1 - nu^2).

Vacuum: the bag presses with p on every outer face of the stack (top, bottom, free ends) *in the
deformed configuration* (follower load): the traction is -p n da = -p cof(F) N dA. Pressure on
all outer faces of a body is equilibrated by a hydrostatic stress -p I, which leaves its
bending stiffness unchanged; a fixed-direction pressure or pressure on some faces only does not
(see ``tests/fem/test_bulk.py``).
"""

from __future__ import annotations

from typing import Any

import ufl


def lame(youngs_modulus: float, poisson_ratio: float) -> tuple[float, float]:
    """(lambda, mu) of an isotropic material [MPa]."""
    E, nu = youngs_modulus, poisson_ratio
    return E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))


def deformation_gradient(u: Any) -> Any:
    return ufl.Identity(2) + ufl.grad(u)


def first_piola(u: Any, youngs_modulus: float, poisson_ratio: float) -> Any:
    """P = F S of Saint Venant-Kirchhoff."""
    lmbda, mu = lame(youngs_modulus, poisson_ratio)
    F = deformation_gradient(u)
    E = 0.5 * (F.T * F - ufl.Identity(2))
    S = lmbda * ufl.tr(E) * ufl.Identity(2) + 2 * mu * E
    return F * S


def strain_energy_density(u: Any, youngs_modulus: float, poisson_ratio: float) -> Any:
    """W = lambda/2 tr(E)^2 + mu E:E [MPa]."""
    lmbda, mu = lame(youngs_modulus, poisson_ratio)
    F = deformation_gradient(u)
    E = 0.5 * (F.T * F - ufl.Identity(2))
    return 0.5 * lmbda * ufl.tr(E) ** 2 + mu * ufl.inner(E, E)


def cofactor(F: Any) -> Any:
    """cof(F) = det(F) F^-T, written out for 2x2 (so that UFL differentiates it plainly)."""
    return ufl.as_matrix([[F[1, 1], -F[1, 0]], [-F[0, 1], F[0, 0]]])


def internal_work(u: Any, v: Any, youngs_modulus: float, poisson_ratio: float, dx: Any) -> Any:
    """Virtual work of the stresses, int P : grad v dX."""
    return ufl.inner(first_piola(u, youngs_modulus, poisson_ratio), ufl.grad(v)) * dx


def follower_pressure_work(u: Any, v: Any, pressure: Any, ds: Any) -> Any:
    """Minus the virtual work of the vacuum, int p (cof(F) N) . v dA (residual sign)."""
    N = ufl.FacetNormal(u.ufl_function_space().mesh)
    return pressure * ufl.dot(cofactor(deformation_gradient(u)) * N, v) * ds


def fixed_pressure_work(v: Any, pressure: Any, ds: Any) -> Any:
    """The same with the reference normal and area (a dead load, for comparison studies)."""
    N = ufl.FacetNormal(v.ufl_function_space().mesh)
    return pressure * ufl.dot(N, v) * ds


def fixed_traction_work(v: Any, tension: Any, ds: Any) -> Any:
    """Minus the virtual work of a fixed-direction outward traction t N (a tension),
    int -t N . v dA."""
    N = ufl.FacetNormal(v.ufl_function_space().mesh)
    return -tension * ufl.dot(N, v) * ds
