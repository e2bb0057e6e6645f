"""The inputs of :func:`gearoma.calibrate`, checked and put in the form the core takes (docs/calibration.md §1)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .._validate import pair, positive, real_scalar

__all__ = ["LoadTarget", "bands", "bounds_of", "prior_of", "start_of", "targets_of"]


@dataclass(frozen=True)
class LoadTarget:
    """What was identified at one load: frequencies (Hz; NaN not observed), optional damping ratios and shapes."""

    load: float
    freq_hz: np.ndarray
    damping: np.ndarray | None = None
    shapes: np.ndarray | None = None  # complex, (n_dofs, n_targets)
    dofs: tuple[str, ...] = ()


def _array(x, name: str, *, complex_ok: bool = False) -> np.ndarray:
    try:
        a = np.asarray(x, dtype=complex if complex_ok else float)
    except (TypeError, ValueError):
        raise TypeError(f"targets: {name} must be numbers, got {x!r}") from None
    return a


def _one(load: float, value) -> LoadTarget:
    if isinstance(value, Mapping):
        unknown = set(value) - {"freq_hz", "damping", "shapes", "dofs"}
        if unknown:
            raise ValueError(
                f"targets: unknown entries {sorted(unknown)} at {load:g} N·m; expected freq_hz, damping, shapes, dofs"
            )
        if "freq_hz" not in value:
            raise ValueError(f"targets: no 'freq_hz' at {load:g} N·m")
        freq = _array(value["freq_hz"], "freq_hz")
        damping = None if value.get("damping") is None else _array(value["damping"], "damping")
        shapes = None if value.get("shapes") is None else _array(value["shapes"], "shapes", complex_ok=True)
        dofs = tuple(value.get("dofs", ()))
    else:
        freq, damping, shapes, dofs = _array(value, "frequencies"), None, None, ()
    if freq.ndim != 1 or freq.size == 0:
        raise ValueError(f"targets: give a non-empty list of frequencies at {load:g} N·m, got shape {freq.shape}")
    bad = ~np.isnan(freq) & ~(np.isfinite(freq) & (freq > 0))
    if bad.any():
        raise ValueError(
            f"targets: frequencies must be > 0 Hz (NaN for a mode not observed), got {freq[bad][0]} at {load:g} N·m"
        )
    if np.isnan(freq).all():
        raise ValueError(f"targets: no observed frequency at {load:g} N·m (all NaN)")
    observed = freq[~np.isnan(freq)]
    if np.any(np.diff(observed) <= 0):
        raise ValueError(f"targets: the observed frequencies at {load:g} N·m must be strictly increasing")
    if damping is not None and damping.shape != freq.shape:
        raise ValueError(f"targets: damping needs one value per frequency at {load:g} N·m")
    if shapes is not None:
        if shapes.ndim != 2 or shapes.shape[1] != freq.size or len(dofs) != shapes.shape[0]:
            raise ValueError(
                f"targets: shapes must be (len(dofs), n_targets) at {load:g} N·m, got {shapes.shape} "
                f"with {len(dofs)} dofs"
            )
    return LoadTarget(load, freq, damping, shapes, dofs)


def targets_of(targets) -> list[LoadTarget]:
    """``{load N·m: frequencies}`` or ``{load: {"freq_hz", "damping", "shapes", "dofs"}}`` or a
    :class:`~gearoma.Study` (its identified modes per load) as a list of :class:`LoadTarget`, ascending in load."""
    from ..study import Study

    if isinstance(targets, Study):
        targets = {r.load: {"freq_hz": r.identified.freq_hz, "damping": r.identified.damping} for r in targets.results}
    if not isinstance(targets, Mapping):
        raise TypeError(f"targets: expected a dict {{load N·m: frequencies}} or a Study, got {type(targets).__name__}")
    if not targets:
        raise ValueError("targets: empty; give at least one load with its frequencies")
    out = []
    for load, value in targets.items():
        load = real_scalar(load, "targets")
        if not (math.isfinite(load) and load >= 0):
            raise ValueError(f"targets: loads must be finite and >= 0 N·m, got {load}")
        out.append(_one(load, value))
    loads = [t.load for t in out]
    if len(set(loads)) != len(loads):
        raise ValueError("targets: a load appears twice")
    return sorted(out, key=lambda t: t.load)


def bands(band, targets: list[LoadTarget]) -> list[tuple[float, float]]:
    """Per load: `band` (one (low, high) Hz pair, or ``{load: pair}``), default (0.9 × lowest, 1.1 × highest)."""
    out = []
    for t in targets:
        observed = t.freq_hz[~np.isnan(t.freq_hz)]
        default = (0.9 * observed.min(), 1.1 * observed.max())
        b = band.get(t.load, default) if isinstance(band, Mapping) else (default if band is None else band)
        lo, hi = pair(b, "band", increasing=True)
        if lo < 0 or observed.min() < lo or observed.max() > hi:
            raise ValueError(
                f"band: ({lo:g}, {hi:g}) Hz at {t.load:g} N·m must hold every target "
                f"({observed.min():g}–{observed.max():g} Hz)"
            )
        out.append((lo, hi))
    return out


def _per_group(value, groups: Sequence[str], name: str) -> dict:
    if isinstance(value, Mapping):
        unknown = [g for g in value if g not in groups]
        if unknown:
            raise ValueError(f"{name}: unknown group(s) {unknown}; the groups are {list(groups)}")
        return dict(value)
    return {g: value for g in groups}


def bounds_of(bounds, groups: Sequence[str]) -> tuple[list[float], list[float]]:
    """ln lower and upper bounds per group from `bounds`: None (unbounded), one (low, high) factor pair, or
    ``{group: pair}`` (others unbounded). Each pair must hold the nominal factor 1 strictly."""
    lo = [-math.inf] * len(groups)
    hi = [math.inf] * len(groups)
    if bounds is None:
        return lo, hi
    for g, b in _per_group(bounds, groups, "bounds").items():
        low, high = pair(b, "bounds", increasing=True) if b is not None else (0.0, math.inf)
        if not (0 <= low < 1 < high):
            raise ValueError(
                f"bounds: ({low:g}, {high:g}) for group {g!r} excludes the nominal factor 1; give 0 <= low < 1 < high"
            )
        i = list(groups).index(g)
        lo[i] = math.log(low) if low > 0 else -math.inf
        hi[i] = math.log(high)
    return lo, hi


def prior_of(prior, groups: Sequence[str]) -> list[tuple[float, float] | None]:
    """(ln μ, σ) per group from `prior`: None, one σ of ln factor (around 1) for every group, or ``{group: σ}`` or
    ``{group: (mean factor, σ)}``."""
    if prior is None:
        return [None] * len(groups)
    out: list[tuple[float, float] | None] = [None] * len(groups)
    for g, p in _per_group(prior, groups, "prior").items():
        if p is None:
            continue
        mean, sigma = (1.0, p) if not isinstance(p, (tuple, list)) else pair(p, "prior")
        mean = positive(mean, "prior")
        out[list(groups).index(g)] = (math.log(mean), positive(sigma, "prior"))
    return out


def start_of(start, groups: Sequence[str], lo: list[float], hi: list[float]) -> list[float]:
    """ln start factors per group from `start` (None: all 1; ``{group: factor}``), strictly inside the bounds."""
    theta = [0.0] * len(groups)
    if start is not None:
        if not isinstance(start, Mapping):
            raise TypeError(f"start: expected a dict {{group: factor}}, got {type(start).__name__}")
        for g, v in _per_group(start, groups, "start").items():
            theta[list(groups).index(g)] = math.log(positive(v, "start"))
    for g, t, a, b in zip(groups, theta, lo, hi):
        if not a < t < b:
            raise ValueError(f"start: the factor {math.exp(t):g} of group {g!r} is not inside its bounds")
    return theta
