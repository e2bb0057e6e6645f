"""Order tracking: tacho → shaft angle, angle-domain resampling, rpm–order maps, order functions, Vold–Kalman.

Conventions
-----------
- Angles θ are in revolutions of the reference shaft (the one the tacho watches); θ = 0 at the first accepted
  tacho pulse (or at ``t[0]`` for :meth:`ShaftAngle.from_rpm`), pulse k at θ = k/ppr.
- An order o is o cycles per reference revolution; its frequency is f = o·rpm/60 Hz.
- Complex order values c follow x(t) ≈ Re{c·e^{i2πoθ(t)}}: |c| is the order's amplitude in the chosen
  convention ("peak" A, "rms" A/√2, "power" A²/2 for maps), arg c its phase in rad at θ = 0. For a
  fractional order o = p/q the phase repeats every q revolutions; the reference cycle is the revolution
  that starts at θ = 0, so phases of fractional orders are only comparable between analyses that share
  the tacho zero.
- Arrays have time/angle/blocks on the last axis; order functions and maps always carry a channel axis first.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from . import _core
from ._validate import choice, flag, integer, pair, positive, real_array, real_scalar

__all__ = [
    "CleaningReport",
    "OrderFunction",
    "OrderMap",
    "ShaftAngle",
    "order_function",
    "order_map",
    "resample_to_angle",
    "vold_kalman",
]

#: The amplitude conventions (``amplitude=``) and order-function methods (``method=``), as the core names them.
AMPLITUDES: tuple[str, ...] = _core.OPTIONS["amplitude"]
METHODS: tuple[str, ...] = _core.OPTIONS["method"]


#: A tacho whose worst kept pulse sits further than this from a smooth timing (pulse periods) gets a warning.
TIMING_WARNING = 0.05


@dataclass(frozen=True)
class CleaningReport:
    """What :meth:`ShaftAngle.from_tacho` did to the raw edges, and how far the angle can be trusted.

    Attributes
    ----------
    levels : (float, float)
        Schmitt-trigger levels (low, high), unit of the tacho signal; the edge time is the mid-level crossing. With
        the default levels, which follow the baseline, their median over the record.
    n_edges : int
        Edges found before cleaning.
    dropped_times : ndarray
        Times of the edges dropped, s: spikes, glitches and edges off the timing of the others.
    inserted_indices : ndarray of int
        Angle indices k (angle k/ppr) of the pulses found missing.
    inserted_times : ndarray
        Where the angle model puts those missing pulses, s.
    max_period_deviation : float
        The largest distance of a kept pulse from where its neighbours put it (the cubic in angle through its
        four nearest kept pulses), in pulse periods. A clean tacho: under 0.01; a noisy one: 0.05 and more.
    rms_period_deviation : float
        The rms of those distances, pulse periods.
    duty : float
        Median fraction of a pulse period the signal stays past the mid level after an edge (NaN if unmeasured).
        Near 1 − the sensor's duty cycle, the tacho is inverted (or ``edge`` is the other one).
    baseline_drift : float
        How far the low level moves over the record (max − min), unit of the tacho signal; 0 for given levels.
    ppr : int
        Pulses per revolution.
    edge_correction : float
        Rms of the correction removed from the edge times for their sub-sample interpolation error, samples (0:
        none applied: not identified from the pulse timing, not significant, or ``edge_correction=False``).

    Examples
    --------
    A one-pulse-per-revolution tacho (V) of a 600 → 3000 rpm run-up with one pulse missing and one spike: the
    spike's edge is dropped, the missing pulse is counted (its angle index advances by two):

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev
    >>> tacho = 5.0 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)
    >>> tacho[(theta > 100) & (theta < 101)] = 0.0  # a pulse the sensor missed
    >>> tacho[(theta > 150.7) & (theta < 150.71)] = 5.0  # a spike
    >>> report = gearoma.ShaftAngle.from_tacho(tacho, fs).report
    >>> report.n_edges, report.n_dropped, report.inserted_indices.tolist()
    (239, 1, [99])
    >>> round(float(report.dropped_times[0]), 3)  # s
    6.017
    """

    levels: tuple[float, float]
    n_edges: int
    dropped_times: np.ndarray
    inserted_indices: np.ndarray
    inserted_times: np.ndarray
    max_period_deviation: float = 0.0
    rms_period_deviation: float = 0.0
    duty: float = float("nan")
    baseline_drift: float = 0.0
    ppr: int = 1
    edge_correction: float = 0.0

    @property
    def n_dropped(self) -> int:
        """Edges dropped (spikes, glitches, off the timing)."""
        return len(self.dropped_times)

    @property
    def angle_jitter_deg(self) -> float:
        """The rms timing deviation as shaft angle, degrees (360 · rms_period_deviation / ppr): about how far a
        knot of the angle model may sit from the true angle; order o's phase is o times as uncertain."""
        return 360.0 * self.rms_period_deviation / self.ppr

    def __str__(self) -> str:
        drop = ", ".join(f"{t:.6f} s" for t in self.dropped_times[:10]) or "none"
        drop += ", ..." if self.n_dropped > 10 else ""
        ins = ", ".join(f"#{k} at {t:.6f} s" for k, t in zip(self.inserted_indices[:10], self.inserted_times)) or "none"
        ins += ", ..." if len(self.inserted_indices) > 10 else ""
        return (
            f"{self.n_edges} edges between levels {self.levels[0]:.4g} / {self.levels[1]:.4g}"
            f" (baseline drift {self.baseline_drift:.3g}); "
            f"dropped {self.n_dropped}: {drop}; inserted {len(self.inserted_indices)} missing: {ins}; "
            f"timing deviation max {100 * self.max_period_deviation:.2g} %"
            f" / rms {100 * self.rms_period_deviation:.2g} % of a period"
            f" (angle jitter ≈ {self.angle_jitter_deg:.2g}°), duty {self.duty:.2f}"
        )


def _optional_scalar(x, name: str) -> float | None:
    return None if x is None else real_scalar(x, name)


def _orders(v, name: str) -> list[float]:
    """A float or a sequence of floats as a list (possibly empty)."""
    try:
        arr = np.atleast_1d(np.asarray(v, dtype=float))
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a number or a sequence of numbers, got {v!r}") from None
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected a flat sequence of orders, got shape {arr.shape}")
    return [float(o) for o in arr]


# Constructors that run Python before the core (tacholess angles): a pickle calls them again on the same inputs.
_PYTHON_BUILT = ("from_speed", "from_vibration")


class ShaftAngle:
    """The angle of the reference shaft vs time: a cubic spline t(θ) pinned at the tacho pulses.

    Build it with :meth:`from_tacho`, :meth:`from_rpm` or :meth:`from_pulse_times`; without a tacho, with
    :meth:`from_speed` (a speed-trace channel) or :meth:`from_vibration` (the ridge of an order family). Valid
    from the first to the last knot (``span``); it is never extrapolated, and queries outside raise
    ``ValueError``. Only a pulse fixes the angle zero (``zero_known``).

    Examples
    --------
    A run-up from 600 to 3000 rpm in 8 s sampled at 4 kHz, a signal of orders 10 (1 m/s² peak) and 20
    (0.5 m/s²), and a one-pulse-per-revolution tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs  # 8 s
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev: 600 → 3000 rpm
    >>> x = np.cos(20 * np.pi * theta) + 0.5 * np.cos(40 * np.pi * theta)  # m/s²
    >>> tacho = 5 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)  # V, 1 pulse/rev
    >>> angle = gearoma.ShaftAngle.from_tacho(tacho, fs)
    >>> angle
    ShaftAngle(238.00 rev over 0.0976–7.9800 s, ppr=1, 239 knots)
    >>> round(float(angle.rpm(4.0)), 1), angle.zero_known  # rev/min at 4 s
    (1800.0, True)

    The same angle from the known speed, with θ = 0 at t = 0 (rev):

    >>> exact = gearoma.ShaftAngle.from_rpm(t, 60 * (10 + 5 * t))
    >>> round(float(exact.angle(4.0)), 6), round(float(exact.time_at(80.0)), 6)  # rev at 4 s, s at 80 rev
    (80.0, 4.0)
    """

    __slots__ = ("_core", "_recipe", "ppr", "ridge")

    def __init__(self, core: _core.ShaftAngle, ppr: int, recipe: tuple | None = None, ridge=None):
        if not isinstance(core, _core.ShaftAngle):
            raise TypeError("ShaftAngle: build it with ShaftAngle.from_tacho, from_rpm or from_pulse_times")
        self._core = core
        self.ppr = ppr
        # (constructor of _core.ShaftAngle, its positional and keyword arguments): a pickle rebuilds the angle by
        # the same deterministic computation, bit for bit (Dask tasks return analyses, docs/distributed.md).
        self._recipe = recipe
        #: The :class:`~gearoma.tacholess.Ridge` of :meth:`from_vibration` (None otherwise).
        self.ridge = ridge

    @classmethod
    def _build(cls, constructor: str, args: tuple, kwargs: dict, ppr: int) -> ShaftAngle:
        if constructor in _PYTHON_BUILT:  # from_speed / from_vibration: rebuilt through this class's own method
            return getattr(cls, constructor)(*args, **kwargs)
        core = getattr(_core.ShaftAngle, constructor)(*args, **kwargs)
        return cls(core, ppr, (constructor, args, kwargs))

    def __reduce__(self):
        if self._recipe is None:
            raise TypeError("ShaftAngle: only angles built by one of its from_* constructors pickle")
        return (ShaftAngle._build, (*self._recipe, self.ppr))

    @classmethod
    def from_tacho(
        cls,
        tacho,
        fs: float,
        *,
        ppr: int = 1,
        levels=None,
        edge: str = "rising",
        delay: float = 0.0,
        smoothing: float | None = None,
        edge_correction: bool = True,
    ) -> ShaftAngle:
        """Shaft angle from a tachometer pulse signal (zebra tape, LED/laser, TTL; any unit).

        Edges: Schmitt trigger between ``levels``, with the mid-level crossing of each armed transition
        interpolated between samples. The default levels follow the signal's slow baseline: 30 % and 70 % of the
        way from its low to its high state, measured in blocks of two pulse periods (docs/algorithms.md §1).
        Cleaning against the local expected pulse interval m: a pulse high for under 30 % of the typical duty
        cycle is a spike; an interval under m/1.5 holds a glitch (the pulse whose removal leaves the intervals
        around it closest to m is dropped); an interval of about j·m means j − 1 missing pulses (the angle index
        advances by j; no knot is invented); a pulse more than 10 % of a period from where its neighbours put it
        is dropped. :attr:`report` says what was done and how consistent the kept pulses are; a warning is given
        when the worst of them is more than 5 % of a period off (the angle is then uncertain).

        The interpolated crossing misses the true edge instant by an error that depends on where the edge falls
        between two samples (up to 0.045 samples for edges two samples wide). With ``edge_correction`` (the
        default) that error is estimated from the pulses' own timing, as a periodic function of the sub-sample
        phase, and removed where it is identified: on a run-up, two-sample edges are then timed to about 10⁻⁴
        samples instead of 0.03 (docs/algorithms.md §1). :attr:`CleaningReport.edge_correction` says how much
        was removed.

        Parameters
        ----------
        tacho : array_like, shape (n_samples,)
            The pulse signal.
        fs : float
            Sampling rate, Hz.
        ppr : int
            Pulses per revolution of the reference shaft (>= 1): pulse k is at angle k/ppr rev.
        levels : (float, float), optional
            Schmitt-trigger (low, high) levels, unit of ``tacho``.
        edge : str
            ``"rising"`` (default) or ``"falling"``: the edge that marks the angle.
        delay : float
            Tacho delay, s: the pulse is recorded ``delay`` after the shaft passes its angle. The pulse times
            are moved ``delay`` earlier, which lowers the phase of order o at f Hz by 2π·o·f·delay.
        smoothing : float, optional
            Rms pulse-timing jitter, s, to smooth away with a smoothing spline, >= 0 (default, or 0: no jitter,
            interpolate).
        edge_correction : bool
            Remove the edge times' sub-sample interpolation error where the pulse timing identifies it (default
            True).
        """
        arr = real_array(tacho, "tacho")
        fs = real_scalar(fs, "fs")
        ppr = integer(ppr, "ppr", minimum=1)
        if levels is not None:
            try:
                lo, hi = levels
            except (TypeError, ValueError):
                raise TypeError(f"levels: expected (low, high), got {levels!r}") from None
            levels = (real_scalar(lo, "levels"), real_scalar(hi, "levels"))
        edge = choice(edge, "edge")
        options = dict(
            ppr=ppr,
            levels=levels,
            edge=edge,
            delay=real_scalar(delay, "delay"),
            smoothing=_optional_scalar(smoothing, "smoothing"),
            edge_correction=flag(edge_correction, "edge_correction"),
        )
        angle = cls._build("from_tacho", (arr, fs), options, ppr)
        rep = angle.report
        if rep is not None and rep.max_period_deviation > TIMING_WARNING:
            warnings.warn(
                f"tacho: the pulse timing is inconsistent: a kept pulse sits {100 * rep.max_period_deviation:.0f} % "
                f"of a period from where its neighbours put it (rms {100 * rep.rms_period_deviation:.1f} %, "
                f"{rep.n_dropped} of {rep.n_edges} edges dropped); the shaft angle is uncertain by about "
                f"{rep.angle_jitter_deg:.2g}° rms (order o: o times that in phase). See ShaftAngle.report.",
                UserWarning,
                stacklevel=2,
            )
        return angle

    @classmethod
    def from_rpm(cls, t, rpm) -> ShaftAngle:
        """Shaft angle from a known speed: ``rpm`` [rev/min] (> 0) at times ``t`` [s] (strictly increasing).

        θ(t) is the exact integral of the cubic spline through rpm/60, with θ = 0 at ``t[0]``; the speed of the
        model equals ``rpm`` at every given time.
        """
        return cls._build("from_rpm", (real_array(t, "t"), real_array(rpm, "rpm")), {}, 1)

    @classmethod
    def from_pulse_times(cls, times, ppr: int = 1, *, smoothing: float | None = None) -> ShaftAngle:
        """Shaft angle from clean pulse times [s] (an encoder): pulse k at angle k/ppr rev, no cleaning."""
        ppr = integer(ppr, "ppr", minimum=1)
        options = {"smoothing": _optional_scalar(smoothing, "smoothing")}
        return cls._build("from_pulse_times", (real_array(times, "times"), ppr), options, ppr)

    @classmethod
    def from_speed(cls, speed, fs: float, *, unit: str = "rpm", min_rpm: float | None = None) -> ShaftAngle:
        """Shaft angle from a speed-trace channel (a drive's speed output, a frequency-to-voltage converter).

        θ is the trapezoidal integral of the trace, with knots every 5 ms, from the first sample at or above
        ``min_rpm`` to the last (``span``); θ = 0 there. A speed trace has no angle mark: ``zero_known`` is False.

        Parameters
        ----------
        speed : array_like, shape (n_samples,)
            The trace, in ``unit``; signals analysed with the angle must have its length.
        fs : float
            Sampling rate, Hz.
        unit : str
            ``"rpm"`` (rev/min, default) or ``"Hz"`` (rev/s).
        min_rpm : float, optional
            Lowest speed the model covers, rpm (default: 2 % of the trace's maximum).
        """
        from .tacholess import speed_angle

        recipe = ("from_speed", (speed, fs), {"unit": unit, "min_rpm": min_rpm})
        return cls(speed_angle(speed, fs, unit=unit, min_rpm=min_rpm), 1, recipe)

    @classmethod
    def from_vibration(
        cls,
        x,
        fs: float,
        *,
        order: float | None,
        rpm_range,
        channels=None,
        harmonics=None,
        sidebands=None,
        bench=None,
        resolution: float | None = None,
        max_freq: float | None = None,
        max_rate: float | None = None,
        refine: bool = True,
        refine_revs: float = 1.0,
        crossover: float | None = None,
    ) -> ShaftAngle:
        """Tacholess shaft angle: the ridge of an order family in the vibration, demodulated and integrated.

        1. Ridge (docs/algorithms.md §4): STFT frames (Hann, ``1/resolution`` s, hop a quarter, power summed
           over the channels) as log spectra; every candidate speed in ``rpm_range`` scores the comb of the
           family's members (harmonics h·f and sidebands h·f ± c) below ``max_freq``; a Viterbi path whose speed
           changes by at most ``max_rate`` maximises the summed score, refined off the speed grid. Each frame's
           energy ratio (``ridge.quality``) says how much of the band the ridge holds.
        2. The speeds of the frames on the ridge, through a smoothing spline, integrated exactly to θ₀(t).
        3. With ``refine``: the phase of every member's narrow-band order signal on θ₀ (blocks of ``refine_revs``
           revolutions), fused over members and channels by a weighted median, corrects θ₀ on time scales
           shorter than ``crossover`` (speed changes the ridge cannot see; the slow part of the phase is the
           structural phase of the transfer path and is left to the ridge).

        The angle zero is arbitrary (θ = 0 at the first used frame; ``zero_known`` is False): order phases carry
        an unknown offset, the same for every channel, so phases between channels are exact.

        Parameters
        ----------
        x : array_like, shape (n,) or (n_channels, n)
            Vibration signal(s), any unit; signals analysed with the angle must have length n.
        fs : float
            Sampling rate, Hz.
        order : float
            The order to track, cycles per reference revolution (the angle is of that reference shaft), e.g. the
            gear-mesh order. With ``bench`` it may be None (the bench's gear-mesh order) or any member
            l·gmf ± carrier of the bench's mesh family.
        rpm_range : (float, float)
            Speed range of the reference shaft to search, rpm (0 < low < high). Frames outside it are not used;
            a ridge that sits on a bound, or whose double or half outside the range fits better, over most of the
            record is an error.
        channels : sequence of int, optional
            Rows of ``x`` to track the ridge on (default: all).
        harmonics : int or sequence of int, optional
            Harmonics h of ``order`` in the family (an int H: 1…H; default: all below ``max_freq`` at the lowest
            speed).
        sidebands : float or sequence of float, optional
            Sideband spacings c, orders: each harmonic also contributes h·order ± c (default: the bench's carrier
            order with ``bench``, else none).
        bench : gearoma.Bench, optional
            Makes the default family the bench's mesh family: harmonics of its gear-mesh order with carrier
            sidebands (on a fixed ring sensor the mesh fundamental is weak and l·gmf ± carrier carry the energy).
        resolution : float, optional
            STFT line spacing, Hz (default: half the fundamental's frequency at the lowest speed, within
            0.5–20 Hz).
        max_freq : float, optional
            Highest member frequency used, Hz (default 0.4·fs).
        max_rate : float, optional
            Largest speed change of the ridge, rpm/s (default: the width of ``rpm_range`` per 4 s; raise it for
            faster run-ups: the limit keeps the ridge from jumping to a harmonic's alias).
        refine : bool
            Apply the demodulation step (default True).
        refine_revs : float
            Block length of the narrow-band order signals, rev.
        crossover : float, optional
            Time scale below which the demodulated phase corrects the ridge, s (default: five frames).

        Returns
        -------
        ShaftAngle
            With ``ridge`` (:class:`~gearoma.tacholess.Ridge`) and ``zero_known`` False.

        Raises
        ------
        ValueError
            ``order``: no ridge of the family (too few frames whose lines stand 4× above the power between them);
            ``rpm_range``: the speed lies outside the range; or any bad argument, named.
        """
        from .tacholess import vibration_angle

        options = {
            "order": order,
            "rpm_range": rpm_range,
            "channels": channels,
            "harmonics": harmonics,
            "sidebands": sidebands,
            "bench": bench,
            "resolution": resolution,
            "max_freq": max_freq,
            "max_rate": max_rate,
            "refine": refine,
            "refine_revs": refine_revs,
            "crossover": crossover,
        }
        core, ridge = vibration_angle(x, fs, **options)
        return cls(core, 1, ("from_vibration", (x, fs), options), ridge)

    def _eval(self, fn, v, name):
        arr = real_array(v, name, ndim=(0, 1))  # first: a ragged list is refused by name, not by np.ndim
        a, b = fn(arr)  # 1-D (real_array makes a 0-D input 1-D)
        return (a[0], b[0]) if np.ndim(v) == 0 else (a, b)

    def angle(self, t):
        """Shaft angle θ(t), rev (scalar or array like ``t`` [s])."""
        return self._eval(self._core.angle, t, "t")[0]

    def rpm(self, t):
        """Shaft speed at ``t`` [s], rev/min (60 / t′(θ))."""
        return 60.0 * self._eval(self._core.angle, t, "t")[1]

    def time_at(self, theta):
        """Time t(θ), s, at angle(s) ``theta`` [rev]."""
        return self._eval(self._core.time_at, theta, "theta")[0]

    @property
    def span(self) -> tuple[float, float]:
        """(first, last) time of the model, s."""
        return self._core.span

    @property
    def top_rpm(self) -> float:
        """The highest speed of the model over its span, rev/min (exact for the spline, not sampled): the speed at
        which the usable band 0.4·fs of a record sets the highest order, 0.4·fs·60/top_rpm."""
        return self._core.top_rpm

    @property
    def revolutions(self) -> tuple[float, float]:
        """(first, last) angle of the model, rev."""
        return self._core.revolutions

    @property
    def zero_known(self) -> bool:
        """Whether θ = 0 is a physical mark (a tacho or encoder pulse). False for angles built from a speed or a
        ridge: their zero is the start of the model, so order phases are relative (the same offset for every
        channel)."""
        return self._core.zero_known

    @property
    def pulse_times(self) -> np.ndarray:
        """Times of the knots (clean pulses, delay removed), s."""
        return self._core.pulse_times

    @property
    def pulse_angles(self) -> np.ndarray:
        """Angles of the knots, rev."""
        return self._core.pulse_angles

    @property
    def fs(self) -> float | None:
        """Sampling rate of the record the angle was derived from (tacho, speed trace, vibration), Hz (None
        otherwise)."""
        return self._core.fs

    @property
    def n_samples(self) -> int | None:
        """Length of the record the angle was derived from (None otherwise); signals analysed with it must match."""
        return self._core.n_samples

    @property
    def report(self) -> CleaningReport | None:
        """The cleaning report of :meth:`from_tacho` (None otherwise)."""
        rep = self._core.report
        if rep is None:
            return None
        times = self.time_at(rep.inserted / self.ppr) if rep.inserted.size else np.empty(0)
        return CleaningReport(
            rep.levels,
            rep.n_edges,
            rep.dropped,
            rep.inserted,
            np.atleast_1d(times),
            rep.max_deviation,
            rep.rms_deviation,
            rep.duty,
            rep.baseline_drift,
            self.ppr,
            rep.edge_correction,
        )

    def __repr__(self) -> str:
        (t0, t1), (a, b) = self.span, self.revolutions
        source = "" if self.ridge is None else f", from the ridge of order {self.ridge.order:g}"
        zero = "" if self.zero_known else ", zero unknown"
        return (
            f"ShaftAngle({b - a:.2f} rev over {t0:.4f}–{t1:.4f} s, ppr={self.ppr}, {len(self.pulse_times)} knots"
            f"{source}{zero})"
        )


def _angle(angle) -> _core.ShaftAngle:
    if not isinstance(angle, ShaftAngle):
        raise TypeError(f"angle: expected a gearoma.ShaftAngle, got {type(angle).__name__}")
    return angle._core


def _signal(x):
    arr = real_array(x, "x", ndim=(1, 2))
    if arr.size == 0:
        raise ValueError(f"x: has no samples (shape {arr.shape})")
    return arr, (arr.reshape(1, -1) if arr.ndim == 1 else arr)


def _channels(channels, n: int) -> tuple[str, ...]:
    if channels is None:
        return tuple(f"ch{i}" for i in range(n))
    if isinstance(channels, (str, bytes)) or not isinstance(channels, (list, tuple, np.ndarray)):
        raise TypeError(f"channels: expected a sequence of {n} channel names, got {type(channels).__name__}")
    names = tuple(str(c) for c in channels)
    if len(names) != n:
        raise ValueError(f"channels: {len(names)} names for {n} channels")
    return names


def _spr(samples_per_rev):
    return None if samples_per_rev is None else integer(samples_per_rev, "samples_per_rev", minimum=4)


def resample_to_angle(
    x, fs: float, angle: ShaftAngle, *, samples_per_rev: int, max_order: float | None = None, speed_floor: float = 0.02
) -> tuple[np.ndarray, np.ndarray]:
    """Computed order tracking: resample ``x`` onto the uniform angle grid θⱼ = j / samples_per_rev.

    A windowed-sinc kernel (Kaiser, 32 taps at the time-domain rate, polyphase table) evaluates ``x`` at
    t(θⱼ). Anti-aliasing is in the angle domain: the kernel's passband is a fixed order band (flat within
    0.001 dB up to ``max_order``, ≥ 95 dB down from 1.5 × max_order), which in time follows the speed — what a
    dense angle grid, an FIR low-pass in angle and decimation compute, fused into one kernel. Below
    ``speed_floor`` × the top speed the kernel stops widening (bounded work near standstill; orders may alias
    there). Content above 0.4·fs is attenuated by the time-domain limit of the kernel.

    Parameters
    ----------
    x : array_like, shape (n,) or (n_channels, n)
        Signal(s), any unit; with a tacho-derived ``angle``, n must equal the tacho's length.
    fs : float
        Sampling rate, Hz.
    angle : ShaftAngle
    samples_per_rev : int
        Output samples per revolution (>= 4).
    max_order : float, optional
        Alias-free order bandwidth (default and maximum: 0.4 × samples_per_rev).
    speed_floor : float
        Fraction of the top speed below which the anti-aliasing stops following the speed, in (0, 1].

    Returns
    -------
    theta : ndarray, shape (m,)
        Output angles, rev (the span where the angle model and the kernel both have data).
    y : ndarray, shape (m,) or (n_channels, m)
        Resampled signal, unit of x.

    Examples
    --------
    A run-up from 600 to 3000 rpm in 8 s sampled at 4 kHz, a signal of orders 10 (1 m/s² peak) and 20
    (0.5 m/s²), and a one-pulse-per-revolution tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs  # 8 s
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev: 600 → 3000 rpm
    >>> x = np.cos(20 * np.pi * theta) + 0.5 * np.cos(40 * np.pi * theta)  # m/s²
    >>> tacho = 5 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)  # V, 1 pulse/rev
    >>> angle = gearoma.ShaftAngle.from_tacho(tacho, fs)
    >>> theta_j, y = gearoma.resample_to_angle(x, fs, angle, samples_per_rev=64)
    >>> float(theta_j[1] - theta_j[0])  # rev
    0.015625

    In the angle domain the orders are plain cosines of θ (the tacho's zero is a pulse, whole revolutions from the
    true one):

    >>> truth = np.cos(20 * np.pi * theta_j) + 0.5 * np.cos(40 * np.pi * theta_j)
    >>> bool(np.abs(y - truth).max() < 0.01)
    True
    """
    arr, x2 = _signal(x)
    r = _core.resample_to_angle(
        x2,
        real_scalar(fs, "fs"),
        _angle(angle),
        samples_per_rev=integer(samples_per_rev, "samples_per_rev", minimum=4),
        max_order=_optional_scalar(max_order, "max_order"),
        speed_floor=real_scalar(speed_floor, "speed_floor"),
    )
    return r.theta, (r.y[0] if arr.ndim == 1 else r.y)


def _db(v: np.ndarray, amplitude: str) -> np.ndarray:
    with np.errstate(divide="ignore"):
        return (10.0 if amplitude == "power" else 20.0) * np.log10(np.abs(v))


@dataclass(frozen=True)
class OrderMap:
    """An rpm–order map: order spectra of angle blocks.

    Attributes
    ----------
    orders : ndarray, shape (n_orders,)
        Order lines k / revs_per_block, cycles per reference revolution.
    rpm, rpm_min, rpm_max : ndarray, shape (n_blocks,)
        Window-weighted mean, minimum and maximum speed over each block, rev/min.
    time : ndarray, shape (n_blocks,)
        Time at each block's centre angle, s.
    values : ndarray, shape (n_channels, n_orders, n_blocks)
        Magnitudes in the ``amplitude`` convention: a tone of peak A on a line reads A ("peak"), A/√2
        ("rms") or A²/2 ("power"), unit of x (squared for power). Off a line the Hann window reads up to
        1.42 dB low: use :meth:`order_cut` for a band reading.

    Examples
    --------
    A run-up from 600 to 3000 rpm in 8 s sampled at 4 kHz, a signal of orders 10 (1 m/s² peak) and 20
    (0.5 m/s²), and a one-pulse-per-revolution tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs  # 8 s
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev: 600 → 3000 rpm
    >>> x = np.cos(20 * np.pi * theta) + 0.5 * np.cos(40 * np.pi * theta)  # m/s²
    >>> tacho = 5 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)  # V, 1 pulse/rev
    >>> angle = gearoma.ShaftAngle.from_tacho(tacho, fs)
    >>> om = gearoma.order_map(x, fs, angle, max_order=25.0)
    >>> om.values.shape  # (channels, order lines, blocks)
    (1, 101, 235)
    >>> om.values[0, [40, 80]].mean(axis=1).round(4).tolist()  # lines 10 and 20, m/s² peak
    [1.0, 0.5]
    >>> round(float(om.order_cut(20.0).mean()), 4)  # the band reading of order 20
    0.5
    """

    orders: np.ndarray
    rpm: np.ndarray
    time: np.ndarray
    values: np.ndarray
    amplitude: str
    channels: tuple[str, ...]
    revs_per_block: float
    samples_per_rev: int
    rpm_min: np.ndarray = field(repr=False)
    rpm_max: np.ndarray = field(repr=False)

    def order_cut(self, order: float, *, width: float | None = None) -> np.ndarray:
        """Band reading of one order, shape (n_channels, n_blocks), in the map's convention.

        Sums the power of the lines within ±width/2 of ``order`` (default width: 5 lines, the Hann main lobe
        plus a line) and divides by the window's noise bandwidth (1.5 lines), so a tone reads its amplitude
        whether or not it falls on a line.
        """
        order = real_scalar(order, "order")
        res = 1.0 / self.revs_per_block
        width = 5.0 * res if width is None else positive(width, "width")
        sel = np.abs(self.orders - order) <= width / 2 + 1e-9 * res
        if not sel.any():
            raise ValueError(f"order: no line of the map lies within ±width/2 = ±{width / 2} of {order}")
        power = {"peak": self.values**2 / 2, "rms": self.values**2, "power": self.values}[self.amplitude]
        band = power[:, sel, :].sum(axis=1) / 1.5
        return {"peak": np.sqrt(2 * band), "rms": np.sqrt(band), "power": band}[self.amplitude]

    def plot(
        self,
        ax=None,
        *,
        channel: int = 0,
        dynamic_range_db: float = 60.0,
        relative: bool = False,
        order_range: tuple[float, float] | None = None,
    ):
        """Colour map of the order spectrum in dB, rpm vs order, the top `dynamic_range_db` dB; returns the axes.

        `relative`: dB re the map's maximum (the colour scale runs from −`dynamic_range_db` to 0), else dB re 1 unit
        of the data; with `order_range` (low, high) the maximum is taken over the orders shown (default the whole
        map). Order lines narrower than two pixels of the axes are max-pooled, so that none drops out of the picture.

        Examples
        --------
        >>> import numpy as np, gearoma
        >>> fs = 2000.0
        >>> t = np.arange(0, 8.0, 1 / fs)
        >>> angle = gearoma.ShaftAngle.from_speed(300.0 + 75.0 * t, fs)  # a run-up 300 → 900 rpm
        >>> om = gearoma.order_map(np.sin(2 * np.pi * 5 * (5.0 * t + 0.625 * t**2)), fs, angle, max_order=20)
        >>> ax = om.plot(relative=True, order_range=(2, 8))
        >>> ax.collections[0].get_clim()
        (-60.0, 0.0)
        """
        import matplotlib.pyplot as plt

        dynamic_range_db = positive(dynamic_range_db, "dynamic_range_db")
        relative = flag(relative, "relative")
        if order_range is not None:
            order_range = pair(order_range, "order_range", increasing=True)
        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4.5))
        orders, db = self.orders, _db(self.values[channel], self.amplitude)
        if order_range is not None:
            res = 1.0 / self.revs_per_block
            sel = (orders >= order_range[0] - res) & (orders <= order_range[1] + res)
            if sel.sum() >= 2:
                orders, db = orders[sel], db[sel]
        # Lines narrower than two pixels are max-pooled, so that no order line drops out of the picture.
        k = int(np.ceil(orders.size / max(ax.get_window_extent().width / 2.0, 1.0)))
        if k > 1 and orders.size >= 2 * k:
            m = orders.size // k * k
            orders = orders[:m].reshape(-1, k).mean(axis=1)
            db = db[:m].reshape(-1, k, db.shape[1]).max(axis=1)
        top = np.nanmax(db[np.isfinite(db)]) if np.isfinite(db).any() else 0.0
        if relative:
            db, top = db - top, 0.0
        mesh = ax.pcolormesh(orders, self.rpm, db.T, shading="nearest", vmin=top - dynamic_range_db, vmax=top)
        label = "dB re the maximum" if relative else f"{self.amplitude} [dB]"
        ax.figure.colorbar(mesh, ax=ax, label=f"{self.amplitude}, {label}" if relative else label)
        if order_range is not None:
            ax.set_xlim(*order_range)
        ax.set_xlabel("order")
        ax.set_ylabel("speed [rpm]")
        ax.set_title(f"order map, {self.channels[channel]}")
        return ax


def order_map(
    x,
    fs: float,
    angle: ShaftAngle,
    *,
    max_order: float,
    revs_per_block: float = 4.0,
    overlap: float = 0.75,
    amplitude: str = "peak",
    channels=None,
    samples_per_rev: int | None = None,
    speed_floor: float = 0.02,
) -> OrderMap:
    """rpm–order map: Hann-windowed order spectra of blocks of ``revs_per_block`` revolutions.

    Parameters
    ----------
    x : array_like, shape (n,) or (n_channels, n)
        Signal(s), any unit; time on the last axis.
    fs : float
        Sampling rate, Hz.
    angle : ShaftAngle
    max_order : float
        Highest order shown (also the resampling's alias-free bandwidth).
    revs_per_block : float
        Revolutions per block (order resolution 1/revs_per_block), rounded to whole angle samples.
    overlap : float
        Fraction of a block shared with the next, in [0, 1).
    amplitude : str
        ``"peak"`` (default), ``"rms"`` or ``"power"``.
    channels : sequence of str, optional
        Channel names.
    samples_per_rev : int, optional
        Angle grid (default: the next power of two >= 2.5 × max_order).
    speed_floor : float
        See :func:`resample_to_angle`.

    Examples
    --------
    A run-up from 600 to 3000 rpm in 8 s sampled at 4 kHz, a signal of orders 10 (1 m/s² peak) and 20
    (0.5 m/s²), and a one-pulse-per-revolution tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs  # 8 s
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev: 600 → 3000 rpm
    >>> x = np.cos(20 * np.pi * theta) + 0.5 * np.cos(40 * np.pi * theta)  # m/s²
    >>> tacho = 5 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)  # V, 1 pulse/rev
    >>> angle = gearoma.ShaftAngle.from_tacho(tacho, fs)
    >>> om = gearoma.order_map(x, fs, angle, max_order=25.0, revs_per_block=4.0)
    >>> om.orders[[40, 80]].tolist(), om.values[0, [40, 80]].mean(axis=1).round(4).tolist()  # m/s² peak
    ([10.0, 20.0], [1.0, 0.5])
    >>> om.rpm[[0, -1]].round(0).tolist()  # first and last block, rev/min
    [684.0, 2982.0]
    """
    _arr, x2 = _signal(x)
    amplitude = choice(amplitude, "amplitude")
    m = _core.order_map(
        x2,
        real_scalar(fs, "fs"),
        _angle(angle),
        max_order=real_scalar(max_order, "max_order"),
        samples_per_rev=_spr(samples_per_rev),
        revs_per_block=real_scalar(revs_per_block, "revs_per_block"),
        overlap=real_scalar(overlap, "overlap"),
        amplitude=amplitude,
        speed_floor=real_scalar(speed_floor, "speed_floor"),
    )
    b = m.blocks
    return OrderMap(
        m.orders,
        b.rpm,
        b.time,
        m.values,
        amplitude,
        _channels(channels, x2.shape[0]),
        m.revs_per_block,
        m.samples_per_rev,
        b.rpm_min,
        b.rpm_max,
    )


@dataclass(frozen=True)
class OrderFunction:
    """The complex amplitude of one order vs speed, time and frequency.

    Attributes
    ----------
    order : float
        Cycles per reference-shaft revolution.
    rpm : ndarray, shape (n,)
        Window-weighted mean speed of each block, rev/min.
    time : ndarray, shape (n,)
        Time at each block's centre angle, s.
    values : ndarray of complex128, shape (n_channels, n)
        c with x ≈ Re{c·e^{i2π·order·θ}}, in the ``amplitude`` convention ("peak" or "rms") and the unit of x;
        phase in rad referenced to θ = 0 (``reference="tacho"``) or to a reference channel.
    amplitude, method, reference : str
    channels : tuple of str

    ``freq_hz = order·rpm/60`` ascends with rpm in a run-up; in a run-down it descends: :meth:`sorted` returns
    the blocks in ascending frequency, as the modal estimators need.

    Examples
    --------
    A run-up from 600 to 3000 rpm in 8 s sampled at 4 kHz, a signal of orders 10 (1 m/s² peak) and 20
    (0.5 m/s²), and a one-pulse-per-revolution tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs  # 8 s
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev: 600 → 3000 rpm
    >>> x = np.cos(20 * np.pi * theta) + 0.5 * np.cos(40 * np.pi * theta)  # m/s²
    >>> tacho = 5 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)  # V, 1 pulse/rev
    >>> angle = gearoma.ShaftAngle.from_tacho(tacho, fs)
    >>> of = gearoma.order_function(x, fs, angle, 20.0)
    >>> of  # doctest: +ELLIPSIS
    OrderFunction(order=20, 235 blocks 684–2982 rpm, channels=('ch0',), method='cot', ...)
    >>> of.values.shape, of.freq_hz[[0, -1]].round(1).tolist()  # Hz
    ((1, 235), [227.9, 994.0])
    >>> fast = of.select(of.rpm > 2000)  # the blocks above 2000 rpm
    >>> fast.values.shape
    (1, 136)
    """

    order: float
    rpm: np.ndarray
    time: np.ndarray
    values: np.ndarray
    amplitude: str = "peak"
    channels: tuple[str, ...] = ("ch0",)
    method: str = "cot"
    reference: str = "tacho"
    rpm_min: np.ndarray | None = field(default=None, repr=False)
    rpm_max: np.ndarray | None = field(default=None, repr=False)

    @property
    def freq_hz(self) -> np.ndarray:
        """Frequency of the order at each block, Hz (order·rpm/60)."""
        return self.order * self.rpm / 60.0

    def select(self, mask) -> OrderFunction:
        """The blocks where boolean ``mask`` (shape (n,)) is true, or at the given block indices."""
        idx = np.asarray(mask)
        if idx.size == 0:
            idx = idx.astype(int)  # select([]): no blocks
        if idx.dtype == bool:
            if idx.shape != self.rpm.shape:
                raise ValueError(f"mask: expected shape {self.rpm.shape}, got {idx.shape}")
        elif idx.dtype.kind not in "iu" or idx.ndim != 1:
            raise TypeError(
                f"mask: expected a boolean mask or a 1-D array of block indices, got {idx.dtype} {idx.shape}"
            )
        elif idx.size and not (-self.rpm.size <= idx.min() and idx.max() < self.rpm.size):
            raise ValueError(
                f"mask: block indices must be in [-{self.rpm.size}, {self.rpm.size}), got {idx.min()}…{idx.max()}"
            )

        def pick(a):
            return None if a is None else a[idx]

        return replace(
            self,
            rpm=self.rpm[idx],
            time=self.time[idx],
            values=self.values[:, idx],
            rpm_min=pick(self.rpm_min),
            rpm_max=pick(self.rpm_max),
        )

    def sorted(self) -> OrderFunction:
        """The blocks in strictly increasing frequency (a run-down reversed).

        Raises ``ValueError`` if two blocks share a frequency (a speed plateau): choose blocks with
        :meth:`select` first.
        """
        order = np.argsort(self.freq_hz, kind="stable")
        out = self.select(order)
        if np.any(np.diff(out.freq_hz) <= 0):
            raise ValueError(
                "freq_hz: blocks repeat a frequency (constant speed); pick a strictly monotonic part with select()"
            )
        return out

    def plot(self, ax=None, *, channel: int | None = None):
        """Amplitude (dB) and phase (deg) vs rpm; ``ax`` is a pair of axes or None. Returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
        rows = range(self.values.shape[0]) if channel is None else [channel]
        for c in rows:
            ax[0].plot(self.rpm, _db(self.values[c], "peak"), label=self.channels[c])
            ax[1].plot(self.rpm, np.degrees(np.angle(self.values[c])), ".", ms=3)
        ax[0].set_ylabel(f"order {self.order:g}, {self.amplitude} [dB]")
        ax[1].set_ylabel(f"phase vs {self.reference} [deg]")
        ax[1].set_xlabel("speed [rpm]")
        ax[0].legend(loc="best", fontsize="small")
        return ax

    def __repr__(self) -> str:
        return (
            f"OrderFunction(order={self.order:g}, {self.values.shape[1]} blocks "
            f"{self.rpm.min():.0f}–{self.rpm.max():.0f} rpm, channels={self.channels}, method={self.method!r}, "
            f"amplitude={self.amplitude!r}, reference={self.reference!r})"
        )


def order_function(
    x,
    fs: float,
    angle: ShaftAngle,
    order: float,
    *,
    method: str = "cot",
    revs_per_block: float = 4.0,
    overlap: float = 0.75,
    amplitude: str = "peak",
    reference="tacho",
    channels=None,
    samples_per_rev: int | None = None,
    max_order: float | None = None,
    compensate=(),
    bandwidth_hz: float | None = None,
    bandwidth_orders: float | None = None,
    decimation: int | None = None,
    speed_floor: float = 0.02,
) -> OrderFunction:
    """The complex order function of one order, for every channel, on angle blocks.

    Methods
    -------
    ``"cot"`` (default)
        Resample to angle (:func:`resample_to_angle`), then per block the seed's Fourier kernels (eq. 1–2) at
        the exact order: X = 2 Σ wₙyₙe^{−i2π·order·θₙ} / Σ wₙ with a Hann window in angle.
    ``"tvdft"``
        The same sum on the original samples weighted by the angle each spans (no resampling). With
        ``compensate`` orders, all are estimated jointly per block (a 2K × 2K Gram solve that removes their
        mutual leakage and that of their negative-frequency images).
    ``"vold_kalman"``
        Joint second-generation Vold–Kalman envelopes of ``order`` and ``compensate`` (:func:`vold_kalman`),
        read at each block's centre time; needs ``bandwidth_hz`` or ``bandwidth_orders``.

    Parameters
    ----------
    x : array_like, shape (n,) or (n_channels, n)
        Signal(s), any unit; time on the last axis.
    fs : float
        Sampling rate, Hz.
    angle : ShaftAngle
    order : float
        Cycles per reference revolution (fractional allowed), > 0 and within the alias-free band.
    revs_per_block, overlap : float
        Block length in revolutions and the fraction shared by consecutive blocks (blocks, labels and the
        Hann window are the same for every method).
    amplitude : str
        ``"peak"`` (default) or ``"rms"`` (a complex value has no "power" convention; use |values|²).
    reference : "tacho", int or str
        Phase reference: the tacho zero (default), or a channel (index or name) whose phase is subtracted from
        every channel's (amplitudes are kept; blocks where the reference is zero become NaN).
    channels : sequence of str, optional
        Channel names.
    samples_per_rev : int, optional
        Angle grid (default: the next power of two >= 2.5 × the highest order).
    max_order : float, optional
        Alias-free bandwidth of the resampling (default: 0.4 × samples_per_rev).
    compensate : sequence of float
        Other orders estimated jointly ("tvdft", "vold_kalman").
    bandwidth_hz, bandwidth_orders : float, optional
        Vold–Kalman −3 dB bandwidth, constant in Hz or in orders (proportional to speed).
    decimation : int, optional
        Vold–Kalman samples per envelope node (default: 20 nodes per 1/bandwidth).
    speed_floor : float
        See :func:`resample_to_angle`.

    Returns
    -------
    OrderFunction

    Examples
    --------
    A run-up from 600 to 3000 rpm in 8 s sampled at 4 kHz, a signal of orders 10 (1 m/s² peak) and 20
    (0.5 m/s²), and a one-pulse-per-revolution tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs  # 8 s
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev: 600 → 3000 rpm
    >>> x = np.cos(20 * np.pi * theta) + 0.5 * np.cos(40 * np.pi * theta)  # m/s²
    >>> tacho = 5 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)  # V, 1 pulse/rev
    >>> angle = gearoma.ShaftAngle.from_tacho(tacho, fs)
    >>> of = gearoma.order_function(x, fs, angle, 20.0)
    >>> a = of.values[0]  # complex peak amplitude, m/s², phase re the tacho
    >>> round(float(np.abs(a).min()), 4), round(float(np.abs(a).max()), 4), bool(np.abs(np.angle(a)).max() < 1e-3)
    (0.5, 0.5, True)

    Order 20 estimated jointly with order 10 on the original samples:

    >>> tv = gearoma.order_function(x, fs, angle, 20.0, method="tvdft", compensate=[10.0])
    >>> round(float(np.abs(tv.values).mean()), 4)
    0.5
    """
    _arr, x2 = _signal(x)
    method = choice(method, "method")
    amplitude = choice(amplitude, "amplitude")
    if amplitude == "power":
        raise ValueError(
            "amplitude: 'power' has no phase; order functions are complex: use 'peak' or 'rms' and |values|**2"
        )
    order = real_scalar(order, "order")
    others = _orders(compensate, "compensate")
    if others and method == "cot":
        raise ValueError("compensate: joint estimation needs method 'tvdft' or 'vold_kalman'")
    names = _channels(channels, x2.shape[0])
    fun = _core.order_function(
        x2,
        real_scalar(fs, "fs"),
        _angle(angle),
        [order, *others],
        method=method,
        samples_per_rev=_spr(samples_per_rev),
        max_order=_optional_scalar(max_order, "max_order"),
        revs_per_block=real_scalar(revs_per_block, "revs_per_block"),
        overlap=real_scalar(overlap, "overlap"),
        compensate=bool(others),
        bandwidth_hz=_optional_scalar(bandwidth_hz, "bandwidth_hz"),
        bandwidth_orders=_optional_scalar(bandwidth_orders, "bandwidth_orders"),
        decimation=None if decimation is None else integer(decimation, "decimation", minimum=1),
        speed_floor=real_scalar(speed_floor, "speed_floor"),
    )
    v = fun.values[:, 0, :]
    if amplitude == "rms":
        v = v / np.sqrt(2.0)
    ref = "tacho"
    if not (isinstance(reference, str) and reference == "tacho"):
        if isinstance(reference, str):
            if reference not in names:
                raise ValueError(f"reference: unknown channel {reference!r}; have {names} or 'tacho'")
            idx = names.index(reference)
        else:
            idx = integer(reference, "reference", minimum=0)
            if idx >= len(names):
                raise ValueError(f"reference: channel {idx} does not exist ({len(names)} channels)")
        r = v[idx]
        with np.errstate(invalid="ignore", divide="ignore"):
            rot = np.where(np.abs(r) > 0, np.conj(r) / np.abs(r), np.nan)
        v = v * rot
        ref = names[idx]
    b = fun.blocks
    return OrderFunction(order, b.rpm, b.time, v, amplitude, names, method, ref, b.rpm_min, b.rpm_max)


def vold_kalman(
    x,
    fs: float,
    angle: ShaftAngle,
    orders,
    *,
    bandwidth_hz: float | None = None,
    bandwidth_orders: float | None = None,
    decimation: int | None = None,
) -> np.ndarray:
    """Second-generation Vold–Kalman filter: joint complex envelopes of ``orders``.

    Solves x(n) = Σ_k Re{c_k(n)·e^{i2πo_kθ(n)}} + η(n) with Δ²c_k small, jointly over all orders (it separates
    crossing orders), by banded Cholesky with iterative refinement in f64, O(N) time and memory. The envelopes
    are carried on nodes every ``decimation`` samples and interpolated linearly (default: 20 nodes per
    1/bandwidth, which leaves the passband untouched; ``decimation=1`` is the classic sample-rate filter, whose
    memory is about 0.13·K² MB per 1000 samples for K orders).

    Parameters
    ----------
    x : array_like, shape (n,) or (n_channels, n)
        Signal(s), any unit.
    fs : float
        Sampling rate, Hz.
    angle : ShaftAngle
    orders : float or sequence of float
        Orders to track (cycles per reference revolution).
    bandwidth_hz : float, optional
        −3 dB bandwidth of the envelope low-pass, Hz, constant over the run.
    bandwidth_orders : float, optional
        The same in orders: bandwidth_orders × shaft speed (rev/s), a constant relative bandwidth over a
        run-up. Give exactly one of the two.
    decimation : int, optional
        Samples per envelope node.

    Returns
    -------
    ndarray of complex128, shape (n_orders, n) or (n_channels, n_orders, n)
        Envelopes c_k (peak convention, unit of x, phase at θ = 0) at every sample; NaN outside the angle span.

    Examples
    --------
    A run-up from 600 to 3000 rpm in 8 s sampled at 4 kHz, a signal of orders 10 (1 m/s² peak) and 20
    (0.5 m/s²), and a one-pulse-per-revolution tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs  # 8 s
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev: 600 → 3000 rpm
    >>> x = np.cos(20 * np.pi * theta) + 0.5 * np.cos(40 * np.pi * theta)  # m/s²
    >>> tacho = 5 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)  # V, 1 pulse/rev
    >>> angle = gearoma.ShaftAngle.from_tacho(tacho, fs)
    >>> env = gearoma.vold_kalman(x, fs, angle, [10.0, 20.0], bandwidth_orders=0.5)
    >>> env.shape
    (2, 32000)
    >>> np.nanmedian(np.abs(env), axis=1).round(3).tolist()  # m/s² peak
    [1.0, 0.5]
    """
    arr, x2 = _signal(x)
    ords = _orders(orders, "orders")
    env = _core.vold_kalman(
        x2,
        real_scalar(fs, "fs"),
        _angle(angle),
        ords,
        bandwidth_hz=_optional_scalar(bandwidth_hz, "bandwidth_hz"),
        bandwidth_orders=_optional_scalar(bandwidth_orders, "bandwidth_orders"),
        decimation=None if decimation is None else integer(decimation, "decimation", minimum=1),
    )
    return env[0] if arr.ndim == 1 else env
