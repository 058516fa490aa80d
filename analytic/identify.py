"""Friction (and Young's modulus) identified from a measured load-deflection curve.

Given the known geometry (n, h, b, L), the vacuum p and a measured curve (w_k, F_k), find the
friction coefficient mu (and optionally E) for which the analytical model fits best in least
squares: minimise sum_k (F_model(w_k; mu, E) - F_k)^2 over the loading branch, and over the
unloading branch too when the curve has one (Masing's branch from the measured peak deflection).

Cheap because of ``analytic.scaling``: for fixed n the model curve is F_s phi(w / w_s) with
F_s = mu p b h and w_s = mu p L^3 / (E_bar h^2), so one slip sequence serves every trial value.
A coarse scan over mu (log-spaced) gives the start, ``scipy.optimize.least_squares`` (trust
region, bounds from ``analytic.specimen.LIMITS``) the estimate.

Uncertainty, from the residuals:

* **Jacobian**: cov = s^2 (J^T J)^-1 at the estimate, s^2 = RSS / (N - k), J by central
  differences; interval = estimate +- t_{N-k} se at the confidence ``level`` (default 95%).
  Valid when the residuals are independent noise and the model is right.
* **Residual bootstrap** (``bootstrap=B``): refit B curves made of the fitted model plus the
  residuals resampled with replacement; the percentile interval of the B estimates.

Neither interval contains *model error*: if the model is systematically off (as it is against
the FE at large deflection, where the FE is a few % stiffer), the residuals are not noise and
the interval may miss the truth. ``w_fit_max`` restricts the fit to the loading branch up to a
deflection where the model holds (and drops the unloading branch, which depends on the peak).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .scaling import ShapeCurve, deflection_scale, load_scale, shape
from .slip import Hypothesis, check_hypothesis
from .specimen import LIMITS, Specimen

# Names a user may give (CLI: --fit mu,E) -> Specimen field.
FIT_ALIASES: dict[str, str] = {
    "mu": "friction",
    "friction": "friction",
    "E": "youngs_modulus",
    "youngs_modulus": "youngs_modulus",
}
SCAN = np.geomspace(1e-3, 10.0, 81)  # start values of mu tried before the local fit


class IdentificationError(ValueError):
    """The data cannot identify the parameters (too few points, mu p = 0, ...)."""


@dataclass(frozen=True)
class Identification:
    """The estimate, its uncertainty and the fit's residuals."""

    parameters: tuple[str, ...]  # Specimen fields fitted
    estimate: dict[str, float]
    std_error: dict[str, float]
    interval: dict[str, tuple[float, float]]  # Jacobian-based, at ``level``
    level: float
    rms_residual: float  # [N]
    n_points: int
    hypothesis: Hypothesis
    specimen: Specimen  # the given specimen with the estimates
    bootstrap_interval: dict[str, tuple[float, float]] = field(default_factory=dict)
    bootstrap_samples: int = 0

    def covers(self, name: str, value: float) -> bool:
        """Whether the Jacobian-based interval of a parameter contains a value.

        Parameters
        ----------
        name
            The parameter, a ``Specimen`` field or its alias (``mu``, ``E``).
        value
            The value, in the field's unit (MPa for E).

        Returns
        -------
        bool
            True if ``value`` lies in ``interval`` at ``level``.
        """
        lo, hi = self.interval[parse_parameters([name])[0]]
        return lo <= value <= hi

    def summary(self) -> str:
        """The estimates, intervals and fit quality as lines of text."""
        lines = []
        for p in self.parameters:
            est, se = self.estimate[p], self.std_error[p]
            lo, hi = self.interval[p]
            text = (
                f"{p} = {est:.5g} +- {se:.2g} (se); {100 * self.level:g}% interval "
                f"[{lo:.5g}, {hi:.5g}]"
            )
            if p in self.bootstrap_interval:
                blo, bhi = self.bootstrap_interval[p]
                text += f"; bootstrap ({self.bootstrap_samples}) [{blo:.5g}, {bhi:.5g}]"
            lines.append(text)
        lines.append(
            f"fit: {self.hypothesis}, {self.n_points} points, RMS residual "
            f"{self.rms_residual:.3g} N"
        )
        return "\n".join(lines)


def parse_parameters(names: Sequence[str]) -> tuple[str, ...]:
    """Aliases (mu, E) to Specimen fields, checked; order kept, duplicates removed."""
    out: list[str] = []
    for name in names:
        key = name.strip()
        if key not in FIT_ALIASES:
            raise IdentificationError(
                f"cannot fit {key!r}; fittable: mu (friction), E (youngs_modulus)"
            )
        if FIT_ALIASES[key] not in out:
            out.append(FIT_ALIASES[key])
    if not out:
        raise IdentificationError("no parameter to fit")
    return tuple(out)


class _Model:
    """F_model at the data points as a function of the fitted parameters."""

    def __init__(
        self,
        spec: Specimen,
        params: tuple[str, ...],
        curve: ShapeCurve,
        w_load: np.ndarray,
        w_unload: np.ndarray,
        w_max: float,
    ) -> None:
        self.spec, self.params, self.curve = spec, params, curve
        self.w_load, self.w_unload, self.w_max = w_load, w_unload, w_max

    def values(self, theta: np.ndarray) -> tuple[float, float]:
        s = self.spec
        v = dict(zip(self.params, theta, strict=True))
        mu = v.get("friction", s.friction)
        e_bar = v.get("youngs_modulus", s.youngs_modulus) / (1.0 - s.poisson_ratio**2)
        f_s = float(load_scale(mu, s.pressure, s.width, s.thickness))
        w_s = float(deflection_scale(mu, s.pressure, s.span, e_bar, s.thickness))
        return f_s, w_s

    def __call__(self, theta: np.ndarray) -> np.ndarray:
        f_s, w_s = self.values(theta)
        fl = self.curve.load(self.w_load, f_s, w_s)
        if self.w_unload.size == 0:
            return fl
        fu = self.curve.unload(self.w_unload, self.w_max, f_s, w_s)
        return np.concatenate([fl, fu])


def identify(
    spec: Specimen,
    w: np.ndarray,
    force: np.ndarray,
    unloading: np.ndarray | None = None,
    parameters: Sequence[str] = ("friction",),
    hypothesis: Hypothesis = "clamped",
    w_fit_max: float | None = None,
    level: float = 0.95,
    bootstrap: int = 0,
    seed: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> Identification:
    """Least-squares estimate of mu and/or E from a measured load-deflection curve.

    The other fields of ``spec`` are taken as known. The model curve is the scaled
    ``analytic.scaling`` shape; its unloading branch is Masing's from the largest loading
    deflection. Uncertainty: the module doc.

    Parameters
    ----------
    spec
        The specimen tested; its mu and E are the fit's nominal values. p > 0.
    w
        Measured mid-span deflection [mm], 1-D.
    force
        Measured total load [N], as ``w``.
    unloading
        True where a point is on the unloading branch; None: all loading.
    parameters
        What to fit: ``friction`` / ``mu``, ``youngs_modulus`` / ``E``.
    hypothesis
        ``"clamped"`` (the paper) or ``"simply_supported"`` (the predecessor model [71]).
    w_fit_max
        Fit only loading points with w <= w_fit_max [mm], and no unloading; None: all.
    level
        Confidence level of the intervals, in (0, 1).
    bootstrap
        Number of residual-bootstrap refits (0: none).
    seed
        Seed of the bootstrap's random draws.
    progress
        Called with (refits done, ``bootstrap``) after each bootstrap refit; None: not told.

    Returns
    -------
    Identification
        Estimates (MPa for E), standard errors, intervals, RMS residual [N] and the specimen
        with the estimates.

    Raises
    ------
    IdentificationError
        For too few loading points, non-finite data, p = 0, a bad ``level`` or an unknown
        parameter.
    """
    check_hypothesis(hypothesis)
    params = parse_parameters(parameters)
    w = np.asarray(w, dtype=float)
    force = np.asarray(force, dtype=float)
    unl = np.zeros(w.shape, bool) if unloading is None else np.asarray(unloading, dtype=bool)
    if not (w.shape == force.shape == unl.shape) or w.ndim != 1:
        raise IdentificationError("w, force and unloading must be 1-D arrays of one length")
    if not (np.all(np.isfinite(w)) and np.all(np.isfinite(force))):
        raise IdentificationError("w and force must be finite")
    if spec.pressure <= 0:
        raise IdentificationError("pressure must be > 0 to identify the friction (mu p = 0)")
    if not 0 < level < 1:
        raise IdentificationError(f"level must be in (0, 1), got {level}")
    load_sel = ~unl
    w_max = float(w[load_sel].max()) if load_sel.any() else 0.0
    if w_fit_max is not None:
        load_sel &= w <= w_fit_max
        unl = np.zeros_like(unl)
    w_load, f_load = w[load_sel], force[load_sel]
    w_unload, f_unload = w[unl], force[unl]
    data = np.concatenate([f_load, f_unload])
    k = len(params)
    if w_load.size < k + 2 or not w_max > 0:
        raise IdentificationError(
            f"need at least {k + 2} loading points with w > 0 to fit {', '.join(params)}"
        )
    model = _Model(spec, params, shape(spec.n_layers, hypothesis), w_load, w_unload, w_max)
    nominal = np.array([getattr(spec, p) for p in params], dtype=float)
    lower = np.array([LIMITS[p][0] for p in params])
    upper = np.array([LIMITS[p][1] for p in params])

    from scipy import optimize, stats  # here, not at import: 0.6 s every command would pay

    def fit(target: np.ndarray, start: np.ndarray) -> np.ndarray:
        res = optimize.least_squares(
            lambda th: model(th) - target,
            start,
            bounds=(lower, upper),
            x_scale=np.abs(start),
            method="trf",
            xtol=1e-12,
            ftol=1e-12,
            gtol=1e-12,
        )
        return np.asarray(res.x)

    start = _scan_start(model, data, params, nominal)
    theta = fit(data, start)
    fitted = model(theta)
    resid = data - fitted
    dof = max(data.size - k, 1)
    s2 = float(resid @ resid) / dof
    jac = _jacobian(model, theta)
    cov = s2 * np.linalg.pinv(jac.T @ jac)
    se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    t = float(stats.t.ppf(0.5 + 0.5 * level, dof))
    estimate = {p: float(v) for p, v in zip(params, theta, strict=True)}
    std_error = {p: float(v) for p, v in zip(params, se, strict=True)}
    interval = {
        p: (float(v - t * e), float(v + t * e)) for p, v, e in zip(params, theta, se, strict=True)
    }
    boot: dict[str, tuple[float, float]] = {}
    if bootstrap > 0:
        rng = np.random.default_rng(seed)
        centred = resid - resid.mean()
        refits = []
        for done in range(1, bootstrap + 1):
            refits.append(fit(fitted + rng.choice(centred, centred.size), theta))
            if progress is not None:
                progress(done, bootstrap)
        draws = np.array(refits)
        a = 50.0 * (1.0 - level)
        for j, p in enumerate(params):
            lo, hi = np.percentile(draws[:, j], [a, 100.0 - a])
            boot[p] = (float(lo), float(hi))
    return Identification(
        parameters=params,
        estimate=estimate,
        std_error=std_error,
        interval=interval,
        level=level,
        rms_residual=math.sqrt(float(resid @ resid) / data.size),
        n_points=int(data.size),
        hypothesis=hypothesis,
        specimen=spec.with_(**estimate),
        bootstrap_interval=boot,
        bootstrap_samples=int(bootstrap),
    )


def _scan_start(
    model: _Model, data: np.ndarray, params: tuple[str, ...], nominal: np.ndarray
) -> np.ndarray:
    """The nominal values with mu replaced by the best of a coarse log-spaced scan."""
    if "friction" not in params:
        return nominal
    j = params.index("friction")
    best, best_cost = nominal, np.inf
    for mu in SCAN:
        trial = nominal.copy()
        trial[j] = mu
        cost = float(np.sum((model(trial) - data) ** 2))
        if cost < best_cost:
            best, best_cost = trial, cost
    return best


def _jacobian(model: _Model, theta: np.ndarray, rel: float = 1e-5) -> np.ndarray:
    """d F_model / d theta by central differences (relative step)."""
    cols = []
    for j in range(theta.size):
        h = rel * abs(theta[j])
        up, down = theta.copy(), theta.copy()
        up[j] += h
        down[j] -= h
        cols.append((model(up) - model(down)) / (2.0 * h))
    return np.column_stack(cols)
