"""Run-up simulation: µs per Newmark step of each solver, against a NumPy/SciPy reference of the same
Woodbury step, and the peak memory of a long run.

The structure is synthetic with the bench's size and scales (72 DOF, 12 rectangular meshes, masses 1 g–50 kg,
springs 1e6–1e9 N/m, Rayleigh damping): the same per-step work as the paper bench.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import numpy as np
import scipy.linalg as sl

import gearoma

NAME = "Run-up simulation (Newmark + time-varying mesh stiffness, 72 DOF, 12 meshes)"

N, M = 72, 12
FS = 40_000.0
MESH_ORDER = 12.84
RAYLEIGH = (24.7, 1.844e-5)  # α [1/s], β [s] of the paper bench at 200 N·m


def synthetic(seed: int = 42):
    """M, C, K0, V, F and the two-level waves of a random structure of the bench's size and scales."""
    rng = np.random.default_rng(seed)
    mass = np.diag(np.exp(rng.uniform(np.log(1e-3), np.log(50.0), N)))
    k0 = np.zeros((N, N))
    for i in range(N):
        k0[i, i] += np.exp(rng.uniform(np.log(1e6), np.log(1e9)))
        for j in rng.integers(0, N, 2):
            if j != i:
                k = np.exp(rng.uniform(np.log(1e6), np.log(1e9)))
                k0[[i, j], [i, j]] += k
                k0[i, j] -= k
                k0[j, i] -= k
    v = np.where(rng.uniform(size=(N, M)) < 0.3, 0.1 * rng.uniform(-0.5, 0.5, (N, M)), 0.0)
    sun = np.arange(M) % 2 == 0
    k_lo = np.where(sun, 2.86e8, 3.41e8)
    waves = dict(k_low=k_lo, k_high=1.75 * k_lo, duty=np.where(sun, 0.55, 0.95),
                 offset=((np.arange(M) // 2) % 3) / 3 + np.where(sun, 0.0, 0.5))
    k_mean = k_lo + 0.75 * k_lo * waves["duty"]
    damping = RAYLEIGH[0] * mass + RAYLEIGH[1] * (k0 + v @ np.diag(k_mean) @ v.T)
    load = np.where(np.arange(N) % 9 == 0, 200.0, 0.0)
    return mass, damping, k0, v, load, waves


def outputs():
    eye = np.eye(N)
    return {f"a{i}": ("acceleration", eye[3 + 7 * i]) for i in range(4)}


def gearoma_run(solver: str, duration: float, sampling: str = "centred"):
    mass, _, k0, v, load, waves = synthetic()
    return gearoma.simulate_system(mass, RAYLEIGH, k0, v, load, **waves, mesh_order=MESH_ORDER, rpm=(0.0, 1000.0 * duration / 10.0),
                                   duration=duration, fs=FS, fs_out=FS / 4, outputs=outputs(), mesh_forces=False,
                                   solver=solver, stiffness_sampling=sampling, progress=False)


class NumpyWoodbury:
    """The same step as gearoma's default, in NumPy/SciPy: Newmark (γ = ½, β = ¼) for accelerations about the
    static deflection, step-centred rectangular mesh stiffness, and the Woodbury update of a kept Cholesky
    factor at the lowest stiffness (scipy.linalg.cho_solve), outputs stored at the integration rate."""

    def __init__(self):
        self.mass, self.damping, self.k0, self.v, self.load, w = synthetic()
        self.k_lo, self.k_hi, self.duty, self.offset = w["k_low"], w["k_high"], w["duty"], w["offset"]
        dt = 1.0 / FS
        self.dt, self.beta, self.gamma = dt, 0.25, 0.5
        a0, a1 = 1 / (self.beta * dt * dt), self.gamma / (self.beta * dt)
        k_mean = self.k_lo + (self.k_hi - self.k_lo) * self.duty
        base = self.k0 + a0 * self.mass + a1 * self.damping + self.v @ np.diag(self.k_lo) @ self.v.T
        self.factor = sl.cho_factor(base)
        self.z = sl.cho_solve(self.factor, self.v)
        self.w = self.v.T @ self.z
        self.qs = np.linalg.solve(self.k0 + self.v @ np.diag(k_mean) @ self.v.T, self.load)
        self.residual = self.load - (self.k0 + self.v @ np.diag(self.k_lo) @ self.v.T) @ self.qs
        self.mesh_s = self.v.T @ self.qs
        self.rows = [3 + 7 * i for i in range(4)]

    def k_mean_over(self, t0: float, t1: float) -> np.ndarray:
        """Mean of each rectangular wave over the mesh-phase interval of [t0, t1] (closed form)."""
        theta = lambda s: 0.5 * (1000.0 / 60.0 / 10.0) * max(s, 0.0) ** 2  # 0 → 1000 rpm in 10 s, rev; at rest before 0
        a = MESH_ORDER * theta(t0) - self.offset
        b = MESH_ORDER * theta(t1) - self.offset
        base = np.floor(a)  # whole cycles cancel: integrate from the cycle holding a, for precision
        a, b = a - base, b - base
        cum = lambda x: np.floor(x) * self.duty + np.minimum(x - np.floor(x), self.duty)
        width = np.maximum(b - a, 1e-300)
        h = np.where(b > a, np.clip((cum(b) - cum(a)) / width, 0.0, 1.0), (a < self.duty).astype(float))
        return self.k_lo + (self.k_hi - self.k_lo) * h

    def run(self, steps: int) -> np.ndarray:
        dt, beta, gamma = self.dt, self.beta, self.gamma
        p = np.zeros(N)
        v = np.zeros(N)
        k = self.k_mean_over(0.0, dt / 2)  # the first step weighs k(0) over [0, Δt/2] only
        a = np.linalg.solve(self.mass, self.load - (self.k0 + self.v @ np.diag(k) @ self.v.T) @ self.qs)
        out = np.empty((4, steps))
        for n in range(steps):
            k = self.k_mean_over((n + 0.5) * dt, (n + 1.5) * dt)
            pp = p + dt * v + (0.5 - beta) * dt * dt * a
            vp = v + (1 - gamma) * dt * a
            rhs = self.residual - self.k0 @ pp - self.damping @ vp - self.v @ ((k - self.k_lo) * self.mesh_s + k * (self.v.T @ pp))
            y = sl.cho_solve(self.factor, rhs)
            d = k - self.k_lo
            act = np.flatnonzero(d > 0)
            if act.size:
                s = np.linalg.solve(np.diag(1 / d[act]) + self.w[np.ix_(act, act)], self.v[:, act].T @ y)
                y = y - self.z[:, act] @ s
            p = pp + y
            v = vp + gamma / (beta * dt) * y
            a = y / (beta * dt * dt)
            out[:, n] = a[self.rows]
        return out


def peak_rss_mb(code: str) -> float:
    """Peak resident memory of a fresh interpreter running `code`, MB."""
    script = "import resource, gearoma, numpy as np\n" + code + "\nprint(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)"
    env = dict(os.environ, PYTHONPATH=os.path.dirname(__file__))
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, check=True)
    return int(res.stdout.split()[-1]) / 1024


def per_step(h, case: str, impl: str, fn, steps: int, baseline: str | None = None, repeat: int = 3) -> float:
    """Time `fn` (which takes `steps` steps) and record the row per step."""
    total = h.time(case, impl, fn, repeat=repeat, min_time=0.0, baseline=baseline)
    h.rows[-1].median_s = total / steps
    h.rows[-1].extra = f"{steps} steps timed"
    return total / steps


def run(h):
    gearoma.set_num_threads(1)
    case = "µs per step"
    ref = NumpyWoodbury()
    ref_steps = 2_000 if not h.quick else 500
    # The reference's accuracy: its accelerations against gearoma's over the same window, before decimation.
    short = ref_steps / FS
    ours = gearoma.simulate_system(*synthetic()[:5], **synthetic()[5], mesh_order=MESH_ORDER, rpm=(0.0, 1000.0 * short / 10.0),
                                   duration=short, fs=FS, fs_out=FS, outputs=outputs(), mesh_forces=False, q0=ref.qs,
                                   progress=False)
    theirs = ref.run(ref_steps)
    worst = max(np.max(np.abs(ours.channels[f"a{i}"][1:] - theirs[i])) / np.max(np.abs(theirs[i])) for i in range(4))
    per_step(h, case, "NumPy/SciPy Woodbury (cho_solve)", lambda: ref.run(ref_steps), ref_steps, repeat=3)
    long = 1.0 if h.quick else 10.0
    steps = int(long * FS)
    for solver, sampling, dur in (("woodbury", "centred", long), ("cached", "point", long), ("dense", "centred", 0.25)):
        n = int(dur * FS) + 64  # + the anti-alias look-ahead
        per_step(h, case, f"gearoma {solver} ({sampling} k)", lambda: gearoma_run(solver, dur, sampling), n,
                 baseline="NumPy/SciPy Woodbury (cho_solve)", repeat=3 if solver != "dense" else 2)
    t0 = time.perf_counter()
    gearoma_run("woodbury", long)
    wall = time.perf_counter() - t0
    rss = peak_rss_mb("import bench_sim\nbench_sim.gearoma_run('woodbury', %r)" % long)
    base = peak_rss_mb("import bench_sim\nbench_sim.synthetic()")
    gearoma.set_num_threads(0)
    h.note(f"one {long:g} s run-up 0 → {1000 * long / 10:g} rpm at {FS / 1e3:g} kHz ({steps} steps, 4 outputs decimated to "
           f"{FS / 4e3:g} kHz), default solver, one thread: {wall:.3f} s wall")
    h.note(f"peak memory of that run: {rss:.0f} MB resident ({rss - base:.1f} MB above the interpreter with gearoma and the "
           f"model loaded)")
    h.note(f"NumPy reference vs gearoma, accelerations over {ref_steps} steps: max relative difference {worst:.1e}")
    h.note("dense is timed on 0.25 s; the reference on a short window; all scaled per step. The NumPy reference stores its "
           "outputs at the integration rate and has no anti-alias filter.")
