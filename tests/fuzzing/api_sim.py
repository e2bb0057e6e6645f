"""Strategy-table entries of the simulation: simulate_runup, simulate_many, simulate_system, RunUp.

The runs are short (tens of ms of simulated time at 8–16 kHz) so that one call stays near 0.1 s."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

import gearoma
from gearoma import _core

from .core import Array, Bad, Entry, Flag, Int, Option, Pair, Real, calls

OUTPUT_NAMES = (
    "T.ring.tangential",
    "R.ring.radial",
    "T.ring.torsion",
    "T.ring.tangential@45",
    "R.carrier.bearing.X",
    "T.sun.bearing.rot_z",
    "disp(R.carrier.x)",
    "vel(T.sun.rot_z)",
    "acc(R.ring.y)",
    "mesh_force",
)
BAD_OUTPUTS = ("nope", "T.ring", "T.ring.tangential@abc", "disp(nope)", "", "t.ring.tangential", 3)


@st.composite
def run_options(draw, *, mesh_order: float = 12.84):
    """Options shared by every simulate_*: a short ramp and its rates (>= 20 steps per mesh cycle at top speed),
    the solver, the tacho and noise."""
    top = draw(st.floats(60.0, 600.0))
    opts: dict = {"progress": False}
    fs = draw(st.sampled_from([8000.0, 12000.0, 16000.0]))
    fs = max(fs, 25.0 * mesh_order * top / 60.0)
    opts["fs"] = fs
    if draw(st.booleans()):
        opts["fs_out"] = fs / draw(st.sampled_from([1, 2, 4, 8]))
    duration = draw(st.floats(0.02, 0.08))
    kind = draw(st.sampled_from(["rpm", "constant", "samples", "callable"]))
    if kind == "rpm":
        opts["rpm"] = (draw(st.floats(0.0, top)), top) if draw(st.booleans()) else (top, draw(st.floats(0.0, top)))
        opts["duration"] = duration
    elif kind == "constant":
        opts["rpm"] = top
        opts["duration"] = duration
    elif kind == "samples":
        t = np.linspace(0.0, duration, draw(st.integers(2, 10)))
        opts["speed"] = (t, top * np.linspace(0.2, 1.0, t.size))
    else:
        opts["speed"] = lambda t, top=top: top * (0.5 + 0.5 * np.sin(np.asarray(t) * 10.0) ** 2)
        opts["duration"] = duration
    solver = draw(st.sampled_from(_core.OPTIONS["solver"]))
    opts["solver"] = solver
    if solver == "cached":
        opts["stiffness_sampling"] = "point"
    elif draw(st.booleans()):
        opts["stiffness_sampling"] = draw(st.sampled_from(_core.OPTIONS["stiffness_sampling"]))
    if draw(st.booleans()):
        opts["hht_alpha"] = draw(st.floats(-1.0 / 3.0, 0.0))
    if draw(st.booleans()):
        opts["tacho_ppr"] = draw(st.integers(1, 4))
        opts["tacho_duty"] = draw(st.floats(0.2, 0.8))
        opts["tacho_phase"] = draw(st.floats(0.0, 0.9))
        opts["tacho_levels"] = (draw(st.floats(-1.0, 0.5)), draw(st.floats(1.0, 12.0)))
    if draw(st.booleans()):
        opts["tacho_noise"] = draw(st.floats(0.0, 0.5))
    if draw(st.booleans()):
        opts["noise"] = draw(st.floats(0.0, 0.1))
        opts["seed"] = draw(st.integers(0, 2**32 - 1))
    return opts


SIM_RATE_EDGES = (1e-300, 1e-12, 1e15, 1e300, -1e300, 0.0, -0.0)

RUN_KINDS = {
    "rpm": Bad(((1.0, 2.0, 3.0), (np.nan, 100.0), (-100.0, 100.0), "fast", np.inf, (100.0,), None)),
    "duration": Real(0.0),
    # Rates at the extremes, without 1e9 Hz: a valid rate whose run takes minutes (the steps, duration × fs, are
    # compute, which no limit bounds; memory is, and 1e15 Hz checks its refusal).
    "fs": Real(0.0, edges=SIM_RATE_EDGES),
    "fs_out": Real(0.0, optional=True, edges=SIM_RATE_EDGES),
    "solver": Option(_core.OPTIONS["solver"]),
    "stiffness_sampling": Option(_core.OPTIONS["stiffness_sampling"]),
    "hht_alpha": Real(-1.0 / 3.0, 0.0, lo_closed=True, hi_closed=True),
    "tacho_ppr": Int(1),
    "tacho_duty": Real(0.0, 1.0),
    "tacho_phase": Real(),
    "tacho_levels": Pair(),
    "tacho_noise": Real(0.0, lo_closed=True),
    "tacho_rise_time": Real(0.0, optional=True),
    "noise": Bad((-1.0, np.nan, np.inf, "ab", {"nope": 0.1}, {"T.ring.tangential": -1.0}, [0.1])),
    "seed": Bad(("abc", 1.5, -1, [1.5], {})),
    "progress": Flag(),
    "speed": Bad(("abc", 3.0, (np.array([0.0, 1.0]), np.array([-5.0, 1.0])), (np.array([1.0, 0.0]), np.ones(2)))),
}


def check_run(r: gearoma.RunUp) -> None:
    n = r.t.size
    assert r.rpm.shape == r.angle.shape == r.tacho.shape == (n,)
    assert all(x.shape == (n,) for x in r.channels.values()) and set(r.units) == set(r.channels)
    assert r.mesh_force is None or r.mesh_force.shape == (len(r.mesh_labels), n)
    assert np.all(np.diff(r.pulse_times) > 0) and np.all(r.rpm >= 0)


# --- simulate_runup, simulate_many ------------------------------------------------------------------------------


@st.composite
def runup_args(draw):
    load = draw(st.floats(200.0, 800.0))
    opts = draw(run_options())
    bench = load if draw(st.booleans()) else gearoma.Bench.paper(load)
    opts["bench"] = bench
    if draw(st.booleans()):
        opts["outputs"] = draw(st.lists(st.sampled_from(OUTPUT_NAMES), min_size=1, max_size=3, unique=True))
    if draw(st.booleans()):
        opts["sensor_angle"] = draw(st.floats(-7.0, 7.0))
    if isinstance(opts.get("noise"), float) and draw(st.booleans()):
        names = [n for n in opts.get("outputs", gearoma.sim.DEFAULT_OUTPUTS) if n != "mesh_force"]
        if names:
            opts["noise"] = {names[0]: opts["noise"]}
    return opts


SIM_KINDS = {
    **RUN_KINDS,
    "outputs": Bad((list(BAD_OUTPUTS[:3]), ["T.ring.tangential@abc"], "T.ring.tangential", [3], ["disp(nope)"], [])),
    "sensor_angle": Real(),
}

SIMULATE_RUNUP = (
    Entry(
        "simulate_runup",
        gearoma.simulate_runup,
        runup_args(),
        {**SIM_KINDS, "bench": Bad((-5.0, np.nan, "paper", None, True, 1e9, [200.0]))},
        positional=("bench",),
        aliases={"bench": ("load",)},
        check=check_run,
        cost=4.0,
    ),
)


@st.composite
def many_args(draw):
    opts = {k: v for k, v in draw(runup_args()).items() if k != "bench"}
    n = draw(st.integers(1, 2))
    opts["benches_or_loads"] = [draw(st.floats(200.0, 800.0)) for _ in range(n)]
    return opts


def check_many(runs) -> None:
    assert isinstance(runs, list) and runs
    for r in runs:
        check_run(r)


SIMULATE_MANY = (
    Entry(
        "simulate_many",
        gearoma.simulate_many,
        many_args(),
        {**SIM_KINDS, "benches_or_loads": Bad(([], None, "ab", 200.0, [None], [-5.0], [np.nan], [200.0, "x"]))},
        positional=("benches_or_loads",),
        aliases={"benches_or_loads": ("benches", "load")},
        check=check_many,
        cost=5.0,
    ),
)


# --- simulate_system --------------------------------------------------------------------------------------------


@st.composite
def system_args(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n, m = draw(st.integers(1, 4)), draw(st.integers(1, 2))
    mesh_order = draw(st.floats(1.0, 30.0))
    opts = draw(run_options(mesh_order=mesh_order))
    mass = np.diag(rng.uniform(0.5, 2.0, n))
    a = rng.standard_normal((n, n))
    stiffness = 1e4 * (a @ a.T + n * np.eye(n))
    damping = (draw(st.floats(0.0, 5.0)), draw(st.floats(0.0, 1e-4))) if draw(st.booleans()) else 1e-4 * stiffness
    args = {
        "mass": mass,
        "damping": damping,
        "stiffness": stiffness,
        "mesh_vectors": rng.standard_normal((n, m)),
        "load": rng.standard_normal(n),
        "k_mean": rng.uniform(1e3, 1e4, m),
        "contact_ratio": rng.uniform(1.0, 2.5, m),
        "offset": rng.uniform(0.0, 1.0, m),
        "mesh_order": mesh_order,
        **opts,
    }
    if draw(st.booleans()):
        args["stiffness_ratio"] = draw(st.floats(1.0, 3.0))
    if opts["solver"] != "cached" and draw(st.booleans()):
        args["mesh_wave"] = draw(st.sampled_from(_core.OPTIONS["mesh_wave"]))
        args["ramp_width"] = draw(st.floats(0.01, 0.5))
    if draw(st.booleans()):
        q = draw(st.sampled_from(_core.OPTIONS["quantity"]))
        args["outputs"] = {"y0": (q, rng.standard_normal(n)), "y1": (q, np.eye(n)[0], "mm")}
    if draw(st.booleans()):
        args["mesh_forces"] = draw(st.booleans())
    if draw(st.booleans()):
        args["q0"] = 1e-4 * rng.standard_normal(n)
        args["v0"] = 1e-4 * rng.standard_normal(n)
    noise = args.pop("noise", None)
    if noise is not None and "outputs" in args:
        args["noise"] = noise
    return args


@st.composite
def mismatched_system(draw):
    """Matrices or mesh arrays whose sizes disagree."""
    args = dict(draw(system_args()))
    n, m = args["mass"].shape[0], args["mesh_vectors"].shape[1]
    name = draw(
        st.sampled_from(
            ["mass", "stiffness", "damping", "mesh_vectors", "load", "k_mean", "contact_ratio", "offset", "q0"]
        )
    )
    grow = {"mass": np.eye(n + 1), "stiffness": np.eye(n + 1) * 1e4, "damping": np.eye(n + 1), "load": np.zeros(n + 1)}
    grow |= {"mesh_vectors": np.ones((n + 1, m)), "k_mean": np.ones(m + 1) * 1e3, "contact_ratio": np.ones(m + 1) * 1.5}
    grow |= {"offset": np.zeros(m + 1), "q0": np.zeros(n + 1)}
    args[name] = grow[name]
    # The sizes are checked against each other: the message may name either side of the mismatch.
    by_dof, by_mesh = (
        ("mass", "stiffness", "damping", "mesh_vectors", "load", "q0"),
        ("mesh_vectors", "k_mean", "contact_ratio", "offset"),
    )
    return gearoma.simulate_system, (), args, by_dof if name in by_dof else by_mesh


SYSTEM_ARRAYS = {
    "mass": Array(ndim=(2,)),
    "stiffness": Array(ndim=(2,)),
    "damping": Bad(((1.0,), (np.nan, 0.0), (-1.0, 0.0), "ab", np.zeros(3), (1.0, 2.0, 3.0))),
    "mesh_vectors": Array(ndim=(2,)),
    "load": Array(),
    "k_mean": Array(),
    "contact_ratio": Array(),
    "offset": Array(),
    "mesh_order": Real(0.0),
    "stiffness_ratio": Real(1.0, lo_closed=True),
    "mesh_wave": Option(_core.OPTIONS["mesh_wave"]),
    "ramp_width": Real(0.0, 1.0),
    "outputs": Bad(
        ({"y": ("jerk", [1.0])}, {"y": ("displacement",)}, {"y": "displacement"}, ["y"], {"y": ("velocity", "ab")})
    ),
    "mesh_forces": Flag(),
    "q0": Array(optional=True),
    "v0": Array(optional=True),
}

SIMULATE_SYSTEM = (
    Entry(
        "simulate_system",
        gearoma.simulate_system,
        system_args(),
        {**RUN_KINDS, **SYSTEM_ARRAYS},
        positional=("mass", "damping", "stiffness", "mesh_vectors", "load"),
        extra_invalid=(calls(mismatched_system(), "simulate_system"),),
        check=check_run,
        cost=1.5,
    ),
)


# --- RunUp ------------------------------------------------------------------------------------------------------


@st.composite
def runup_methods(draw):
    args = draw(runup_args())
    run = gearoma.simulate_runup(**{k: v for k, v in args.items() if k != "_check"})
    chans = draw(st.none() | st.lists(st.sampled_from(sorted(run.channels) or ["x"]), unique=True, max_size=3))
    return {"run": run, "channels": chans} if chans is None or set(chans) <= set(run.channels) else {"run": run}


def to_recording(run, channels=None):
    rec = run.to_recording(channels)
    assert rec.tacho_channel == "tacho" and rec.n_samples == run.t.size and run.duration > 0
    return rec


RUNUP = (
    Entry(
        "RunUp",
        to_recording,
        runup_methods(),
        {"channels": Bad((["nope"], ["tacho"], "T.ring", [3]))},
        positional=("run",),
        nan_ok=("result.sensitivity",),  # NaN: unknown (documented)
        cost=4.0,
    ),
)

ENTRIES = {
    "simulate_runup": SIMULATE_RUNUP,
    "simulate_many": SIMULATE_MANY,
    "simulate_system": SIMULATE_SYSTEM,
    "RunUp": RUNUP,
}
