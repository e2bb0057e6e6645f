"""Small valid inputs with known structure, drawn by hypothesis: run-ups (signal, tacho, shaft angle) and modal
data (FRFs of a few damped modes, order functions of a rotating force). Each is a few thousand samples or a few
hundred lines, so one call into gearoma takes milliseconds."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from hypothesis import strategies as st

import gearoma

PASS = 0.4  # the usable band of a record, × fs (docs/algorithms.md §2)
MARGIN = 0.75  # valid orders stay below MARGIN × the usable band at the top speed


@dataclass(frozen=True, eq=False)
class Run:
    """A linear speed ramp rpm0 → rpm1 over `duration` s at `fs`, its tacho (ppr pulses/rev, 0/5 V), a shaft angle
    built from the tacho, the rpm or the exact pulse times (`source`), and `x` (n_channels, n): orders `orders`
    with random amplitudes and phases plus a little noise."""

    fs: float
    duration: float
    rpm0: float
    rpm1: float
    ppr: int
    source: str
    t: np.ndarray
    theta: np.ndarray
    tacho: np.ndarray
    x: np.ndarray
    orders: tuple[float, ...]
    angle: gearoma.ShaftAngle

    @property
    def top_rpm(self) -> float:
        return max(self.rpm0, self.rpm1)

    @property
    def order_limit(self) -> float:
        """The highest order a valid call may ask for: MARGIN × 0.4·fs at the top speed (in orders)."""
        return MARGIN * PASS * self.fs * 60.0 / self.top_rpm

    @property
    def revs(self) -> float:
        a, b = self.angle.revolutions
        return b - a

    def rpm(self, t):
        return self.rpm0 + (self.rpm1 - self.rpm0) * np.asarray(t) / self.duration

    def pulse_times(self) -> np.ndarray:
        """Exact times where θ·ppr crosses a whole number (the rising edges of the tacho)."""
        a = (self.rpm1 - self.rpm0) / (2 * self.duration * 60.0)
        b = self.rpm0 / 60.0
        k = np.arange(np.ceil(self.theta[0] * self.ppr), np.floor(self.theta[-1] * self.ppr) + 1) / self.ppr
        if abs(a) < 1e-12:
            return k / b
        return (-b + np.sqrt(b * b + 4 * a * k)) / (2 * a)


def _angle(source: str, t, tacho, rpm, times, fs, ppr) -> gearoma.ShaftAngle:
    if source == "tacho":
        return gearoma.ShaftAngle.from_tacho(tacho, fs, ppr=ppr)
    if source == "pulses":
        return gearoma.ShaftAngle.from_pulse_times(times, ppr)
    return gearoma.ShaftAngle.from_rpm(t[::8], rpm[::8])


@st.composite
def runs(
    draw,
    *,
    sources=("tacho", "rpm", "pulses"),
    max_channels: int = 3,
    monotonic: bool = False,
    durations: tuple[float, float] = (1.5, 3.0),
    lowest: tuple[float, float] = (300.0, 900.0),
) -> Run:
    """A Run (see the class); `monotonic` keeps the speed strictly changing (order functions for OBMA); the
    duration and the lower speed of the ramp are drawn from `durations` (s) and `lowest` (rpm)."""
    fs = draw(st.floats(1000.0, 5000.0))
    duration = draw(st.floats(*durations))
    lo = draw(st.floats(*lowest))
    top = min(lo + 1500.0, 1.2 * fs)  # keeps order_limit >= 15
    hi = draw(st.floats(lo + 300.0, top)) if monotonic else draw(st.floats(lo, top))
    rpm0, rpm1 = (hi, lo) if draw(st.booleans()) else (lo, hi)
    ppr = draw(st.sampled_from([p for p in (1, 2, 4) if fs / (hi / 60.0 * p) >= 10.0]))
    source = draw(st.sampled_from(sources))
    seed = draw(st.integers(0, 2**32 - 1))
    n_ch = draw(st.integers(1, max_channels))
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * fs)) / fs
    theta = (rpm0 * t + (rpm1 - rpm0) * t**2 / (2 * duration)) / 60.0
    tacho = np.where((theta * ppr) % 1.0 < 0.5, 5.0, 0.0)
    limit = MARGIN * PASS * fs * 60.0 / hi
    orders = tuple(sorted(draw(st.lists(st.floats(0.5, limit), min_size=1, max_size=3, unique=True))))
    x = 0.05 * rng.standard_normal((n_ch, t.size))
    for o in orders:
        amp = rng.uniform(0.2, 2.0, (n_ch, 1))
        x += amp * np.cos(2 * np.pi * o * theta + rng.uniform(0, 2 * np.pi, (n_ch, 1)))
    proto = Run(fs, duration, rpm0, rpm1, ppr, source, t, theta, tacho, x, orders, None)  # type: ignore[arg-type]
    with warnings.catch_warnings():  # a tacho whose pulse timing the cleaner doubts warns: not the entry's concern
        warnings.simplefilter("ignore")
        angle = _angle(source, t, tacho, proto.rpm(t), proto.pulse_times(), fs, ppr)
    return Run(fs, duration, rpm0, rpm1, ppr, source, t, theta, tacho, x, orders, angle)


@dataclass(frozen=True, eq=False)
class Modal:
    """FRFs H (n_out, n_ref, n_freq) of `poles` (rad/s, Im > 0) with mode shapes and participation, on the
    uniform grid freq_hz = k·df (k = k0 … k1), the grid LSCE needs."""

    freq_hz: np.ndarray
    frf: np.ndarray
    poles: np.ndarray
    shapes: np.ndarray
    fn: np.ndarray
    zeta: np.ndarray


@st.composite
def modal(draw, *, max_out: int = 3, max_ref: int = 2, max_modes: int = 3) -> Modal:
    n_modes = draw(st.integers(1, max_modes))
    n_out, n_ref = draw(st.integers(1, max_out)), draw(st.integers(1, max_ref))
    scale = draw(st.sampled_from([1.0, 10.0, 100.0]))
    gaps = draw(st.lists(st.floats(8.0, 25.0), min_size=n_modes, max_size=n_modes))
    fn = scale * (12.0 + np.cumsum(gaps))  # 20–87 (× scale) Hz, at least 8 apart
    zeta = np.array(draw(st.lists(st.floats(0.005, 0.05), min_size=n_modes, max_size=n_modes)))
    df = scale * draw(st.sampled_from([0.25, 0.5, 1.0]))
    k0 = int(draw(st.floats(5.0, 15.0)) * scale / df)
    k1 = int(100.0 * scale / df)
    f = np.arange(k0, k1 + 1) * df
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    wn = 2 * np.pi * fn
    lam = -zeta * wn + 1j * wn * np.sqrt(1 - zeta**2)
    phi = rng.uniform(0.3, 1.0, (n_out, n_modes)) * rng.choice([-1.0, 1.0], (n_out, n_modes))
    part = rng.uniform(0.3, 1.0, (n_ref, n_modes))
    jw = 2j * np.pi * f
    h = np.zeros((n_out, n_ref, f.size), complex)
    for r in range(n_modes):
        a = np.outer(phi[:, r], part[:, r])[..., None] * wn[r]
        h += a / (jw - lam[r]) + a / (jw - lam[r].conj())
    h += 1e-6 * np.abs(h).max() * rng.standard_normal(h.shape)
    return Modal(f, h, lam, phi, fn, zeta)


def rotating_force_functions(m: Modal, n_functions: int, rng) -> list[gearoma.OrderFunction]:
    """Order functions of a rotating force O(ω) = ω²·(H_x − jH_y) (seed eq. 4–6) on the grid of `m`, one per
    synthetic order, with speeds rpm = 60·f/order."""
    out = []
    hx = m.frf[:, 0, :]
    hy = m.frf[:, -1, :] * rng.uniform(0.5, 1.5)
    for i in range(n_functions):
        order = 10.0 + 7.0 * i
        w = 2 * np.pi * m.freq_hz
        values = w**2 * (hx - 1j * hy)
        rpm = 60.0 * m.freq_hz / order
        names = tuple(f"c{j}" for j in range(hx.shape[0]))
        out.append(gearoma.OrderFunction(order, rpm, rpm / rpm.max(), values, channels=names))
    return out
