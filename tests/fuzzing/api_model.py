"""Strategy-table entries of the model: Bench, Stage, Modes, StaticState."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

import gearoma
from gearoma import _core

from .core import Array, Bad, Entry, Flag, Int, Option, Real, calls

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

ENTRIES = {"Bench": BENCH, "Stage": STAGE, "Modes": MODES, "StaticState": STATIC_STATE}
