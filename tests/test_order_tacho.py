"""Tacho → shaft angle on synthetic run-ups with analytic truth: edges, speed, cleaning, ppr, delay, smoothing."""

import numpy as np
import pytest
from synthetic_runup import Component, make_runup

import gearoma


def test_edges_and_speed_match_the_truth(synthetic_run):
    angle = gearoma.ShaftAngle.from_tacho(synthetic_run.tacho, synthetic_run.fs)
    assert angle.report.n_edges == synthetic_run.edge_times.size
    # Sub-sample edges: a few µs against a 39 µs sample interval, with 0.5 % tacho noise and ~1-sample edges.
    np.testing.assert_allclose(angle.pulse_times, synthetic_run.edge_times, atol=3e-6, rtol=0)
    t = np.linspace(1.0, angle.span[1], 4000)
    rel = np.abs(angle.rpm(t) / synthetic_run.rpm(t) - 1)
    assert np.median(rel) < 1e-4
    # The angle is pinned at the pulses: no drift over the 91 revolutions. (Below 2 s, at 100-280 rpm, one
    # knot per revolution leaves up to 4e-4 rev of spline error: the speed changes by half within two revs.)
    late = t > 2.0
    assert np.max(np.abs(angle.angle(t[late]) - synthetic_run.theta(t[late]))) < 1e-4
    assert angle.span == (angle.pulse_times[0], angle.pulse_times[-1])
    assert angle.revolutions == (0.0, float(synthetic_run.edge_times.size - 1))
    assert angle.n_samples == synthetic_run.x.size and angle.fs == synthetic_run.fs


def test_time_at_inverts_angle(synthetic_run):
    angle = gearoma.ShaftAngle.from_tacho(synthetic_run.tacho, synthetic_run.fs)
    t = np.linspace(*angle.span, 777)
    np.testing.assert_allclose(angle.time_at(angle.angle(t)), t, rtol=0, atol=1e-10)
    assert np.ndim(angle.rpm(2.0)) == 0 and np.ndim(angle.angle(2.0)) == 0 and np.ndim(angle.time_at(3.5)) == 0


def test_cleaning_recovers_dropped_and_glitch_pulses_exactly():
    drop, glitches = (7, 30, 64), (3.62, 7.913)
    run = make_runup(drop=drop, glitches=glitches, seed=3)
    angle = gearoma.ShaftAngle.from_tacho(run.tacho, run.fs)
    rep = angle.report
    assert tuple(rep.inserted_indices) == drop
    assert len(rep.dropped_times) == 2
    np.testing.assert_allclose(rep.dropped_times, glitches, atol=2 / run.fs)
    # The missing pulses land where the true edges were.
    np.testing.assert_allclose(rep.inserted_times, run.edge_times[list(drop)], atol=1e-4)
    assert rep.n_edges == run.edge_times.size - 3 + 2
    t = np.linspace(1.0, angle.span[1], 4000)
    assert np.median(np.abs(angle.rpm(t) / run.rpm(t) - 1)) < 1e-4
    assert "dropped 2:" in str(rep) and "inserted 3 missing" in str(rep)
    # The kept pulses are on a smooth timing (a clean tacho: ~1 % of a period at worst, from the cubic's fit).
    assert (
        rep.max_period_deviation < 0.03 and rep.rms_period_deviation < 0.005 and rep.duty == pytest.approx(0.25, 0.02)
    )


@pytest.mark.parametrize("ppr", [2, 5])
def test_several_pulses_per_revolution(ppr):
    run = make_runup(ppr=ppr, duration=4.0, theta0=-0.4 / ppr, components=(Component(3.0, 1.0),), resonance=None)
    angle = gearoma.ShaftAngle.from_tacho(run.tacho, run.fs, ppr=ppr)
    np.testing.assert_allclose(angle.pulse_angles, np.arange(run.edge_times.size) / ppr)
    t = np.linspace(1.0, angle.span[1], 1000)
    assert np.max(np.abs(angle.angle(t) - run.theta(t))) < 1e-4


def test_falling_edges_mark_the_end_of_each_pulse():
    run = make_runup(duration=4.0, resonance=None)
    falling = gearoma.ShaftAngle.from_tacho(run.tacho, run.fs, edge="falling")
    # Pulses are high for a quarter revolution: every falling edge sits at true angle k + 0.25.
    at = run.theta(falling.pulse_times)
    np.testing.assert_allclose(at - np.round(at - 0.25), 0.25, atol=1e-4)


def test_tacho_delay_shifts_order_phase_by_2_pi_o_f_delay(synthetic_run):
    delay = 2e-4
    a0 = gearoma.ShaftAngle.from_tacho(synthetic_run.tacho, synthetic_run.fs)
    a1 = gearoma.ShaftAngle.from_tacho(synthetic_run.tacho, synthetic_run.fs, delay=delay)
    f0 = gearoma.order_function(synthetic_run.x, synthetic_run.fs, a0, 23.0)
    f1 = gearoma.order_function(synthetic_run.x, synthetic_run.fs, a1, 23.0)
    # Pulses recorded `delay` late are moved earlier, so the angle reads r·delay more at any time and the
    # order's phase drops by 2π·o·(rpm/60)·delay.
    n = min(f0.rpm.size, f1.rpm.size)
    dphi = np.angle(f1.values[0, :n] / f0.values[0, :n])
    expected = -2 * np.pi * 23.0 * f0.rpm[:n] / 60 * delay
    np.testing.assert_allclose(dphi[5:-5], expected[5:-5], atol=np.radians(0.5))


def test_smoothing_spline_reduces_the_speed_error_of_jittery_pulses(synthetic_run):
    # A 16-pulse encoder with 20 µs rms timing jitter: interpolating the pulses turns jitter into speed noise.
    ppr, jitter = 16, 20e-6
    ang = np.arange(90 * ppr) / ppr
    times = np.interp(ang, synthetic_run.theta(synthetic_run.t), synthetic_run.t)
    times -= (synthetic_run.theta(times) - ang) / (synthetic_run.rpm(times) / 60)
    times += jitter * np.random.default_rng(5).standard_normal(times.size)
    raw = gearoma.ShaftAngle.from_pulse_times(times, ppr)
    smooth = gearoma.ShaftAngle.from_pulse_times(times, ppr, smoothing=jitter)
    np.testing.assert_allclose(np.std(smooth.time_at(smooth.pulse_angles) - times), jitter, rtol=0.01)
    t = np.linspace(1.0, 9.5, 2000)
    err = lambda a: np.median(np.abs(a.rpm(t) / synthetic_run.rpm(t) - 1))  # noqa: E731
    assert err(smooth) < 0.25 * err(raw)


def test_from_rpm_follows_a_known_speed():
    t = np.linspace(0, 5, 501)
    rpm = 300 + 120 * t  # θ = 5t + t² rev
    angle = gearoma.ShaftAngle.from_rpm(t, rpm)
    q = np.array([0.1, 2.345, 4.9])
    np.testing.assert_allclose(angle.angle(q), 5 * q + q**2, atol=1e-7)
    np.testing.assert_allclose(angle.rpm(q), 300 + 120 * q, rtol=1e-6)
    assert angle.report is None and angle.n_samples is None


@pytest.mark.parametrize("seed", range(4))
def test_noise_edges_and_a_drifting_baseline_leave_the_angle_zero_on_the_first_pulse(seed):
    """Issue 12: with σ = 1 V on 5 V pulses the zero landed on a noise edge (every order ~48° off, no warning);
    a 0 → 10 V drift under the pulses gave "only 1 pulse(s)"."""
    run = make_runup(fs=5000.0, duration=2.0, rpm=(600.0, 1800.0), resonance=None, tacho_noise=0.2, seed=seed)
    for tacho in (run.tacho, run.tacho + 10.0 * run.t / run.duration):
        angle = gearoma.ShaftAngle.from_tacho(tacho, run.fs)
        rep = angle.report
        assert angle.pulse_times[0] == pytest.approx(run.edge_times[0], abs=2 / run.fs)
        np.testing.assert_array_equal(np.round(run.theta(angle.pulse_times)), angle.pulse_angles)
        t = np.linspace(*angle.span, 2000)
        assert np.max(np.abs(angle.angle(t) - run.theta(t))) * 360 < 3.0  # degrees of shaft
        assert rep.max_period_deviation < 0.02 and rep.n_dropped == rep.n_edges - run.edge_times.size
    assert rep.baseline_drift == pytest.approx(10.0, rel=0.05)


def test_an_inconsistent_tacho_warns_and_a_non_pulse_channel_is_named():
    """A speed fluctuation of 120 rpm at 9 Hz seen by 10–30 pulses a second: the knots cannot follow it, and the
    warning says so; noise given as the tacho, and 60 pulses per revolution at 2.8 samples each, are refused."""
    jittered = make_runup(fs=5000.0, duration=2.0, rpm=(600.0, 1800.0), resonance=None, fluctuation=(120.0, 9.0))
    with pytest.warns(UserWarning, match=r"^tacho: the pulse timing is inconsistent"):
        angle = gearoma.ShaftAngle.from_tacho(jittered.tacho, jittered.fs)
    assert angle.report.max_period_deviation > 0.05
    with pytest.raises(ValueError, match=r"^tacho: does not look like a pulse train"):
        gearoma.ShaftAngle.from_tacho(np.random.default_rng(1).standard_normal(10_000), 5000.0)
    with pytest.raises(ValueError, match=r"^tacho: its pulses come [0-9.]+ samples apart"):
        fast = make_runup(fs=5000.0, duration=1.0, rpm=(1800.0, 1800.0), ppr=60, theta0=-0.4 / 60, resonance=None)
        gearoma.ShaftAngle.from_tacho(fast.tacho, fast.fs, ppr=60)


def _raised_cosine_tacho(rise_samples, noise=0.0, fs=10_000.0, duration=30.0, seed=0):
    """1 pulse/rev, θ = 2t + 0.6t² rev (120 → 2280 rpm), high for half a revolution, raised-cosine edges
    `rise_samples` wide (the simulator's shape), Gaussian noise `noise` × the 1 V pulse height; rising-edge times."""
    t = np.arange(int(fs * duration)) / fs
    theta = 2.0 * t + 0.3 * t**2 + 0.2
    t_at = lambda a: (-2.0 + np.sqrt(4.0 + 1.2 * (a - 0.2))) / 0.6  # noqa: E731
    ramp = lambda x: 0.5 * (1 - np.cos(np.pi * np.clip(x / (rise_samples / fs) + 0.5, 0, 1)))  # noqa: E731
    k = np.floor(theta)
    x = np.zeros_like(t)
    for j in (k - 1, k, k + 1):
        ok = j >= 1
        x += np.where(ok, ramp(t - t_at(np.maximum(j, 1))) - ramp(t - t_at(np.maximum(j, 1) + 0.5)), 0.0)
    x += noise * np.random.default_rng(seed).standard_normal(t.size)
    return x, fs, t_at(np.arange(1, np.floor(theta[-1]) + 1))


def _edge_error(angle, truth, fs):
    """Edge time error, samples, without the common delay (not an angle error): rms and worst."""
    e = (np.asarray(angle.pulse_times) - truth[: len(angle.pulse_times)]) * fs
    e -= e.mean()
    return float(np.sqrt(np.mean(e**2))), float(np.max(np.abs(e)))


def test_the_edge_correction_times_two_sample_edges_to_a_thousandth_of_a_sample():
    # Linear interpolation of a raised-cosine edge two samples wide errs by up to 0.045 samples with where the
    # edge falls between samples; the pulses' timing identifies that error and the correction removes it.
    x, fs, truth = _raised_cosine_tacho(2.0)
    plain = gearoma.ShaftAngle.from_tacho(x, fs, edge_correction=False)
    fixed = gearoma.ShaftAngle.from_tacho(x, fs)
    assert len(plain.pulse_times) == len(fixed.pulse_times) == truth.size
    rms0, worst0 = _edge_error(plain, truth, fs)
    rms1, worst1 = _edge_error(fixed, truth, fs)
    assert rms0 > 0.025 and worst0 > 0.04
    assert rms1 < 1e-3 and worst1 < 5e-3
    assert plain.report.edge_correction == 0.0
    assert fixed.report.edge_correction == pytest.approx(rms0, rel=0.2)


@pytest.mark.parametrize(("rise", "noise"), [(2.0, 0.01), (8.0, 0.0), (8.0, 0.01)])
def test_the_edge_correction_never_makes_the_timing_worse(rise, noise):
    # With 1 % noise the two-sample edges' correction leaves the noise's own timing error; an eight-sample edge is
    # timed well by the interpolation already, and what is left to correct is at most that small.
    x, fs, truth = _raised_cosine_tacho(rise, noise)
    rms0, _ = _edge_error(gearoma.ShaftAngle.from_tacho(x, fs, edge_correction=False), truth, fs)
    fixed = gearoma.ShaftAngle.from_tacho(x, fs)
    rms1, _ = _edge_error(fixed, truth, fs)
    assert rms1 <= 1.02 * rms0 + 1e-4
    if rise == 2.0:
        assert rms1 < 0.8 * rms0
    assert fixed.report.edge_correction < (0.04 if rise == 2.0 else 0.005)


def test_the_edge_correction_is_a_flag():
    x, fs, _ = _raised_cosine_tacho(2.0, duration=3.0)
    with pytest.raises(TypeError, match="^edge_correction"):
        gearoma.ShaftAngle.from_tacho(x, fs, edge_correction="yes")
