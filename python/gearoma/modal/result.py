"""Results of modal estimation: LSFD residues and the selected modes (:class:`ModalResult`)."""

from __future__ import annotations

import csv
from dataclasses import dataclass

import numpy as np

from .. import _core
from .._validate import choice, flag, real_array
from ._arrays import complex_array, frf3, unit_max


@dataclass(frozen=True)
class Lsfd:
    """LSFD residues: D(ω) = Σ_r [A_r/(jω − λ_r) + B_r/(jω − λ_r*)] + LR/(jω)² + UR.

    `residues` A (n_out, n_ref, n_modes), `residues_conj` B (A* for a real structure), `lower`/`upper`
    (n_out, n_ref), all in the data's unit × rad/s (residues) or the data's unit × (rad/s)² (`lower`).
    `shapes` (n_out, n_modes): the residue column of the reference that sees each mode best, largest entry 1.

    Examples
    --------
    The residues of two known modes (100 Hz at 2 %, 180 Hz at 1 %) in receptances (m/N) at two outputs: the
    shapes come back, and the fitted model reproduces the data:

    >>> import numpy as np
    >>> import gearoma
    >>> f = np.linspace(50.0, 250.0, 401)
    >>> fn, zeta = np.array([100.0, 180.0]), np.array([0.02, 0.01])
    >>> phi = np.array([[1.0, 1.0], [0.5, -1.0]])  # mode shapes at the two outputs
    >>> w, wn = 2 * np.pi * f[:, None], 2 * np.pi * fn
    >>> frf = phi @ (1 / (wn**2 - w**2 + 2j * zeta * wn * w)).T  # m/N, (2, 401)
    >>> lam = -2 * np.pi * fn * zeta + 2j * np.pi * fn * np.sqrt(1 - zeta**2)  # poles, rad/s
    >>> fit = gearoma.lsfd(f, frf, lam)
    >>> fit.residues.shape  # (n_out, n_ref, n_modes)
    (2, 1, 2)
    >>> fit.shapes.real.round(3).tolist()
    [[1.0, -1.0], [0.5, 1.0]]
    >>> bool(np.allclose(fit.synthesize(f)[:, 0, :], frf))
    True
    """

    poles: np.ndarray
    residues: np.ndarray
    residues_conj: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    @property
    def shapes(self) -> np.ndarray:
        a = self.residues
        best = np.argmax(np.sum(np.abs(a) ** 2, axis=0), axis=0)  # reference per mode
        s = a[:, best, np.arange(a.shape[2])]
        return unit_max(s)

    def synthesize(self, freq_hz) -> np.ndarray:
        """The fitted model at `freq_hz` (Hz), shape (n_out, n_ref, n_freq)."""
        jw = 2j * np.pi * np.asarray(freq_hz, dtype=float)
        lam = self.poles
        with np.errstate(divide="ignore", invalid="ignore"):
            low = np.where(jw != 0, 1.0 / np.where(jw != 0, jw, 1.0) ** 2, 0.0)
        return (
            np.einsum("oir,rk->oik", self.residues, 1.0 / (jw[None] - lam[:, None]))
            + np.einsum("oir,rk->oik", self.residues_conj, 1.0 / (jw[None] - lam.conj()[:, None]))
            + self.lower[..., None] * low
            + self.upper[..., None]
        )


def lsfd(freq_hz, frf, poles, *, residuals: bool = True, conjugate: str = "real", weights=None) -> Lsfd:
    """Least-squares frequency-domain residues for known poles (the mode-shape step after pLSCF).

    Parameters
    ----------
    freq_hz : array_like (n_freq,)
        Strictly increasing line frequencies, Hz (any grid).
    frf : array_like (n_out, n_ref, n_freq) or (n_out, n_freq), complex
        Data in any unit u.
    poles : array_like (n_modes,), complex
        λ_r = −ζω_n + jω_d in rad/s with Im λ > 0 and Re λ ≤ 0 (e.g. ``ModalResult.poles``); a growing pole
        (Re λ > 0, a sign-convention slip) is refused, and so are poles the lines cannot tell apart (a ValueError
        naming ``freq_hz`` when the basis on the grid is rank-deficient, condition above 1e12).
    residuals : bool
        Fit the lower LR/(jω)² and upper UR residuals (lines at 0 Hz are then left out).
    conjugate : "real" or "independent"
        "real": B_r = A_r* and real residuals (FRFs of a real structure). "independent": A_r, B_r and the
        residuals are independent complex numbers (order functions of a rotating force, seed eq. 6).
    weights : array_like (n_freq,), optional
        Weight per line (≥ 0).

    Returns
    -------
    Lsfd
        Residues (the data's unit × rad/s) and the lower and upper residuals.

    Examples
    --------
    Residues of a 100 Hz mode with 2 % damping in a receptance of unit modal mass (m/N): A = 1/(2jω_d),
    so |A|·2ω_d = 1:

    >>> import numpy as np
    >>> import gearoma
    >>> f = np.linspace(50.0, 150.0, 201)
    >>> wn, w = 2 * np.pi * 100.0, 2 * np.pi * f
    >>> frf = (1 / (wn**2 - w**2 + 0.04j * wn * w))[None, :]
    >>> lam = wn * (-0.02 + 1j * np.sqrt(1 - 0.02**2))
    >>> a = gearoma.lsfd(f, frf, [lam]).residues[0, 0, 0]
    >>> round(float(abs(a) * 2 * lam.imag), 6)
    1.0
    """
    f, h = frf3(freq_hz, frf)
    p = complex_array(poles, "poles", (1,))
    choice(conjugate, "conjugate")
    w = None if weights is None else real_array(weights, "weights")
    no, ni, nf = h.shape
    r = _core.lsfd(f, h.reshape(no * ni, nf), p, conjugate=conjugate, residuals=flag(residuals, "residuals"), weights=w)
    nm = p.size
    return Lsfd(p, r.a.reshape(no, ni, nm), r.b.reshape(no, ni, nm), r.lower.reshape(no, ni), r.upper.reshape(no, ni))


@dataclass(frozen=True)
class ModalResult:
    """Selected modes, by ascending frequency (docs/algorithms.md §3.2, §3.6).

    Attributes
    ----------
    freq_hz, damping : ndarray (n_modes,)
        Natural frequency, Hz, and damping ratio (not %): the medians over each mode's cluster of poles.
    spread_freq_hz, spread_damping : ndarray (n_modes,)
        Standard deviations over the cluster (how much the estimate moves with the model order), Hz and ratio.
    cluster_size : ndarray of int (n_modes,)
        Model orders in each cluster.
    shapes : ndarray complex (n_out, n_modes)
        Largest entry 1 (from LSFD when the data are at hand, else from the cluster's representative pole).
    participation : ndarray complex (n_ref, n_modes)
        Participation factors of the representative poles.
    freq_std, damping_std : ndarray (n_modes,)
        Standard deviation from the noise on the data, Hz and ratio: first-order propagation of the noise, estimated
        from the residual of the fitted order of least output error, through the pLSCF estimate: the median over up
        to 5 cluster members spread over the model orders (docs/algorithms.md §3.6); with ``refined``, the refined
        model's. NaN for LSCE diagrams (no covariance).
    sweep_rate : ndarray (n_modes,)
        η = (df/dt)/(2ζf)² of the fastest order function through each mode (order-based analysis; quasi-stationary
        up to 0.1). NaN for FRFs and for order functions without times.
    min_duration_s : ndarray (n_modes,)
        Run-up length at which η would be 0.1 with the same speed profile, stretched: duration × η/0.1, s.
        The last four default to NaN (unknown) when a result is built by hand.
    refined : ndarray of bool (n_modes,)
        True where frequency, damping and σ come from the nonlinear least-squares refinement of the poles on the
        LSFD model (``select(refine=True)``, :func:`gearoma.obma`'s default; docs/algorithms.md §3.3): of all modes
        jointly, or, where that fit is rejected, of the mode's band; σ is then the refined model's (§3.6). False
        (the default) for the cluster medians of the diagram.

    Examples
    --------
    The modes a stabilization diagram selects from receptances (m/N) of two modes at two outputs:

    >>> import numpy as np
    >>> import gearoma
    >>> f = np.linspace(50.0, 250.0, 401)
    >>> fn, zeta = np.array([100.0, 180.0]), np.array([0.02, 0.01])
    >>> phi = np.array([[1.0, 1.0], [0.5, -1.0]])  # mode shapes at the two outputs
    >>> w, wn = 2 * np.pi * f[:, None], 2 * np.pi * fn
    >>> frf = phi @ (1 / (wn**2 - w**2 + 2j * zeta * wn * w)).T  # m/N, (2, 401)
    >>> modes = gearoma.plscf(f, frf, max_order=8).select()
    >>> len(modes), modes.freq_hz.round(2).tolist(), (100 * modes.damping).round(2).tolist()
    (2, [100.0, 180.0], [2.0, 1.0])
    >>> modes.cluster_size.tolist()  # model orders that agree on each mode
    [4, 4]
    >>> np.abs(modes.shapes).round(3).tolist()  # largest entry 1
    [[1.0, 1.0], [0.5, 1.0]]
    >>> modes.to_csv("modes.csv")
    """

    freq_hz: np.ndarray
    damping: np.ndarray
    spread_freq_hz: np.ndarray
    spread_damping: np.ndarray
    cluster_size: np.ndarray
    shapes: np.ndarray
    participation: np.ndarray
    freq_std: np.ndarray = None  # type: ignore[assignment]  # NaN after __post_init__
    damping_std: np.ndarray = None  # type: ignore[assignment]  # NaN after __post_init__
    sweep_rate: np.ndarray = None  # type: ignore[assignment]  # NaN after __post_init__
    min_duration_s: np.ndarray = None  # type: ignore[assignment]  # NaN after __post_init__
    refined: np.ndarray = None  # type: ignore[assignment]  # False after __post_init__

    def __post_init__(self) -> None:
        # Results built by hand (as before these fields existed) get NaN: not known, not zero.
        for name in ("freq_std", "damping_std", "sweep_rate", "min_duration_s"):
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.full(np.shape(self.freq_hz), np.nan))
        if self.refined is None:
            object.__setattr__(self, "refined", np.zeros(np.shape(self.freq_hz), bool))

    @property
    def spread(self) -> np.ndarray:
        """(n_modes, 2): standard deviation of frequency (Hz) and of damping ratio over each cluster."""
        return np.column_stack([self.spread_freq_hz, self.spread_damping])

    @property
    def poles(self) -> np.ndarray:
        """λ = −ζω_n + jω_n√(1 − ζ²), rad/s, from frequency and damping."""
        wn = 2 * np.pi * self.freq_hz
        return -self.damping * wn + 1j * wn * np.sqrt(np.clip(1 - self.damping**2, 0, None))

    def __len__(self) -> int:
        return int(self.freq_hz.size)

    def table(self) -> str:
        """The modes as a fixed-width text table: frequency and damping with their noise σ and order spread."""
        eta = bool(np.any(np.isfinite(self.sweep_rate)))
        head = (
            f"{'mode':>4} {'freq [Hz]':>11} {'σ [Hz]':>8} {'spread':>8} {'damping [%]':>11} {'σ [%]':>7}"
            f" {'spread':>7} {'orders':>6}" + (f" {'η sweep':>8} {'T(η=0.1) [s]':>12}" if eta else "")
        )
        lines = [head]
        for i in range(len(self)):
            row = (
                f"{i + 1:>4} {self.freq_hz[i]:>11.4f} {self.freq_std[i]:>8.4f} {self.spread_freq_hz[i]:>8.4f}"
                f" {100 * self.damping[i]:>11.4f} {100 * self.damping_std[i]:>7.4f}"
                f" {100 * self.spread_damping[i]:>7.4f} {self.cluster_size[i]:>6d}"
            )
            if eta:
                row += f" {self.sweep_rate[i]:>8.3g} {self.min_duration_s[i]:>12.1f}"
            lines.append(row)
        return "\n".join(lines)

    CSV_HEADER = (
        "mode",
        "freq_hz",
        "freq_std_hz",
        "spread_freq_hz",
        "damping",
        "damping_std",
        "spread_damping",
        "cluster_size",
        "sweep_rate",
        "min_duration_s",
    )

    def to_csv(self, path) -> None:
        """Write one row per mode (columns :attr:`CSV_HEADER`; Hz, ratios, s) to `path`."""
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(self.CSV_HEADER)
            for i in range(len(self)):
                w.writerow(
                    [
                        i + 1,
                        self.freq_hz[i],
                        self.freq_std[i],
                        self.spread_freq_hz[i],
                        self.damping[i],
                        self.damping_std[i],
                        self.spread_damping[i],
                        int(self.cluster_size[i]),
                        self.sweep_rate[i],
                        self.min_duration_s[i],
                    ]
                )

    def __repr__(self) -> str:
        return f"ModalResult({len(self)} modes)\n{self.table()}"
