"""Order functions and order maps on synthetic run-ups whose order envelopes are analytic."""

import numpy as np
import pytest
from synthetic_runup import Component, make_runup

import gearoma


def errors(run, of, lo=150.0, hi=950.0):
    """Median |amplitude error| (dB) and |phase error| (deg) against the truth over lo–hi rpm."""
    truth = run.truth(of.order, of.time)
    sel = (of.rpm > lo) & (of.rpm < hi)
    ratio = of.values[0, sel] / truth[sel]
    return np.median(np.abs(20 * np.log10(np.abs(ratio)))), np.median(np.abs(np.degrees(np.angle(ratio))))


@pytest.mark.parametrize("order,max_db,max_deg", [(23.0, 0.05, 0.5), (160.0, 0.25, 1.5), (4.5, 0.05, 0.5)])
def test_cot_reads_the_true_amplitude_and_phase(synthetic_run, synthetic_angle, order, max_db, max_deg):
    # 23: a low order crossing the 200 Hz resonance; 160: near the top of the band (0.4 × 512 = 204.8);
    # 4.5: fractional, its phase referenced to the tacho zero.
    of = gearoma.order_function(synthetic_run.x, synthetic_run.fs, synthetic_angle, order, samples_per_rev=512)
    db, deg = errors(synthetic_run, of)
    assert db <= max_db and deg <= max_deg, (db, deg)


def test_the_resonant_order_peaks_where_the_truth_does(synthetic_run, synthetic_angle):
    of = gearoma.order_function(synthetic_run.x, synthetic_run.fs, synthetic_angle, 23.0)
    peak_hz = of.freq_hz[np.argmax(np.abs(of.values[0]))]
    assert abs(peak_hz - 200.0) < 3.0
    np.testing.assert_allclose(of.freq_hz, 23.0 * of.rpm / 60.0)
    # A synthetic_run-up: frequencies ascend with rpm.
    assert np.all(np.diff(of.freq_hz) > 0)


@pytest.mark.parametrize("order", [23.0, 160.0])
def test_cot_and_tvdft_agree(synthetic_run, synthetic_angle, order):
    cot = gearoma.order_function(synthetic_run.x, synthetic_run.fs, synthetic_angle, order, samples_per_rev=512)
    tv = gearoma.order_function(
        synthetic_run.x, synthetic_run.fs, synthetic_angle, order, samples_per_rev=512, method="tvdft"
    )
    np.testing.assert_allclose(tv.time, cot.time)
    db = 20 * np.log10(np.abs(tv.values[0] / cot.values[0]))
    assert np.max(np.abs(db)) < 0.02
    assert np.max(np.abs(np.degrees(np.angle(tv.values[0] / cot.values[0])))) < 0.2


def test_vold_kalman_reads_the_resonant_order(synthetic_run, synthetic_angle):
    of = gearoma.order_function(
        synthetic_run.x,
        synthetic_run.fs,
        synthetic_angle,
        23.0,
        method="vold_kalman",
        bandwidth_orders=0.5,
        compensate=[1.0, 2.0, 4.5, 46.0, 160.0],
    )
    db, deg = errors(synthetic_run, of)
    assert db <= 0.05 and deg <= 0.5, (db, deg)


def test_vold_kalman_envelopes_follow_the_truth_sample_by_sample(synthetic_run, synthetic_angle):
    orders = [1.0, 2.0, 4.5, 23.0, 46.0, 160.0]
    env = gearoma.vold_kalman(synthetic_run.x, synthetic_run.fs, synthetic_angle, orders, bandwidth_orders=0.5)
    assert env.shape == (6, synthetic_run.x.size) and env.dtype == np.complex128
    t0, t1 = synthetic_angle.span
    assert np.all(np.isnan(env[:, synthetic_run.t < t0])) and np.all(np.isnan(env[:, synthetic_run.t > t1]))
    sel = (synthetic_run.rpm(synthetic_run.t) > 300) & (synthetic_run.rpm(synthetic_run.t) < 900)
    for k in (3, 5):  # 23 and 160
        ratio = env[k, sel] / synthetic_run.truth(orders[k], synthetic_run.t[sel])
        assert np.median(np.abs(20 * np.log10(np.abs(ratio)))) < 0.1


def test_multichannel_rows_equal_single_channel_calls_and_reference_phase(synthetic_run, synthetic_angle):
    x2 = np.vstack([synthetic_run.x, -2.0 * synthetic_run.x])
    of = gearoma.order_function(x2, synthetic_run.fs, synthetic_angle, 23.0, channels=["a", "b"])
    single = gearoma.order_function(synthetic_run.x, synthetic_run.fs, synthetic_angle, 23.0)
    assert of.values.shape == (2, single.rpm.size)
    np.testing.assert_allclose(of.values[0], single.values[0], rtol=1e-12)
    np.testing.assert_allclose(of.values[1], -2.0 * single.values[0], rtol=1e-12)
    ref = gearoma.order_function(x2, synthetic_run.fs, synthetic_angle, 23.0, channels=["a", "b"], reference="a")
    assert ref.reference == "a"
    np.testing.assert_allclose(np.abs(ref.values), np.abs(of.values), rtol=1e-12)
    np.testing.assert_allclose(np.angle(ref.values[0]), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(np.angle(ref.values[1])), np.pi, atol=1e-9)  # the sign flip


def test_a_run_down_sorts_into_increasing_frequency():
    run = make_runup(rpm=(1000.0, 200.0), duration=6.0, components=(Component(10.0, 1.0),), resonance=None)
    angle = gearoma.ShaftAngle.from_tacho(run.tacho, run.fs)
    of = gearoma.order_function(run.x, run.fs, angle, 10.0)
    assert np.all(np.diff(of.freq_hz) < 0)
    up = of.sorted()
    assert np.all(np.diff(up.freq_hz) > 0)
    np.testing.assert_array_equal(up.values[0], of.values[0, ::-1])
    np.testing.assert_array_equal(up.time, of.time[::-1])


def test_sorted_refuses_a_speed_plateau():
    fs, n = 4096.0, 4 * 4096
    t = np.arange(n) / fs
    angle = gearoma.ShaftAngle.from_rpm(t, np.full(n, 1200.0))
    of = gearoma.order_function(np.cos(2 * np.pi * 60 * t), fs, angle, 3.0)
    with pytest.raises(ValueError, match="freq_hz"):
        of.sorted()


@pytest.fixture(scope="module")
def steady():
    """A tone at constant speed, 20 rev/s, 4096 Hz, 8 s."""
    fs, n = 4096.0, 8 * 4096
    t = np.arange(n) / fs
    return fs, t, gearoma.ShaftAngle.from_rpm(t, np.full(n, 1200.0))


@pytest.mark.parametrize("order", [3.0, 3.125])  # on a line of 4-rev blocks, and half-way between two
def test_amplitude_conventions_of_order_functions(steady, order):
    fs, t, angle = steady
    amp = 1.7
    x = amp * np.cos(2 * np.pi * order * 20.0 * t + 0.4)
    peak = gearoma.order_function(x, fs, angle, order)
    rms = gearoma.order_function(x, fs, angle, order, amplitude="rms")
    np.testing.assert_allclose(np.abs(peak.values), amp, rtol=1e-4)
    np.testing.assert_allclose(np.angle(peak.values), 0.4, atol=1e-4)
    np.testing.assert_allclose(np.abs(rms.values), amp / np.sqrt(2), rtol=1e-4)
    np.testing.assert_allclose(np.abs(peak.values) ** 2 / 2, amp**2 / 2, rtol=2e-4)  # power = |peak|²/2


@pytest.mark.parametrize("order", [3.0, 3.125])
def test_amplitude_conventions_of_order_maps(steady, order):
    fs, t, angle = steady
    amp = 1.7
    x = amp * np.cos(2 * np.pi * order * 20.0 * t)
    want = {"peak": amp, "rms": amp / np.sqrt(2), "power": amp**2 / 2}
    for convention, value in want.items():
        m = gearoma.order_map(x, fs, angle, max_order=10.0, amplitude=convention)
        assert m.values.shape == (1, m.orders.size, m.rpm.size)
        np.testing.assert_allclose(m.order_cut(order), value, rtol=2e-3)
        line = np.argmin(np.abs(m.orders - order))
        if m.orders[line] == order:  # on a line the line itself reads the tone
            np.testing.assert_allclose(m.values[0, line], value, rtol=1e-4)
        else:  # half a line off, a Hann window reads 1.42 dB low (scalloping)
            scallop = 20 * np.log10(m.values[0, line] / value) * (0.5 if convention == "power" else 1.0)
            np.testing.assert_allclose(scallop, -1.42, atol=0.02)


def test_order_map_lines_follow_the_run_up(synthetic_run, synthetic_angle):
    m = gearoma.order_map(synthetic_run.x, synthetic_run.fs, synthetic_angle, max_order=50.0)
    assert m.revs_per_block == 4.0 and m.orders[1] == 0.25
    k = np.argmin(np.abs(m.orders - 23.0))
    truth = np.abs(synthetic_run.truth(23.0, m.time))
    sel = (m.rpm > 150) & (m.rpm < 950)
    db = 20 * np.log10(m.values[0, k, sel] / truth[sel])
    assert np.median(np.abs(db)) < 0.05
    # Between orders there is only noise: 40 dB below the order 23 line.
    k_between = np.argmin(np.abs(m.orders - 30.0))
    assert np.median(m.values[0, k_between, sel]) < 0.01 * np.median(m.values[0, k, sel])
    assert np.all((m.rpm_min <= m.rpm) & (m.rpm <= m.rpm_max))


def test_plots_show_the_data(synthetic_run, synthetic_angle):
    import matplotlib

    matplotlib.use("Agg")
    of = gearoma.order_function(synthetic_run.x, synthetic_run.fs, synthetic_angle, 23.0)
    ax = of.plot()
    x, y = ax[0].lines[0].get_data()
    np.testing.assert_allclose(x, of.rpm)
    np.testing.assert_allclose(y, 20 * np.log10(np.abs(of.values[0])))
    m = gearoma.order_map(synthetic_run.x, synthetic_run.fs, synthetic_angle, max_order=30.0)
    ax = m.plot()
    assert ax.collections[0].get_array().size == m.orders.size * m.rpm.size
