"""Run-ups of the paper bench: solver agreement (O7), the harmonic selection rule (O6), static load sharing
at low speed (O4), the fixed-frame ring sensor, simulate_many, and the bench-specific argument errors."""

import numpy as np
import pytest

import gearoma

FS = 40_000.0


@pytest.fixture(scope="module")
def bench():
    return gearoma.Bench.paper(200.0)


def steady_rpm(bench, steps_per_mesh_period: int) -> float:
    """The constant input speed at which one mesh period is exactly `steps_per_mesh_period` steps at FS."""
    return 60.0 * FS / (steps_per_mesh_period * bench.gear_mesh_order())


def test_o7_dense_woodbury_and_cached_agree_to_1e_12_over_0p2_s(bench):
    # 0.2 s of a run-up through 600 rpm with point-sampled rectangular waves (which the cached solver needs).
    outputs = [
        "T.ring.tangential",
        "R.ring.radial",
        "acc(T.sun.rot_z)",
        "disp(R.planet2.x)",
        "vel(T.carrier.rot_z)",
        "T.ring.bearing.rot_z",
        "mesh_force",
    ]
    runs = {
        s: gearoma.simulate_runup(
            bench,
            rpm=(600.0, 612.0),
            duration=0.2,
            fs=FS,
            fs_out=FS,
            outputs=outputs,
            solver=s,
            stiffness_sampling="point",
            progress=False,
        )
        for s in ("dense", "woodbury", "cached")
    }
    ref = runs["dense"]
    assert ref.metadata["solver_factors"] == 0 and runs["cached"].metadata["solver_factors"] > 5
    for solver in ("woodbury", "cached"):
        r = runs[solver]
        for name, x in ref.channels.items():
            err = np.max(np.abs(r.channels[name] - x)) / np.max(np.abs(x))
            assert err < 1e-12, f"{solver} {name}: {err:.1e}"
        err = np.max(np.abs(r.mesh_force - ref.mesh_force)) / np.max(np.abs(ref.mesh_force))
        assert err < 1e-12, f"{solver} mesh_force: {err:.1e}"


def harmonics(x: np.ndarray, samples_per_period: int, n_periods: int, top: int) -> np.ndarray:
    """Amplitudes of mesh harmonics 1..top over the last `n_periods` whole mesh periods of `x`."""
    seg = x[-samples_per_period * n_periods :]
    spec = np.abs(np.fft.rfft(seg - seg.mean())) / seg.size
    return spec[n_periods * np.arange(1, top + 1)]


def test_o6_rotations_hold_only_harmonics_3_6_9_and_translations_none_of_them(bench):
    # Constant speed, 300 steps per mesh period (a multiple of the 3 planets), steady state after 2.4 s. The
    # rotations are the two rings' and the twists of the two shafts (sun and carrier rotations alone also carry
    # the slow creep of the drive-line rigid mode, which the placeholder torsion springs leave free).
    dofs = [
        "T.ring.rot_z",
        "R.ring.rot_z",
        "T.sun.rot_z",
        "R.sun.rot_z",
        "T.carrier.rot_z",
        "R.carrier.rot_z",
        "T.sun.x",
        "T.ring.y",
        "R.carrier.x",
        "R.sun.y",
    ]
    r = gearoma.simulate_runup(
        bench,
        rpm=steady_rpm(bench, 300),
        duration=3.5,
        fs=FS,
        fs_out=FS,
        outputs=[f"disp({d})" for d in dofs],
        progress=False,
    )
    q = {d: r.channels[f"disp({d})"] for d in dofs}
    rotations = {
        "T.ring.rot_z": q["T.ring.rot_z"],
        "R.ring.rot_z": q["R.ring.rot_z"],
        "sun shaft twist": q["T.sun.rot_z"] - q["R.sun.rot_z"],
        "carrier tube twist": q["T.carrier.rot_z"] - q["R.carrier.rot_z"],
    }
    translations = {d: q[d] for d in dofs[6:]}
    ell = np.arange(1, 31)
    triple = ell % 3 == 0
    for group, allowed in ((rotations, triple), (translations, ~triple)):
        for name, x in group.items():
            a = harmonics(x, 300, 150, 30)
            ratio = a[~allowed].max() / a[allowed].max()
            assert ratio < 1e-9, f"{name}: forbidden/allowed = {ratio:.1e}"
            assert a[allowed].max() > 1e-12  # there is a response to speak of (m or rad)


def test_o4_mean_dynamic_mesh_forces_at_low_speed_are_the_static_ones(bench):
    # 60 rpm: mesh frequency 12.8 Hz, well below the first elastic mode; mean over whole mesh cycles after 1 s.
    rpm = 60.0
    r = gearoma.simulate_runup(
        bench, rpm=rpm, duration=3.0, fs=FS, fs_out=FS / 4, outputs=["mesh_force"], progress=False
    )
    f_mesh = bench.gear_mesh_order() * rpm / 60.0
    cycles = int((r.duration - 1.0) * f_mesh)
    n = round(cycles / f_mesh * r.fs)
    mean = r.mesh_force[:, -n:].mean(axis=1)
    static = bench.static().mesh_force
    np.testing.assert_allclose(mean, static, rtol=1e-3)
    assert np.ptp(r.mesh_force[:, -n:], axis=1).min() > 0.05 * static.min()  # the forces do vary with k(t)


def in_band(x, fs, f_max=2_000.0):
    """`x` with everything above `f_max` Hz removed (FFT brick wall)."""
    spec = np.fft.rfft(x)
    spec[np.fft.rfftfreq(x.size, 1 / fs) > f_max] = 0
    return np.fft.irfft(spec, x.size)


@pytest.mark.parametrize("sampling,order", [("centred", (1.8, 2.3)), ("point", (0.8, 1.6))])
def test_convergence_order_of_the_stiffness_sampling_on_the_bench(bench, sampling, order):
    # Relative RMS error below 2 kHz (docs/model.md §7.2's metric) against a 4× finer step, at 20, 40 and 80 kHz:
    # second order with the step-centred average of the rectangular waves, first order point-sampled.
    def run(fs):
        return gearoma.simulate_runup(
            bench,
            rpm=(600.0, 640.0),
            duration=0.25,
            fs=fs,
            fs_out=10_000.0,
            outputs=["T.ring.tangential", "R.ring.tangential"],
            stiffness_sampling=sampling,
            progress=False,
        )

    errors = []
    for fs in (20_000.0, 40_000.0, 80_000.0):
        coarse, fine = run(fs), run(4 * fs)
        rel = [
            np.sqrt(np.mean((in_band(coarse.channels[n], 1e4) - in_band(x, 1e4)) ** 2) / np.mean(in_band(x, 1e4) ** 2))
            for n, x in fine.channels.items()
        ]
        errors.append(max(rel))
    observed = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((observed >= order[0]) & (observed <= order[1])), f"{sampling}: errors {errors}, orders {observed}"


def test_fixed_frame_ring_sensor_is_the_second_derivative_of_the_housing_frame_motion(bench):
    # X = R(θ_c) x from the carrier-frame ring translation, differentiated twice numerically and read along the
    # housing-fixed directions at 30° (plus r_br θ̈z for the tangential one), against the sensor outputs; both
    # low-passed to 200 Hz, where the finite differences are exact to < 1e-3.
    from scipy.signal import butter, sosfiltfilt

    outputs = [
        "T.ring.tangential@30",
        "T.ring.radial@30",
        "disp(T.ring.x)",
        "disp(T.ring.y)",
        "acc(T.ring.x)",
        "acc(T.ring.y)",
        "acc(T.ring.rot_z)",
    ]
    r = gearoma.simulate_runup(
        bench, rpm=(800.0, 1000.0), duration=0.5, fs=FS, fs_out=FS, outputs=outputs, progress=False
    )
    c = r.channels
    theta_c = 2 * np.pi * bench.kinematics()["carrier"] * r.angle  # carrier angle, rad
    x, y = c["disp(T.ring.x)"], c["disp(T.ring.y)"]

    def second(u):
        return np.gradient(np.gradient(u, r.t), r.t)

    ax = second(np.cos(theta_c) * x - np.sin(theta_c) * y)
    ay = second(np.sin(theta_c) * x + np.cos(theta_c) * y)
    phi, torsion = np.radians(30.0), bench.params()["T.r_base_ring"] * c["acc(T.ring.rot_z)"]
    want = {
        "T.ring.tangential@30": -np.sin(phi) * ax + np.cos(phi) * ay + torsion,
        "T.ring.radial@30": np.cos(phi) * ax + np.sin(phi) * ay,
    }
    # Reading the carrier-frame accelerations as if they were the housing's (no Coriolis, centripetal, Euler terms).
    rel = phi - theta_c
    naive = {
        "T.ring.tangential@30": -np.sin(rel) * c["acc(T.ring.x)"] + np.cos(rel) * c["acc(T.ring.y)"] + torsion,
        "T.ring.radial@30": np.cos(rel) * c["acc(T.ring.x)"] + np.sin(rel) * c["acc(T.ring.y)"],
    }
    sos = butter(4, 200.0, fs=r.fs, output="sos")

    def low(u):
        return sosfiltfilt(sos, u)[2000:-2000]

    def relative_rms(u, ref):
        return np.sqrt(np.mean(u**2)) / np.sqrt(np.mean(ref**2))

    for name in want:
        got = low(c[name])
        assert relative_rms(low(want[name]) - got, got) < 5e-3, name
        assert relative_rms(low(naive[name]) - got, got) > 1e-2, name


def test_simulate_many_runs_in_input_order_and_matches_single_runs(bench):
    kw = dict(
        rpm=(0.0, 1000.0), duration=0.1, outputs=["T.ring.tangential", "mesh_force"], progress=False, noise=0.01, seed=7
    )
    many = gearoma.simulate_many([400.0, bench, 800.0], **kw)
    assert [r.metadata["load"] for r in many] == [400.0, 200.0, 800.0]
    single = gearoma.simulate_runup(bench, **kw)
    # Run 1 of the batch has the noise of child 1 of the seed; the signal itself is the single run's.
    clean = gearoma.simulate_many([400.0, bench], **dict(kw, noise=None))
    np.testing.assert_array_equal(clean[1].mesh_force, single.mesh_force)
    alone = gearoma.simulate_many([400.0], **kw)[0]
    np.testing.assert_array_equal(many[0].channels["T.ring.tangential"], alone.channels["T.ring.tangential"])
    # Mesh forces scale with the load (linear model, Table 4 stiffness nearly constant).
    assert np.mean(many[2].mesh_force) / np.mean(many[0].mesh_force) == pytest.approx(2.0, rel=1e-3)
    # Thread count does not change a bit.
    gearoma.set_num_threads(1)
    try:
        one = gearoma.simulate_many([400.0, 800.0], **dict(kw, noise=None))
    finally:
        gearoma.set_num_threads(0)
    two = gearoma.simulate_many([400.0, 800.0], **dict(kw, noise=None))
    for a, b in zip(one, two):
        np.testing.assert_array_equal(a.mesh_force, b.mesh_force)


BAD = [
    (
        dict(fs=4_000.0, fs_out=1_000.0),
        ValueError,
        r"fs: 4000 Hz cannot resolve the mesh frequency 214\.0 Hz .* minimum is fs = 4280 Hz",
    ),
    (dict(outputs=["T.ring.tangental"]), ValueError, "outputs: unknown output"),
    (dict(outputs=["acc(T.moon.x)"]), ValueError, "outputs: the bench has no DOF"),
    (dict(outputs=["T.ring.tangential@north"]), ValueError, "outputs:"),
    (dict(outputs="T.ring.tangential"), TypeError, "outputs:"),
    (dict(noise={"R.ring.radial": 1.0}), ValueError, "noise:"),  # not among the outputs
    (dict(rpm=None, speed=(np.array([0.0, 1.0, 0.5]), np.array([0.0, 1.0, 2.0]))), ValueError, "speed:"),
    (dict(rpm=(0.0, -1.0)), ValueError, "rpm:"),
    (dict(duration=0.0), ValueError, "duration:"),
]


@pytest.mark.parametrize("bad,exc,match", BAD)
def test_bad_input_raises_naming_the_argument(bench, bad, exc, match):
    kw = dict(rpm=(0.0, 1000.0), duration=0.05, progress=False)
    kw.update(bad)
    with pytest.raises(exc, match=rf"^{match}"):
        gearoma.simulate_runup(bench, **kw)


def test_benches_or_loads_are_checked():
    with pytest.raises(TypeError, match="^benches"):
        gearoma.simulate_many(["paper"], duration=0.01, progress=False)
    with pytest.raises(ValueError, match="^benches_or_loads"):
        gearoma.simulate_many([], duration=0.01, progress=False)


def test_the_simulated_tacho_reads_back_to_the_true_speed_and_angle(bench):
    # The analogue pulse train, with noise, through the order-tracking front end (ShaftAngle.from_tacho).
    r = gearoma.simulate_runup(
        bench,
        rpm=(100.0, 1000.0),
        duration=2.0,
        tacho_ppr=4,
        tacho_noise=0.05,
        seed=1,
        outputs=["T.ring.tangential"],
        progress=False,
    )
    shaft = gearoma.ShaftAngle.from_tacho(r.tacho, r.fs, ppr=4)
    inside = (r.t > 0.2) & (r.t < 1.8)
    np.testing.assert_allclose(shaft.rpm(r.t[inside]), r.rpm[inside], rtol=1e-2)
    # The reconstructed angle starts at the first detected pulse: equal to the truth up to a constant.
    drift = shaft.angle(r.pulse_times[5:-5]) - r.pulse_angles[5:-5]
    assert np.ptp(drift) < 1e-3
