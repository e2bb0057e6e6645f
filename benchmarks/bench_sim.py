"""Run-up simulation of the paper bench: µs per Newmark step of each solver against a NumPy/SciPy reference of
the same Woodbury step, the 10 s run-up against its 1 s goal, simulate_many on 1 and 2 threads, peak memory."""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import scipy.linalg as sl

import gearoma

NAME = "Run-up simulation (paper bench, 72 DOF, 12 meshes, 10 s 0 → 1000 rpm at 40 kHz)"

FS = 40_000.0
OUTPUTS = ["T.ring.tangential", "T.ring.radial", "R.ring.tangential", "T.ring.torsion"]


def runup(
    bench, duration: float, solver: str = "woodbury", sampling: str = "centred", fs_out: float = FS / 4, outputs=OUTPUTS
):
    """A 0 → 1000·duration/10 rpm run-up (the 10 s run-up's ramp rate) of `bench`, without progress bar."""
    return gearoma.simulate_runup(
        bench,
        rpm=(0.0, 100.0 * duration),
        duration=duration,
        fs=FS,
        fs_out=fs_out,
        outputs=outputs,
        solver=solver,
        stiffness_sampling=sampling,
        progress=False,
    )


class NumpyWoodbury:
    """gearoma's default step in NumPy/SciPy, on the bench's own matrices: Newmark (γ = ½, β = ¼) solved for the
    acceleration about the static deflection, step-centred mesh stiffness (``Bench.mesh_stiffness`` with the
    step's phase width), and the Woodbury update of a kept Cholesky factor (``scipy.linalg.cho_solve``) at the
    lowest stiffness; the four outputs are stored at the integration rate (no anti-alias filter)."""

    def __init__(self, bench):
        self.bench = bench
        mass, _, c = bench.matrices()
        self.mass, self.c, self.k0, self.v = mass, c, bench.k_fixed(), bench.mesh_vectors()
        st = bench.static()
        phi0 = st.rigid_modes
        # As gearoma does: the load's share on the drive-line rigid mode removed.
        self.load = bench.load_vector() - mass @ phi0 @ (phi0.T @ bench.load_vector())
        self.qs = st.q
        self.k_lo = bench.mesh_stiffness_min()
        dt = 1.0 / FS
        self.dt, self.beta, self.gamma = dt, 0.25, 0.5
        a0, a1 = 1 / (self.beta * dt * dt), self.gamma / (self.beta * dt)
        base = self.k0 + a0 * mass + a1 * c + self.v @ np.diag(self.k_lo) @ self.v.T
        self.factor = sl.cho_factor(base)
        self.z = sl.cho_solve(self.factor, self.v)
        self.w = self.v.T @ self.z
        self.residual = self.load - (self.k0 + self.v @ np.diag(self.k_lo) @ self.v.T) @ self.qs
        self.mesh_s = self.v.T @ self.qs
        self.mesh_order = bench.kinematics()["mesh"]
        self.rz = bench.dof_index("T.ring.rot_z")
        self.r_br = bench.params()["T.r_base_ring"]

    def k(self, t0: float, t1: float) -> np.ndarray:
        """Mean mesh stiffness over the phase interval of [t0, t1] of the 0 → 1000 rpm / 10 s ramp."""

        def theta(s):
            return 0.5 * (100.0 / 60.0) * max(s, 0.0) ** 2

        a, b = self.mesh_order * theta(t0), self.mesh_order * theta(t1)
        return self.bench.mesh_stiffness(np.array([0.5 * (a + b)]), width=b - a)[:, 0]

    def run(self, steps: int) -> np.ndarray:
        dt, beta, gamma = self.dt, self.beta, self.gamma
        p, v = np.zeros_like(self.qs), np.zeros_like(self.qs)
        k = self.k(0.0, dt / 2)  # the first step weighs k(0) over [0, Δt/2] only
        a = np.linalg.solve(self.mass, self.load - (self.k0 + self.v @ np.diag(k) @ self.v.T) @ self.qs)
        out = np.empty(steps)
        for n in range(steps):
            k = self.k((n + 0.5) * dt, (n + 1.5) * dt)
            pp = p + dt * v + (0.5 - beta) * dt * dt * a
            vp = v + (1 - gamma) * dt * a
            mesh = (k - self.k_lo) * self.mesh_s + k * (self.v.T @ pp)
            rhs = self.residual - self.k0 @ pp - self.c @ vp - self.v @ mesh
            y = sl.cho_solve(self.factor, rhs)
            d = k - self.k_lo
            act = np.flatnonzero(d > 0)
            if act.size:
                s = np.linalg.solve(np.diag(1 / d[act]) + self.w[np.ix_(act, act)], self.v[:, act].T @ y)
                y = y - self.z[:, act] @ s
            p = pp + y
            v = vp + gamma / (beta * dt) * y
            a = y / (beta * dt * dt)
            out[n] = self.r_br * a[self.rz]
        return out


def peak_rss_mb(duration: float) -> float:
    """Peak resident memory of a fresh interpreter (gearoma alone, no SciPy) doing one run-up of `duration` s, MB."""
    # VmHWM, not ru_maxrss: the latter keeps the high-water mark of the forked parent across exec.
    script = (
        "import gearoma\n"
        "b = gearoma.Bench.paper(200.0)\n"
        f"gearoma.simulate_runup(b, rpm=(0.0, {100.0 * duration!r}), duration={duration!r}, outputs={OUTPUTS!r}, "
        "progress=False)\n"
        "print(next(line.split()[1] for line in open('/proc/self/status') if line.startswith('VmHWM')))"
    )
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    return int(res.stdout.split()[-1]) / 1024


def per_step(h, case: str, impl: str, fn, steps: int, baseline: str | None = None, repeat: int = 3) -> float:
    """Time `fn` (which takes `steps` steps) and record its row per step."""
    total = h.time(case, impl, fn, repeat=repeat, min_time=0.0, baseline=baseline)
    h.rows[-1].median_s = total / steps
    h.rows[-1].extra = f"{steps} steps per call"
    return total / steps


def run(h):
    bench = gearoma.Bench.paper(200.0)
    long = 1.0 if h.quick else 10.0
    ref_name = "NumPy/SciPy Woodbury (cho_solve)"
    # One run uses one core whatever the pool size; the default pool also keeps the reference's per-step calls
    # into gearoma (Bench.mesh_stiffness) on the calling thread instead of handing each to a worker thread.
    case = "µs per step (one run, one core)"

    ref = NumpyWoodbury(bench)
    ref_steps = 500 if h.quick else 2_000
    theirs = ref.run(ref_steps)
    ours = runup(bench, ref_steps / FS, fs_out=FS, outputs=["T.ring.torsion"]).channels["T.ring.torsion"][1:]
    agreement = np.max(np.abs(ours - theirs)) / np.max(np.abs(theirs))
    per_step(h, case, ref_name, lambda: ref.run(ref_steps), ref_steps)
    lookahead = 64  # the anti-alias filter's half length at fs/fs_out = 4
    for solver, sampling, dur in (("woodbury", "centred", long), ("cached", "point", long), ("dense", "centred", 0.25)):
        steps = int(dur * FS) + lookahead
        per_step(
            h,
            case,
            f"gearoma {solver} ({sampling} k)",
            lambda dur=dur, solver=solver, sampling=sampling: runup(bench, dur, solver, sampling),
            steps,
            baseline=ref_name,
            repeat=2 if solver == "dense" else 3,
        )

    t0 = time.perf_counter()
    runup(bench, long)
    wall = time.perf_counter() - t0

    loads = [200.0, 400.0, 600.0, 800.0]

    def many():
        return gearoma.simulate_many(
            loads, rpm=(0.0, 100.0 * long), duration=long, fs=FS, outputs=OUTPUTS, progress=False
        )

    case4 = f"simulate_many, 4 loads × {long:g} s"
    gearoma.set_num_threads(1)
    h.time(case4, "gearoma, 1 thread", many, repeat=2, min_time=0.0)
    gearoma.set_num_threads(2)
    h.time(case4, "gearoma, 2 threads", many, repeat=2, min_time=0.0, baseline="gearoma, 1 thread")
    gearoma.set_num_threads(0)

    base, rss = peak_rss_mb(0.01), peak_rss_mb(long)
    h.note(
        f"one {long:g} s run-up 0 → {100 * long:g} rpm at 40 kHz ({int(long * FS)} steps), default solver, 4 outputs "
        f"decimated to 10 kHz: {wall:.3f} s wall (goal ≤ 1.0 s for 10 s)"
    )
    h.note(
        f"peak resident memory of that run in a fresh interpreter: {rss:.0f} MB in all, {rss - base:.1f} MB more "
        f"than for a 0.01 s run (goal ≤ 100 MB)"
    )
    h.note(
        f"NumPy reference vs gearoma over {ref_steps} steps (T.ring.torsion at the integration rate): max relative "
        f"difference {agreement:.1e}"
    )
    h.note(
        "µs per step: dense on a 0.25 s window, the reference on its first steps, gearoma woodbury/cached on the whole "
        "run (set-up included: statics, factorisation, tacho); the machine is shared, so wall times carry its load."
    )
