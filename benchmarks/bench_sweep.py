"""The sweep-rate bias of the chain on synthetic truth: a single-degree-of-freedom resonance driven by one order of a
linear run-up, its exact response (SciPy's lsim of the continuous system), order function by COT on the exact angle,
OBMA with the model order from the data. The damping error against η = (df/dt)/(2ζf)² and the block length
(docs/algorithms.md §3.7). An accuracy measurement, not a timing.
"""

from __future__ import annotations

import warnings

import numpy as np
from harness import load_average
from scipy import signal

import gearoma

NAME = "Sweep-rate bias: SDOF resonance through one order of a linear run-up, COT + OBMA (auto order)"

FS = 20_000.0
#: (natural frequency Hz, damping ratio, order): the default bench's torsional mode and reaction-ring pair, the
#: soft bench's lowest pair, and a lightly damped mode crossed by a low order.
MODES = ((80.0, 0.03, 38.5), (230.0, 0.02, 38.5), (700.0, 0.044, 51.4), (500.0, 0.01, 20.0))
ETAS = (0.1, 0.05, 0.025)
BLOCKS = (1.0, 4.0)


def sweep(fn: float, zeta: float, order: float, eta: float, revs_per_block: float):
    """Identified (f, ζ) nearest `fn` and the number of modes within ±10 % of it; the speed sweeps the order's
    frequency linearly from 0.4 fn to 1.6 fn at the rate that gives `eta`."""
    rpm0, rpm1 = 0.4 * 60 * fn / order, 1.6 * 60 * fn / order
    duration = (rpm1 - rpm0) * order / 60 / (eta * (2 * zeta * fn) ** 2)
    t = np.arange(int(duration * FS)) / FS
    rpm = rpm0 + (rpm1 - rpm0) * t / duration
    theta = (rpm0 * t + 0.5 * (rpm1 - rpm0) * t**2 / duration) / 60  # rev
    wn = 2 * np.pi * fn
    _, y, _ = signal.lsim(signal.lti([wn**2], [1, 2 * zeta * wn, wn**2]), np.cos(2 * np.pi * order * theta), t)
    of = gearoma.order_function(y, FS, gearoma.ShaftAngle.from_rpm(t, rpm), order, revs_per_block=revs_per_block)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the SweepRateWarning at η = 0.1 is the point
        st, m = gearoma.obma([of], max_order="auto", band=(0.6 * fn, 1.4 * fn))
    near = np.flatnonzero(np.abs(m.freq_hz / fn - 1) <= 0.1)
    k = near[np.argmin(np.abs(m.freq_hz[near] - fn))] if near.size else None
    found = (np.nan, np.nan) if k is None else (m.freq_hz[k] / fn - 1, m.damping[k] / zeta - 1)
    return duration, found, near.size, int(st.orders.max())


def run(h):
    loads = [load_average()]
    lines = [
        "| mode | η | run-up s | blocks (rev) | β | f error | ζ error | modes within ±10 % | model order |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for fn, zeta, order in MODES:
        for eta in ETAS:
            for rpb in BLOCKS:
                duration, (df, dz), n, top = sweep(fn, zeta, order, eta, rpb)
                beta = 4 * eta * zeta * order * rpb  # frequency swept during one block, in half-power half-widths
                lines.append(
                    f"| {fn:g} Hz, ζ {100 * zeta:g} %, order {order:g} | {eta:g} | {duration:.1f} | {rpb:g} | "
                    f"{beta:.2f} | {100 * df:+.2f} % | {100 * dz:+.1f} % | {n} | {top} |"
                )
    loads.append(load_average())
    h.note("\n\n" + "\n".join(lines) + "\n")
    h.note(
        "β = 4ηζ·order·(revolutions per block): the frequency the order sweeps during one block, in half-power "
        "half-widths. Where more than one mode lies within ±10 % the fit has split the one resonance in two (the "
        "nearest is reported); the order function itself is within 1–3 % of the true FRF there."
    )
    h.note(f"1-minute load average of the 2 shared cores at the start and the end: {', '.join(loads)}.")
