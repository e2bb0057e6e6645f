"""Run-up simulation: Newmark integration with time-varying mesh stiffness, virtual sensors and a tachometer.

The Rust core integrates M q̈ + C q̇ + (K₀ + V diag(k(t)) Vᵀ) q = F at the integration rate ``fs`` and keeps only
the requested outputs, low-pass filtered and decimated to ``fs_out`` (flat to 0.4·fs_out, 100 dB alias
rejection), so memory grows with outputs × output samples, not with DOF × steps. The mesh stiffness follows the
nominal mesh phase of the input-shaft angle, which is integrated exactly from the speed profile.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from . import _core
from ._validate import choice, flag, integer, optional, pair, real_array, real_scalar
from .model import Bench
from .recording import Recording

__all__ = ["RunUp", "simulate_many", "simulate_runup", "simulate_system"]

#: The step solvers (``solver=``) and stiffness samplings (``stiffness_sampling=``), as the core names them.
SOLVERS: tuple[str, ...] = _core.OPTIONS["solver"]
SAMPLINGS: tuple[str, ...] = _core.OPTIONS["stiffness_sampling"]
#: What :func:`simulate_runup` records when ``outputs`` is None.
DEFAULT_OUTPUTS = ("T.ring.tangential", "T.ring.radial", "T.ring.torsion", "mesh_force")
_MESH_PREFIX = "mesh_force"


@dataclass(frozen=True, eq=False, repr=False)
class RunUp:
    """A simulated run: sensor signals, the tacho as recorded, and the truth behind them.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times, s (0 at the start of the run).
    fs : float
        Output sampling rate, Hz.
    rpm : ndarray, shape (n,)
        True input-shaft speed, rpm.
    angle : ndarray, shape (n,)
        True input-shaft angle, rev (0 at t = 0).
    tacho : ndarray, shape (n,)
        The tachometer's analogue pulse signal, V, sampled at ``fs`` (with its noise, if any).
    channels : dict of str → ndarray, shape (n,)
        The requested outputs, in the units of ``units``.
    units : dict of str → str
        Unit of each channel.
    mesh_force : ndarray, shape (n_mesh, n), or None
        Dynamic mesh forces k_j(t)·v_jᵀq, N (None unless requested).
    mesh_labels : tuple of str
        Name of each row of ``mesh_force``.
    pulse_times : ndarray
        Exact times of the tacho's rising edges, s (the mid-level crossings of ``tacho`` without noise).
    pulse_angles : ndarray
        Input-shaft angle at each pulse, rev.
    metadata : dict
        Load, speed profile, solver, rates and the other settings of the run.

    Examples
    --------
    Half a second of the paper bench at 200 N·m run up from 0 to 1000 rpm (a short run to keep the example fast):

    >>> import gearoma
    >>> run = gearoma.simulate_runup(200.0, duration=0.5, fs=20_000.0, outputs=["T.ring.tangential"], progress=False)
    >>> run
    RunUp(2501 samples at 5000 Hz over 0.500 s, 0→1000 rpm, 4 tacho pulses; T.ring.tangential [m/s^2])
    >>> run.metadata["load"], run.metadata["fs_integration"]  # N·m, Hz
    (200.0, 20000.0)

    As a measured-data recording, with the tacho as its last channel:

    >>> run.to_recording()
    Recording(2 channels × 2501 samples at 5000 Hz, 0.500 s: T.ring.tangential [m/s^2], tacho [V] (tacho))
    """

    t: np.ndarray
    fs: float
    rpm: np.ndarray
    angle: np.ndarray
    tacho: np.ndarray
    channels: Mapping[str, np.ndarray]
    units: Mapping[str, str]
    mesh_force: np.ndarray | None
    mesh_labels: tuple[str, ...]
    pulse_times: np.ndarray
    pulse_angles: np.ndarray
    metadata: Mapping[str, Any] = field(default_factory=dict)

    @property
    def duration(self) -> float:
        """Length of the run, s."""
        return float(self.t[-1])

    def to_recording(self, channels: Sequence[str] | None = None) -> Recording:
        """The run as a measured-data :class:`~gearoma.Recording`: the chosen channels plus the tacho (``"tacho"``, V).

        The truth (pulse times, true rpm) travels in ``metadata`` under ``"pulse_times"`` and ``"true_rpm"``.
        """
        names = list(self.channels) if channels is None else list(channels)
        for name in names:
            if name not in self.channels:
                raise ValueError(f"channels: no output named {name!r}; outputs: {list(self.channels)}")
        if "tacho" in names:
            raise ValueError("channels: 'tacho' is reserved for the tacho signal")
        data = np.vstack([self.channels[n] for n in names] + [self.tacho])
        meta = dict(self.metadata, pulse_times=self.pulse_times, pulse_angles=self.pulse_angles, true_rpm=self.rpm)
        return Recording(
            data,
            self.fs,
            (*tuple(names), "tacho"),
            (*tuple(self.units[n] for n in names), "V"),
            tacho_channel="tacho",
            metadata=meta,
        )

    def __repr__(self) -> str:
        chans = ", ".join(f"{n} [{u}]" for n, u in self.units.items())
        mesh = f", mesh_force {self.mesh_force.shape}" if self.mesh_force is not None else ""
        return (
            f"RunUp({self.t.size} samples at {self.fs:g} Hz over {self.duration:.3f} s, "
            f"{self.rpm[0]:.0f}→{self.rpm[-1]:.0f} rpm, {self.pulse_times.size} tacho pulses; {chans}{mesh})"
        )

    def plot(self, channels: Sequence[str] | None = None, ax=None):
        """The chosen channels (default: all) vs time, with the rpm on a twin axis; returns the axes."""
        import matplotlib.pyplot as plt

        names = list(self.channels) if channels is None else list(channels)
        for name in names:
            if name not in self.channels:
                raise ValueError(f"channels: no output named {name!r}; outputs: {list(self.channels)}")
        if ax is None:
            _, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
        for name in names:
            ax.plot(self.t, self.channels[name], lw=0.5, label=f"{name} [{self.units[name]}]")
        ax.set_xlabel("time [s]")
        if names:
            ax.legend(loc="upper left", fontsize="small")
        twin = ax.twinx()
        twin.plot(self.t, self.rpm, color="k", lw=1.0, ls="--")
        twin.set_ylabel("input speed [rpm]")
        return ax


# --- argument handling shared by the simulate_* functions -------------------------------------------------------


def _speed(rpm, speed, duration, fs_out: float):
    """(rpm pair or None, (t, rpm) samples or None, duration, description) from the user's speed arguments."""
    if speed is not None and rpm is not None:
        raise ValueError("rpm: give either rpm=(start, end) or speed=..., not both")
    if duration is not None:
        duration = real_scalar(duration, "duration")
    if speed is None:
        rpm = (0.0, 1000.0) if rpm is None else rpm
        if isinstance(rpm, (tuple, list)):
            if len(rpm) != 2:
                raise ValueError(f"rpm: expected (start, end), got {len(rpm)} values")
            pair = (real_scalar(rpm[0], "rpm"), real_scalar(rpm[1], "rpm"))
        else:
            pair = (real_scalar(rpm, "rpm"),) * 2
        duration = 10.0 if duration is None else duration
        return pair, None, duration, f"linear {pair[0]:g} → {pair[1]:g} rpm over {duration:g} s"
    if callable(speed):
        duration = 10.0 if duration is None else duration
        if not (math.isfinite(duration) and duration > 0):
            raise ValueError(f"duration: must be finite and > 0 s, got {duration}")
        n = _core.check_alloc("duration", math.floor(duration * fs_out * (1 + 1e-12)) + 1.0, 8)
        t = np.arange(n) / fs_out
        if t[-1] < duration:  # a duration between output samples: the profile must still cover it
            t = np.append(t, duration)
        try:
            r = np.broadcast_to(np.asarray(speed(t), dtype=float), t.shape)
        except Exception as exc:
            raise ValueError(f"speed: the callable must map an array of times [s] to rpm; it failed: {exc}") from exc
        return None, (t, np.ascontiguousarray(r)), duration, "user callable, sampled at the output rate"
    if isinstance(speed, (tuple, list)) and len(speed) == 2:
        t = real_array(speed[0], "speed")
        r = real_array(speed[1], "speed")
        duration = float(t[-1]) if duration is None and t.size else (10.0 if duration is None else duration)
        return None, (t, r), duration, f"user samples ({t.size} points)"
    raise TypeError(f"speed: expected (t, rpm) arrays or a callable, got {type(speed).__name__}")


def _tacho(fs_out: float, ppr, duty, phase, rise_time, levels) -> _core.Tacho:
    ppr = integer(ppr, "tacho_ppr", minimum=1)
    rise = 2.0 / fs_out if rise_time is None else real_scalar(rise_time, "tacho_rise_time")
    low, high = pair(levels, "tacho_levels")
    return _core.Tacho(
        ppr=int(ppr),
        duty=real_scalar(duty, "tacho_duty"),
        phase=real_scalar(phase, "tacho_phase"),
        rise_time=rise,
        low=low,
        high=high,
    )


def _flags(seed, progress) -> None:
    """The options every simulate_* takes besides the run's, checked before any work."""
    optional(integer, seed, "seed", minimum=0)
    flag(progress, "progress")


def _tacho_noise(sigma) -> float:
    sigma = real_scalar(sigma, "tacho_noise")
    if not (math.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"tacho_noise: must be finite and >= 0 V, got {sigma}")
    return sigma


def _rates(fs, fs_out) -> tuple[float, float]:
    fs = real_scalar(fs, "fs")
    fs_out = fs / 4.0 if fs_out is None else real_scalar(fs_out, "fs_out")
    for name, rate in (("fs", fs), ("fs_out", fs_out)):
        if not (math.isfinite(rate) and rate > 0):
            raise ValueError(f"{name}: must be finite and > 0 Hz, got {rate}")
    return fs, fs_out


def _run_options(
    rpm,
    speed,
    duration,
    fs,
    fs_out,
    solver,
    stiffness_sampling,
    hht_alpha,
    tacho_ppr,
    tacho_duty,
    tacho_phase,
    tacho_rise_time,
    tacho_levels,
) -> tuple[_core.RunSpec, dict[str, Any]]:
    """The options every run of a `_core.Simulation` shares, checked, and the metadata that describes them."""
    fs, fs_out = _rates(fs, fs_out)
    rpm_pair, samples, duration, speed_desc = _speed(rpm, speed, duration, fs_out)
    alpha = real_scalar(hht_alpha, "hht_alpha")
    run = _core.RunSpec(
        rpm=rpm_pair,
        speed=samples,
        duration=duration,
        fs=fs,
        fs_out=fs_out,
        solver=choice(solver, "solver"),
        stiffness_sampling=choice(stiffness_sampling, "stiffness_sampling"),
        hht_alpha=alpha,
        tacho=_tacho(fs_out, tacho_ppr, tacho_duty, tacho_phase, tacho_rise_time, tacho_levels),
    )
    meta = dict(
        speed=speed_desc,
        duration=duration,
        fs_integration=fs,
        fs_out=fs_out,
        solver=solver,
        stiffness_sampling=stiffness_sampling,
        hht_alpha=alpha,
        tacho_ppr=tacho_ppr,
    )
    return run, meta


def _advance(sim: _core.Simulation, progress: bool, desc: str) -> list[_core.RunRecord]:
    """Run a `_core.Simulation` to the end in chunks, with a tqdm bar unless `progress` is False."""
    from tqdm import tqdm

    total = sim.total_steps
    chunk = max(2_000, total // 200)
    with tqdm(total=total, desc=desc, unit="step", unit_scale=True, disable=not progress, leave=False) as bar:
        done = sim.steps_done
        while done < total:
            new = sim.advance(chunk)
            bar.update(new - done)
            done = new
    return sim.finish()


def _rngs(seed, n: int) -> list[np.random.Generator]:
    """One noise generator per run: run i of a batch gets child i of the seed, so a run's noise does not
    depend on how many runs share the batch."""
    return [np.random.default_rng(child) for child in np.random.SeedSequence(seed).spawn(n)]


def _noise_levels(noise, names: Sequence[str]) -> dict[str, float]:
    if noise is None:
        return {}
    if isinstance(noise, Mapping):
        levels = {}
        for name, sigma in noise.items():
            if name not in names:
                raise ValueError(f"noise: no output named {name!r}; outputs: {list(names)}")
            levels[name] = real_scalar(sigma, "noise")
    else:
        sigma = real_scalar(noise, "noise")
        levels = {name: sigma for name in names}
    for name, sigma in levels.items():
        if not (math.isfinite(sigma) and sigma >= 0):
            raise ValueError(f"noise: the standard deviation of {name!r} must be finite and >= 0, got {sigma}")
    return levels


def _runup(
    rec: _core.RunRecord,
    noise: dict[str, float],
    tacho_noise: float,
    rng: np.random.Generator,
    mesh_labels: Sequence[str],
    metadata: dict[str, Any],
) -> RunUp:
    """A RunUp from one finished record of `_core.Simulation`, with its sensor noise added."""
    chans: dict[str, np.ndarray] = {}
    units: dict[str, str] = {}
    mesh = []
    for name, unit, x in zip(rec.names, rec.units, rec.channels):
        if name.startswith(_MESH_PREFIX):
            mesh.append(x)
            continue
        if noise.get(name, 0.0) > 0:
            x = x + rng.normal(0.0, noise[name], x.shape)
        chans[name], units[name] = x, unit
    tacho = rec.tacho
    if tacho_noise > 0:
        tacho = tacho + rng.normal(0.0, tacho_noise, tacho.shape)
    meta = dict(metadata, steps=rec.steps, solver_factors=rec.factors)
    return RunUp(
        rec.t,
        rec.fs,
        rec.rpm,
        rec.angle,
        tacho,
        chans,
        units,
        np.vstack(mesh) if mesh else None,
        tuple(mesh_labels) if mesh else (),
        rec.pulse_times,
        rec.pulse_angles,
        meta,
    )


# --- the generic structure ------------------------------------------------------------------------------------


def simulate_system(
    mass,
    damping,
    stiffness,
    mesh_vectors,
    load,
    *,
    k_mean,
    contact_ratio,
    offset,
    mesh_order: float,
    stiffness_ratio: float = 1.75,
    mesh_wave: str = "rectangular",
    ramp_width: float = 0.05,
    rpm=None,
    speed: tuple | Callable | None = None,
    duration: float | None = None,
    fs: float = 40_000.0,
    fs_out: float | None = None,
    outputs: Mapping[str, tuple] | None = None,
    mesh_forces: bool = True,
    q0=None,
    v0=None,
    solver: str = "woodbury",
    stiffness_sampling: str = "centred",
    hht_alpha: float = 0.0,
    tacho_ppr: int = 1,
    tacho_duty: float = 0.5,
    tacho_phase: float = 0.25,
    tacho_rise_time: float | None = None,
    tacho_levels: tuple[float, float] = (0.0, 5.0),
    tacho_noise: float = 0.0,
    noise: float | Mapping[str, float] | None = None,
    seed: int | None = None,
    progress: bool = True,
) -> RunUp:
    """Run-up of a generic structure M q̈ + C q̇ + (K₀ + V diag(k(t)) Vᵀ) q = F with gear-mesh stiffness waves.

    The bench's own entry point is :func:`simulate_runup`; this one takes the matrices, for structures of
    your own and for checking the integrator against known truth.

    Parameters
    ----------
    mass, stiffness : array_like, shape (n, n)
        M (kg, kg·m²) and the constant part K₀ (N/m, N·m/rad, ...) of the stiffness; symmetric.
    damping : array_like, shape (n, n), or (float, float)
        C (N·s/m, ...), symmetric; or Rayleigh damping (α [1/s], β [s]): C = αM + β(K₀ + V diag(k̄) Vᵀ) at the
        cycle-mean mesh stiffness k̄, which the integrator then applies in factored form (faster).
    mesh_vectors : array_like, shape (n, m)
        V: mesh j adds k_j(t)·v_j v_jᵀ to the stiffness.
    load : array_like, shape (n,)
        Constant external load F (N, N·m).
    k_mean, contact_ratio, offset : array_like, shape (m,)
        Mesh j's wave, as the bench's (docs/model.md §6.3–6.4): mean stiffness k̄_j (N/m), contact ratio ε_j ≥ 1 and
        phase offset o_j (mesh cycles); at mesh phase φ the mesh is at local phase φ + o_j, stiff (k_hi = r·k_lo)
        for the first frac(ε_j) of each cycle and k_lo = k̄_j/(1 + frac(ε_j)(r − 1)) otherwise.
    mesh_order : float
        Mesh cycles per input-shaft revolution: the mesh phase is mesh_order × input angle [rev].
    stiffness_ratio : float
        r = k_hi/k_lo ≥ 1.
    mesh_wave : str
        ``"rectangular"`` or ``"trapezoid"`` (linear ramps of `ramp_width` mesh cycles centred on each switch).
    ramp_width : float
        Ramp width of the trapezoid, mesh cycles, in (0, 1).
    rpm : float or (float, float)
        Input speed: constant, or a linear ramp (start, end) over `duration` (run-up or run-down), rpm ≥ 0.
        Default (0, 1000).
    speed : (t, rpm) arrays or callable
        Any other profile instead of `rpm`: samples (t strictly increasing, s; rpm ≥ 0), linear between them, or
        a callable mapping an array of times [s] to rpm, sampled once at the output rate.
    duration : float
        Run length, s (default 10, or the last time of `speed` samples).
    fs : float
        Integration rate, Hz (the step is 1/fs). It must give at least 20 steps per mesh cycle at top speed.
    fs_out : float
        Output rate, Hz (default fs/4); fs/fs_out must be a whole number.
    outputs : dict name → (quantity, row) or (quantity, row, unit)
        Linear outputs row·z with z the displacement, velocity or acceleration (`quantity`), row of length n.
        Default units m, m/s, m/s^2.
    mesh_forces : bool
        Also record the dynamic mesh forces k_j(t)·v_jᵀq (N) into ``RunUp.mesh_force``.
    q0, v0 : array_like, shape (n,)
        Initial displacement and velocity (default: the static deflection under F at the cycle-mean mesh
        stiffness, at rest).
    solver : str
        ``"woodbury"`` (default; low-rank update of one factor), ``"dense"`` (Cholesky every step, the reference)
        or ``"cached"`` (one factor per stiffness pattern; needs point-sampled rectangles).
    stiffness_sampling : str
        ``"centred"`` (default: mean of k over each step-centred interval, second order) or ``"point"``.
    hht_alpha : float
        HHT-α in [−1/3, 0] (0: Newmark average acceleration, no numerical damping).
    tacho_ppr, tacho_duty, tacho_phase : int, float, float
        Stripes per revolution, fraction of a pitch each stripe covers, angle of the first rising edge as a
        fraction of a pitch.
    tacho_rise_time : float
        Duration of each edge (0 → 100 %), s (default 2/fs_out).
    tacho_levels : (float, float)
        Low and high output voltage, V.
    tacho_noise : float
        Standard deviation of additive Gaussian noise on the tacho, V.
    noise : float or dict name → float
        Standard deviation of additive Gaussian sensor noise, in each channel's unit (one value for all, or per
        channel); mesh forces get none.
    seed : int
        Seed of the noise generator (runs with the same seed get the same noise).
    progress : bool
        Show a progress bar.

    Returns
    -------
    RunUp

    Raises
    ------
    ValueError
        Shapes or values out of range (naming the argument), a step too coarse for the mesh frequency (with the
        smallest admissible fs), or a run that diverged (with the time and the reason).

    Examples
    --------
    One mass (1 kg) held by a gear mesh of 1e6 N/m mean stiffness (a rectangular wave, contact ratio 1.6) against a
    100 N load, at a constant 600 rpm with 20 mesh cycles per revolution: the mean mesh force carries the load.

    >>> import gearoma
    >>> mesh = dict(k_mean=[1e6], contact_ratio=[1.6], offset=[0.0], mesh_order=20.0)
    >>> run = gearoma.simulate_system([[1.0]], (0.0, 0.0), [[0.0]], [[1.0]], [100.0], rpm=600.0, duration=0.5,
    ...                               fs=20_000.0, outputs={"x": ("displacement", [1.0])}, progress=False, **mesh)
    >>> run
    RunUp(2501 samples at 5000 Hz over 0.500 s, 600→600 rpm, 5 tacho pulses; x [m], mesh_force (1, 2501))
    >>> round(float(run.mesh_force.mean()), 1)  # N
    100.0
    """
    _flags(seed, progress)
    run, meta = _run_options(
        rpm,
        speed,
        duration,
        fs,
        fs_out,
        solver,
        stiffness_sampling,
        hht_alpha,
        tacho_ppr,
        tacho_duty,
        tacho_phase,
        tacho_rise_time,
        tacho_levels,
    )
    mats = [
        real_array(a, name, ndim=(2,))
        for a, name in ((mass, "mass"), (stiffness, "stiffness"), (mesh_vectors, "mesh_vectors"))
    ]
    n = mats[0].shape[0]
    c: np.ndarray | tuple[float, float]
    if isinstance(damping, tuple):
        if len(damping) != 2:
            raise ValueError(f"damping: Rayleigh damping is (alpha, beta), got {len(damping)} values")
        c = (real_scalar(damping[0], "damping"), real_scalar(damping[1], "damping"))
    else:
        c = real_array(damping, "damping", ndim=(2,))
    k_bar, ratio, phase = (
        real_array(a, name) for a, name in ((k_mean, "k_mean"), (contact_ratio, "contact_ratio"), (offset, "offset"))
    )
    rows = []
    for name, spec in (outputs or {}).items():
        if not isinstance(spec, (tuple, list)) or len(spec) not in (2, 3):
            raise TypeError(f"outputs: {name!r} must map to (quantity, row) or (quantity, row, unit)")
        quantity = choice(spec[0], "outputs", option="quantity")
        unit = str(spec[2]) if len(spec) == 3 else None
        rows.append(_core.LinearOutput(str(name), quantity, real_array(spec[1], "outputs"), unit))
    sim = _core.Simulation.linear(
        mats[0],
        c,
        mats[1],
        mats[2],
        real_array(load, "load"),
        k_bar,
        ratio,
        phase,
        stiffness_ratio=real_scalar(stiffness_ratio, "stiffness_ratio"),
        mesh_wave=choice(mesh_wave, "mesh_wave"),
        ramp_width=real_scalar(ramp_width, "ramp_width"),
        mesh_order=real_scalar(mesh_order, "mesh_order"),
        outputs=rows,
        mesh_forces=flag(mesh_forces, "mesh_forces"),
        q0=None if q0 is None else real_array(q0, "q0"),
        v0=None if v0 is None else real_array(v0, "v0"),
        run=run,
    )
    levels = _noise_levels(noise, [str(name) for name in (outputs or {})])
    tacho_noise = _tacho_noise(tacho_noise)
    rec = _advance(sim, progress, "simulate_system")[0]
    meta.update(mesh_order=mesh_order, mesh_wave=mesh_wave, n_dof=n, seed=seed)
    labels = [f"mesh {j}" for j in range(mats[2].shape[1])]
    return _runup(rec, levels, tacho_noise, _rngs(seed, 1)[0], labels, meta)


# --- the paper bench ------------------------------------------------------------------------------------------


def _bench(b, name: str) -> Bench:
    """A bench, or the paper bench at load `b` N·m; errors name the argument `name`."""
    if isinstance(b, Bench):
        return b
    if isinstance(b, (int, float, np.integer, np.floating)) and not isinstance(b, (bool, np.bool_)):
        try:
            return Bench.paper(float(b))
        except ValueError as exc:
            raise ValueError(f"{name}: {b!r} is no bench load ({exc})") from None
    raise TypeError(f"{name}: expected a gearoma.Bench or a load in N·m, got {type(b).__name__}")


def simulate_many(
    benches_or_loads: Sequence,
    *,
    rpm=None,
    speed: tuple | Callable | None = None,
    duration: float | None = None,
    fs: float = 40_000.0,
    fs_out: float | None = None,
    outputs: Sequence[str] | None = None,
    sensor_angle: float = 0.0,
    solver: str = "woodbury",
    stiffness_sampling: str = "centred",
    hht_alpha: float = 0.0,
    tacho_ppr: int = 1,
    tacho_duty: float = 0.5,
    tacho_phase: float = 0.25,
    tacho_rise_time: float | None = None,
    tacho_levels: tuple[float, float] = (0.0, 5.0),
    tacho_noise: float = 0.0,
    noise: float | Mapping[str, float] | None = None,
    seed: int | None = None,
    progress: bool = True,
    client=None,
) -> list[RunUp]:
    """Run-ups of several benches (or paper benches at several loads, N·m) in parallel, in input order.

    Every run uses the same settings (see :func:`simulate_runup`); the runs share the worker threads
    (:func:`gearoma.set_num_threads`) with the GIL released, and the results do not depend on the thread count.
    Run i's noise comes from child i of ``seed``.

    With ``client`` (a ``dask.distributed.Client``, the ``gearoma[dask]`` extra) each run is one task on the cluster,
    carrying its bench's parameters and the options; the runs are the same bit for bit (docs/distributed.md). If
    some runs fail, :class:`gearoma.distributed.TaskError` is raised after all finished, naming each failed bench
    (``.failures``) and holding the others' run-ups (``.results``).

    Examples
    --------
    The paper bench at 200 and 800 N·m, half a second each at a constant 600 rpm, in one parallel call: the heavier
    load deflects the meshes more and doubles the ring's vibration.

    >>> import numpy as np
    >>> import gearoma
    >>> runs = gearoma.simulate_many([200.0, 800.0], rpm=600.0, duration=0.5, fs=20_000.0,
    ...                              outputs=["T.ring.tangential"], progress=False)
    >>> [r.metadata["load"] for r in runs]  # N·m
    [200.0, 800.0]
    >>> [round(float(np.std(r.channels["T.ring.tangential"])), 1) for r in runs]  # m/s² rms
    [0.9, 1.9]
    """
    options = {k: v for k, v in locals().items() if k not in ("benches_or_loads", "seed", "progress", "client")}
    if isinstance(benches_or_loads, (str, bytes)) or not isinstance(benches_or_loads, Sequence):
        kind = type(benches_or_loads).__name__
        raise TypeError(f"benches_or_loads: expected a sequence of benches or loads, got {kind}")
    benches = [_bench(b, f"benches_or_loads[{i}]") for i, b in enumerate(benches_or_loads)]
    if not benches:
        raise ValueError("benches_or_loads: give at least one bench or load")
    _flags(seed, progress)
    children = np.random.SeedSequence(seed).spawn(len(benches))
    if client is None:
        return _simulate(benches, children, seed, progress, **options)
    from . import distributed

    distributed.check_client(client)
    _options(**options)  # bad arguments raise here, before any task is sent
    specs = [(b, child, seed, options) for b, child in zip(benches, children)]
    labels = [f"bench {i} (load {b.params()['load']:g} N·m)" for i, b in enumerate(benches)]
    results, failures = distributed.map_tasks(
        _simulate_task, specs, labels, client=client, desc="run-ups", progress=progress
    )
    return distributed.results_or_raise("simulate_many", results, failures)


def _simulate_task(spec) -> RunUp:
    """One run-up of :func:`simulate_many` on a worker."""
    bench, child, seed, options = spec
    return _simulate([bench], [child], seed, False, **options)[0]


def _options(
    outputs=None, sensor_angle=0.0, noise=None, tacho_noise=0.0, **run_options
) -> tuple[_core.RunSpec, dict[str, Any], list[str], float, dict[str, float], float]:
    """The checked options of :func:`simulate_many`: run spec, metadata, outputs, sensor angle, noise levels."""
    run, meta = _run_options(**run_options)
    names = list(DEFAULT_OUTPUTS if outputs is None else outputs)
    if isinstance(outputs, str) or not all(isinstance(n, str) for n in names):
        raise TypeError("outputs: expected a sequence of output names (str)")
    levels = _noise_levels(noise, [n for n in names if n != "mesh_force"])
    return run, meta, names, real_scalar(sensor_angle, "sensor_angle"), levels, _tacho_noise(tacho_noise)


def _simulate(
    benches: list[Bench], children: list[np.random.SeedSequence], seed, progress: bool, **options
) -> list[RunUp]:
    """The run-ups of `benches` in one parallel simulation, run i with the noise of SeedSequence `children[i]`;
    `options` are those of :func:`simulate_many` (defaults for those not given)."""
    run, meta, names, sensor_angle, levels, tacho_noise = _options(**{**_DEFAULTS, **options})
    sim = _core.Simulation.bench([b._core for b in benches], outputs=names, sensor_angle=sensor_angle, run=run)
    records = _advance(sim, progress, f"run-up × {len(benches)}" if len(benches) > 1 else "run-up")
    out = []
    for bench, rec, child in zip(benches, records, children):
        rng = np.random.default_rng(child)
        p = bench.params()
        run_meta = dict(
            meta,
            load=p["load"],
            input_member=p["input_member"],
            mesh_wave=p["mesh_wave"],
            mesh_order=bench.gear_mesh_order(),
            sensor_angle=sensor_angle,
            outputs=tuple(names),
            seed=seed,
        )
        out.append(_runup(rec, levels, tacho_noise, rng, bench.mesh_labels, run_meta))
    return out


def simulate_runup(bench, **kwargs) -> RunUp:
    """Newmark run-up of the bench with time-varying mesh stiffness: sensor signals and the tacho as recorded.

    The run starts from the static deflection at rest (docs/model.md §5.9) and integrates at ``fs`` with the mesh
    stiffness of the nominal mesh phase (step-centred average by default, second order); the outputs are
    low-pass filtered and decimated to ``fs_out``.

    Parameters
    ----------
    bench : gearoma.Bench or float
        The model, or a load in N·m for ``Bench.paper(load)``.
    rpm : float or (float, float)
        Input-shaft speed: constant, or a linear ramp (start, end) over `duration` (a run-up, or a run-down when
        start > end), rpm ≥ 0. Default (0, 1000).
    speed : (t, rpm) arrays or callable
        Any other profile instead of `rpm`: samples (t strictly increasing, s; rpm ≥ 0), linear between them, or a
        callable mapping an array of times [s] to rpm, sampled once at the output rate. The input angle is
        integrated exactly from it.
    duration : float
        Run length, s (default 10, or the last time of `speed` samples).
    fs : float
        Integration rate, Hz (default 40 kHz, docs/model.md §7.2). Refused below 20 steps per mesh cycle at top speed
        (the error gives the minimum).
    fs_out : float
        Output rate, Hz (default fs/4); fs/fs_out must be a whole number. Outputs are flat to 0.4·fs_out.
    outputs : sequence of str
        What to record (default ``DEFAULT_OUTPUTS``): ``"<S>.ring.tangential"`` / ``"<S>.ring.radial"`` (S = R or
        T; fixed-frame ring acceleration at the sensor angle including the ring's translation, m/s²; append
        ``"@<deg>"`` for a sensor at that angle), ``"<S>.ring.torsion"`` (r_br·θ̈z, m/s²),
        ``"<S>.<carrier|ring|sun>.bearing.<X|Y|z|rot_x|rot_y|rot_z>"`` (ground-bearing force on the housing, N or
        N·m; X, Y in the fixed frame), ``"disp(<dof>)"``, ``"vel(<dof>)"``, ``"acc(<dof>)"`` for any DOF label of
        ``bench.dof_labels`` (carrier frame), and ``"mesh_force"`` (every mesh, into ``RunUp.mesh_force``).
    sensor_angle : float
        Angle of the ring sensors named without ``@``, rad from the fixed x axis.
    solver : str
        ``"woodbury"`` (default), ``"dense"`` (reference) or ``"cached"`` (point-sampled rectangular waves only).
    stiffness_sampling : str
        ``"centred"`` (default) or ``"point"``.
    hht_alpha : float
        HHT-α in [−1/3, 0]; 0 is Newmark average acceleration.
    tacho_ppr, tacho_duty, tacho_phase, tacho_rise_time, tacho_levels, tacho_noise
        The input-shaft tacho: pulses per revolution, stripe fraction of a pitch, angle of the first rising edge
        (fraction of a pitch), edge duration (s, default 2/fs_out), (low, high) volts, noise standard deviation (V).
    noise : float or dict name → float
        Standard deviation of additive Gaussian sensor noise in each channel's unit (mesh forces get none).
    seed : int
        Seed of the noise.
    progress : bool
        Show a progress bar.

    Returns
    -------
    RunUp
        ``channels`` by output name; ``mesh_force`` (12 × n, N) if requested; ``tacho`` (V), ``rpm``, and the exact
        ``pulse_times``; ``metadata`` with the load, speed profile and settings.

    Raises
    ------
    ValueError
        Bad arguments (naming the argument): a non-monotonic or negative speed profile, duration ≤ 0, a step too
        coarse for the mesh frequency, an unknown output name; or a run that diverged (time and reason).

    Examples
    --------
    Half a second of a 0 → 1000 rpm run-up of the paper bench at 200 N·m (the seed's run lasts 10 s), with the
    test ring's tangential accelerometer and two tacho pulses per revolution:

    >>> import numpy as np
    >>> import gearoma
    >>> run = gearoma.simulate_runup(200.0, duration=0.5, fs=20_000.0, outputs=["T.ring.tangential"],
    ...                              tacho_ppr=2, progress=False)
    >>> run.fs, run.t.size, run.units  # Hz (fs/4), samples, unit per channel
    (5000.0, 2501, {'T.ring.tangential': 'm/s^2'})
    >>> round(float(run.rpm[-1]), 1), run.pulse_times.size  # rev/min at the end, tacho pulses
    (1000.0, 9)
    """
    return simulate_many([_bench(bench, "bench")], **kwargs)[0]


# simulate_runup takes simulate_many's keyword options: show them in its signature (help(), IDEs, docs).
_many = inspect.signature(simulate_many)
#: The run options of simulate_many and their defaults.
_DEFAULTS = {
    name: p.default for name, p in list(_many.parameters.items())[1:] if name not in ("seed", "progress", "client")
}
_bench_parameter = inspect.Parameter("bench", inspect.Parameter.POSITIONAL_OR_KEYWORD)
simulate_runup.__signature__ = _many.replace(  # type: ignore[attr-defined]
    parameters=[_bench_parameter, *list(_many.parameters.values())[1:]], return_annotation=RunUp
)
