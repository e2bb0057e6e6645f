"""Tacholess shaft angles: ShaftAngle.from_vibration (ridge, demodulation), from_speed, and the analysis without a
tacho (docs/algorithms.md §4), against the simulated bench's true speed and its tacho-based analysis."""

import numpy as np
import pytest
from synthetic_runup import Component, make_runup

import gearoma
from gearoma import io

BENCH = gearoma.Bench.paper(400.0)
GMF, CARRIER = BENCH.gear_mesh_order(), BENCH.orders()["carrier"]
CHANNELS = ("T.ring.tangential", "R.ring.tangential")


def signals(run):
    return np.vstack([run.channels[c] for c in CHANNELS])


def tacholess_angle(run):
    return gearoma.ShaftAngle.from_vibration(signals(run), run.fs, order=None, bench=BENCH, rpm_range=(50, 1100))


@pytest.fixture(scope="module")
def tacholess(bench_runup):
    return tacholess_angle(bench_runup)


@pytest.fixture(scope="module")
def tacho(bench_runup):
    return gearoma.ShaftAngle.from_tacho(bench_runup.tacho, bench_runup.fs)


@pytest.fixture(scope="module", params=["0-1000 rpm", "100-1000 rpm"])
def case(request, bench_runup, tacho, tacholess):
    """(run-up, its tacho angle, its tacholess angle, its exact angle) for both simulated run-ups."""
    if request.param.startswith("0"):
        run, by_tacho, by_ridge = bench_runup, tacho, tacholess
    else:
        run = request.getfixturevalue("bench_runup_from_100")
        by_tacho, by_ridge = gearoma.ShaftAngle.from_tacho(run.tacho, run.fs), tacholess_angle(run)
    k = np.flatnonzero(run.rpm > 20.0)[::50]
    return run, by_tacho, by_ridge, gearoma.ShaftAngle.from_rpm(run.t[k], run.rpm[k])


def between(run, angle, lo=150.0, hi=950.0):
    """Sample times inside the angle's span where the true speed is within [lo, hi] rpm."""
    t = np.linspace(*angle.span, 5000)
    rpm = np.interp(t, run.t, run.rpm)
    return t[(rpm >= lo) & (rpm <= hi)]


def test_tacholess_speed_follows_the_true_speed_within_half_a_percent(case):
    run, _, tacholess, _ = case
    t = between(run, tacholess)
    true = np.interp(t, run.t, run.rpm)
    assert true.min() < 155 and true.max() > 945, "the model covers 150-950 rpm"
    err = tacholess.rpm(t) / true - 1
    assert np.sqrt(np.mean(err**2)) < 0.005
    assert np.sqrt(np.mean(err**2)) < 0.001, "measured 0.04-0.05 %: a regression shows long before the spec's 0.5 %"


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


def test_order_amplitudes_match_the_tacho_analysis_within_half_a_db(case):
    """Order functions (1-rev blocks) over 150–950 rpm on the tacholess angle: within 0.5 dB of those on the exact
    angle in every block (measured: 0.39 dB at most, median 0.002–0.006 dB), and of those on the 1/rev tacho in 95 %
    of the blocks (median < 0.01 dB). The rest are the tacho's own error below 200 rpm, where its spline through
    pulses 0.3–0.4 s apart misses the acceleration by up to 4 % in speed (the exact angle shows it)."""
    run, tacho, tacholess, exact = case
    x, fs = signals(run), run.fs
    for order in (4 * GMF + CARRIER, 5 * GMF - CARRIER, 7 * GMF + CARRIER):
        got = gearoma.order_function(x, fs, tacholess, order, revs_per_block=1.0, channels=CHANNELS)
        for ref_angle, share in ((exact, 1.0), (tacho, 0.95)):
            ref = gearoma.order_function(x, fs, ref_angle, order, revs_per_block=1.0, channels=CHANNELS)
            keep = (ref.rpm > 150) & (ref.rpm < 950) & (ref.time > got.time[0]) & (ref.time < got.time[-1])
            assert keep.sum() > 100
            for c in range(2):
                amp = np.interp(ref.time[keep], got.time, np.abs(got.values[c]))
                db = np.abs(20 * np.log10(amp / np.abs(ref.values[c, keep])))
                assert np.mean(db < 0.5) >= share and np.median(db) < 0.02, (order, c, np.sort(db)[-5:])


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


@pytest.mark.parametrize(
    "runup",
    ["bench_runup", pytest.param("bench_runup_from_100", marks=pytest.mark.slow)],
)
def test_obma_frequencies_match_the_tacho_analysis(runup, request):
    """The 646 and 810 Hz modes, which the tacho-based analysis (orders from detect_orders) determines to within
    the bar (reported σ_f under 0.3 %), within 0.4 % of the nearest tacholess one; the ~905 Hz mode
    (ζ ≈ 9 %, σ_f ≈ 0.6 %; with the corrected edges of the 100 → 1000 rpm run-up a pair at 893 and 904 Hz,
    σ_f ≈ 0.15 %) is found with the tacho only. (0.3 % until the tacho's edge times were corrected for
    their interpolation error: on the 100 → 1000 rpm run-up that moves the tacho analysis's 810 Hz mode from 808.8
    to 809.5 Hz, nearer the model's 811.4 Hz, and the tacholess 806.5 Hz is then 0.37 % from it; on the 0 → 1000
    rpm run-up, with 83 pulses, too few rows identify the correction and nothing changes.) Over six simulated
    run-ups (benchmarks/bench_tacholess.py, both profiles) see benchmarks/RESULTS.md for the differences. Both
    analyses keep pLSCF's poles (refine=False): the test compares the angles, and the refinement treats the two
    differently (the tacholess analysis misses the ~905 Hz mode, so the refinement's guard keeps its pLSCF poles,
    while the tacho analysis, with that mode, is refined: 810.1 → 812.1 Hz on the 0 → 1000 rpm run-up, the model's
    pair being at 811.4 Hz)."""
    rec = request.getfixturevalue(runup).to_recording(list(CHANNELS))
    with_tacho = gearoma.analyze(rec, band=(300.0, 1100.0), refine=False)
    orders = [p.order for p in with_tacho.orders]
    without = gearoma.analyze(
        rec.select(list(CHANNELS)),
        band=(300.0, 1100.0),
        orders=orders,
        tacholess=GMF,
        rpm_range=(50.0, 1100.0),
        sidebands=(CARRIER,),
        refine=False,
    )
    assert not without.angle.zero_known and "tacholess" in without.summary()
    m = with_tacho.modes
    sharp = m.freq_hz[m.freq_std < 0.003 * m.freq_hz]
    for f0 in (646.0, 810.0):
        near = sharp[np.abs(sharp / f0 - 1) < 0.005]
        assert near.size == 1, m
        nearest = without.modes.freq_hz[np.argmin(np.abs(without.modes.freq_hz - near[0]))]
        assert abs(nearest / near[0] - 1) < 0.004, (near[0], without.modes.freq_hz)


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


def run_cli(*args):
    from gearoma.__main__ import main

    return main(["analyze", *map(str, args)])


@pytest.fixture(scope="module")
def speed_file(bench_runup, tmp_path_factory):
    """The 0 → 1000 rpm run-up as an .npz without its tacho, plus the drive's speed in rpm and in Hz."""
    rec = bench_runup.to_recording(list(CHANNELS)).select(list(CHANNELS))
    rpm = bench_runup.rpm + np.random.default_rng(2).normal(0.0, 2.0, bench_runup.rpm.size)
    data = np.vstack([rec.data, rpm, rpm / 60.0])
    names, units = (*CHANNELS, "drive", "drive_hz"), (*rec.units, "rpm", "Hz")
    path = tmp_path_factory.mktemp("cli") / "run.npz"
    return io.write_npz(gearoma.Recording(data, rec.fs, names, units), path)


def modes_csv(out):
    return np.atleast_2d(np.genfromtxt(out / "modes.csv", delimiter=",", names=True)["freq_hz"]).ravel()


ORDERS = (4 * GMF + CARRIER, 5 * GMF - CARRIER)
SETTINGS = dict(band=(300.0, 1100.0), channels=CHANNELS, orders=ORDERS)
CLI_SETTINGS = ["--band", 300, 1100, "--channel", CHANNELS[0], "--channel", CHANNELS[1]]
CLI_SETTINGS += ["--order", ORDERS[0], "--order", ORDERS[1]]


@pytest.mark.parametrize("channel", ["drive", "drive_hz"])
def test_cli_rpm_channel(speed_file, tmp_path, capsys, channel):
    """`--rpm-channel NAME` (a channel in rpm or in Hz, by its unit) is `analyze(speed_channel=NAME)`: the same
    modes, and the reaction-ring mode (model 644.2 Hz) within 0.5 %."""
    assert run_cli(speed_file, "--rpm-channel", channel, *CLI_SETTINGS, "--out", tmp_path) == 0
    assert f"speed trace {channel!r}" in capsys.readouterr().out
    api = gearoma.analyze(io.read_npz(speed_file), speed_channel=channel, **SETTINGS)
    np.testing.assert_allclose(modes_csv(tmp_path), api.modes.freq_hz, rtol=1e-12)
    assert np.min(np.abs(api.modes.freq_hz / 644.2 - 1)) < 0.005, api.modes.freq_hz


def test_cli_tacholess(speed_file, tmp_path, capsys):
    """`--tacholess ORDER --rpm-range LO HI --sideband C` is `analyze(tacholess=..., rpm_range=..., sidebands=...)`
    (no speed channel used), and finds the reaction-ring mode of the tacho-based analysis within 0.3 %."""
    args = [speed_file, "--tacholess", GMF, "--rpm-range", 50, 1100, "--sideband", CARRIER, *CLI_SETTINGS]
    assert run_cli(*args, "--out", tmp_path) == 0
    out = capsys.readouterr().out
    assert "angle: tacholess" in out and "zero is unknown" in out
    rec = io.read_npz(speed_file)
    api = gearoma.analyze(rec, tacholess=GMF, rpm_range=(50, 1100), sidebands=(CARRIER,), **SETTINGS)
    np.testing.assert_allclose(modes_csv(tmp_path), api.modes.freq_hz, rtol=1e-12)
    assert np.min(np.abs(api.modes.freq_hz / 646.2 - 1)) < 0.003, api.modes.freq_hz


@pytest.mark.parametrize(
    "args, message",
    [
        (["--tacholess", 12.84], "--rpm-range: a tacholess analysis needs"),
        (["--rpm-range", 50, 1100], "--rpm-range: only used with --tacholess"),
        (["--rpm-channel", "zebra"], "--rpm-channel: no channel named 'zebra'"),
        (["--rpm-channel", CHANNELS[0]], f"speed_channel: '{CHANNELS[0]}' is in 'm/s^2'"),
        (["--rpm-unit", "Hz"], "--rpm-unit: only used with --rpm-channel"),
        (["--tacholess", 12.84, "--rpm-range", 1500, 3000], "rpm_range: the ridge of order 12.84 sits on a bound"),
    ],
)
def test_cli_speed_errors_name_the_option(speed_file, tmp_path, capsys, args, message):
    with pytest.raises(SystemExit) as exc:
        run_cli(speed_file, *args, "--out", tmp_path / "o")
    assert exc.value.code == 2 and message in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
