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
    return bench.modes().multiplet_freq_hz()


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
    _coverage(h)
    _recovery(h)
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


def _coverage(h, draws: int = 50) -> None:
    """The Monte-Carlo check of tests/test_calibration.py: 0.5 % noise, σ estimated from the residuals."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    import test_calibration as tc

    clean = tc._ordered_targets(tc.ORDERED_TRUTH)
    rng = np.random.default_rng(7)
    inside = dict.fromkeys(tc.ORDERED_GROUPS, 0)
    for _ in range(draws):
        noisy = {load: f * np.exp(0.005 * rng.standard_normal(f.size)) for load, f in clean.items()}
        cal = gearoma.calibrate(noisy, tc.ORDERED_GROUPS, band=tc.BAND, progress=False)
        for g, v in tc.ORDERED_TRUTH.items():
            inside[g] += abs(cal.factors[g] - v) <= 2 * cal.std[g]
    h.note(
        f"σ check (0.5 % noise on 5 targets × 4 loads, 4 groups, {draws} draws): error within the reported 2σ in "
        + ", ".join(f"{g} {n}/{draws}" for g, n in inside.items())
    )


def _recovery(h, draws: int = 20) -> None:
    """Recovery from the nominal start of random ×0.3…×3 truths on five groups (12 multiplets, four loads)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    import test_calibration as tc

    rng = np.random.default_rng(1)
    ok = {"mac": 0, "order": 0}
    for _ in range(draws):
        truth = {g: float(np.exp(rng.uniform(np.log(0.3), np.log(3)))) for g in tc.GROUPS}
        targets = tc.synthetic(truth, 12, shapes=True)
        for pairing in ok:
            t = targets if pairing == "mac" else {load: v["freq_hz"] for load, v in targets.items()}
            cal = gearoma.calibrate(t, tc.GROUPS, pairing=pairing, progress=False)
            ok[pairing] += max(abs(cal.factors[g] / v - 1) for g, v in truth.items()) < 0.01
    h.note(
        f"recovery within 1 % from the nominal start, {draws} truths ×0.3…×3 on 5 groups, 12 multiplets × 4 loads: "
        f"pairing 'mac' (shapes at the 36 translational DOFs) {ok['mac']}/{draws}, 'order' {ok['order']}/{draws}"
    )
