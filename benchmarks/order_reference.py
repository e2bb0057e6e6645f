"""A careful NumPy/SciPy reference of computed order tracking, the same steps as gearoma (benchmark only).

tacho → sub-sample Schmitt-trigger edges → running-median interval check → not-a-knot cubic spline t(θ) →
cubic-spline interpolation of x onto a dense angle grid (dense enough for the lowest speed, floored at 2 %
of the top speed) → Kaiser FIR low-pass in angle → decimation to samples_per_rev → Hann blocks of
revs_per_block revolutions → DFT at the exact order, X = 2 Σ w y e^{−i2πoθ} / Σ w.
"""

from __future__ import annotations

import numpy as np
import scipy.interpolate as si
import scipy.ndimage as nd
import scipy.signal as ss


def edges(tacho, fs):
    """Rising-edge times, s: arm below 30 %, fire above 70 % of the 1–99 % range, mid-level crossing."""
    p1, p99 = np.percentile(tacho, [1, 99])
    lo, hi = p1 + 0.3 * (p99 - p1), p1 + 0.7 * (p99 - p1)
    mid = 0.5 * (lo + hi)
    state = np.where(tacho > hi, 1, np.where(tacho < lo, -1, 0))
    idx = np.flatnonzero(state)
    s = state[idx]
    fire = idx[1:][(s[1:] == 1) & (s[:-1] == -1)]
    up = np.flatnonzero((tacho[:-1] < mid) & (tacho[1:] >= mid))
    j = up[np.searchsorted(up, fire, side="left") - 1]
    return (j + (mid - tacho[j]) / (tacho[j + 1] - tacho[j])) / fs


def clean(times):
    """Angle index of each pulse against the running median interval (9 intervals); glitches dropped."""
    iv = np.diff(times)
    m = nd.median_filter(iv, size=9, mode="nearest")
    if np.any(iv < m / 1.5):
        keep = np.concatenate([[True], iv >= m / 1.5])
        times = times[keep]
        iv = np.diff(times)
        m = nd.median_filter(iv, size=9, mode="nearest")
    steps = np.where(iv > 1.5 * m, np.round(iv / m), 1).astype(int)
    return times, np.concatenate([[0], np.cumsum(steps)])


def order_function(x, tacho, fs, order, *, samples_per_rev=512, revs_per_block=4, overlap=0.75, floor=0.02):
    """(time, rpm, values) of one order: the whole reference pipeline."""
    times, k = clean(edges(tacho, fs))
    t_of = si.CubicSpline(k.astype(float), times)  # not-a-knot, as scipy's default
    speed = 1.0 / t_of(np.linspace(k[0], k[-1], 4096), 1)
    r_top = speed.max()
    r_min = max(speed.min(), floor * r_top)
    max_order = 0.4 * samples_per_rev
    q = int(np.ceil(fs / (r_min * samples_per_rev)))  # dense grid at least the time-domain rate everywhere
    dense = q * samples_per_rev
    # FIR in angle: passband to max_order, stopband from samples_per_rev − max_order, 100 dB; odd length
    # with its centre on a multiple of q so that decimated samples land on the output grid.
    numtaps, beta = ss.kaiserord(100.0, (samples_per_rev - 2 * max_order) / (0.5 * dense))
    half = int(np.ceil((numtaps - 1) / 2 / q)) * q
    h = ss.firwin(2 * half + 1, 0.5 * samples_per_rev, window=("kaiser", beta), fs=dense)
    th = np.arange(int(np.ceil(k[0] * dense)), int(np.floor(k[-1] * dense)) + 1) / dense
    tau = t_of(th)
    ok = (tau >= 0) & (tau <= (x.size - 1) / fs)
    th, tau = th[ok], tau[ok]
    xs = si.CubicSpline(np.arange(x.size) / fs, x)
    y_dense = xs(tau)
    y = ss.upfirdn(h, y_dense, up=1, down=q)
    lag = half // q
    y = y[2 * lag : (y_dense.size - 1) // q + 1]  # outputs whose filter lies wholly on data
    theta = th[0] + (np.arange(y.size) + lag) / samples_per_rev
    nb = revs_per_block * samples_per_rev
    hop = round(nb * (1 - overlap))
    starts = np.arange(0, y.size - nb + 1, hop)
    w = ss.get_window("hann", nb)
    blocks = np.lib.stride_tricks.sliding_window_view(y, nb)[starts]
    phasor = np.exp(-2j * np.pi * order * np.arange(nb) / samples_per_rev) * w
    values = 2 * blocks @ phasor / w.sum() * np.exp(-2j * np.pi * order * theta[starts])
    centre = theta[starts] + 0.5 * nb / samples_per_rev
    time = t_of(centre)
    rev_s = 1.0 / t_of(theta[starts][:, None] + np.arange(nb) / samples_per_rev, 1)
    rpm = 60 * (rev_s * w).sum(axis=1) / w.sum()
    return time, rpm, values
