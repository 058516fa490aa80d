"""Uncertainty bands of the model's curves from scatter in mu, E, p and h (Monte Carlo).

A scatter is given per parameter as a distribution and a width, relative to the nominal value
or absolute (in the field's unit: MPa for E and p, mm for h):

    mu=normal:0.05        normal, standard deviation 5% of the nominal mu
    p=uniform:0.1         uniform on nominal * (1 +- 0.1)
    E=normal:100:abs      normal, standard deviation 100 MPa
    h=uniform:0.005:abs   uniform on nominal +- 0.005 mm

Normal draws are truncated at zero (redrawn: a parameter must stay > 0). Vectorised with
``analytic.scaling``: n is fixed, so every sample is the same dimensionless curve scaled by its
own F_s = mu p b h and w_s = mu p L^3 / (E_bar h^2); 10^4 samples of a 400-point loop take well
under a second. The bands are the 5%, 50% and 95% quantiles (``quantiles``) pointwise in w of
the loading branch, of Masing's unloading branch from ``w_max`` and of the hysteresis energy.
The quantiles are taken over blocks of deflections of at most ``BLOCK`` values (samples x
deflections), so that the memory stays bounded at ``MAX_SAMPLES`` (a whole 10^6 x 401 array is
3.2 GB); ``progress`` is told of each block.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .scaling import deflection_scale, load_scale, shape
from .slip import Hypothesis, check_hypothesis
from .specimen import Specimen

SCATTER_ALIASES: dict[str, str] = {
    "mu": "friction",
    "friction": "friction",
    "E": "youngs_modulus",
    "youngs_modulus": "youngs_modulus",
    "p": "pressure",
    "pressure": "pressure",
    "h": "thickness",
    "thickness": "thickness",
}
DISTRIBUTIONS = ("normal", "uniform")
MAX_SAMPLES = 10**6
BLOCK = 4_000_000  # samples x deflections of one block of the bands (32 MB of float64)


class ScatterError(ValueError):
    """A scatter specification that cannot be used; the message names it."""


@dataclass(frozen=True)
class Scatter:
    """One parameter's distribution: ``width`` is the standard deviation (normal) or the
    half-width (uniform), a fraction of the nominal value if ``relative``."""

    field: str
    distribution: str
    width: float
    relative: bool = True

    def sample(self, nominal: float, size: int, rng: np.random.Generator) -> np.ndarray:
        """Random values of the parameter around a nominal value (normal: truncated at zero).

        Parameters
        ----------
        nominal
            The nominal value, in the field's unit (mm for h, MPa for E and p).
        size
            Number of values.
        rng
            The random generator drawn from.

        Returns
        -------
        np.ndarray
            ``size`` values > 0, in the nominal's unit.

        Raises
        ------
        ScatterError
            If the uniform range reaches zero, or a normal's standard deviation exceeds half the
            nominal.
        """
        scale = self.width * nominal if self.relative else self.width
        if self.distribution == "uniform":
            if scale >= nominal:
                raise ScatterError(
                    f"{self.text()}: the uniform range reaches 0 or below (nominal {nominal:g})"
                )
            return nominal + scale * rng.uniform(-1.0, 1.0, size)
        if scale > nominal / 2.0:
            raise ScatterError(
                f"{self.text()}: a standard deviation above half the nominal ({nominal:g}) "
                "truncates the normal too much"
            )
        out = nominal + scale * rng.standard_normal(size)
        bad = out <= 0
        while bad.any():  # truncated at zero (rare: more than 2 sd below the nominal)
            out[bad] = nominal + scale * rng.standard_normal(int(bad.sum()))
            bad = out <= 0
        return out

    def text(self) -> str:
        """The scatter as ``PARAM=DIST:WIDTH[:abs]``, the form ``parse_scatter`` reads."""
        return f"{self.field}={self.distribution}:{self.width:g}" + (
            "" if self.relative else ":abs"
        )


def parse_scatter(items: Sequence[str]) -> tuple[Scatter, ...]:
    """Scatter specifications of the form ``PARAM=DIST:WIDTH[:abs|:rel]`` (see the module doc).

    Parameters
    ----------
    items
        e.g. ``["mu=normal:0.05", "E=normal:100:abs"]``; PARAM one of mu, E, p, h (or their
        field names), DIST ``normal`` or ``uniform``; an absolute WIDTH is in the field's
        unit (MPa for E and p, mm for h).

    Returns
    -------
    tuple[Scatter, ...]
        One per parameter, in the order given.

    Raises
    ------
    ScatterError
        For a malformed item or a parameter given twice.
    """
    out: dict[str, Scatter] = {}
    for item in items:
        name, sep, rest = item.partition("=")
        name = name.strip()
        if not sep or name not in SCATTER_ALIASES:
            raise ScatterError(
                f"scatter {item!r}: expected PARAM=DIST:WIDTH[:abs] with PARAM one of mu, E, p, h"
            )
        parts = rest.split(":")
        if len(parts) not in (2, 3) or parts[0] not in DISTRIBUTIONS:
            raise ScatterError(
                f"scatter {item!r}: expected {name}=normal:WIDTH or {name}=uniform:WIDTH "
                "(optionally :abs)"
            )
        try:
            width = float(parts[1])
        except ValueError:
            raise ScatterError(f"scatter {item!r}: width {parts[1]!r} is not a number") from None
        if not np.isfinite(width) or width < 0:
            raise ScatterError(f"scatter {item!r}: width must be finite and >= 0")
        mode = parts[2] if len(parts) == 3 else "rel"
        if mode not in ("abs", "rel"):
            raise ScatterError(f"scatter {item!r}: the third part must be abs or rel")
        fld = SCATTER_ALIASES[name]
        if fld in out:
            raise ScatterError(f"scatter {item!r}: {name} given twice")
        out[fld] = Scatter(fld, parts[0], width, mode == "rel")
    return tuple(out.values())


def sample_parameters(
    spec: Specimen, scatter: Sequence[Scatter], samples: int, seed: int = 0
) -> dict[str, np.ndarray]:
    """Arrays of ``samples`` values of mu, E, p, h (nominal where no scatter is given)."""
    if not 1 <= samples <= MAX_SAMPLES:
        raise ScatterError(f"samples must be in [1, {MAX_SAMPLES}], got {samples}")
    rng = np.random.default_rng(seed)
    values = {f: np.full(samples, float(getattr(spec, f))) for f in set(SCATTER_ALIASES.values())}
    for s in scatter:
        values[s.field] = s.sample(float(getattr(spec, s.field)), samples, rng)
    return values


@dataclass(frozen=True)
class Bands:
    """Pointwise quantiles of the model's loop over the samples (rows: ``quantiles``)."""

    hypothesis: Hypothesis
    quantiles: tuple[float, ...]
    w: np.ndarray  # [mm] grid of the loading branch, 0 .. w_max
    loading: np.ndarray  # [len(quantiles), len(w)] N
    w_unload: np.ndarray  # [mm] grid of the unloading branch, w_max .. 0
    unloading: np.ndarray  # [len(quantiles), len(w_unload)] N (0 below the residual)
    energy: np.ndarray  # [len(quantiles)] N mm
    nominal_loading: np.ndarray  # the nominal specimen's curve on ``w``
    nominal_energy: float
    samples: int


def scaled_samples(spec: Specimen, values: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(F_s, w_s) of every sample (b, L, nu and n from ``spec``)."""
    e_bar = values["youngs_modulus"] / (1.0 - spec.poisson_ratio**2)
    f_s = load_scale(values["friction"], values["pressure"], spec.width, values["thickness"])
    w_s = deflection_scale(
        values["friction"], values["pressure"], spec.span, e_bar, values["thickness"]
    )
    return f_s, w_s


def bands(
    spec: Specimen,
    scatter: Sequence[Scatter],
    w_max: float,
    hypothesis: Hypothesis = "clamped",
    samples: int = 10_000,
    points: int = 401,
    quantiles: Sequence[float] = (0.05, 0.5, 0.95),
    seed: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> Bands:
    """Monte Carlo bands of the load-unload loop to ``w_max`` and of its hysteresis energy.

    Parameters
    ----------
    spec
        The nominal specimen; mu p > 0.
    scatter
        The parameters' distributions (``parse_scatter``); the others stay nominal.
    w_max
        Peak mid-span deflection of the cycle [mm], > 0.
    hypothesis
        ``"clamped"`` (the paper) or ``"simply_supported"`` (the predecessor model [71]).
    samples
        Number of Monte Carlo samples, 1 .. ``MAX_SAMPLES``.
    points
        Number of deflections on each branch's grid.
    quantiles
        The quantiles of the bands, in [0, 1].
    seed
        Seed of the random draws.
    progress
        Called with (deflections done, deflections in all) after each block of both
        branches; None: not told.

    Returns
    -------
    Bands
        Pointwise quantiles of the loading and unloading load [N] on their grids [mm], of
        the energy [N mm], and the nominal specimen's curve and energy.

    Raises
    ------
    ScatterError
        If mu p = 0, ``w_max`` <= 0, or a scatter or ``samples`` is out of range.
    """
    check_hypothesis(hypothesis)
    if spec.slip_stress <= 0:
        raise ScatterError("bands need friction * pressure > 0")
    if not (np.isfinite(w_max) and w_max > 0):
        raise ScatterError(f"w_max must be > 0, got {w_max}")
    curve = shape(spec.n_layers, hypothesis)
    values = sample_parameters(spec, scatter, samples, seed)
    f_s, w_s = scaled_samples(spec, values)
    f_s, w_s = f_s[:, None], w_s[:, None]
    w = np.linspace(0.0, w_max, points)
    w_un = w[::-1]
    q = np.asarray(quantiles, dtype=float)
    loading = np.empty((q.size, points))
    unloading = np.empty((q.size, points))
    step = max(1, BLOCK // samples)
    for start in range(0, points, step):
        block = slice(start, min(start + step, points))
        loading[:, block] = np.quantile(curve.load(w[None, block], f_s, w_s), q, axis=0)
        unloading[:, block] = np.quantile(
            curve.unload(w_un[None, block], w_max, f_s, w_s), q, axis=0
        )
        if progress is not None:
            progress(block.stop, points)
    energy = np.quantile(curve.energy(w_max, f_s[:, 0], w_s[:, 0]), q)
    nominal = {f: np.array([float(getattr(spec, f))]) for f in values}
    nf, nw = scaled_samples(spec, nominal)
    return Bands(
        hypothesis=hypothesis,
        quantiles=tuple(float(x) for x in q),
        w=w,
        loading=loading,
        w_unload=w_un,
        unloading=unloading,
        energy=energy,
        nominal_loading=curve.load(w, nf[0], nw[0]),
        nominal_energy=float(curve.energy(w_max, nf[0], nw[0])),
        samples=samples,
    )
