"""pLSCF and LSCE stabilization diagrams, and the model order chosen from the data (docs/algorithms.md §3.1, §3.2)."""

from __future__ import annotations

import numpy as np

from .._validate import choice, integer, real_array
from ._arrays import band_of, frf3
from .diagram import Stabilization, diagram_of

#: ``max_order="auto"``: the diagram is computed up to this order (or what the data allow), and the model order is
#: the lowest order of :data:`AUTO_LADDER` at which the number of selected modes reaches its maximum.
AUTO_CEILING = 128
AUTO_LADDER = (8, 12, 16, 24, 32, 48, 64, 96, 128)


def ceiling(groups, n_ref: int, extra: int) -> int:
    """The highest model order the data of `groups` (``(freq_hz, data (n_out, n_ref, n))``) can fit, at most
    :data:`AUTO_CEILING`: per reference, n_out·(n + extra + 1) + n·n_ref unknowns ≤ 2·Σ lines·outputs equations."""
    equations = sum(2 * h.shape[0] * f.size for f, h in groups)
    n_out = sum(h.shape[0] for _, h in groups)
    fit = (equations - n_out * (extra + 1)) // (n_out + n_ref)
    return int(max(1, min(AUTO_CEILING, fit)))


def model_order(max_order, name: str = "max_order"):
    """An integer ≥ 1 or the string "auto"."""
    if isinstance(max_order, str):
        if max_order != "auto":
            raise ValueError(f"{name}: expected an integer >= 1 or 'auto', got {max_order!r}")
        return max_order
    return integer(max_order, name, minimum=1)


def auto_order(st: Stabilization, **select_options) -> Stabilization:
    """`st` truncated at the lowest order of :data:`AUTO_LADDER` (and its top order) at which the number of modes
    that automatic selection finds (with `select_options`) reaches its maximum over the ladder: the order where
    the count of stable clusters saturates."""
    top = int(st.orders.max())
    ladder = sorted({n for n in AUTO_LADDER if int(st.orders.min()) + 2 < n < top} | {top})
    counts = [len(st.truncated(n).select(uncertainty=False, **select_options).freq_hz) for n in ladder]
    best = ladder[int(np.argmax(counts))]
    return st.truncated(best) if best < top else st


def plscf(
    freq_hz, frf, *, max_order, band=None, constraint: str = "a0", weights=None, min_order: int = 1
) -> Stabilization:
    """Poly-reference least-squares complex frequency-domain estimator (PolyMAX) on any frequency grid.

    Real-coefficient right matrix-fraction model in z on the unit circle, solved for every model order
    `min_order…max_order` from moments computed once (Rust, parallel over orders). The frequency axis is mapped
    bilinearly, z = (1 + jωT/2)/(1 − jωT/2) with 2/T = ω_min + (ω_max − ω_min)/4 of the lines used: a rational
    H(s) stays rational of the same degree in z, without the aliased images of z = e^{jωΔt} that bias modes
    near the top of a band.

    Parameters
    ----------
    freq_hz : array_like (n_freq,)
        Strictly increasing line frequencies, Hz, ≥ 0. Uniform spacing is not required.
    frf : array_like (n_out, n_ref, n_freq) or (n_out, n_freq), complex
        FRFs (any unit: receptance, mobility, accelerance) or any responses sharing the poles.
    max_order : int or "auto"
        Highest model order n (each order has up to n·n_ref poles). "auto": chosen from the data, the order at
        which the count of stable clusters saturates (:func:`auto_order`, up to :data:`AUTO_CEILING`).
    band : (float, float), optional
        Use only the lines in [low, high] Hz; must lie inside the data.
    constraint : "a0" or "an"
        Denominator coefficient fixed to the identity (α₀ = I gives fewer spurious stable poles on noise).
    weights : array_like (n_freq,) or (n_out, n_freq), optional
        Weight per line (and output), ≥ 0; e.g. 1/σ of the FRF. Default 1.
    min_order : int
        Lowest model order computed.

    Returns
    -------
    Stabilization
        Per-order poles (rad/s), shapes and participation factors; `.select()` gives the modes.

    Examples
    --------
    Receptances (m/N) of two modes, 100 Hz at 2 % and 180 Hz at 1 % damping, at two outputs, on 401 lines from
    50 to 250 Hz; the diagram up to model order 8 gives both back:

    >>> import numpy as np
    >>> import gearoma
    >>> f = np.linspace(50.0, 250.0, 401)
    >>> fn, zeta = np.array([100.0, 180.0]), np.array([0.02, 0.01])
    >>> phi = np.array([[1.0, 1.0], [0.5, -1.0]])  # mode shapes at the two outputs
    >>> w, wn = 2 * np.pi * f[:, None], 2 * np.pi * fn
    >>> frf = phi @ (1 / (wn**2 - w**2 + 2j * zeta * wn * w)).T  # m/N, (2, 401)
    >>> stab = gearoma.plscf(f, frf, max_order=8)
    >>> stab
    Stabilization(plscf, orders 1…8, 10 poles)
    >>> modes = stab.select()
    >>> modes.freq_hz.round(3).tolist(), (100 * modes.damping).round(3).tolist()
    ([100.0, 180.0], [2.0, 1.0])
    """
    f, h = frf3(freq_hz, frf)
    max_order = model_order(max_order)
    min_order = integer(min_order, "min_order", minimum=1)
    choice(constraint, "constraint")
    w = None
    if weights is not None:
        w = real_array(weights, "weights", ndim=(1, 2))
        if w.shape not in ((f.size,), (h.shape[0], f.size)):
            raise ValueError(f"weights: expected shape ({f.size},) or ({h.shape[0]}, {f.size}), got {w.shape}")
        w = np.ascontiguousarray(np.broadcast_to(w, (h.shape[0], f.size)))
    band = band_of(band)
    kept_f, kept_h = f, h
    if band is not None:
        keep = (f >= band[0]) & (f <= band[1])
        kept_f, kept_h = f[keep], h[..., keep]
    top = ceiling([(kept_f, kept_h)], h.shape[1], 0) if max_order == "auto" else max_order
    kwargs = dict(
        max_order=top, min_order=min_order, constraint=constraint, extra_numerator=0, mapping="bilinear", band=band
    )
    recipe = ("plscf", [(f, h, w)], kwargs, None)
    st = diagram_of(recipe, "plscf", [(kept_f, kept_h)])
    return auto_order(st) if max_order == "auto" else st


def lsce(freq_hz, frf, *, max_order: int, min_order: int = 1, skip: int = 1, n_samples: int = 0) -> Stabilization:
    """Poly-reference least-squares complex exponential (time domain) from the FRFs' impulse responses.

    For cross-checks of `plscf` on uniform grids. Parameters as `plscf`; `freq_hz` must be a uniform grid of
    whole multiples of its spacing Δf (lines below the first are taken as zero); the impulse responses have
    Δt = 1/(2 f_max). `skip` leading IRF samples are left out (the t = 0 impulse of accelerance); `n_samples`
    IRF samples are used (0: half of them). Shapes are empty: labels use participation vectors. Its modes have
    no noise standard deviations (``freq_std`` is NaN).

    Examples
    --------
    Receptance (m/N) of a 100 Hz mode with 2 % damping on the uniform grid 0.5, 1, …, 400 Hz:

    >>> import numpy as np
    >>> import gearoma
    >>> f = 0.5 * np.arange(1, 801)
    >>> wn, w = 2 * np.pi * 100.0, 2 * np.pi * f
    >>> frf = (1 / (wn**2 - w**2 + 0.04j * wn * w))[None, :]  # (1 output, 800 lines)
    >>> modes = gearoma.lsce(f, frf, max_order=6).select()
    >>> modes.freq_hz.round(1).tolist(), (100 * modes.damping).round(1).tolist()
    ([100.0], [2.0])
    """
    f, h = frf3(freq_hz, frf)
    kwargs = dict(
        max_order=integer(max_order, "max_order", minimum=1),
        min_order=integer(min_order, "min_order", minimum=1),
        skip=integer(skip, "skip", minimum=0),
        n_samples=integer(n_samples, "n_samples", minimum=0),
    )
    recipe = ("lsce", [(f, h)], kwargs, None)
    return diagram_of(recipe, "lsce", [(f, h)])
