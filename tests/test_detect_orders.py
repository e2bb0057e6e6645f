"""gearoma.detect_orders: significant orders of a run-up from its order map, grouped into families and sideband
pairs (docs/algorithms.md §4.4), on synthetic orders with known truth and on the simulated bench against what its
model predicts."""

import numpy as np
import pytest
from synthetic_runup import Component, make_runup

import gearoma
from gearoma.study.prediction import OrderResponseModel

BENCH = gearoma.Bench.paper(400.0)
GMF, CARRIER = BENCH.gear_mesh_order(), BENCH.orders()["carrier"]
CHANNELS = ("T.ring.tangential", "R.ring.tangential")


def crossing_runup():
    """Orders 3, 6, 9, 12 (a family), 20 with sidebands ±0.5, and 27.3, plus a second shaft's order 10 whose order
    on the reference shaft sweeps 14 → 8, crossing orders 12 and 9, and a fixed-frequency resonance."""
    comps = [Component(o, a) for o, a in [(3, 0.3), (6, 0.28), (9, 0.1), (12, 0.08), (20, 0.26), (27.3, 0.1)]]
    comps += [Component(19.5, 0.05), Component(20.5, 0.05)]
    run = make_runup(components=tuple(comps), fs=12_800.0, resonance=(1500.0, 0.01, 0.05), noise=0.01)
    # Second shaft: speed ratio 1.4 → 0.8 of the reference over the record; its order 10 crosses order 12.
    ratio = 1.4 - 0.6 * run.t / run.duration
    theta_b = np.cumsum(ratio * run.rpm(run.t) / 60.0) / run.fs
    x = run.x + 0.1 * np.cos(2 * np.pi * 10.0 * theta_b)
    return run, x


@pytest.fixture(scope="module")
def crossing():
    run, x = crossing_runup()
    angle = gearoma.ShaftAngle.from_tacho(run.tacho, run.fs)
    return run, x, gearoma.detect_orders(x, run.fs, angle, max_order=40.0)


def test_finds_the_known_orders_and_nothing_else(crossing):
    _, _, found = crossing
    truth = np.array([3, 6, 9, 12, 19.5, 20, 20.5, 27.3])
    got = found.values
    assert got.size == truth.size, found.table()
    assert np.abs(got - truth).max() < 0.05, found.table()


def test_groups_the_harmonic_family_and_the_sideband_pair(crossing):
    _, _, found = crossing
    fam = found.families[0]
    assert abs(fam.fundamental - 3.0) < 0.01 and fam.sideband is None
    assert sorted(round(found.orders[i].order) for i in fam.members) == [3, 6, 9, 12]
    assert [o.harmonic for o in found.orders if o.family == 0] == [1, 2, 3, 4]
    pair = [p for p in found.pairs if abs(p.centre - 20.0) < 0.05]
    assert len(pair) == 1 and abs(pair[0].spacing - 0.5) < 0.02
    lonely = [o for o in found.orders if abs(o.order - 27.3) < 0.05]
    assert lonely[0].family is None


def test_levels_are_the_orders_amplitudes(crossing):
    _, _, found = crossing
    by_order = {round(o.order, 1): o for o in found.orders}
    assert by_order[3.0].level_db == 0.0
    assert abs(by_order[3.0].level - 0.3) < 0.01  # peak amplitude: the band reading, for a tone between lines too
    assert by_order[9.0].level > 0.1, "a crossing order adds to the band reading where it passes"
    assert abs(by_order[27.3].level_db - 20 * np.log10(0.1 / 0.3)) < 0.5


def test_n_and_level_db_select(crossing):
    run, x, found = crossing
    angle = gearoma.ShaftAngle.from_tacho(run.tacho, run.fs)
    strongest = gearoma.detect_orders(x, run.fs, angle, max_order=40.0, n=3)
    assert [round(o.order) for o in strongest.orders] == [3, 6, 20]
    loud = gearoma.detect_orders(x, run.fs, angle, max_order=40.0, level_db=12.0)
    assert all(o.level_db >= -12.0 for o in loud.orders) and len(loud) < len(found)
    assert [o.order for o in found.strongest(2)] == [o.order for o in strongest.orders[:2]]
    ax = found.plot()
    assert ax.get_xlabel() == "order" and ax.get_title().startswith(f"{len(found)} orders in 1 family")


def test_the_bench_shows_what_its_model_predicts(bench_runup):
    """Every mesh harmonic and carrier sideband l·gmf + s·c (l ≤ 11, s ∈ {−1, 0, 1}) that the model's linear
    prediction puts within 45 dB of the strongest is found, within 0.05 orders, and nothing else within 45 dB."""
    model = OrderResponseModel.of(BENCH)
    rpm = np.linspace(150.0, 950.0, 200)
    predicted = {}
    for l in range(1, 12):
        for s in (-1, 0, 1):
            level = max(np.abs(model.response(l, c, s, l * GMF * rpm / 60)[0]).max() for c in CHANNELS)
            predicted[l * GMF + s * CARRIER] = level
    top = max(predicted.values())
    expected = sorted(o for o, v in predicted.items() if v >= top * 10 ** (-45 / 20))
    x = np.vstack([bench_runup.channels[c] for c in CHANNELS])
    angle = gearoma.ShaftAngle.from_tacho(bench_runup.tacho, bench_runup.fs)
    found = gearoma.detect_orders(x, bench_runup.fs, angle, max_order=11.5 * GMF, level_db=45.0, channels=CHANNELS)
    got = found.values
    assert len(expected) == 11
    for o in expected:
        assert np.abs(got - o).min() < 0.05, (o, found.table())
    for o in got:
        assert min(abs(o - e) for e in expected) < 0.05, (o, found.table())
    fam = found.families[0]
    assert abs(fam.fundamental - GMF) < 0.005 and abs(fam.sideband - CARRIER) < 0.005 and len(fam.members) == 11


def test_the_order_map_of_a_tacholess_angle_gives_the_same_orders(bench_runup):
    x = np.vstack([bench_runup.channels[c] for c in CHANNELS])
    tacho = gearoma.ShaftAngle.from_tacho(bench_runup.tacho, bench_runup.fs)
    vib = gearoma.ShaftAngle.from_vibration(x, bench_runup.fs, order=None, bench=BENCH, rpm_range=(50, 1100))
    a = gearoma.detect_orders(x, bench_runup.fs, tacho, max_order=150.0)
    b = gearoma.detect_orders(x, bench_runup.fs, vib, max_order=150.0)
    assert a.values.size == b.values.size and np.abs(a.values - b.values).max() < 0.02


@pytest.mark.parametrize(
    "kwargs, exc, name",
    [
        (dict(level_db=-3.0), ValueError, "level_db"),
        (dict(persistence=1.5), ValueError, "persistence"),
        (dict(n=0), ValueError, "n"),
        (dict(revs_per_block=60.0), ValueError, "revs_per_block"),
        (dict(max_order=-1.0), ValueError, "max_order"),
        (dict(angle=np.zeros(3)), TypeError, "angle"),
    ],
)
def test_bad_input_names_the_argument(crossing, kwargs, exc, name):
    run, x, _ = crossing
    args = dict(angle=gearoma.ShaftAngle.from_tacho(run.tacho, run.fs), max_order=40.0)
    args.update(kwargs)
    angle = args.pop("angle")
    with pytest.raises(exc, match=f"^{name}:"):
        gearoma.detect_orders(x, run.fs, angle, **args)


def test_default_max_order_is_the_map_limit_at_the_exact_top_speed():
    # A speed peaking between samples of a coarse time grid (run-up then coast-down, 3000 rpm at t = 5.3217 s): a
    # sampled maximum underestimates the top speed, and the default max_order then lands a few ppm above the order
    # map's own limit (issue 12's analyze defect, in detect_orders).
    fs = 4000.0
    t = np.arange(32000) / fs
    rpm = 3000 - 2400 * ((t - 5.3217) / 5.3217) ** 2
    theta = np.cumsum(rpm / 60) / fs  # rev
    x = np.cos(20 * np.pi * theta) + 0.5 * np.cos(40 * np.pi * theta)
    tacho = 5.0 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)
    angle = gearoma.ShaftAngle.from_tacho(tacho, fs)
    found = gearoma.detect_orders(x, fs, angle)
    assert found.order_map.orders[-1] <= 0.4 * fs * 60 / angle.top_rpm
    np.testing.assert_allclose(found.values, [10.0, 20.0], atol=0.05)
