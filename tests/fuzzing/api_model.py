"""Strategy-table entries of the model: Bench, Stage, Modes, StaticState, DampingLaw, SEED_DAMPING, Sensitivity,
calibrate, Calibration."""

from __future__ import annotations

import functools
import math

import numpy as np
from hypothesis import strategies as st

import gearoma
from gearoma import _core

from .core import Array, Bad, Call, Entry, Flag, Int, Option, Real, calls

PAPER = gearoma.Bench.paper()
BENCH_PARAMS = PAPER.params()
STAGE_PARAMS = gearoma.Stage.paper().params()
# Parameters that scale freely (masses, inertias, stiffnesses): a valid override is the preset × [0.5, 2].
SCALABLE = ("mass", "inertia", "k_")


def scalable(params: dict) -> list[str]:
    return sorted(
        n for n, v in params.items() if isinstance(v, float) and any(s in n.rsplit(".", 1)[-1] for s in SCALABLE)
    )


def valid_overrides(params: dict):
    names = scalable(params)
    return st.dictionaries(st.sampled_from(names), st.floats(0.5, 2.0), max_size=4).map(
        lambda d: {n: params[n] * f for n, f in d.items()}
    )


def bad_override(params: dict) -> st.SearchStrategy:
    """One parameter given a wrong value: (name, value)."""
    reals = sorted(n for n, v in params.items() if isinstance(v, float))
    ints = sorted(n for n, v in params.items() if isinstance(v, int))
    texts = sorted(n for n, v in params.items() if isinstance(v, str))
    wrong_real = st.sampled_from([np.nan, np.inf, -np.inf, "1.0", None, [1.0], True, 1j])
    wrong_int = st.sampled_from([2.5, 2**63, -(2**63) - 1, 10**30, 0, "3", np.nan, None])  # (-1 is a flank)
    wrong_text = st.sampled_from(["", "nope", "SUN", "Rectangular", 3, None])
    return st.one_of(
        st.tuples(st.sampled_from(reals), wrong_real),
        st.tuples(st.sampled_from(ints), wrong_int),
        *([st.tuples(st.sampled_from(texts), wrong_text)] if texts else []),
        st.tuples(st.sampled_from(["nope", "R.nope", "load ", "T.planet.k_w"]), st.just(1.0)),
        st.tuples(st.sampled_from(scalable(params)), st.sampled_from([-1.0, -1e-3])),
    )


def edge_override(params: dict) -> st.SearchStrategy:
    reals = sorted(n for n, v in params.items() if isinstance(v, float))
    ints = sorted(n for n, v in params.items() if isinstance(v, int))
    return st.one_of(
        st.tuples(st.sampled_from(reals), st.sampled_from([0.0, 1e-300, 1e300, -1.0, 1e15, -1e15])),
        st.tuples(st.sampled_from(ints), st.sampled_from([1, 2, 5, 64, 65, 10**4, 10**5, 2**62])),
    )


def coupled(name: str) -> tuple[str, ...]:
    """A parameter checked against another (z_ring > z_sun) may be named by its last component in the other's
    message ("T.z_ring: must exceed z_sun")."""
    return (name, name.rsplit(".", 1)[-1])


def check_modes(m: gearoma.Modes) -> None:
    assert np.all(m.freq_hz > 0) and np.all(np.diff(m.freq_hz) >= -1e-9 * m.freq_hz[1:])
    assert m.shapes.shape == (len(m.dof_labels), len(m))
    assert np.allclose(m.strain_energy.sum(axis=0), 1.0, atol=1e-6), "strain-energy shares do not sum to 1"
    assert m.table()


# --- Bench ------------------------------------------------------------------------------------------------------

BENCH_METHODS = {
    "modes": lambda draw: {
        "rigid_below_hz": draw(st.floats(0.1, 5.0)),
        "multiplicity_tol": draw(st.floats(1e-9, 1e-5)),
    },
    "static": lambda draw: {},
    "matrices": lambda draw: {},
    "k_fixed": lambda draw: {},
    "mesh_vectors": lambda draw: {},
    "mean_mesh_stiffness": lambda draw: {},
    "load_vector": lambda draw: {},
    "mesh_stiffness_min": lambda draw: {},
    "kinematics": lambda draw: {},
    "gear_mesh_order": lambda draw: {"reference": draw(st.sampled_from(_core.OPTIONS["reference"]))},
    "orders": lambda draw: {"reference": draw(st.sampled_from(_core.OPTIONS["reference"]))},
    "mesh_stiffness": lambda draw: {
        "phi": np.linspace(0.0, draw(st.floats(0.1, 10.0)), draw(st.integers(1, 50))),
        "width": draw(st.floats(0.0, 0.5)),
    },
    "dof_index": lambda draw: {"label": draw(st.sampled_from(PAPER.dof_labels))},
}
PROPERTIES = ("n_dof", "dof_labels", "mesh_labels", "rayleigh")


PAPER_ARGS = ("load", "extrapolate", "geometry")


def bench(*, method="modes", overrides=None, **kw):
    """Bench.paper(load, extrapolate=..., geometry=..., **overrides) with the arguments given, then one of its
    methods with the rest."""
    b = gearoma.Bench.paper(**{k: kw.pop(k) for k in PAPER_ARGS if k in kw}, **(overrides or {}))
    return getattr(b, method)(**kw)


@st.composite
def bench_args(draw):
    extrapolate = draw(st.booleans())
    args = {"load": draw(st.floats(50.0, 1500.0) if extrapolate else st.floats(200.0, 800.0))}
    if extrapolate or draw(st.booleans()):
        args["extrapolate"] = extrapolate
    if draw(st.booleans()):
        args["geometry"] = draw(st.sampled_from(_core.OPTIONS["geometry"]))
    if draw(st.booleans()):
        args["overrides"] = draw(valid_overrides(BENCH_PARAMS))
    method = draw(st.sampled_from(sorted(BENCH_METHODS)))
    return {**args, "method": method, **BENCH_METHODS[method](draw)}


@st.composite
def bench_bad_override(draw, edge: bool = False):
    name, value = draw(edge_override(BENCH_PARAMS) if edge else bad_override(BENCH_PARAMS))
    return bench, (), {"overrides": {name: value}, "method": "modes"}, coupled(name)


@st.composite
def unextrapolated_load(draw):
    load = draw(st.one_of(st.floats(-1e3, 199.0), st.floats(801.0, 1e4)))
    return bench, (), {"load": load, **({"extrapolate": False} if draw(st.booleans()) else {})}, ("load",)


BENCH = (
    Entry(
        "Bench",
        bench,
        bench_args(),
        {
            "load": Real(),  # (a load outside 200–800 N·m without extrapolate: extra_invalid)
            "extrapolate": Flag(),
            "geometry": Option(_core.OPTIONS["geometry"]),
            "reference": Option(_core.OPTIONS["reference"]),
            "phi": Array(),
            "width": Real(0.0, lo_closed=True),
            "label": Bad((3, None, "nope", "r.carrier.x")),
            "rigid_below_hz": Real(0.0, lo_closed=True),
            "multiplicity_tol": Real(0.0),
        },
        present_only=True,
        extra_invalid=(calls(bench_bad_override(), "Bench.paper"), calls(unextrapolated_load(), "Bench.paper")),
        extra_edge=(calls(bench_bad_override(edge=True), "Bench.paper"),),
    ),
)


# --- Stage, Modes, StaticState ----------------------------------------------------------------------------------


def stage(*, make="paper", overrides=None, method="modes", **kw):
    """A Stage (lin_parker_1999, paper or Stage(**params)) with the arguments given, then one of
    modes/matrices/dof_labels with the rest."""
    if make == "lin_parker_1999":
        s = gearoma.Stage.lin_parker_1999(**({"n_planets": kw.pop("n_planets")} if "n_planets" in kw else {}))
    elif make == "paper":
        s = gearoma.Stage.paper(
            **{k: kw.pop(k) for k in ("stage", "load", "extrapolate") if k in kw}, **(overrides or {})
        )
    else:
        s = gearoma.Stage(**(overrides or {}))
    return getattr(s, method)(**kw)


@st.composite
def stage_args(draw):
    make = draw(st.sampled_from(["lin_parker_1999", "paper", "params"]))
    args: dict = {"make": make}
    if make == "lin_parker_1999" and draw(st.booleans()):
        args["n_planets"] = draw(st.sampled_from([1, 2, 3, 4, 5, 6, 8]))  # divisors of z_sun + z_ring = 120
    if make == "paper":
        args["stage"] = draw(st.sampled_from(_core.OPTIONS["stage"]))
        args["load"] = draw(st.floats(200.0, 800.0))
    if make != "lin_parker_1999" and draw(st.booleans()):
        args["overrides"] = draw(valid_overrides(STAGE_PARAMS))
    method = draw(st.sampled_from(["modes", "matrices", "dof_labels"]))
    args["method"] = method
    if draw(st.booleans()):
        args["planar"] = draw(st.booleans())
    if method == "modes" and draw(st.booleans()):
        args["rigid_below_hz"] = draw(st.floats(0.1, 5.0))
    return args


@st.composite
def stage_bad_override(draw, edge: bool = False):
    name, value = draw(edge_override(STAGE_PARAMS) if edge else bad_override(STAGE_PARAMS))
    make = draw(st.sampled_from(["paper", "params"]))
    return stage, (), {"make": make, "overrides": {name: value}}, coupled(name)


STAGE = (
    Entry(
        "Stage",
        stage,
        stage_args(),
        {
            "n_planets": Int(1, 64),
            "stage": Option(_core.OPTIONS["stage"]),
            "load": Real(200.0, 800.0, lo_closed=True, hi_closed=True),
            "planar": Flag(),
            "rigid_below_hz": Real(0.0, lo_closed=True),
        },
        present_only=True,
        extra_invalid=(calls(stage_bad_override(), "Stage"),),
        extra_edge=(calls(stage_bad_override(edge=True), "Stage"),),
    ),
)


@st.composite
def modes_args(draw):
    m = (
        gearoma.Stage.lin_parker_1999(draw(st.integers(3, 5))).modes()
        if draw(st.booleans())
        else gearoma.Bench.paper(draw(st.floats(200.0, 800.0))).modes()
    )
    args = {"modes": m, "what": draw(st.sampled_from(["table", "multiplets"]))}
    if draw(st.booleans()):
        args["max_hz"] = draw(st.floats(float(m.freq_hz[0]), float(m.freq_hz[-1]) * 1.1))
    if args["what"] == "table" and draw(st.booleans()):
        args["shares"] = draw(st.integers(1, 10))
    return args


def modes_view(modes, what, **kw):
    return getattr(modes, what)(**kw)


MODES = (
    Entry(
        "Modes",
        modes_view,
        modes_args(),
        {"max_hz": Real(0.0, optional=True, inf_ok=True), "shares": Int(1)},
        positional=("modes", "what"),
    ),
)


@st.composite
def static_args(draw):
    return {"load": draw(st.floats(200.0, 800.0)), "overrides": draw(valid_overrides(BENCH_PARAMS))}


def static(load, overrides):
    s = gearoma.Bench.paper(load, **overrides).static()
    assert s.q.shape == (len(s.dof_labels),) and s.mesh_force.shape == (len(s.mesh_labels),)
    return s


STATIC_STATE = (Entry("StaticState", static, static_args()),)


# --- DampingLaw, SEED_DAMPING -----------------------------------------------------------------------------------


@st.composite
def damping_law_args(draw):
    zeta0 = draw(st.floats(0.0, 0.2))
    return {
        "zeta0": zeta0,
        "zeta1": draw(st.floats(-zeta0 / 1000.0, 1e-4)),  # ζ stays in [0, 1) up to 1000 N·m
        "load": draw(st.floats(200.0, 800.0)),
        "modal": draw(st.booleans()),
    }


def damping_law(zeta0, zeta1, load, modal=False):
    """DampingLaw(zeta0, zeta1)(load); with `modal`, the bench damped by the law has that ratio in every mode."""
    law = gearoma.DampingLaw(zeta0, zeta1)
    zeta = law(load)
    # In float64, as the law computes (a NumPy float32 coefficient would keep float32 arithmetic under NEP 50).
    assert zeta == float(zeta0) + float(zeta1) * float(load)
    if modal and zeta > 0:
        ratios = gearoma.Bench.paper(load, damping="modal", zeta=law).damping_ratios()
        assert np.allclose(ratios, zeta, rtol=1e-9), (ratios, zeta)
    return zeta


DAMPING_LAW = (
    Entry(
        "DampingLaw",
        damping_law,
        damping_law_args(),
        {"zeta0": Real(), "zeta1": Real(), "load": Real()},
        extra_invalid=(
            # A law that leaves [0, 1) at the load it is called at (negative or overdamped modes).
            st.sampled_from([(-0.05, 0.0, 400.0), (0.5, 1e-3, 800.0), (0.01, -1e-4, 800.0)]).map(
                lambda a: Call(damping_law, a, {}, ("load",), "DampingLaw")
            ),
        ),
        cost=2.0,
    ),
)


def seed_damping(load):
    """SEED_DAMPING at a load of Table 5: a DampingLaw within the seed's identified 3.3–6.4 % at 200–800 N·m, the
    default modal damping of Bench.paper(damping='modal')."""
    law = gearoma.SEED_DAMPING
    assert isinstance(law, gearoma.DampingLaw)
    zeta = law(load)
    assert 0.033 <= zeta <= 0.064, zeta
    assert np.allclose(gearoma.Bench.paper(load, damping="modal").damping_ratios(), zeta, rtol=1e-9)
    return zeta


SEED_DAMPING = (
    Entry("SEED_DAMPING", seed_damping, st.fixed_dictionaries({"load": st.floats(200.0, 800.0)}), cost=4.0),
)


# --- Sensitivity ------------------------------------------------------------------------------------------------

STIFFNESSES = sorted(n for n in scalable(BENCH_PARAMS) if "k_" in n.rsplit(".", 1)[-1])
INERTIAS = sorted(n for n in scalable(BENCH_PARAMS) if n not in STIFFNESSES)


@st.composite
def sensitivity_args(draw):
    stiff = draw(st.lists(st.sampled_from(STIFFNESSES), min_size=1, max_size=4, unique=True))
    mass = draw(st.lists(st.sampled_from(INERTIAS), min_size=1, max_size=3, unique=True))
    how = draw(st.sampled_from(["names", "groups", "group_names"]))
    if how == "names":
        parameters = stiff + mass
    elif how == "groups":
        parameters = {"stiffness": stiff, "inertia": mass}
    else:
        parameters = {"k": stiff[0], "m": mass[0]}
    args = {"load": draw(st.floats(200.0, 800.0)), "parameters": parameters}
    if draw(st.booleans()):
        args["max_hz"] = draw(st.floats(100.0, 3000.0))
    return args


def sensitivity(load, parameters, **kw):
    """Bench.paper(load).sensitivity(...): by Rayleigh's quotient ∂ln f/∂ln k = ½·(strain-energy share) in
    [0, ½] for a stiffness (group) and −½·(kinetic-energy share) in [−½, 0] for an inertia (group)."""
    s = gearoma.Bench.paper(load).sensitivity(parameters, **kw)
    groups = parameters if isinstance(parameters, dict) else {p: [p] for p in parameters}
    assert s.names == tuple(groups) and s.values.shape == (s.freq_hz.size, len(groups))
    assert s.per_mode.shape == (s.mode_freq_hz.size, len(groups)) and np.all(s.multiplicity >= 1)
    assert np.all(np.diff(s.freq_hz) > 0) and ("max_hz" not in kw or np.all(s.freq_hz <= kw["max_hz"]))
    for j, members in enumerate(groups.values()):
        members = [members] if isinstance(members, str) else members
        v = s.per_mode[:, j]
        if all(m in STIFFNESSES for m in members):
            assert np.all((v >= -1e-6) & (v <= 0.5 + 1e-6)), (members, v.min(), v.max())
        elif all(m in INERTIAS for m in members):
            assert np.all((v >= -0.5 - 1e-6) & (v <= 1e-6)), (members, v.min(), v.max())
    assert s.table() and repr(s)
    return s


SENSITIVITY = (
    Entry(
        "Sensitivity",
        sensitivity,
        sensitivity_args(),
        {
            "load": Real(200.0, 800.0, lo_closed=True, hi_closed=True),
            "parameters": Bad(
                ("nope", [], ["R.ring.kx"], [3], None, 3, {3: ["R.ring.k_x"]}, {"g": []}, {"g": [None]}, "load ")
            ),
            "max_hz": Real(0.0, optional=True),
        },
    ),
)


# --- calibrate, Calibration -------------------------------------------------------------------------------------

#: Groups the small calibrations fit (the lowest multiplets depend on them).
CAL_GROUPS = {
    "shafts": ["sun_shaft.k_torsion", "carrier_shaft.k_torsion"],
    "ring_axial": ["R.ring.k_z", "T.ring.k_z"],
    "ring_radial": ["R.ring.k_x", "R.ring.k_y", "T.ring.k_x", "T.ring.k_y"],
}


@functools.cache
def _multiplets(load: float, factors: tuple) -> np.ndarray:
    """The lowest five multiplet frequencies of the bench at `load` with CAL_GROUPS scaled by `factors`, Hz."""
    base = gearoma.Bench.paper(load)
    p = base.params()
    scaled = {n: p[n] * f for f, names in zip(factors, CAL_GROUPS.values()) for n in names}
    return base.with_params(scaled).modes().multiplet_freq_hz()[:5]


@st.composite
def calibrate_args(draw):
    loads = draw(st.sampled_from([(200.0,), (800.0,), (200.0, 800.0)]))
    factors = tuple(draw(st.sampled_from([0.8, 1.0, 1.25])) for _ in CAL_GROUPS)
    n_groups = draw(st.integers(1, len(CAL_GROUPS)))
    groups = dict(list(CAL_GROUPS.items())[:n_groups])
    args = {
        "targets": {load: _multiplets(load, factors) for load in loads},
        "parameters": groups,
        "max_evaluations": draw(st.integers(5, 30)),
        "progress": False,
        "pairing": draw(st.sampled_from(["order", "nearest"])),
        "method": draw(st.sampled_from(["trf", "lm"])),
    }
    if args["method"] == "trf" and draw(st.booleans()):
        args["bounds"] = (0.5, 2.0)
    if draw(st.booleans()):
        args["prior"] = draw(st.floats(0.05, 1.0))
    if draw(st.booleans()):
        args["sigma"] = draw(st.floats(1e-3, 0.05))
    if draw(st.booleans()):
        args["n_starts"] = 2
        args["seed"] = draw(st.integers(0, 100))
    return args


def _misfit(fits, which: str) -> float:
    e = np.concatenate([np.log1p(f.error(which)) for f in fits])
    return float(np.sum(e[~np.isnan(e)] ** 2))


def calibrate(**kw):
    """calibrate(...) from the nominal start: factors > 0 for every group, one fit per load, and the paired
    misfit after no larger than before (a least-squares fit cannot end worse than where it started unless a prior
    pulls it); the JSON round trip gives the same factors."""
    cal = gearoma.calibrate(**kw)
    assert set(cal.factors) == set(kw["parameters"]) and all(v > 0 for v in cal.factors.values())
    assert len(cal.fits) == len(kw["targets"]) and cal.covariance.shape == (len(cal.factors),) * 2
    before, after = _misfit(cal.fits, "before"), _misfit(cal.fits, "after")
    if "prior" not in kw and not math.isnan(before):
        assert after <= before * (1 + 1e-9) + 1e-12, (before, after)
    back = gearoma.Calibration.from_json(cal.to_json())
    assert back.factors == cal.factors and cal.table()
    return cal


CALIBRATE = (
    Entry(
        "calibrate",
        calibrate,
        calibrate_args(),
        {
            "targets": Bad(({}, None, 3, {200.0: []}, {200.0: [-1.0]}, {200.0: [300.0, 80.0]}, {200.0: "ab"})),
            "parameters": Bad(({}, None, ["R.ring.k_z"], {"g": ["nope"]}, {"g": []}, {3: ["R.ring.k_z"]})),
            "pairing": Option(("order", "nearest", "mac")),
            "method": Option(("trf", "lm")),
            "bounds": Bad(((2.0, 5.0), (np.nan, 2.0), "ab", (0.5,), (0.0, 2.0))),
            "prior": Bad((-1.0, np.nan, {"nope": 0.1}, "ab")),
            "sigma": Real(0.0, optional=True),
            "n_starts": Int(1, 10_000),
            "seed": Int(0),
            "max_evaluations": Int(1, 100_000),
            "progress": Flag(),
        },
        present_only=True,
        aliases={"parameters": ("nope",)},
        nan_ok=("result.std*", "result.directions*"),
        cost=24.0,
    ),
)


@functools.cache
def table5() -> gearoma.Calibration:
    return gearoma.Calibration.load("table5")


@st.composite
def calibration_args(draw):
    what = draw(st.sampled_from(["bench", "overrides", "table", "changes", "poorly_determined", "json", "load"]))
    args: dict = {"what": what}
    if what in ("bench", "overrides"):
        args["load"] = draw(st.floats(200.0, 800.0))
    if what == "poorly_determined" and draw(st.booleans()):
        args["threshold"] = draw(st.floats(1e-3, 10.0))
    if what == "load":
        args["source"] = draw(st.sampled_from(["table5", "json", "calibration"]))
    return args


def calibration(what, **kw):
    """A method of the package's Table 5 calibration; `json` round-trips it, `load` reads it back three ways."""
    cal = table5()
    if what == "json":
        back = gearoma.Calibration.from_json(cal.to_json())
        assert back.factors == cal.factors and back.groups == cal.groups
        return back.factors
    if what == "load":
        src = {"table5": "table5", "json": cal.to_json(), "calibration": cal}.get(kw.get("source"), kw.get("source"))
        return gearoma.Calibration.load(src).factors
    if what == "bench":
        b = cal.bench(kw["load"])
        p = b.params()
        assert all(math.isclose(p[n], v) for n, v in cal.overrides(kw["load"]).items())
        return p["load"]
    return getattr(cal, what)(**kw)


CALIBRATION = (
    Entry(
        "Calibration",
        calibration,
        calibration_args(),
        {
            "load": Real(200.0, 800.0, lo_closed=True, hi_closed=True),
            "threshold": Real(0.0),
            "source": Bad(("nope", "{", '{"format": "other"}', '{"format": "gearoma.calibration/1"}', 3, None, b"x")),
        },
        present_only=True,
        aliases={"source": ("calibration",)},
        nan_ok=("*std*",),  # an undetermined direction has σ = inf (documented)
    ),
)

ENTRIES = {
    "Bench": BENCH,
    "Stage": STAGE,
    "Modes": MODES,
    "StaticState": STATIC_STATE,
    "DampingLaw": DAMPING_LAW,
    "SEED_DAMPING": SEED_DAMPING,
    "Sensitivity": SENSITIVITY,
    "calibrate": CALIBRATE,
    "Calibration": CALIBRATION,
}
