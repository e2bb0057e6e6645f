"""gearoma.simulate_system on small generic structures with known truth: decimation, tacho truth, speed
profiles, noise, and the argument errors. (Solver agreement, energy, period error and convergence order are
Rust tests beside the integrator: `cargo test sim::`.)"""

import numpy as np
import pytest

import gearoma

N, M = 6, 2


def structure():
    """A 6-DOF chain with two meshes: modes 100 Hz – 2 kHz, Rayleigh damping, a static load."""
    mass = np.diag([1.0, 1.5, 0.8, 1.2, 2.0, 0.6])
    k = np.zeros((N, N))
    for i, ki in enumerate([4e6, 2e6, 3e6, 1e6, 5e6, 2e6]):
        k[i, i] += ki  # to ground
        if i + 1 < N:
            k[i, i] += 1e6
            k[i + 1, i + 1] += 1e6
            k[i, i + 1] -= 1e6
            k[i + 1, i] -= 1e6
    v = np.zeros((N, M))
    v[[0, 1], 0] = [1.0, -1.0]
    v[[3, 4], 1] = [1.0, -1.0]
    damping = 20.0 * mass + 2e-5 * k
    load = np.array([100.0, 0, 0, 50.0, 0, 0])
    return mass, damping, k, v, load


WAVES = dict(k_mean=[1.4e6, 2.7e6], contact_ratio=[1.55, 1.95], offset=[0.0, 0.3], mesh_order=12.84)


def run(**kw):
    args = dict(
        WAVES,
        rpm=(0.0, 1000.0),
        duration=0.5,
        fs=40_000.0,
        progress=False,
        outputs={"a1": ("acceleration", np.eye(N)[1]), "x4": ("displacement", np.eye(N)[4])},
    )
    args.update(kw)
    return gearoma.simulate_system(*structure(), **args)


def hann_spectrum(x):
    return np.abs(np.fft.rfft(x * np.hanning(x.size)))


def test_decimated_outputs_match_the_undecimated_ones_within_0p1_db_to_0p4_fs_out():
    raw = run(fs_out=40_000.0)
    dec = run(fs_out=10_000.0)
    assert dec.t.size == (raw.t.size - 1) // 4 + 1
    np.testing.assert_allclose(dec.t, raw.t[::4], rtol=0, atol=1e-12)
    for name in ("a1", "x4"):
        x = raw.channels[name]
        # The ideal reference: brick-wall low-pass of the raw record at the output Nyquist, then every 4th sample.
        spec = np.fft.rfft(x)
        f = np.fft.rfftfreq(x.size, 1 / 40_000.0)
        spec[f > 5_000.0] = 0
        ideal = np.fft.irfft(spec, x.size)[::4]
        ref, got = hann_spectrum(ideal), hann_spectrum(dec.channels[name])
        fb = np.fft.rfftfreq(ideal.size, 1 / 10_000.0)
        band = (fb <= 4_000.0) & (ref > 1e-3 * ref[fb <= 4_000.0].max())
        assert band.sum() > 100
        err_db = 20 * np.log10(got[band] / ref[band])
        assert np.max(np.abs(err_db)) < 0.1, f"{name}: worst {np.max(np.abs(err_db)):.3f} dB"
        if name == "a1":
            # The acceleration has content above 5 kHz that plain subsampling folds into the band.
            naive = hann_spectrum(x[::4])
            assert np.max(np.abs(20 * np.log10(naive[band] / ref[band]))) > 1.0


def test_tacho_pulse_times_are_exact_and_the_signal_crosses_mid_level_there():
    r = run(tacho_ppr=3, tacho_phase=0.1, tacho_rise_time=3e-4)
    a = 1000.0 / 60.0 / 0.5  # rev/s²
    k = np.arange(r.pulse_times.size)
    np.testing.assert_allclose(r.pulse_angles, (k + 0.1) / 3, rtol=0, atol=1e-14)
    np.testing.assert_allclose(r.pulse_times, np.sqrt(2 * r.pulse_angles / a), rtol=0, atol=1e-9)
    assert r.pulse_times.size == int(np.floor(0.5 * a * 0.25 * 3 - 0.1)) + 1
    # Mid-level (2.5 V) rising crossings of the sampled signal, interpolated, land on the pulses.
    x, t = r.tacho - 2.5, r.t
    i = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    tc = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    np.testing.assert_allclose(tc, r.pulse_times, atol=2e-6)
    np.testing.assert_allclose(r.rpm, 2000.0 * r.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(r.angle, 0.5 * a * r.t**2, rtol=0, atol=1e-12)


def test_user_profiles_arrays_and_callables():
    # A run-down as samples, and the same ramp given by a callable, give the same run.
    t = np.array([0.0, 0.5])
    down = run(rpm=None, speed=(t, np.array([1000.0, 0.0])))
    call = run(rpm=None, speed=lambda s: 1000.0 - 2000.0 * s, duration=0.5)
    scale = np.abs(down.channels["x4"]).max()
    np.testing.assert_allclose(call.channels["x4"], down.channels["x4"], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(down.rpm, 1000.0 - 2000.0 * down.t, atol=1e-9)
    # Pulses of a piecewise profile hold the exact angle θ(t_k) = (k + phase)/ppr.
    tk, rk = np.array([0.0, 0.1, 0.3, 0.5]), np.array([0.0, 900.0, 300.0, 600.0])
    pw = run(rpm=None, speed=(tk, rk), tacho_ppr=2)
    seg = np.searchsorted(tk, pw.pulse_times, side="right") - 1
    tau = pw.pulse_times - tk[seg]
    slope = np.diff(rk) / np.diff(tk)
    theta_knots = np.concatenate([[0.0], np.cumsum(0.5 * (rk[1:] + rk[:-1]) * np.diff(tk) / 60)])
    theta = theta_knots[seg] + (rk[seg] + 0.5 * slope[seg] * tau) * tau / 60
    np.testing.assert_allclose(theta, pw.pulse_angles, rtol=0, atol=1e-12)
    # Constant speed from a scalar.
    const = run(rpm=600.0, duration=0.2)
    np.testing.assert_allclose(np.diff(const.pulse_times), 0.1, atol=1e-12)


def test_noise_is_seeded_and_has_the_requested_level():
    a = run(noise={"a1": 0.5}, tacho_noise=0.01, seed=3)
    b = run(noise={"a1": 0.5}, tacho_noise=0.01, seed=3)
    c = run(seed=3)
    np.testing.assert_array_equal(a.channels["a1"], b.channels["a1"])
    np.testing.assert_array_equal(a.channels["x4"], c.channels["x4"])  # only the named channel is noisy
    assert np.std(a.channels["a1"] - c.channels["a1"]) == pytest.approx(0.5, rel=0.03)
    assert np.std(a.tacho - c.tacho) == pytest.approx(0.01, rel=0.03)
    assert not np.array_equal(run(noise=0.5, seed=4).channels["a1"], a.channels["a1"])


def test_result_converts_to_a_recording_and_plots():
    r = run()
    rec = r.to_recording()
    assert rec.names == ("a1", "x4", "tacho") and rec.tacho_channel == "tacho" and rec.fs == r.fs
    np.testing.assert_array_equal(rec.channel("a1"), r.channels["a1"])
    np.testing.assert_array_equal(rec.metadata["pulse_times"], r.pulse_times)
    assert r.mesh_force.shape == (M, r.t.size)
    import matplotlib

    matplotlib.use("Agg")
    ax = r.plot()
    assert ax.get_xlabel() == "time [s]"
    assert "RunUp(" in repr(r)


BAD = [
    (dict(rpm=None, speed=(np.array([0.0, 0.3, 0.2, 0.5]), np.arange(4.0))), ValueError, "speed:.*increasing"),
    (dict(rpm=None, speed=(np.array([0.0, 0.5]), np.array([0.0, -10.0]))), ValueError, "speed:.*>= 0"),
    (dict(rpm=None, speed=lambda t: 100.0 - 1000.0 * t), ValueError, "speed:.*>= 0"),
    (dict(rpm=None, speed=(np.array([0.0, 0.2]), np.array([0.0, 100.0]))), ValueError, r"speed:.*covers"),
    (dict(rpm=(0.0, -100.0)), ValueError, "rpm:"),
    (dict(rpm=(0.0, 1.0, 2.0)), ValueError, "rpm:"),
    (dict(rpm=600.0, speed=lambda t: t), ValueError, "rpm:"),
    (dict(duration=0.0), ValueError, "duration:"),
    (dict(duration=-1.0), ValueError, "duration:"),
    (dict(fs=4_000.0, fs_out=1_000.0, duration=0.5), ValueError, r"fs:.*4280 Hz"),
    (dict(fs_out=3_000.0), ValueError, "fs_out:"),
    (dict(fs=-1.0, rpm=None, speed=lambda t: 100.0 + 0 * t), ValueError, "fs:"),
    (dict(fs_out=0.0), ValueError, "fs_out:"),
    (dict(fs_out=80_000.0), ValueError, "fs_out:"),
    (dict(solver="lu"), ValueError, "solver:"),
    (dict(solver="cached"), ValueError, "solver:.*point"),
    (dict(stiffness_sampling="midpoint"), ValueError, "stiffness_sampling:"),
    (dict(hht_alpha=-0.5), ValueError, "hht_alpha:"),
    (dict(tacho_ppr=0), ValueError, "tacho_ppr:"),
    (dict(tacho_rise_time=0.2), ValueError, "tacho_rise_time:"),
    (dict(noise={"nope": 1.0}), ValueError, "noise:"),
    (dict(outputs={"z": ("jerk", np.eye(N)[0])}), ValueError, "outputs:"),
    (dict(outputs={"z": ("displacement", np.ones(N + 1))}), ValueError, "outputs:"),
    (dict(contact_ratio=[0.5, 1.95]), ValueError, "contact_ratio:"),
    (dict(k_mean=[-1.0, 2.7e6]), ValueError, "k_mean:"),
    (dict(mesh_wave="sine"), ValueError, "mesh_wave:"),
    (dict(mesh_wave="trapezoid", ramp_width=0.0), ValueError, "ramp_width:"),
]


@pytest.mark.parametrize("bad,exc,match", BAD)
def test_bad_input_raises_naming_the_argument(bad, exc, match):
    with pytest.raises(exc, match=rf"^{match}"):
        run(**bad)


def test_bad_matrices_name_their_argument():
    mass, damping, k, v, load = structure()
    with pytest.raises(ValueError, match="^stiffness: must be symmetric"):
        gearoma.simulate_system(mass, damping, k + np.triu(np.ones((N, N)), 1), v, load, **WAVES, progress=False)
    with pytest.raises(ValueError, match="^mesh_vectors:"):
        gearoma.simulate_system(mass, damping, k, v[:3], load, **WAVES, progress=False)
    with pytest.raises(ValueError, match="^mass:"):
        gearoma.simulate_system(mass[:, :3], damping, k, v, load, **WAVES, progress=False)


def test_a_diverging_run_stops_with_the_time_and_the_reason():
    # A negative spring makes the structure unstable: the response grows as e^{100 t} until it is declared
    # divergent (1e6 × its initial amplitude), well before the end of the run.
    mass, damping, k = np.eye(1), np.zeros((1, 1)), -np.full((1, 1), 1e4)
    with pytest.raises(ValueError, match=r"stopped at t = 0\.1[0-9]+ s .*diverged"):
        gearoma.simulate_system(
            mass,
            damping,
            k,
            np.zeros((1, 0)),
            np.zeros(1),
            k_mean=[],
            contact_ratio=[],
            offset=[],
            mesh_order=1.0,
            rpm=100.0,
            duration=1.0,
            q0=[1e-3],
            progress=False,
        )
