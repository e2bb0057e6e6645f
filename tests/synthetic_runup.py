"""A synthetic run-up whose truth is analytic: speed, angle, tacho pulse times and every order's envelope.

Importable by any test (``from synthetic_runup import make_runup``; pytest puts ``tests/`` on the path) and by
the benchmarks. The default case follows docs/algorithms.md §2: 25.6 kHz, 100 → 1000 rpm in 10 s with a small
speed fluctuation, a 1/rev analogue tacho with finite edges and noise, orders 1, 2, 4.5 (fractional), 23
(through an SDOF resonance at 200 Hz, ζ = 5 %), 46 and 160, a fixed-frequency resonance (noise through a
1500 Hz, ζ = 1 % resonator) and white noise.

Signal model: x(t) = Σ_o Re{c_o(t)·e^{i2πoθ(t)}} + resonance(t) + noise(t), with θ in revolutions measured from
the first rising tacho edge (the tacho zero), so c_o(t) is exactly what an order function with the tacho
reference should read (peak convention).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.signal as ss


def sdof(f, fn: float, zeta: float):
    """Receptance-like SDOF response normalised to 1 at 0 Hz: 1 / (1 − r² + 2iζr), r = f/fn."""
    r = np.asarray(f, dtype=float) / fn
    return 1.0 / (1.0 - r**2 + 2j * zeta * r)


@dataclass(frozen=True)
class Component:
    """One order: c(t) = amp(rpm)·e^{i·phase(rpm)}·H(f), f = order·rpm/60 (H = 1 unless resonant)."""

    order: float
    amp: float
    amp_slope: float = 0.0  # relative amplitude change per 1000 rpm
    phase_deg: float = 0.0
    phase_slope_deg: float = 0.0  # phase change per 1000 rpm
    resonance: tuple[float, float] | None = None  # (fn Hz, ζ)

    def envelope(self, rpm):
        rpm = np.asarray(rpm, dtype=float)
        c = (
            self.amp
            * (1.0 + self.amp_slope * rpm / 1000.0)
            * np.exp(1j * np.radians(self.phase_deg + self.phase_slope_deg * rpm / 1000.0))
        )
        if self.resonance is not None:
            c = c * sdof(self.order * rpm / 60.0, *self.resonance)
        return c


DEFAULT_COMPONENTS = (
    Component(1.0, 0.30, amp_slope=1.0, phase_deg=30.0, phase_slope_deg=20.0),
    Component(2.0, 0.20, phase_deg=-45.0),
    Component(4.5, 0.15, phase_deg=60.0, phase_slope_deg=-30.0),
    Component(23.0, 0.30, phase_deg=10.0, resonance=(200.0, 0.05)),
    Component(46.0, 0.20, amp_slope=-0.3, phase_deg=120.0, phase_slope_deg=40.0),
    Component(160.0, 0.10, phase_deg=-30.0, phase_slope_deg=15.0),
)


@dataclass(frozen=True)
class SyntheticRunUp:
    fs: float
    t: np.ndarray
    x: np.ndarray
    tacho: np.ndarray
    components: tuple[Component, ...]
    rpm0: float
    rpm1: float
    duration: float
    fluctuation: tuple[float, float]
    theta0: float
    ppr: int
    edge_times: np.ndarray = field(repr=False)  # true rising-edge times of every pulse (dropped ones too)
    dropped: tuple[int, ...] = ()
    glitch_times: tuple[float, ...] = ()

    def rpm(self, t):
        """True speed, rev/min."""
        t = np.asarray(t, dtype=float)
        a, fm = self.fluctuation
        return self.rpm0 + (self.rpm1 - self.rpm0) * t / self.duration + a * np.sin(2 * np.pi * fm * t)

    def theta(self, t):
        """True angle, rev from the tacho zero (the first rising edge)."""
        t = np.asarray(t, dtype=float)
        a, fm = self.fluctuation
        raw = self.rpm0 * t + (self.rpm1 - self.rpm0) * t**2 / (2 * self.duration)
        if fm > 0:
            raw = raw + a * (1.0 - np.cos(2 * np.pi * fm * t)) / (2 * np.pi * fm)
        return raw / 60.0 + self.theta0

    def component(self, order: float) -> Component:
        return next(c for c in self.components if c.order == order)

    def truth(self, order: float, t):
        """The complex envelope (peak) of ``order`` at times ``t``, phase at the tacho zero."""
        return self.component(order).envelope(self.rpm(t))


def _edge_times(run, fs, n, angles):
    """Times where θ(t) = angle: interpolation on the sample grid, then two Newton steps on the analytic θ."""
    t = np.arange(n) / fs
    tk = np.interp(angles, run.theta(t), t)
    for _ in range(2):
        tk = tk - (run.theta(tk) - angles) / (run.rpm(tk) / 60.0)
    return tk


def make_runup(
    *,
    fs: float = 25_600.0,
    duration: float = 10.0,
    rpm=(100.0, 1000.0),
    fluctuation=(2.0, 0.25),
    components=DEFAULT_COMPONENTS,
    ppr: int = 1,
    theta0: float = -0.4,
    tacho_volts: float = 5.0,
    tacho_rise: float = 40e-6,
    tacho_noise: float = 0.005,
    duty: float = 0.25,
    drop=(),
    glitches=(),
    resonance=(1500.0, 0.01, 0.05),
    noise: float = 0.03,
    seed: int = 0,
) -> SyntheticRunUp:
    """Build a run-up.

    Parameters
    ----------
    fs, duration : float
        Sampling rate (Hz) and length (s).
    rpm : (float, float)
        Linear ramp from rpm[0] to rpm[1] over the record.
    fluctuation : (float, float)
        Speed fluctuation added to the ramp: (amplitude rpm, frequency Hz).
    components : sequence of Component
        The orders and their envelopes.
    ppr : int
        Tacho pulses per revolution (pulse k at θ = k/ppr).
    theta0 : float
        Angle at t = 0 (rev, in (−1/ppr, 0)), so that the first rising edge defines θ = 0.
    tacho_volts, tacho_rise, tacho_noise, duty :
        Pulse height (V), edge time constant (s, tanh edges), noise std relative to the height, and the
        fraction of a pulse period spent high.
    drop : sequence of int
        Pulse indices whose pulse is missing from the tacho signal.
    glitches : sequence of float
        Times (s) of 3-sample spikes to full height (false pulses).
    resonance : (fn, ζ, rms) or None
        A fixed-frequency resonance driven by white noise.
    noise : float
        White-noise std added to x.
    """
    rng = np.random.default_rng(seed)
    n = round(fs * duration)
    t = np.arange(n) / fs
    run = SyntheticRunUp(
        fs,
        t,
        np.empty(0),
        np.empty(0),
        tuple(components),
        float(rpm[0]),
        float(rpm[1]),
        float(duration),
        tuple(map(float, fluctuation)),
        float(theta0),
        int(ppr),
        np.empty(0),
    )
    th = run.theta(t)
    r = run.rpm(t)
    x = np.zeros(n)
    for c in components:
        x += np.real(c.envelope(r) * np.exp(2j * np.pi * np.mod(c.order * th, 1.0)))
    if resonance is not None:
        fn, zeta, rms = resonance
        w = 2 * np.pi * fn / fs
        rad = np.exp(-zeta * w)
        b, a = [1.0], [1.0, -2 * rad * np.cos(w * np.sqrt(1 - zeta**2)), rad**2]
        y = ss.lfilter(b, a, rng.standard_normal(n + 20_000))[20_000:]
        x += rms * y / y.std()
    x += noise * rng.standard_normal(n)

    # Tacho: pulse j rises at θ = j/ppr and falls at θ = (j + duty)/ppr.
    kmax = int(np.floor(th[-1] * ppr)) + 2
    ks = np.arange(0, kmax + 1)
    rise = _edge_times(run, fs, n, ks / ppr)
    fall = _edge_times(run, fs, n, (ks + duty) / ppr)
    rise[ks / ppr > th[-1]] = np.inf
    fall[(ks + duty) / ppr > th[-1]] = np.inf
    keep = np.ones(ks.size, bool)
    keep[list(drop)] = False
    idx = np.floor(th * ppr).astype(int)
    tacho = np.zeros(n)
    for off in (-1, 0, 1):
        j = idx + off
        ok = (j >= 0) & (j < ks.size)
        jj = np.where(ok, j, 0)
        on = ok & keep[jj] & np.isfinite(rise[jj])
        te, tf = rise[jj], np.where(np.isfinite(fall[jj]), fall[jj], t[-1] + 1.0)
        with np.errstate(over="ignore", invalid="ignore"):
            pulse = 0.5 * (1 + np.tanh((t - te) / tacho_rise)) * 0.5 * (1 - np.tanh((t - tf) / tacho_rise))
        tacho += np.where(on, pulse, 0.0)
    tacho = tacho_volts * tacho
    for g in glitches:
        i = round(g * fs)
        tacho[i : i + 3] = tacho_volts
    tacho += tacho_noise * tacho_volts * rng.standard_normal(n)
    edges = rise[np.isfinite(rise)]
    return SyntheticRunUp(
        fs,
        t,
        x,
        tacho,
        tuple(components),
        float(rpm[0]),
        float(rpm[1]),
        float(duration),
        tuple(map(float, fluctuation)),
        float(theta0),
        int(ppr),
        edges,
        tuple(drop),
        tuple(glitches),
    )
