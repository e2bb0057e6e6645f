"""Calibration (docs/calibration.md): gearoma.calibrate (Rust: eigen-solves, analytic Jacobian, trust region, loads
in parallel) against scipy.optimize.least_squares with finite differences on the same model and pairing."""

from __future__ import annotations

import os
import time

import numpy as np
from scipy.optimize import least_squares

import gearoma
from gearoma import Bench

NAME = "Calibration: 8 groups, 4 loads, complete-spectrum pairing"

LOADS = (200.0, 400.0, 600.0, 800.0)
GROUPS = {
    "central_radial": ["R.sun.k_x", "R.sun.k_y", "T.sun.k_x", "T.sun.k_y", "R.carrier.k_x", "R.carrier.k_y",
                       "T.carrier.k_x", "T.carrier.k_y"],
    "ring_radial": ["R.ring.k_x", "R.ring.k_y", "T.ring.k_x", "T.ring.k_y"],
    "planet_radial": ["R.planet.k_x", "R.planet.k_y", "T.planet.k_x", "T.planet.k_y"],
    "ring_axial": ["R.ring.k_z", "T.ring.k_z"],
    "shaft_torsion": ["sun_shaft.k_torsion", "carrier_shaft.k_torsion"],
    "mesh": ["R.k_mesh_sun", "R.k_mesh_ring", "T.k_mesh_sun", "T.k_mesh_ring"],
    "central_mass": ["R.sun.mass", "T.sun.mass", "R.carrier.mass", "T.carrier.mass"],
    "planet_mass": ["R.planet.mass", "T.planet.mass"],
}  # fmt: skip
#: Mild factors that keep the nominal mode order, so that both solvers face the same smooth problem.
TRUTH = dict(zip(GROUPS, (1.15, 0.9, 0.85, 1.2, 0.9, 1.1, 1.15, 0.9)))
BAND_HI = 1500.0


def _multiplet_freqs(bench: Bench) -> np.ndarray:
    m = bench.modes()
    return np.array([np.exp(np.log(m.freq_hz[g]).mean()) for g in m.multiplets()])


def _scaled(base: Bench, theta: np.ndarray) -> Bench:
    p = base.params()
    return base.with_params({n: p[n] * np.exp(t) for t, names in zip(theta, GROUPS.values()) for n in names})


def _targets() -> dict:
    out = {}
    for load in LOADS:
        f = _multiplet_freqs(_scaled(Bench.paper(load), np.log(list(TRUTH.values()))))
        out[load] = f[f < BAND_HI]
    return out


class _Reference:
    """The same residuals in NumPy around gearoma's eigen-analysis: order pairing from the band's low edge, ln f
    residuals (no unused modes arise here), Jacobian by scipy's finite differences."""

    def __init__(self, targets):
        self.targets = targets
        self.bases = {load: Bench.paper(load) for load in LOADS}
        self.eigen_solves = 0

    def residuals(self, theta):
        out = []
        for load, t in self.targets.items():
            f = _multiplet_freqs(_scaled(self.bases[load], theta))
            self.eigen_solves += 1
            out.append(np.log(f[: t.size] / t) / 0.01)
        return np.concatenate(out)


def run(h):
    targets = _targets()
    band = {load: (1.0, BAND_HI) for load in LOADS}
    n = len(GROUPS)
    err = lambda factors: max(abs(factors[g] / v - 1) for g, v in TRUTH.items())  # noqa: E731
    fitted = {}
    for method in ("lm", "trf"):
        case = f"{method}: {n} groups, {len(LOADS)} loads, {sum(t.size for t in targets.values())} targets"
        ours: dict = {}

        def gearoma_fit(ours=ours, method=method):
            ours["cal"] = gearoma.calibrate(targets, GROUPS, band=band, method=method, progress=False)

        def scipy_fit(ours=ours, method=method):
            ref = _Reference(targets)
            ours["ref"] = (least_squares(ref.residuals, np.zeros(n), method=method, diff_step=1e-6), ref.eigen_solves)

        h.time(case, "scipy least_squares, FD Jacobian", scipy_fit, repeat=3, min_time=0.0)
        h.time(
            case, "gearoma.calibrate", gearoma_fit, repeat=5, min_time=0.0, baseline="scipy least_squares, FD Jacobian"
        )
        cal = fitted[method] = ours["cal"]
        res, solves = ours["ref"]
        h.note(
            f"{method}: gearoma {cal.options['evaluations']} evaluations × {len(LOADS)} loads = "
            f"{cal.options['evaluations'] * len(LOADS)} eigen-solves (Jacobian analytic), max factor error "
            f"{err(cal.factors):.1e}, stop '{cal.options['status']}'; scipy {res.nfev} evaluations + finite "
            f"differences = {solves} eigen-solves, max factor error "
            f"{err({g: np.exp(t) for g, t in zip(GROUPS, res.x)}):.1e}"
        )
    # Thread-count independence and the load at the time of measuring (2 cores shared with other work).
    gearoma.set_num_threads(1)
    t0 = time.perf_counter()
    one = gearoma.calibrate(targets, GROUPS, band=band, method="lm", progress=False)
    t1 = time.perf_counter() - t0
    gearoma.set_num_threads(0)
    h.note(
        f"lm on 1 thread: {t1:.3f} s, factors identical to the default pool: {one.factors == fitted['lm'].factors}; "
        f"load average during the run "
        f"{os.getloadavg()[0]:.1f} (2 cores)"
    )
