"""Shaft angles without a tacho: from a speed trace, or from the vibration itself (the ridge of an order family).

:meth:`gearoma.ShaftAngle.from_vibration` and :meth:`gearoma.ShaftAngle.from_speed` are the entry points; this
module holds their argument handling and the :class:`Ridge` they report. The numerics are in the Rust core
(docs/algorithms.md §4). Without a pulse the angle zero is arbitrary: ``ShaftAngle.zero_known`` is False, order
phases are relative to an unknown offset (the same for every channel, so phases between channels are exact).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from . import _core
from ._validate import choice, flag, integer, optional, pair, positive, real_array, real_scalar

__all__ = ["Ridge"]

SPEED_UNITS = ("rpm", "Hz")


@dataclass(frozen=True, eq=False)
class Ridge:
    """The STFT ridge a tacholess :class:`~gearoma.ShaftAngle` was built from, frame by frame.

    Attributes
    ----------
    order : float
        The order named by the user, cycles per reference revolution.
    members : ndarray
        Every order of the family tracked jointly (harmonics and sidebands), ascending.
    rpm_range : (float, float)
        The speed range searched, rpm.
    time : ndarray, shape (n_frames,)
        Frame centres, s from the first sample.
    rpm : ndarray, shape (n_frames,)
        Ridge speed of each frame, rpm (before smoothing and demodulation).
    quality : ndarray, shape (n_frames,)
        Ridge energy ratio: the power on the members' lines over the power in the band up to ``max_freq``, 0–1.
    prominence : ndarray, shape (n_frames,)
        The ridge's comb score above the frame's median score over the speed grid, in robust standard deviations
        (a few in noise). Runs of 8 frames of 6 or more seed the ridge; a frame within 4 of a used one joins when its
        comb, re-scanned within 3 % of the speed that continues the used frames, scores 3 or more.
    used : ndarray of bool
        Frames whose speed shaped the angle (on the ridge, off the bounds of ``rpm_range``).
    at_bound, octave : ndarray of bool
        Frames on a bound of ``rpm_range``, and frames where twice or half the speed, outside it, fits better.
    frame, hop : float
        STFT frame length and hop, s.
    correction_time, correction : ndarray
        Where the demodulation corrected the ridge's angle (block centres, s) and by how much, rev (empty without
        refinement).
    """

    order: float
    members: np.ndarray
    rpm_range: tuple[float, float]
    time: np.ndarray
    rpm: np.ndarray
    quality: np.ndarray
    prominence: np.ndarray
    used: np.ndarray
    at_bound: np.ndarray
    octave: np.ndarray
    frame: float
    hop: float
    correction_time: np.ndarray
    correction: np.ndarray

    def plot(self, ax=None, *, angle=None):
        """Ridge speed (used frames as dots, the others grey) and, if ``angle`` is given, its smooth speed, over
        the ridge energy ratio; ``ax`` is a pair of axes or None. Returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 5), height_ratios=(3, 1), constrained_layout=True)
        u = self.used
        ax[0].plot(self.time[~u], self.rpm[~u], ".", color="0.7", ms=3, label="frames not used")
        ax[0].plot(self.time[u], self.rpm[u], ".", ms=3, label=f"ridge of order {self.order:g}")
        if angle is not None:
            lo, hi = angle.span
            t = np.linspace(lo, hi, 1000)
            ax[0].plot(t, angle.rpm(t), "k", lw=1, label="angle model")
        ax[0].set_ylabel("speed [rpm]")
        ax[0].legend(loc="best", fontsize="small")
        ax[1].plot(self.time, self.quality, lw=1)
        ax[1].set_ylim(0, 1)
        ax[1].set_ylabel("energy ratio")
        ax[1].set_xlabel("time [s]")
        return ax

    def __repr__(self) -> str:
        return (
            f"Ridge(order {self.order:g}, {self.members.size} members, {self.time.size} frames of "
            f"{1e3 * self.frame:.0f} ms, {int(self.used.sum())} used, rpm_range={self.rpm_range}, "
            f"median energy ratio {np.median(self.quality):.2f})"
        )


def _floats(v, name: str) -> tuple[float, ...]:
    if isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_)):
        return (positive(v, name),)
    if isinstance(v, (str, bytes)) or not isinstance(v, (Sequence, np.ndarray)):
        raise TypeError(f"{name}: expected a number or a sequence of numbers, got {type(v).__name__}")
    return tuple(positive(c, name) for c in v)


def _family(order, harmonics, sidebands, bench, max_freq: float, lo_rpm: float):
    """(fundamental, harmonics, sidebands) of the family the user names."""
    if bench is not None:
        from .model import Bench

        if not isinstance(bench, Bench):
            raise TypeError(f"bench: expected a gearoma.Bench, got {type(bench).__name__}")
    if order is None:
        if bench is None:
            raise TypeError("order: give the order to track (or a bench, whose gear-mesh order is then used)")
        order = bench.gear_mesh_order()
    order = positive(order, "order")
    fundamental = order
    if bench is not None and harmonics is None:
        # The bench's mesh family: l·gmf + s·carrier; the named order must be one of them.
        gmf, carrier = bench.gear_mesh_order(), bench.orders()["carrier"]
        l = max(1, round(order / gmf))
        if min(abs(order - (l * gmf + s * carrier)) for s in (-1, 0, 1)) > 1e-6 * order:
            raise ValueError(
                f"order: {order:g} is no member l·gmf ± carrier of the bench's mesh family (gmf {gmf:.4f}, "
                f"carrier {carrier:.4f}); pass harmonics= and sidebands= for another family"
            )
        fundamental = gmf
        if sidebands is None:
            sidebands = (carrier,)
    if harmonics is None:
        top = max(1, math.floor(max_freq / (fundamental * lo_rpm / 60.0)))
        harmonics = range(1, min(top, 2000) + 1)
    elif isinstance(harmonics, (int, np.integer)) and not isinstance(harmonics, (bool, np.bool_)):
        harmonics = range(1, integer(harmonics, "harmonics", minimum=1) + 1)
    elif isinstance(harmonics, (str, bytes)) or not isinstance(harmonics, (Sequence, np.ndarray, range)):
        raise TypeError(f"harmonics: expected an int or a sequence of ints, got {type(harmonics).__name__}")
    hs = [integer(h, "harmonics", minimum=1, maximum=2**32 - 1) for h in harmonics]
    sbs = () if sidebands is None else _floats(sidebands, "sidebands")
    return fundamental, hs, list(sbs)


def vibration_angle(
    x,
    fs,
    *,
    order,
    rpm_range,
    channels,
    harmonics,
    sidebands,
    bench,
    resolution,
    max_freq,
    max_rate,
    refine,
    refine_revs,
    crossover,
) -> tuple[_core.ShaftAngle, Ridge]:
    """Argument handling of :meth:`gearoma.ShaftAngle.from_vibration` (see there)."""
    arr = real_array(x, "x", ndim=(1, 2))
    x2 = arr.reshape(1, -1) if arr.ndim == 1 else arr
    if channels is not None:
        if isinstance(channels, (str, bytes)) or not isinstance(channels, (Sequence, np.ndarray, range)):
            raise TypeError(f"channels: expected a sequence of row indices of x, got {type(channels).__name__}")
        rows = [integer(c, "channels", minimum=0) for c in channels]
        if not rows:
            raise ValueError("channels: at least one channel is needed")
        bad = [r for r in rows if r >= x2.shape[0]]
        if bad:
            raise ValueError(f"channels: rows {bad} do not exist (x has {x2.shape[0]} channels)")
        x2 = np.ascontiguousarray(x2[rows])
    fs = positive(fs, "fs")
    lo, hi = pair(rpm_range, "rpm_range", increasing=True)
    if lo <= 0:
        raise ValueError(f"rpm_range: expected (low, high) rpm with 0 < low < high, got {rpm_range!r}")
    max_freq = 0.4 * fs if max_freq is None else positive(max_freq, "max_freq")
    fundamental, hs, sbs = _family(order, harmonics, sidebands, bench, max_freq, lo)
    if resolution is None:
        # Lines of the fundamental at the lowest speed two frame bins apart, within 0.5–20 Hz.
        resolution = min(max(fundamental * lo / 60.0 / 2.0, 0.5), 20.0)
    resolution = positive(resolution, "resolution")
    max_rate = (hi - lo) / 4.0 if max_rate is None else positive(max_rate, "max_rate")
    refine = flag(refine, "refine")
    refine_revs = positive(refine_revs, "refine_revs")
    crossover = 5.0 / resolution if crossover is None else positive(crossover, "crossover")
    track = _core.vibration_angle(
        x2,
        fs,
        fundamental,
        hs,
        sbs,
        rpm_range=(lo, hi),
        resolution=resolution,
        max_freq=max_freq,
        max_rate=max_rate,
        refine_revs=refine_revs if refine else None,
        crossover=crossover,
        dynamic_db=20.0,
    )
    ridge = Ridge(
        order=float(order if order is not None else fundamental),
        members=track.members,
        rpm_range=(lo, hi),
        time=track.time,
        rpm=track.rpm,
        quality=track.quality,
        prominence=track.prominence,
        used=track.used,
        at_bound=track.at_bound,
        octave=track.octave,
        frame=track.nperseg / fs,
        hop=track.hop / fs,
        correction_time=track.correction_time,
        correction=track.correction,
    )
    return track.angle, ridge


def speed_angle(speed, fs, *, unit: str, min_rpm) -> _core.ShaftAngle:
    """Argument handling of :meth:`gearoma.ShaftAngle.from_speed` (see there)."""
    trace = real_array(speed, "speed")
    fs = positive(fs, "fs")
    unit = choice(unit, "unit", SPEED_UNITS)
    to_rpm = 60.0 if unit == "Hz" else 1.0
    if min_rpm is None:
        if trace.size == 0 or not np.all(np.isfinite(trace)):
            raise ValueError("speed: expected a non-empty trace of finite speeds")
        top = float(trace.max()) * to_rpm
        if top <= 0:
            raise ValueError(f"speed: the trace never turns forward (its largest value is {top:g} rpm)")
        min_rpm = 0.02 * top
    min_rpm = positive(optional(real_scalar, min_rpm, "min_rpm"), "min_rpm")
    knot_every = max(1, round(0.005 * fs))
    return _core.speed_trace_angle(trace, fs, scale=to_rpm / 60.0, min_speed=min_rpm / 60.0, knot_every=knot_every)
