"""Tacholess shaft angles: ShaftAngle.from_vibration (ridge, demodulation), from_speed, and the analysis without a
tacho (docs/algorithms.md §1.5), against the simulated bench's true speed and its tacho-based analysis."""

import numpy as np
import pytest
from synthetic_runup import Component, make_runup

import gearoma

BENCH = gearoma.Bench.paper(400.0)
GMF, CARRIER = BENCH.gear_mesh_order(), BENCH.orders()["carrier"]
CHANNELS = ("T.ring.tangential", "R.ring.tangential")


def signals(run):
    return np.vstack([run.channels[c] for c in CHANNELS])


@pytest.fixture(scope="module")
def tacholess(bench_runup):
    return gearoma.ShaftAngle.from_vibration(
        signals(bench_runup), bench_runup.fs, order=None, bench=BENCH, rpm_range=(50, 1100)
    )


@pytest.fixture(scope="module")
def tacho(bench_runup):
    return gearoma.ShaftAngle.from_tacho(bench_runup.tacho, bench_runup.fs)


def between(run, angle, lo=150.0, hi=950.0):
    """Sample times inside the angle's span where the true speed is within [lo, hi] rpm."""
    t = np.linspace(*angle.span, 5000)
    rpm = np.interp(t, run.t, run.rpm)
    return t[(rpm >= lo) & (rpm <= hi)]


def test_tacholess_speed_follows_the_true_speed_within_half_a_percent(bench_runup, tacholess):
    t = between(bench_runup, tacholess)
    true = np.interp(t, bench_runup.t, bench_runup.rpm)
    assert true.min() < 155 and true.max() > 945, "the model covers 150-950 rpm"
    err = tacholess.rpm(t) / true - 1
    assert np.sqrt(np.mean(err**2)) < 0.005
    assert np.sqrt(np.mean(err**2)) < 0.001, "measured 0.04 %: a regression shows long before the spec's 0.5 %"


def test_demodulation_recovers_a_speed_fluctuation_the_ridge_cannot_see():
    """±15 rpm at 6 Hz on a 100 → 1000 rpm ramp: faster than the ridge's smoothing, seen by the members' phase.

    A block's phase is the Hann-weighted mean of the angle error over the block (T = refine_revs/speed), so the
    correction recovers the fluctuation times W(f·T), W(ν) = sinc(ν)/(1 − ν²) the Hann window's transform: over
    700–950 rpm with one-rev blocks (f·T = 0.51…0.38) 9–17 % of it remains; at 300 rpm (f·T = 1.2) the block
    averages the fluctuation away."""
    run = make_runup(
        components=tuple(Component(10.0 * h, 0.3 / h) for h in range(1, 8)),
        fluctuation=(15.0, 6.0),
        fs=12_800.0,
        resonance=None,
        noise=0.01,
    )
    errors = []
    for refine in (False, True):
        a = gearoma.ShaftAngle.from_vibration(run.x, run.fs, order=10.0, rpm_range=(50, 1100), refine=refine)
        t = np.linspace(*a.span, 5000)
        t = t[(run.rpm(t) > 700) & (run.rpm(t) < 950)]
        errors.append(np.sqrt(np.mean((a.rpm(t) / run.rpm(t) - 1) ** 2)))
    assert errors[0] > 0.01 and errors[1] < 0.2 * errors[0], errors


def test_order_amplitudes_match_the_tacho_analysis_within_half_a_db(bench_runup, tacho, tacholess):
    x, fs = signals(bench_runup), bench_runup.fs
    for order in (4 * GMF + CARRIER, 5 * GMF - CARRIER, 7 * GMF + CARRIER):
        ref = gearoma.order_function(x, fs, tacho, order, revs_per_block=1.0, channels=CHANNELS)
        got = gearoma.order_function(x, fs, tacholess, order, revs_per_block=1.0, channels=CHANNELS)
        keep = (ref.rpm > 150) & (ref.rpm < 950) & (ref.time > got.time[0]) & (ref.time < got.time[-1])
        for c in range(2):
            amp = np.interp(ref.time[keep], got.time, np.abs(got.values[c]))
            db = 20 * np.log10(amp / np.abs(ref.values[c, keep]))
            assert np.median(np.abs(db)) < 0.5 and np.median(np.abs(db)) < 0.05, (order, c, np.median(np.abs(db)))


def test_phase_between_channels_is_that_of_the_tacho_analysis(bench_runup, tacho, tacholess):
    # The angle error is common to every channel: the phase of T relative to R does not see it.
    x, fs = signals(bench_runup), bench_runup.fs
    order = 4 * GMF + CARRIER
    ref = gearoma.order_function(x, fs, tacho, order, revs_per_block=1.0, channels=CHANNELS, reference=CHANNELS[1])
    got = gearoma.order_function(x, fs, tacholess, order, revs_per_block=1.0, channels=CHANNELS, reference=CHANNELS[1])
    keep = (ref.rpm > 300) & (ref.rpm < 950) & (ref.time > got.time[0]) & (ref.time < got.time[-1])
    z = np.interp(ref.time[keep], got.time, got.values[0].real) + 1j * np.interp(
        ref.time[keep], got.time, got.values[0].imag
    )
    diff = np.degrees(np.angle(z / ref.values[0, keep]))
    assert np.median(np.abs(diff)) < 1.0, np.median(np.abs(diff))


def test_the_angle_says_its_zero_is_unknown(tacho, tacholess):
    assert tacho.zero_known and not tacholess.zero_known
    assert "zero unknown" in repr(tacholess) and "zero unknown" not in repr(tacho)
    r = tacholess.ridge
    assert r.members.size > 100 and np.all((r.quality >= 0) & (r.quality <= 1)) and r.used.sum() > 0.7 * r.used.size
    assert "Ridge(order 12.8395" in repr(r)
    ax = r.plot(angle=tacholess)
    assert ax[0].get_ylabel() == "speed [rpm]" and len(ax[0].lines) == 3


def test_results_do_not_depend_on_the_thread_count(bench_runup):
    x = signals(bench_runup)[:, :40_000]
    angles = []
    for n in (1, 2):
        gearoma.set_num_threads(n)
        try:
            a = gearoma.ShaftAngle.from_vibration(x, bench_runup.fs, order=None, bench=BENCH, rpm_range=(50, 600))
        finally:
            gearoma.set_num_threads(0)
        angles.append(a.angle(np.linspace(*a.span, 100)))
    assert np.array_equal(*angles)


def test_obma_frequencies_match_the_tacho_analysis(bench_runup):
    """The reaction-ring mode (646 Hz, the best-determined) within 0.3 % of the tacho-based analysis, every other
    mode both find within 0.5 %: over 12 simulated run-ups (benchmarks/bench_tacholess.py) the second mode (810 Hz)
    differs by 0.00–0.12 % in 10 and by 0.34 % and 0.41 % in two, this one among them; shifting the angle zero of an
    exact angle alone moves it by ±0.13 % (std)."""
    rec = bench_runup.to_recording(list(CHANNELS))
    with_tacho = gearoma.analyze(rec, band=(300.0, 1100.0))
    orders = [p.order for p in with_tacho.orders]
    without = gearoma.analyze(
        rec.select(list(CHANNELS)),
        band=(300.0, 1100.0),
        orders=orders,
        tacholess=GMF,
        rpm_range=(50.0, 1100.0),
        sidebands=(CARRIER,),
    )
    assert not without.angle.zero_known and "tacholess" in without.summary()
    assert with_tacho.modes.freq_hz.size >= 2
    for f in with_tacho.modes.freq_hz:
        nearest = without.modes.freq_hz[np.argmin(np.abs(without.modes.freq_hz - f))]
        assert abs(nearest / f - 1) < (0.003 if abs(f - 646) < 5 else 0.005), (f, without.modes.freq_hz)


def test_a_speed_trace_channel_gives_the_angle(bench_runup, tmp_path):
    rng = np.random.default_rng(2)
    trace = bench_runup.rpm + rng.normal(0.0, 2.0, bench_runup.rpm.size)  # a drive's speed output, ±2 rpm noise
    a = gearoma.ShaftAngle.from_speed(trace, bench_runup.fs)
    hz = gearoma.ShaftAngle.from_speed(trace / 60.0, bench_runup.fs, unit="Hz")
    t = between(bench_runup, a)
    assert not a.zero_known
    assert np.sqrt(np.mean((a.rpm(t) / np.interp(t, bench_runup.t, bench_runup.rpm) - 1) ** 2)) < 0.002
    drift = a.angle(t) - np.interp(t, bench_runup.t, bench_runup.angle)
    assert np.ptp(drift) < 0.01, "the angle is the trace's integral: noise does not drift it"
    assert np.allclose(hz.angle(t), a.angle(t))
    data = np.vstack([signals(bench_runup), trace])
    rec = gearoma.Recording(
        data, bench_runup.fs, (*CHANNELS, "speed"), ("m/s^2", "m/s^2", "rpm"), speed_channel="speed"
    )
    assert rec.roles == {CHANNELS[0]: "response", CHANNELS[1]: "response", "speed": "speed"}
    assert rec.response_channels == CHANNELS and "speed [rpm] (speed)" in repr(rec)
    result = gearoma.analyze(rec, band=(300.0, 1100.0), orders=[4 * GMF + CARRIER, 5 * GMF - CARRIER])
    assert any(abs(f / 646.1 - 1) < 0.005 for f in result.modes.freq_hz), result.modes.freq_hz


def test_constant_speed_is_tracked(bench_runup):
    run = gearoma.simulate_runup(
        BENCH, rpm=600.0, duration=3.0, outputs=list(CHANNELS), noise=0.005, seed=4, progress=False
    )
    a = gearoma.ShaftAngle.from_vibration(signals(run), run.fs, order=None, bench=BENCH, rpm_range=(300, 900))
    err = a.rpm(np.linspace(*a.span, 200)) / 600.0 - 1
    assert np.abs(err).max() < 5e-4 and np.sqrt(np.mean(err**2)) < 2e-4
    with pytest.raises(ValueError, match="^angle: the speed only spans"):
        gearoma.detect_orders(signals(run), run.fs, a, revs_per_block=4.0)
    with pytest.raises(ValueError, match="^angle: the speed only spans"):
        gearoma.analyze(run.to_recording(list(CHANNELS)))


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(rpm_range=(1500, 3000)), "rpm_range"),  # the true speed lies below the range
        (dict(rpm_range=(900, 600)), "rpm_range"),
        (dict(rpm_range=(0, 600)), "rpm_range"),
        (dict(order=7.3), "order"),  # no member of the bench's mesh family
        (dict(order=-1.0, bench=None), "order"),
        (dict(channels=[2]), "channels"),
        (dict(harmonics=0), "harmonics"),
        (dict(sidebands=[-0.2]), "sidebands"),
        (dict(refine_revs=0.0), "refine_revs"),
        (dict(resolution=1e5), "resolution"),
    ],
)
def test_bad_input_names_the_argument(bench_runup, kwargs, name):
    options = dict(order=None, bench=BENCH, rpm_range=(50, 1100))
    options.update(kwargs)
    with pytest.raises(ValueError, match=f"^{name}:"):
        gearoma.ShaftAngle.from_vibration(signals(bench_runup), bench_runup.fs, **options)


def test_an_order_without_energy_is_an_error():
    rng = np.random.default_rng(1)
    fs, n = 10_000.0, 100_000
    tone = np.sin(2 * np.pi * 437.0 * np.arange(n) / fs)  # a fixed frequency: no order moves with a speed
    with pytest.raises(ValueError, match="^order: no ridge of order 12.84"):
        gearoma.ShaftAngle.from_vibration(tone + rng.normal(0.0, 0.1, n), fs, order=12.84, rpm_range=(100, 1100))
    with pytest.raises(TypeError, match="^order:"):
        gearoma.ShaftAngle.from_vibration(tone, fs, order=None, rpm_range=(100, 1100))


def test_speed_trace_errors_name_the_argument():
    with pytest.raises(ValueError, match="^speed:"):
        gearoma.ShaftAngle.from_speed(np.zeros(1000), 1000.0)
    with pytest.raises(ValueError, match="^unit:"):
        gearoma.ShaftAngle.from_speed(np.full(1000, 600.0), 1000.0, unit="rad/s")
    with pytest.raises(ValueError, match="^speed_channel:"):
        gearoma.Recording(np.ones((2, 10)), 100.0, ("a", "b"), ("g", "V"), speed_channel="b")
    with pytest.raises(ValueError, match="^rpm_range:"):
        gearoma.AnalysisSettings(tacholess=12.8)
