"""Nonlinear least-squares refinement of selected poles on the LSFD modal model (docs/algorithms.md §3.3, §3.6)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _core
from .._validate import choice, flag, integer, real_array
from ._arrays import complex_array

#: Noise estimate of the uncertainty, of the pLSCF poles and of the refined ones (docs/algorithms.md §3.6):
#: |residual|² averaged over ±20 lines of each output, line-to-line correlation up to 16 lags (or `noise_lags`).
NOISE_HALF_WIDTH = 20
NOISE_MAX_LAG = 16
#: Levenberg–Marquardt iterations of :func:`refine_poles` by default, and of the band-by-band fallback.
MAX_ITER = 100


def noise_max_lag(noise_lags) -> int:
    """The highest lag of the noise correlation estimate: `noise_lags` (checked, >= 0) or NOISE_MAX_LAG."""
    return NOISE_MAX_LAG if noise_lags is None else integer(noise_lags, "noise_lags", minimum=0)


@dataclass(frozen=True)
class Refinement:
    """Poles refined on the LSFD model, and their noise covariance.

    `poles` (n_modes,) rad/s (the start when not `converged`); `freq_hz`, `damping` from them; `freq_std` [Hz]
    and `damping_std` (ratio) per mode; `cov` (2·n_modes, 2·n_modes) of (Re λ_0, Im λ_0, Re λ_1, …) [(rad/s)²];
    `iterations` of Levenberg–Marquardt; `cost_start`, `cost`: the squared residual at the start and at `poles`
    (data unit²).

    Examples
    --------
    See :func:`refine_poles`.
    """

    poles: np.ndarray
    converged: bool
    iterations: int
    cost_start: float
    cost: float
    freq_std: np.ndarray
    damping_std: np.ndarray
    cov: np.ndarray

    @property
    def freq_hz(self) -> np.ndarray:
        """Natural frequencies |λ|/2π, Hz."""
        return np.abs(self.poles) / (2 * np.pi)

    @property
    def damping(self) -> np.ndarray:
        """Damping ratios −Re λ/|λ|."""
        return -self.poles.real / np.abs(self.poles)


def refine_poles(
    data,
    poles,
    *,
    conjugate: str = "real",
    residuals: bool = True,
    max_iter: int = MAX_ITER,
    weights=None,
    noise_lags: int | None = None,
) -> Refinement:
    """Refine `poles` by nonlinear least squares on the LSFD model of `data`, with their covariance.

    The model of every output (and reference) is D(ω) = Σ_r [A_r/(jω − λ_r) + B_r/(jω − λ_r*)] + LR/(jω)² + UR
    (:func:`gearoma.lsfd`): B_r = A_r* and real residuals (``conjugate="real"``, an FRF) or all independent complex
    (``"independent"``, an order function of a rotating force). For fixed poles the residues are eliminated by
    least squares; the residual is minimised over the poles by Levenberg–Marquardt (variable projection). The
    covariance of the poles is (JᵀJ)⁻¹ JᵀΣJ (JᵀJ)⁻¹, Σ the noise (level per line and line-to-line correlation)
    estimated from the refined model's residual, propagated to frequency and damping to first order.

    Parameters
    ----------
    data : sequence of (freq_hz, frf)
        Groups of outputs on their own grids: `freq_hz` (n,) strictly increasing, Hz; `frf` (n_out, n_ref, n) or
        (n_out, n) complex, any unit. All groups share the poles; every output has its own residues.
    poles : array_like complex (n_modes,)
        Starting poles λ, rad/s, Im λ > 0 (e.g. ``Stabilization.select().poles``).
    conjugate : {"real", "independent"}
    residuals : bool
        Fit the lower and upper residuals.
    max_iter : int
        Most iterations.
    weights : sequence of array_like (n,), optional
        Weight per line of each group.
    noise_lags : int, optional
        Lines further apart than this carry uncorrelated noise, >= 0: for order functions from overlapping blocks,
        ⌈1/(1 − overlap)⌉ − 1 (3 at 75 % overlap), the lags at which two blocks share samples. The line-to-line
        correlation of the noise is estimated from the residual up to this lag only, so a smooth misfit of the
        model (which correlates the residual over many lines) does not count as correlated noise. Default: up to
        16 lags, while the estimate stands above its own noise.

    Returns
    -------
    Refinement
        Not `converged` (the poles are then the start): no step lowered the residual to convergence within
        `max_iter`, or a pole left the data's span or became unstable.

    Examples
    --------
    Two overlapping modes (100 Hz at 8 %, 112 Hz at 9 %) in receptances (m/N) at two outputs, refined from a start
    1 % off in frequency and 20 % off in damping:

    >>> import numpy as np
    >>> import gearoma
    >>> f = np.linspace(50.0, 200.0, 601)
    >>> fn, zeta = np.array([100.0, 112.0]), np.array([0.08, 0.09])
    >>> phi = np.array([[1.0, 1.0], [0.5, -1.0]])
    >>> w, wn = 2 * np.pi * f[:, None], 2 * np.pi * fn
    >>> frf = phi @ (1 / (wn**2 - w**2 + 2j * zeta * wn * w)).T  # m/N, (2, 601)
    >>> start = -1.2 * zeta * wn * 1.01 + 1j * wn * 1.01
    >>> fit = gearoma.refine_poles([(f, frf)], start)
    >>> fit.converged, fit.freq_hz.round(4).tolist(), (100 * fit.damping).round(4).tolist()
    (True, [100.0, 112.0], [8.0, 9.0])
    """
    groups = _groups(data, weights)
    lam = complex_array(poles, "poles", (1,)).astype(complex)
    r = _core.refine_poles(
        groups,
        np.ascontiguousarray(lam),
        conjugate=choice(conjugate, "conjugate"),
        residuals=flag(residuals, "residuals"),
        max_iter=integer(max_iter, "max_iter", minimum=1),
        noise_half_width=NOISE_HALF_WIDTH,
        noise_max_lag=noise_max_lag(noise_lags),
    )
    return Refinement(
        np.asarray(r.poles),
        bool(r.converged),
        int(r.iterations),
        float(r.cost_start),
        float(r.cost),
        np.asarray(r.freq_std),
        np.asarray(r.damping_std),
        np.asarray(r.cov),
    )


def _groups(data, weights=None) -> list:
    """`data` (and `weights`) of :func:`refine_poles` checked, as the core's (freq_hz, rows × lines, weights)."""
    if isinstance(data, (str, bytes)) or not isinstance(data, (list, tuple)):
        raise TypeError(f"data: expected a sequence of (freq_hz, frf) groups, got {type(data).__name__}")
    if weights is not None and (not isinstance(weights, (list, tuple)) or len(weights) != len(data)):
        raise ValueError("weights: must give one array per group of data")
    groups = []
    for i, g in enumerate(data):
        if not isinstance(g, (list, tuple)) or len(g) != 2:
            raise TypeError(f"data[{i}]: expected a (freq_hz, frf) pair")
        f = real_array(g[0], f"data[{i}] freq_hz")
        h = complex_array(g[1], f"data[{i}] frf", (2, 3))
        if h.shape[-1] != f.size:
            raise ValueError(f"data[{i}] frf: has {h.shape[-1]} lines but freq_hz has {f.size}")
        w = None if weights is None else real_array(weights[i], f"weights[{i}]")
        groups.append((f, np.ascontiguousarray(h.reshape(-1, f.size), dtype=complex), w))
    return groups


def _refine_in_bands(data, poles, *, conjugate: str = "real", noise_lags: int | None = None):
    """The band-by-band refinement, the fallback of `Stabilization.select(refine=True)` where the joint one is
    rejected (docs/algorithms.md §3.3): the core's BandRefinement (poles rad/s, `refined` per mode, `freq_std` Hz,
    `damping_std`, NaN where not refined). `data` and the options as :func:`refine_poles`."""
    lam = complex_array(poles, "poles", (1,)).astype(complex)
    return _core.refine_bands(
        _groups(data),
        np.ascontiguousarray(lam),
        conjugate=choice(conjugate, "conjugate"),
        residuals=True,
        max_iter=MAX_ITER,
        noise_half_width=NOISE_HALF_WIDTH,
        noise_max_lag=noise_max_lag(noise_lags),
    )
