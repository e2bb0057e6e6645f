"""Strategy-table entries of order tracking: ShaftAngle, CleaningReport, resample_to_angle, order_map/OrderMap,
order_function/OrderFunction, vold_kalman, detect_orders/DetectedOrders."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

import gearoma
from gearoma import _core

from .cases import Run, runs
from .core import Array, Bad, Entry, Int, Option, Pair, Real, calls

FRACTION = Real(0.0, 1.0, lo_closed=True)  # overlap: [0, 1)
SPEED_FLOOR = Real(0.0, 1.0, hi_closed=True)  # (0, 1]
ANGLE = Bad(("angle", None, 3.0, np.zeros(8), _core))
SIGNAL = Array(ndim=(1, 2))
# An absurd fs makes the record x too short for the angle span: a message may blame x, which is right too.
SIGNAL_ALIASES = {"fs": ("x",)}


def channel_names(n: int) -> st.SearchStrategy:
    return st.one_of(st.none(), st.just([f"acc{i}" for i in range(n)]), st.just(tuple(f"c{i}" for i in range(n))))


CHANNELS = Bad((("a",) * 9, 3, "abc", [1.0, None]))  # a wrong count, not names


def signal_of(run: Run, draw) -> np.ndarray:
    """The run's signal, 1-D for one channel half of the time."""
    return run.x[0] if run.x.shape[0] == 1 and draw(st.booleans()) else run.x


# --- ShaftAngle -------------------------------------------------------------------------------------------------


def check_angle(a: gearoma.ShaftAngle) -> None:
    t0, t1 = a.span
    t = np.linspace(t0, t1, 64)
    theta = a.angle(t)
    assert np.all(np.diff(theta) > 0), "angle not increasing over the span"
    assert np.all(a.rpm(t) > 0), "rpm not positive over the span"
    back = a.time_at(theta)
    assert np.allclose(back, t, rtol=0, atol=1e-7 * (t1 - t0) + 1e-12), "time_at is not the inverse of angle"


@st.composite
def from_tacho_args(draw, *, clean: bool = True):
    r = draw(runs(sources=("rpm",), max_channels=1))
    args = {"tacho": r.tacho, "fs": r.fs, "ppr": r.ppr}
    if draw(st.booleans()):
        args["edge"] = draw(st.sampled_from(["rising", "falling"]))
    if draw(st.booleans()):
        args["levels"] = (draw(st.floats(0.5, 2.0)), draw(st.floats(3.0, 4.5)))
    if draw(st.booleans()):
        args["delay"] = draw(st.floats(0.0, 1e-3))
    if draw(st.booleans()):
        args["smoothing"] = draw(st.floats(1e-6, 1e-4))
    return args


@st.composite
def flat_tacho(draw):
    r = draw(runs(sources=("rpm",), max_channels=1))
    kind = draw(st.sampled_from(["flat", "one pulse", "noise-free ramp"]))
    tacho = {"flat": np.full(r.t.size, 2.0), "one pulse": np.where(np.arange(r.t.size) == r.t.size // 2, 5.0, 0.0)}.get(
        kind, np.linspace(0.0, 5.0, r.t.size)
    )
    return gearoma.ShaftAngle.from_tacho, (tacho, r.fs), {"ppr": r.ppr}, ("tacho",)


@st.composite
def from_rpm_args(draw):
    m = draw(st.integers(3, 200))
    t = draw(st.floats(0.0, 10.0)) + np.linspace(0.0, draw(st.floats(0.05, 5.0)), m)
    lo = draw(st.floats(1.0, 3000.0))
    rpm = lo * (1.0 + draw(st.floats(0.0, 2.0)) * np.linspace(0.0, 1.0, m) ** draw(st.floats(0.5, 2.0)))
    return {"t": t, "rpm": rpm}


@st.composite
def from_pulse_times_args(draw):
    r = draw(runs(sources=("rpm",), max_channels=1))
    args = {"times": r.pulse_times(), "ppr": r.ppr}
    if draw(st.booleans()):
        args["smoothing"] = draw(st.floats(1e-7, 1e-4))
    return args


@st.composite
def query_args(draw):
    r = draw(runs(max_channels=1))
    t0, t1 = r.angle.span
    what = draw(st.sampled_from(["angle", "rpm", "time_at"]))
    if what == "time_at":
        a, b = r.angle.revolutions
        v = np.sort(np.array(draw(st.lists(st.floats(a, b), min_size=1, max_size=20))))
    else:
        v = np.sort(np.array(draw(st.lists(st.floats(t0, t1), min_size=1, max_size=20))))
    return {"angle": r.angle, "what": what, "value": float(v[0]) if v.size == 1 and draw(st.booleans()) else v}


def query(angle, what, value):
    return getattr(angle, what)(value)


def outside_span():
    @st.composite
    def s(draw):
        r = draw(runs(max_channels=1))
        t0, t1 = r.angle.span
        what = draw(st.sampled_from(["angle", "rpm"]))
        value = draw(st.sampled_from([t0 - 1.0, t1 + 1.0, np.array([t0, t1 + 0.5]), -1e300]))
        return query, (r.angle, what, value), {}, ("t",)

    return calls(s(), "ShaftAngle.query")


SHAFT_ANGLE = (
    Entry(
        "ShaftAngle.from_tacho",
        gearoma.ShaftAngle.from_tacho,
        from_tacho_args(),
        {
            "tacho": Array(),
            "fs": Real(0.0),
            "ppr": Int(1),
            "levels": Pair(optional=True),
            "edge": Option(_core.OPTIONS["edge"]),
            "delay": Real(),
            "smoothing": Real(0.0, lo_closed=True, optional=True),  # 0: no jitter, interpolate
        },
        positional=("tacho", "fs"),
        extra_invalid=(calls(flat_tacho(), "ShaftAngle.from_tacho"),),
        check=check_angle,
    ),
    Entry(
        "ShaftAngle.from_rpm",
        gearoma.ShaftAngle.from_rpm,
        from_rpm_args(),
        {"t": Array(), "rpm": Array()},
        positional=("t", "rpm"),
        aliases={"t": ("rpm",), "rpm": ("t",)},  # a length mismatch may name either
        check=check_angle,
    ),
    Entry(
        "ShaftAngle.from_pulse_times",
        gearoma.ShaftAngle.from_pulse_times,
        from_pulse_times_args(),
        {"times": Array(), "ppr": Int(1), "smoothing": Real(0.0, lo_closed=True, optional=True)},
        positional=("times",),
        check=check_angle,
    ),
    Entry(
        "ShaftAngle.query",
        query,
        query_args(),
        {"value": Array(ndim=(0, 1), empty_ok=True)},
        positional=("angle", "what", "value"),
        aliases={"value": ("t", "theta")},
        extra_invalid=(outside_span(),),
    ),
)


# --- CleaningReport ---------------------------------------------------------------------------------------------


@st.composite
def dirty_tacho_args(draw):
    """A tacho with pulses dropped and glitches added: the report lists them."""
    r = draw(runs(sources=("rpm",), max_channels=1))
    tacho = r.tacho.copy()
    edges = np.searchsorted(r.t, r.pulse_times())
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if edges.size > 10:
        for k in rng.choice(np.arange(3, edges.size - 3), size=draw(st.integers(0, 2)), replace=False):
            tacho[edges[k] : edges[k + 1]] = 0.0  # one pulse missing
    if draw(st.booleans()):
        i = rng.integers(r.t.size // 4, 3 * r.t.size // 4)
        tacho[i : i + 1] = 5.0 - tacho[i]  # a one-sample glitch
    return {"tacho": tacho, "fs": r.fs, "ppr": r.ppr}


def cleaning_report(tacho, fs, ppr):
    rep = gearoma.ShaftAngle.from_tacho(tacho, fs, ppr=ppr).report
    assert rep is not None and str(rep)
    return rep


def check_report(rep: gearoma.CleaningReport) -> None:
    assert rep.n_edges >= 3 and rep.levels[0] < rep.levels[1]
    assert rep.inserted_indices.size == rep.inserted_times.size
    assert np.all(np.diff(rep.inserted_times) > 0)


CLEANING_REPORT = (
    Entry("CleaningReport", cleaning_report, dirty_tacho_args(), positional=("tacho", "fs", "ppr"), check=check_report),
)


# --- resample_to_angle, order_map, OrderMap ---------------------------------------------------------------------


@st.composite
def resample_args(draw):
    r = draw(runs())
    spr = draw(st.integers(32, 256))  # with max_order >= 10: a kernel of under 0.2 s at the lowest speed
    args = {"x": signal_of(r, draw), "fs": r.fs, "angle": r.angle, "samples_per_rev": spr}
    if draw(st.booleans()):
        args["max_order"] = draw(st.floats(10.0, 0.4 * spr))
    if draw(st.booleans()):
        args["speed_floor"] = draw(st.floats(0.01, 1.0))
    spr_ = spr

    def check(out):
        theta, y = out
        assert np.allclose(np.diff(theta), 1.0 / spr_), "theta is not the uniform grid j/samples_per_rev"
        assert y.shape[-1] == theta.size and y.ndim == np.ndim(args["x"])

    args["_check"] = check
    return args


def mismatched_signal(fn, label, extra=lambda r, draw: {}):
    """The tacho's angle with a signal one sample short, or the tacho's angle at another fs."""

    @st.composite
    def s(draw):
        r = draw(runs(sources=("tacho",)))
        if draw(st.booleans()):
            return fn, (r.x[:, :-1], r.fs, r.angle), extra(r, draw), ("x", "angle")
        return fn, (r.x, r.fs * 1.01, r.angle), extra(r, draw), ("fs", "angle")

    return calls(s(), label)


def past_the_band(fn, label, arg):
    """An order or max_order above 0.4·fs at the top speed."""

    @st.composite
    def s(draw):
        r = draw(runs())
        o = r.order_limit / 0.75 * draw(st.floats(1.01, 100.0))
        kw = {arg: o} if arg != "order" else {}
        args = (r.x, r.fs, r.angle) + ((o,) if arg == "order" else ())
        return fn, args, kw, (arg,)

    return calls(s(), label)


RESAMPLE = (
    Entry(
        "resample_to_angle",
        gearoma.resample_to_angle,
        resample_args(),
        {
            "x": SIGNAL,
            "fs": Real(0.0),
            "angle": ANGLE,
            "samples_per_rev": Int(4),
            "max_order": Real(0.0, optional=True),
            "speed_floor": SPEED_FLOOR,
        },
        positional=("x", "fs", "angle"),
        aliases=SIGNAL_ALIASES,
        extra_invalid=(
            mismatched_signal(gearoma.resample_to_angle, "resample_to_angle", lambda r, d: {"samples_per_rev": 32}),
        ),
    ),
)


def default_spr(order: float) -> int:
    return 1 << int(np.ceil(np.log2(max(16.0, order * 2.5))))


@st.composite
def order_map_args(draw):
    r = draw(runs())
    mo = draw(st.floats(10.0, r.order_limit))
    args = {"x": signal_of(r, draw), "fs": r.fs, "angle": r.angle, "max_order": mo}
    spr = default_spr(mo)
    if draw(st.booleans()):
        spr = spr * draw(st.sampled_from([1, 2]))
        args["samples_per_rev"] = spr
    rpb = draw(st.floats(max(0.5, 4.0 / spr), max(0.5, min(8.0, r.revs / 4))))
    args["revs_per_block"] = rpb
    if draw(st.booleans()):
        args["overlap"] = draw(st.floats(0.0, 0.9))
    if draw(st.booleans()):
        args["amplitude"] = draw(st.sampled_from(_core.OPTIONS["amplitude"]))
    if draw(st.booleans()):
        args["channels"] = draw(channel_names(r.x.shape[0]))
    if draw(st.booleans()):
        args["speed_floor"] = draw(st.floats(0.01, 1.0))
    return args


def check_map(m: gearoma.OrderMap) -> None:
    assert m.values.shape == (len(m.channels), m.orders.size, m.rpm.size)
    assert np.all(m.values >= 0) and np.all(np.diff(m.orders) > 0)
    assert np.all((m.rpm_min <= m.rpm * (1 + 1e-9)) & (m.rpm <= m.rpm_max * (1 + 1e-9)))


ORDER_MAP_KINDS = {
    "x": SIGNAL,
    "fs": Real(0.0),
    "angle": ANGLE,
    "max_order": Real(0.0),
    "revs_per_block": Real(0.0),
    "overlap": FRACTION,
    "amplitude": Option(_core.OPTIONS["amplitude"]),
    "channels": CHANNELS,
    "samples_per_rev": Int(4, optional=True),
    "speed_floor": SPEED_FLOOR,
}

ORDER_MAP = (
    Entry(
        "order_map",
        gearoma.order_map,
        order_map_args(),
        ORDER_MAP_KINDS,
        positional=("x", "fs", "angle"),
        aliases=SIGNAL_ALIASES,
        extra_invalid=(
            past_the_band(gearoma.order_map, "order_map", "max_order"),
            mismatched_signal(gearoma.order_map, "order_map", lambda r, d: {"max_order": 2.0}),
        ),
        check=check_map,
    ),
)


@st.composite
def order_cut_args(draw):
    m = gearoma.order_map(**{k: v for k, v in draw(order_map_args()).items() if k != "_check"})
    res = 1.0 / m.revs_per_block
    args = {"map": m, "order": draw(st.floats(float(m.orders[0]), float(m.orders[-1])))}
    if draw(st.booleans()):
        args["width"] = draw(st.floats(1.01 * res, 10 * res))
    n_ = (len(m.channels), m.rpm.size)
    args["_check"] = lambda cut: _assert(cut.shape == n_ and np.all(cut >= 0), "order_cut shape or sign")
    return args


def _assert(cond: bool, what: str) -> None:
    assert cond, what


def order_cut(map, order, width=None):
    return map.order_cut(order, width=width)


ORDER_MAP_RESULT = (
    Entry(
        "OrderMap.order_cut",
        order_cut,
        order_cut_args(),
        {"order": Real(), "width": Real(0.0, optional=True)},
        positional=("map", "order"),
    ),
)


# --- order_function, OrderFunction, vold_kalman -----------------------------------------------------------------


@st.composite
def order_function_args(draw, *, monotonic: bool = False):
    r = draw(runs(monotonic=monotonic))
    method = draw(st.sampled_from(_core.OPTIONS["method"]))
    order = draw(st.sampled_from(r.orders)) if draw(st.booleans()) else draw(st.floats(0.5, r.order_limit))
    args = {"x": signal_of(r, draw), "fs": r.fs, "angle": r.angle, "order": order, "method": method}
    top = order
    rpb = draw(st.floats(0.5, max(0.5, min(8.0, r.revs / 4))))
    args["revs_per_block"] = rpb
    if method != "cot" and draw(st.booleans()):
        gap = 2.0 / rpb
        others = [o for o in draw(st.lists(st.floats(0.5, r.order_limit), max_size=2)) if abs(o - order) >= gap]
        others = [o for i, o in enumerate(others) if all(abs(o - p) >= gap for p in others[:i])]
        args["compensate"] = others
        top = max([order, *others])
    if method == "vold_kalman":
        if draw(st.booleans()):
            args["bandwidth_orders"] = bw = draw(st.floats(0.05, 1.0))
            bw_hz = bw * r.top_rpm / 60.0
        else:
            args["bandwidth_hz"] = bw_hz = draw(st.floats(0.5, 10.0))
        if draw(st.booleans()):
            args["decimation"] = draw(st.integers(1, max(1, int(r.fs / (10.0 * bw_hz)))))
    if draw(st.booleans()):
        spr = default_spr(top) * draw(st.sampled_from([1, 2]))
        args["samples_per_rev"] = spr
        lo, hi = max(top, 6.4), min(0.4 * spr, r.order_limit)
        if lo <= hi and draw(st.booleans()):
            args["max_order"] = draw(st.floats(lo, hi))
    elif draw(st.booleans()):
        args["max_order"] = draw(st.floats(max(top, 10.0), r.order_limit))
    if draw(st.booleans()):
        args["overlap"] = draw(st.floats(0.0, 0.9))
    if draw(st.booleans()):
        args["amplitude"] = draw(st.sampled_from(["peak", "rms"]))
    n = r.x.shape[0]
    names = draw(channel_names(n))
    if names is not None:
        args["channels"] = names
    if draw(st.booleans()):
        args["reference"] = draw(st.sampled_from(["tacho", *range(n), *(names or [])]))
    if draw(st.booleans()):
        args["speed_floor"] = draw(st.floats(0.01, 1.0))
    return args


def check_order_function(f: gearoma.OrderFunction) -> None:
    assert f.values.shape == (len(f.channels), f.rpm.size) and f.values.dtype == complex
    assert np.all(f.rpm > 0) and np.all(np.diff(f.time) > 0)


ORDER_FUNCTION_KINDS = {
    "x": SIGNAL,
    "fs": Real(0.0),
    "angle": ANGLE,
    "order": Real(0.0),
    "method": Option(_core.OPTIONS["method"]),
    "revs_per_block": Real(0.0),
    "overlap": FRACTION,
    "amplitude": Option(("peak", "rms")),
    "reference": Bad(("nope", -1, 99, 1.5, None, True)),
    "channels": CHANNELS,
    "samples_per_rev": Int(4, optional=True),
    "max_order": Real(0.0, optional=True),
    "compensate": Bad(([0.0], [-1.0], [np.nan], [np.inf], "ab", [[1.0, 2.0]], [None], 1e300)),
    "bandwidth_hz": Real(0.0, optional=True),
    "bandwidth_orders": Real(0.0, optional=True),
    "decimation": Int(1, optional=True),
    "speed_floor": SPEED_FLOOR,
}


@st.composite
def unused_options(draw):
    """An option the method does not use, given a wrong value: still checked (not silently ignored)."""
    r = draw(runs())
    method = draw(st.sampled_from(["cot", "tvdft"]))
    name = draw(st.sampled_from(["bandwidth_hz", "bandwidth_orders", "decimation"]))
    bad = draw(st.sampled_from([-1.0, 0.0, np.nan] if name != "decimation" else [0, -3]))
    kw = {"method": method, "revs_per_block": 0.5, name: bad}
    return gearoma.order_function, (r.x, r.fs, r.angle, r.orders[0]), kw, (name,)


ORDER_FUNCTION = (
    Entry(
        "order_function",
        gearoma.order_function,
        order_function_args(),
        ORDER_FUNCTION_KINDS,
        positional=("x", "fs", "angle", "order"),
        aliases=SIGNAL_ALIASES,
        extra_invalid=(
            past_the_band(gearoma.order_function, "order_function", "order"),
            mismatched_signal(gearoma.order_function, "order_function", lambda r, d: {"order": r.orders[0]}),
            calls(unused_options(), "order_function"),
        ),
        check=check_order_function,
        cost=1.5,
    ),
)


@st.composite
def order_function_methods(draw):
    args = {k: v for k, v in draw(order_function_args(monotonic=True)).items() if k != "_check"}
    f = gearoma.order_function(**args)
    how = draw(st.sampled_from(["mask", "indices", "sorted"]))
    if how == "mask":
        sel = np.asarray(draw(st.lists(st.booleans(), min_size=f.rpm.size, max_size=f.rpm.size)), bool)
    elif how == "indices":
        sel = np.array(draw(st.lists(st.integers(0, f.rpm.size - 1), max_size=f.rpm.size)), int)
    else:
        sel = None
    return {"function": f, "selection": sel}


def select_or_sort(function, selection):
    out = function.sorted() if selection is None else function.select(selection)
    assert out.values.shape == (len(out.channels), out.rpm.size)
    _ = out.freq_hz
    return out


ORDER_FUNCTION_RESULT = (
    Entry(
        "OrderFunction.select",
        select_or_sort,
        order_function_methods(),
        {"selection": Bad((np.ones(3, bool), np.zeros((2, 2), bool), np.array([10**6]), "ab"))},
        positional=("function", "selection"),
        aliases={"selection": ("mask",)},
    ),
)


@st.composite
def vold_kalman_args(draw):
    r = draw(runs())
    orders = sorted(draw(st.lists(st.floats(0.5, r.order_limit), min_size=1, max_size=3)))
    orders = [o for i, o in enumerate(orders) if i == 0 or o - orders[i - 1] >= 0.5]
    args = {"x": signal_of(r, draw), "fs": r.fs, "angle": r.angle}
    args["orders"] = orders[0] if len(orders) == 1 and draw(st.booleans()) else orders
    if draw(st.booleans()):
        args["bandwidth_orders"] = bw = draw(st.floats(0.05, 1.0))
        bw_hz = bw * r.top_rpm / 60.0
    else:
        args["bandwidth_hz"] = bw_hz = draw(st.floats(0.5, 10.0))
    if draw(st.booleans()):  # nodes at least 10 per 1/bandwidth (the filter refuses coarser)
        args["decimation"] = draw(st.integers(1, max(1, int(r.fs / (10.0 * bw_hz)))))
    t, (t0, t1) = r.t, r.angle.span
    inside = (t >= t0 + 1.0 / r.fs) & (t <= t1 - 1.0 / r.fs)
    one = np.ndim(args["x"]) == 1

    def check(env):
        assert env.shape[-1] == t.size and env.ndim == (2 if one else 3)
        assert np.all(np.isfinite(env[..., inside])), "non-finite envelope inside the angle span"

    args["_check"] = check
    return args


VOLD_KALMAN = (
    Entry(
        "vold_kalman",
        gearoma.vold_kalman,
        vold_kalman_args(),
        {
            "x": SIGNAL,
            "fs": Real(0.0),
            "angle": ANGLE,
            "orders": Bad(([], [0.0], [-2.0], [np.nan], "ab", [[1.0]], None, [1e300])),
            "bandwidth_hz": Real(0.0, optional=True),
            "bandwidth_orders": Real(0.0, optional=True),
            "decimation": Int(1, optional=True),
        },
        positional=("x", "fs", "angle", "orders"),
        aliases=SIGNAL_ALIASES,
        nan_ok=("result",),  # NaN outside the angle span (documented); check() tests the inside
        extra_invalid=(
            mismatched_signal(
                gearoma.vold_kalman, "vold_kalman", lambda r, d: {"orders": [r.orders[0]], "bandwidth_hz": 2.0}
            ),
        ),
        cost=1.5,
    ),
)

# --- detect_orders, DetectedOrders -------------------------------------------------------------------------------


@st.composite
def detect_args(draw):
    r = draw(runs(monotonic=True))
    rpb = draw(st.floats(1.0, max(1.0, r.revs / 6.0)))
    args = {"x": signal_of(r, draw), "fs": r.fs, "angle": r.angle, "revs_per_block": rpb}
    if draw(st.booleans()):
        lo = max(max(r.orders) + 2.0 / rpb, 8.0 / rpb)  # the map needs 8 lines
        args["max_order"] = draw(st.floats(lo, max(lo, r.order_limit)))
    if draw(st.booleans()):
        args["n"] = draw(st.integers(1, 5))
    if draw(st.booleans()):
        args["level_db"] = draw(st.floats(6.0, 60.0))
    if draw(st.booleans()):
        args["persistence"] = draw(st.floats(0.2, 1.0))
    if draw(st.booleans()):
        args["snr_db"] = draw(st.floats(3.0, 20.0))
    lines = 1.0 / rpb

    def check(d):
        v = d.values
        assert np.all(np.diff(v) > 0) and np.all(v > 0) and ("n" not in args or len(d) <= args["n"])
        assert all(-d.level_db - 1e-9 <= o.level_db <= 1e-9 for o in d.orders)
        assert all(d.persistence - 1e-9 <= o.persistence <= 1 + 1e-9 for o in d.orders)
        # Orders of 0.2 to 2 (× a 0.05 noise floor) that stay put for the whole run: the strongest one detected
        # is one of them (within two lines of the map, or half an order).
        if len(d):
            top = max(d.orders, key=lambda o: o.level).order
            assert min(abs(top - o) for o in r.orders) <= max(2.0 * lines, 0.5), (top, r.orders)
        assert d.table() and repr(d)

    args["_check"] = check
    return args


DETECT_ORDERS = (
    Entry(
        "detect_orders",
        gearoma.detect_orders,
        detect_args(),
        {
            "x": SIGNAL,
            "fs": Real(0.0),
            "angle": ANGLE,
            "revs_per_block": Real(0.0),
            "max_order": Real(0.0, optional=True),
            "n": Int(1, optional=True),
            "level_db": Real(0.0),
            "persistence": Real(0.0, 1.0, hi_closed=True),
            "snr_db": Real(0.0),
            "channels": CHANNELS,
        },
        positional=("x", "fs", "angle"),
        aliases=SIGNAL_ALIASES,
        cost=3.0,
    ),
)


@st.composite
def detected_methods(draw):
    args = {k: v for k, v in draw(detect_args()).items() if k != "_check"}
    return {"found": gearoma.detect_orders(**args), "n": draw(st.integers(1, 6))}


def detected_orders(found, n):
    """DetectedOrders.strongest(n): the n strongest (by level), ascending; family members point back at it."""
    top = found.strongest(n)
    assert len(top) == min(n, len(found)) and all(a.order < b.order for a, b in zip(top, top[1:]))
    rest = [o for o in found.orders if o not in top]
    assert not rest or not top or max(o.level for o in rest) <= min(o.level for o in top)
    for i, fam in enumerate(found.families):
        assert all(found.orders[k].family == i for k in fam.members)
    for p in found.pairs:
        assert found.orders[p.lower].order < found.orders[p.upper].order
    return top


DETECTED_ORDERS = (
    Entry(
        "DetectedOrders",
        detected_orders,
        detected_methods(),
        {"n": Int(1)},
        positional=("found", "n"),
        cost=3.0,
    ),
)

ENTRIES = {
    "detect_orders": DETECT_ORDERS,
    "DetectedOrders": DETECTED_ORDERS,
    "ShaftAngle": SHAFT_ANGLE,
    "CleaningReport": CLEANING_REPORT,
    "resample_to_angle": RESAMPLE,
    "order_map": ORDER_MAP,
    "OrderMap": ORDER_MAP_RESULT,
    "order_function": ORDER_FUNCTION,
    "OrderFunction": ORDER_FUNCTION_RESULT,
    "vold_kalman": VOLD_KALMAN,
}
