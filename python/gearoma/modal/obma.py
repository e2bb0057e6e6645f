"""Order-based modal analysis (docs/algorithms.md §3.3): pLSCF on order functions with LSFD shapes of complex
participation, and the sweep rate of every identified mode."""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np

from .._validate import choice, flag, integer, real_array, real_scalar
from ._arrays import band_of, complex_array
from .diagram import diagram_of
from .estimators import auto_order, ceiling, model_order
from .result import ModalResult

#: Quasi-stationary identification needs η = (df/dt)/(2ζf)² at most this (docs/algorithms.md §3.4).
MAX_SWEEP_RATE = 0.1


class SweepRateWarning(UserWarning):
    """An identified mode was swept faster than quasi-stationary identification allows (η > 0.1): its damping
    and frequency carry a sweep bias; ``ModalResult.min_duration_s`` says how long a run-up would do.

    Examples
    --------
    Order 10 of a 600 → 3000 rpm run-up in 8 s sweeps a 300 Hz mode with 1 % damping at 50 Hz/s: η ≈ 1.4, far
    above 0.1. The warning names the mode and the run-up length that would do:

    >>> import warnings
    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev
    >>> r = 10 * (10 + 5 * t) / 300.0
    >>> h = r**2 / (1 - r**2 + 0.02j * r)  # ζ = 1 %
    >>> x = np.real(h * np.exp(20j * np.pi * theta))
    >>> angle = gearoma.ShaftAngle.from_rpm(t, 60 * (10 + 5 * t))
    >>> of = gearoma.order_function(x, fs, angle, 10.0)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     _, modes = gearoma.obma(of, max_order=16)
    >>> caught[0].category.__name__, bool(modes.sweep_rate[0] > 1)
    ('SweepRateWarning', True)
    >>> print(caught[0].message)  # doctest: +ELLIPSIS
    swept too fast for quasi-stationary identification (η > 0.1): ... Hz (η 1..., needs a ... s run-up)
    """


def _order_function_arrays(of, i):
    name = f"order_functions[{i}]"
    for attr in ("order", "freq_hz", "values"):
        if not hasattr(of, attr):
            raise TypeError(f"{name}: has no attribute {attr!r} (expected an OrderFunction)")
    f = real_array(of.freq_hz, f"{name}.freq_hz")
    v = complex_array(of.values, f"{name}.values", (1, 2))
    v = v[None, :] if v.ndim == 1 else v
    if v.shape[-1] != f.size:
        raise ValueError(f"{name}.values: has {v.shape[-1]} points but freq_hz has {f.size}")
    extra = {}
    for attr in ("rpm", "time"):
        x = getattr(of, attr, None)
        if x is not None:
            x = real_array(x, f"{name}.{attr}")
            if x.size != f.size:
                raise ValueError(f"{name}.{attr}: has {x.size} points but freq_hz has {f.size}")
        extra[attr] = x
    o = np.argsort(f, kind="stable")  # a run-down comes in decreasing frequency
    f, v = f[o], v[:, o]
    rpm, time = (None if x is None else x[o] for x in (extra["rpm"], extra["time"]))
    if np.any(np.diff(f) == 0):
        k = int(np.flatnonzero(np.diff(f) == 0)[0])
        raise ValueError(
            f"{name}.freq_hz: duplicate frequency {f[k]} Hz (a speed held constant?); average or drop the repeats"
        )
    return name, f, v, rpm, time


def _fitted_lines(ofs, band, mask_ends: float, masks) -> list[tuple]:
    """(name, freq_hz, values, sweep) of each order function's lines that enter the fit (those with 2 or more):
    without the `mask_ends` fraction of its speed range at both ends, the `masks` bands and 0 Hz, inside `band`."""
    groups = []
    for i, of in enumerate(ofs):
        name, f, v, rpm, time = _order_function_arrays(of, i)
        axis = rpm if rpm is not None else f
        lo, hi = axis.min(), axis.max()
        keep = (axis >= lo + mask_ends * (hi - lo)) & (axis <= hi - mask_ends * (hi - lo)) & (f > 0)
        for mlo, mhi in masks:
            keep &= ~((f >= mlo) & (f <= mhi))
        if band is not None:
            keep &= (f >= band[0]) & (f <= band[1])
        if keep.sum() >= 2:
            sweep = None if time is None else (time[keep], float(np.ptp(time)))
            groups.append((name, f[keep], v[:, keep], sweep))
    return groups


def supported_order(order_functions, *, band=None, compensate: bool = True, mask_ends: float = 0.02) -> int:
    """The highest model order that :func:`obma` with these arguments can fit to `order_functions` (the lines it
    keeps give at least as many equations as the fit has unknowns), at most 128; 0 when no order function keeps
    2 lines. What ``max_order="auto"`` starts from; :func:`gearoma.analyze` lowers its ``max_model_order`` to it."""
    groups = _fitted_lines(list(order_functions), band, mask_ends, ())
    if not groups:
        return 0
    return ceiling([(f, v[:, None, :]) for _, f, v, _ in groups], 1, 0 if compensate else 2)


def sweep_rates(modes: ModalResult, sweeps) -> tuple[np.ndarray, np.ndarray]:
    """(η, run-up length for η = 0.1 [s]) per mode: η = (df/dt)/(2ζf)² of the fastest of the `sweeps` ((freq_hz,
    time [s]) of the lines used and the whole run's duration [s], per order function) whose lines reach the mode,
    NaN where none does; the length is the duration × η/0.1, the same speed profile stretched."""
    eta = np.full(len(modes), np.nan)
    need = np.full(len(modes), np.nan)
    for f, t, duration in sweeps:
        if f.size < 3 or np.any(np.diff(t) <= 0) or np.ptp(f) <= 0:
            continue  # no sweep to rate (one speed, or times that do not advance)
        rate = np.gradient(f, t)  # Hz/s along the run
        for k, (fk, zk) in enumerate(zip(modes.freq_hz, modes.damping)):
            if not (f[0] <= fk <= f[-1]) or zk <= 0:
                continue
            e = abs(float(np.interp(fk, f, rate))) / (2 * zk * fk) ** 2
            if not e <= eta[k]:  # NaN or smaller
                eta[k], need[k] = e, duration * e / MAX_SWEEP_RATE
    return eta, need


def _canonical_turn(values: np.ndarray) -> complex:
    """The unit factor e^{−jφ} that makes Σ |O|²·O² over the channels and lines of one order function `values`
    (n_channels, n) real and positive: a phase reference taken from the data, chiefly from its strongest
    response. An order function's phase moves with the angle's zero (by e^{−j2πo} when the zero moves one
    revolution), and the real-coefficient pLSCF numerators cannot absorb that (docs/algorithms.md §3.3); turned by
    this factor, ``values·e^{jψ}`` gives the same data for any ψ (up to the sign, which the fit ignores)."""
    s = np.sum(np.abs(values) ** 2 * values**2)
    return complex(np.exp(-0.5j * np.angle(s))) if s != 0 else 1.0 + 0j


def obma(
    order_functions,
    *,
    max_order="auto",
    band=None,
    compensate: bool = True,
    cap_hz=None,
    mask_ends: float = 0.02,
    mask_hz=(),
    constraint: str = "a0",
    min_order: int = 1,
    freqs=None,
    refine: bool = True,
    noise_lags: int | None = None,
    **select_options,
):
    """Order-based modal analysis: pLSCF on order functions, then LSFD with complex participation.

    A rotating force at ω = o·Ω gives O_p(ω) ∝ ω²(H_px(ω) − jH_py(ω)) (seed eq. 4–6). Every channel of
    every order function is an output of one common-denominator fit on its own frequency grid.

    Parameters
    ----------
    order_functions : OrderFunction or sequence of them
        Objects with `order`, `freq_hz` (n,) [Hz], `values` complex (n_channels, n), optionally `rpm` (n,) and
        `time` (n,) [s] (for the sweep rates). Unsorted frequencies (a run-down) are sorted; duplicate frequencies
        are rejected.
    max_order : int or "auto"
        Highest model order; "auto" (default): the order at which the count of stable clusters saturates, up to
        128 (docs/algorithms.md §3.2).
    band : (float, float), optional
        Frequency band, Hz.
    compensate : bool
        True: fit O/(jω)² with weight min(1, (f/cap_hz)²) per line (the division would amplify the low lines'
        noise). False: keep the ω² factor and give the numerator 2 extra degrees.
    cap_hz : float, optional
        With `compensate`, lines below `cap_hz` get weight (f/cap_hz)² (the division by (jω)² amplifies their
        noise by 1/ω²); lines above keep weight 1. Default: the lowest line used, i.e. unit weights.
    mask_ends : float
        Fraction of each order function's speed range (of its frequency range when it has no `rpm`) dropped at
        both ends, where a resonance is only partly swept.
    mask_hz : sequence of (float, float)
        Frequency bands (Hz) to drop, e.g. where another order or a fixed-frequency component crosses.
    constraint, min_order :
        As `plscf`.
    freqs : sequence of float, optional
        Manual selection at these frequencies (Hz) instead of automatic clustering.
    refine : bool
        True (default): refine the selected poles by nonlinear least squares on the LSFD model of the order functions
        (independent λ and λ* residues; :func:`refine_poles`, docs/algorithms.md §3.3), which removes the bias of
        the linearised pLSCF on heavily damped, overlapping modes; σ is then the refined model's (§3.6). Where the
        joint fit of all poles is rejected, band by band (`Stabilization.select`); ``ModalResult.refined`` says
        which modes were refined. False: the cluster medians of the diagram and the pLSCF σ.
    noise_lags : int, optional
        Lines (blocks) of an order function further apart than this share no samples, so their noise is
        uncorrelated: ⌈1/(1 − overlap)⌉ − 1 for blocks that overlap by `overlap` (3 at the default 75 %), as
        :func:`gearoma.analyze` passes. The σ's line-to-line noise correlation is then estimated up to this lag
        only, and a smooth misfit of the model (a simulated run-up's sweep and tracking leakage, the same in every
        noise realisation) no longer counts as correlated noise (docs/algorithms.md §3.6). Default: estimated up
        to 16 lags.
    **select_options :
        Passed to `Stabilization.select` (tol_freq, tol_damping, tol_mac, levels, min_fraction, uncertainty).

    Returns
    -------
    (Stabilization, ModalResult)
        The diagram, and the selected modes with shapes (n_order_functions·n_channels, n_modes) from an LSFD
        with independent complex residues of the λ and λ* terms, noise standard deviations, and the sweep rate η
        of each mode with the run-up length it needs (a :class:`SweepRateWarning` when some η exceeds 0.1).

    Examples
    --------
    A run-up from 600 to 3000 rpm in 8 s whose order 10 drives a 300 Hz mode with 5 % damping (the steady response
    of a single-mode accelerance, m/s²), and a one-pulse-per-revolution tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs  # 8 s
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev: 600 → 3000 rpm
    >>> r = 10 * (10 + 5 * t) / 300.0  # order 10's frequency over the mode's
    >>> h = r**2 / (1 - r**2 + 0.1j * r)  # the mode's accelerance, 5 % damping
    >>> x = np.real(h * np.exp(20j * np.pi * theta))  # its response to order 10, m/s²
    >>> tacho = 5 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)  # V, 1 pulse/rev
    >>> angle = gearoma.ShaftAngle.from_tacho(tacho, fs)
    >>> of = gearoma.order_function(x, fs, angle, 10.0)
    >>> stab, modes = gearoma.obma(of, max_order=16)
    >>> modes.freq_hz.round(0).tolist(), (100 * modes.damping).round(1).tolist()  # Hz, %
    ([300.0], [5.0])
    >>> bool(modes.sweep_rate[0] < 0.1)  # η = (df/dt)/(2ζf)² = 50/30² ≈ 0.055: quasi-stationary
    True
    """
    if hasattr(order_functions, "values"):
        ofs = [order_functions]
    elif isinstance(order_functions, (list, tuple)):
        ofs = list(order_functions)
    else:
        raise TypeError(
            f"order_functions: expected an OrderFunction or a sequence of them, got {type(order_functions).__name__}"
        )
    if not ofs:
        raise ValueError("order_functions: is empty")
    if not (0 <= real_scalar(mask_ends, "mask_ends") < 0.5):
        raise ValueError(f"mask_ends: must be in [0, 0.5), got {mask_ends}")
    max_order = model_order(max_order)
    band = band_of(band)
    if isinstance(mask_hz, (str, bytes)) or not isinstance(mask_hz, (list, tuple, np.ndarray)):
        raise TypeError(f"mask_hz: expected a sequence of (low, high) bands in Hz, got {type(mask_hz).__name__}")
    masks = [band_of(m, "mask_hz") for m in mask_hz]
    compensate = flag(compensate, "compensate")
    groups = _fitted_lines(ofs, band, mask_ends, masks)
    if not groups:
        raise ValueError("order_functions: no order function keeps 2 or more lines after band and masks")
    fall = np.concatenate([g[1] for g in groups])
    cap = fall.min() if cap_hz is None else real_scalar(cap_hz, "cap_hz")
    if not cap > 0:
        raise ValueError(f"cap_hz: must be > 0, got {cap_hz}")
    fit_groups: list[tuple] = []
    lsfd_data = []
    turns = []
    for _, f, v, _ in groups:
        jw2 = (2j * np.pi * f) ** 2
        lsfd_data.append((f, (v / jw2)[:, None, :]))
        # The fit sees each order function in its own phase reference, so the poles do not depend on the angle's
        # zero; the LSFD shapes (and the diagram's shapes, turned back below) keep the phases between orders.
        turns.append(_canonical_turn(v))
        v = v * turns[-1]
        comp = v / jw2
        if compensate:
            w = np.broadcast_to(np.minimum(1.0, (f / cap) ** 2), v.shape).copy()
            fit_groups.append((f, np.ascontiguousarray(comp[:, None, :]), w))
        else:
            fit_groups.append((f, np.ascontiguousarray(v[:, None, :])))
    extra = 0 if compensate else 2
    top = ceiling(lsfd_data, 1, extra) if max_order == "auto" else max_order
    # The sampled map z = e^{jωΔt}: order functions have independent λ and λ* residues, so the bilinear map's
    # exactness for a real H(s) does not apply to them, and measured it let spare poles into the span.
    kwargs = dict(
        max_order=top,
        min_order=integer(min_order, "min_order", minimum=1),
        constraint=choice(constraint, "constraint"),
        extra_numerator=extra,
        mapping="sampled",
        band=None,
    )
    recipe = ("plscf", fit_groups, kwargs, None)
    diagram = diagram_of(recipe, "plscf", lsfd_data, conjugate="independent")
    back = np.concatenate([np.full(g[2].shape[0], 1 / t) for g, t in zip(groups, turns)])[:, None]
    diagram = replace(diagram, _shapes=tuple(s * back if s.size else s for s in diagram._shapes))
    if max_order == "auto":
        diagram = auto_order(diagram, **{k: v for k, v in select_options.items() if k != "uncertainty"})
    modes = diagram.select(freqs, refine=flag(refine, "refine"), noise_lags=noise_lags, **select_options)
    eta, need = sweep_rates(modes, [(f, *sw) for _, f, _, sw in groups if sw is not None])
    modes = replace(modes, sweep_rate=eta, min_duration_s=need)
    fast = np.flatnonzero(eta > MAX_SWEEP_RATE)
    if fast.size:
        warnings.warn(
            SweepRateWarning(
                "swept too fast for quasi-stationary identification (η > 0.1): "
                + ", ".join(f"{modes.freq_hz[k]:.1f} Hz (η {eta[k]:.2g}, needs a {need[k]:.0f} s run-up)" for k in fast)
            ),
            stacklevel=2,
        )
    return diagram, modes
