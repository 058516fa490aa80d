"""The slip sequence derived from the beam mechanics (independent of the paper's Eqs. 8-15).

Derivation (Caruso et al. 2023, Section 2; and its predecessor, ref. [71]):

* Between the supports the shear force is constant, V = F/2 (F the total load), so every
  interface is uniformly stressed along the span and slips as a whole.
* In a phase the stack is a set of *cohesive blocks* separated by the interfaces that already
  slipped. A slipped interface transmits the constant friction stress mu p, so a load increment
  dV is carried by the blocks alone, as Euler-Bernoulli beams of equal curvature: block j takes
  dV * EI_j / sum(EI). Within a block the increment of shear at depth d below the block's top
  is Jourawski's tau = V_j S(d) / (I_j b), S(d) = b d (t_j - d) / 2 (Eq. 1 is its maximum).
* Superposing the phases, the accumulated shear at each intact interface is known; the next
  interface(s) to slip are those for which the smallest increment brings the shear to mu p.
  Symmetric pairs reach the limit in the same increment and slip together.
* Deflection increment of a phase: dw = 2 dV / K with K = c EI / L^3, c = 48 for a simply
  supported beam under a central load (Eq. 2) and c = 192 for a clamped-clamped one (Eq. 5).
  ``hypothesis="clamped"`` is the paper's model (48 in the pre-slip phase, 192 after the first
  slip: the cohesive overhangs clamp the span); ``"simply_supported"`` is its predecessor [71]
  (48 throughout). The loads F_i do not depend on the hypothesis (the shear force between the
  supports is F/2 in both).

This works for any n (odd n: the first slip is the pair of interfaces next to the middle layer)
and needs none of the closed forms, which are checked against it in the tests.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from .specimen import Specimen

Hypothesis = Literal["clamped", "simply_supported"]
HYPOTHESES: tuple[Hypothesis, ...] = ("clamped", "simply_supported")

# Interfaces whose required increments agree to this relative tolerance slip together.
_SIMULTANEOUS = 1e-9


@dataclass(frozen=True)
class SlipEvent:
    """One slip of the sequence (index i of Eqs. 8-15).

    ``interfaces`` are counted from the top, 1 .. n-1 (interface j lies between layers j and
    j+1 counted from the top, as in the paper's Fig. 2). ``load_increment`` is F_i (a shear
    force: the total load grows by 2 F_i), ``deflection_increment`` is w_i. ``load`` and
    ``deflection`` are the critical point (2 sum F, sum w) at which the event happens, and
    ``stiffness`` is the stiffness dF/dw [N/mm] of the phase that ends with it.
    """

    index: int
    interfaces: tuple[int, ...]
    load_increment: float
    deflection_increment: float
    load: float
    deflection: float
    stiffness: float


@dataclass(frozen=True)
class SlipSequence:
    """All slip events of a specimen under one hypothesis, and the full-slip stiffness after."""

    specimen: Specimen
    hypothesis: Hypothesis
    events: tuple[SlipEvent, ...]
    full_slip_stiffness: float

    @property
    def loads(self) -> np.ndarray:
        """Critical total loads 2 sum_{j<=i} F_j [N]."""
        return np.array([e.load for e in self.events])

    @property
    def deflections(self) -> np.ndarray:
        """Critical deflections sum_{j<=i} w_j [mm]."""
        return np.array([e.deflection for e in self.events])

    @property
    def load_increments(self) -> np.ndarray:
        """F_i [N] (Eqs. 8-11)."""
        return np.array([e.load_increment for e in self.events])

    @property
    def deflection_increments(self) -> np.ndarray:
        """w_i [mm] (Eqs. 12-15)."""
        return np.array([e.deflection_increment for e in self.events])

    @property
    def stiffnesses(self) -> np.ndarray:
        """Stiffness of each phase, pre-slip first, full-slip last [N/mm]."""
        return np.array([e.stiffness for e in self.events] + [self.full_slip_stiffness])


def check_hypothesis(hypothesis: str) -> Hypothesis:
    if hypothesis not in HYPOTHESES:
        raise ValueError(f"hypothesis must be one of {HYPOTHESES}, got {hypothesis!r}")
    return hypothesis  # type: ignore[return-value]


def beam_coefficient(hypothesis: Hypothesis, phase: int) -> float:
    """c in K = c EI / L^3 for phase ``phase`` (0 = pre-slip): Eqs. 2 and 5."""
    check_hypothesis(hypothesis)
    if phase == 0 or hypothesis == "simply_supported":
        return 48.0
    return 192.0


def cohesive_blocks(slipped: np.ndarray) -> list[tuple[int, int]]:
    """Blocks of layers joined by intact interfaces, as (first layer, number of layers).

    ``slipped[j]`` tells whether interface j (0-based, between layers j and j+1 from the top)
    has slipped.
    """
    blocks = []
    start = 0
    for j, s in enumerate(slipped):
        if s:
            blocks.append((start, j + 1 - start))
            start = j + 1
    blocks.append((start, len(slipped) + 1 - start))
    return blocks


def shear_rates(spec: Specimen, slipped: np.ndarray) -> tuple[np.ndarray, float]:
    """Shear stress per unit shear force at every interface, and the phase's bending EI.

    Returns ``(rate, EI)``: ``rate[j]`` = d tau_j / dV (1/mm^2; zero at slipped interfaces)
    by Jourawski's formula in each cohesive block, the increment shared by the blocks in
    proportion to their stiffness; ``EI`` = sum of the blocks' E_bar I [N mm^2].
    """
    h, b, e_bar = spec.thickness, spec.width, spec.plane_strain_modulus
    blocks = cohesive_blocks(slipped)
    ei_blocks = np.array([e_bar * b * (m * h) ** 3 / 12.0 for _, m in blocks])
    ei_total = float(ei_blocks.sum())
    rate = np.zeros(len(slipped))
    for (first, m), ei in zip(blocks, ei_blocks, strict=True):
        t = m * h
        share = ei / ei_total
        for j in range(first, first + m - 1):  # intact interfaces inside the block
            d = (j + 1 - first) * h
            rate[j] = share * 6.0 * d * (t - d) / (b * t**3)
    return rate, ei_total


@dataclass(frozen=True)
class _Phase:
    """One phase of the virgin loading: the shear rates and the increment that ends it."""

    number: int
    rate: np.ndarray  # d tau / dV at every interface (0 where slipped)
    bending_stiffness: float  # sum of the blocks' E_bar I
    tau_start: np.ndarray  # shear at the phase's start
    shear_increment: float  # dV that brings the next interface(s) to mu p
    slipping: np.ndarray  # interfaces that reach mu p at the phase's end


def _virgin_phases(spec: Specimen) -> list[_Phase]:
    """Phases of monotonic loading from the unloaded stack until every interface slipped."""
    n = spec.n_layers
    tau_limit = spec.slip_stress
    slipped = np.zeros(n - 1, dtype=bool)
    tau = np.zeros(n - 1)
    phases: list[_Phase] = []
    while not slipped.all():
        rate, ei = shear_rates(spec, slipped)
        intact = ~slipped
        needed = np.full(n - 1, np.inf)
        needed[intact] = (tau_limit - tau[intact]) / rate[intact]
        d_v = float(needed.min())
        now = intact & (needed <= d_v * (1.0 + _SIMULTANEOUS) + 1e-300)
        phases.append(_Phase(len(phases), rate, ei, tau.copy(), d_v, now))
        tau = tau + rate * d_v
        tau[now] = tau_limit
        slipped = slipped | now
    return phases


def slip_sequence(spec: Specimen, hypothesis: Hypothesis = "clamped") -> SlipSequence:
    """The sequence of slips from the beam mechanics (the derivation of this module's doc).

    For even n and the paper's hypothesis it reproduces Eqs. 8-13 and 15; see
    ``analytic.closed_form`` for where the published equations differ.
    """
    check_hypothesis(hypothesis)
    span3 = spec.span**3
    events: list[SlipEvent] = []
    load = deflection = 0.0
    phases = _virgin_phases(spec)
    for ph in phases:
        stiffness = beam_coefficient(hypothesis, ph.number) * ph.bending_stiffness / span3
        d_w = 2.0 * ph.shear_increment / stiffness
        load += 2.0 * ph.shear_increment
        deflection += d_w
        events.append(
            SlipEvent(
                index=ph.number,
                interfaces=tuple(int(j) + 1 for j in np.flatnonzero(ph.slipping)),
                load_increment=ph.shear_increment,
                deflection_increment=d_w,
                load=load,
                deflection=deflection,
                stiffness=stiffness,
            )
        )
    ei_free = spec.n_layers * spec.plane_strain_modulus * spec.width * spec.thickness**3 / 12.0
    full_slip = beam_coefficient(hypothesis, len(phases)) * ei_free / span3
    return SlipSequence(spec, hypothesis, tuple(events), full_slip)


def interface_shear(spec: Specimen, shear_force: float) -> np.ndarray:
    """Shear stress [MPa] at interfaces 1..n-1 (from the top) at shear force V = F/2 [N].

    On the virgin loading path; the interfaces at mu p are slipping (the slip front).
    """
    if shear_force < 0:
        raise ValueError(f"shear_force must be >= 0, got {shear_force}")
    v = 0.0
    tau = np.zeros(spec.n_layers - 1)
    for ph in _virgin_phases(spec):
        if v + ph.shear_increment >= shear_force:
            return ph.tau_start + ph.rate * (shear_force - v)
        v += ph.shear_increment
        tau = ph.tau_start + ph.rate * ph.shear_increment
        tau[ph.slipping] = spec.slip_stress
    return tau
