"""The model's matrices, energies, orders, mesh stiffness and Python API against independent computations, and its
argument errors."""

import numpy as np
import pytest
import scipy.linalg as sl

import gearoma


@pytest.fixture(scope="module")
def bench():
    return gearoma.Bench.paper(200.0)


@pytest.fixture(scope="module")
def modes(bench):
    return bench.modes()


def test_matrices_are_symmetric_positive_definite_with_the_low_rank_mesh_part(bench):
    M, K, C = bench.matrices()
    V, kbar = bench.mesh_vectors(), bench.mean_mesh_stiffness()
    assert M.shape == K.shape == C.shape == (72, 72) and V.shape == (72, 12)
    assert np.array_equal(M, np.diag(np.diag(M))) and np.all(np.diag(M) > 0)
    assert np.array_equal(K, K.T) and np.array_equal(bench.k_fixed(), bench.k_fixed().T)
    np.testing.assert_allclose(K, bench.k_fixed() + V @ np.diag(kbar) @ V.T, rtol=0, atol=1e-14 * np.abs(K).max())
    alpha, beta = bench.rayleigh
    np.testing.assert_allclose(C, alpha * M + beta * K, rtol=1e-15, atol=1e-15 * np.abs(C).max())
    # With the 1e-3 N·m/rad placeholders K is positive definite, its lowest eigenvalue being the rigid mode.
    lam = sl.eigh(K, M, eigvals_only=True)
    assert lam[0] > 0 and np.sqrt(lam[1]) / (2 * np.pi) > 50


def test_placeholders_off_leave_exactly_one_null_vector(bench):
    zero = {
        n: 0.0 for n in ["R.sun.k_rot_z", "R.carrier.k_rot_z", "R.ring.k_rot_z", "T.sun.k_rot_z", "T.carrier.k_rot_z"]
    }
    M, K, _ = bench.with_params(zero).matrices()
    lam = sl.eigh(K, M, eigvals_only=True)
    # Round-off of the generalized problem is ~1e-16 of its largest eigenvalue (3e13 rad²/s²).
    assert abs(lam[0]) < 1e-12 * lam[-1] and lam[1] > 1e5


def test_frequencies_agree_with_scipy_eigh_on_the_same_matrices(bench, modes):
    M, K, _ = bench.matrices()
    ref = np.sqrt(sl.eigh(K, M, eigvals_only=True)) / (2 * np.pi)
    np.testing.assert_allclose(modes.freq_hz, ref[1:], rtol=1e-7)
    # Shapes are mass-normalised eigenvectors.
    phi = modes.shapes
    np.testing.assert_allclose(phi.T @ M @ phi, np.eye(phi.shape[1]), atol=1e-9)
    omega2 = (2 * np.pi * modes.freq_hz) ** 2
    np.testing.assert_allclose(phi.T @ K @ phi, np.diag(omega2), rtol=0, atol=1e-9 * omega2.max())


def test_energy_shares_sum_to_one_and_predict_frequency_sensitivity(bench, modes):
    np.testing.assert_allclose(modes.strain_energy.sum(axis=0), 1.0, rtol=1e-12)
    np.testing.assert_allclose(modes.kinetic_energy.sum(axis=0), 1.0, rtol=1e-12)
    # d ln f / d ln k_e = SE_e / 2: scale the test ring's radial bearing and compare the frequency change of each
    # simple mode (multiplets would need the subspace) with its strain-energy share of that bearing group.
    eps = 1e-4
    p = bench.params()
    stiffer = bench.with_params(
        {
            "T.ring.k_x": p["T.ring.k_x"] * (1 + eps),
            "T.ring.k_y": p["T.ring.k_y"] * (1 + eps),
            "T.ring.k_z": p["T.ring.k_z"] * (1 + eps),
            "T.ring.k_rot_x": p["T.ring.k_rot_x"] * (1 + eps),
            "T.ring.k_rot_y": p["T.ring.k_rot_y"] * (1 + eps),
            "T.ring.k_rot_z": p["T.ring.k_rot_z"] * (1 + eps),
        }
    )
    f1 = stiffer.modes().freq_hz
    share = modes.strain_energy[modes.strain_energy_names.index("T.bearing.ring")]
    simple = modes.multiplicity == 1
    predicted = share[simple] / 2 * eps
    np.testing.assert_allclose(np.log(f1[simple] / modes.freq_hz[simple]), predicted, atol=2e-3 * eps)


def test_spec_section9_trends_below_1100_hz(bench, modes):
    # docs/model.md §9.2: halving every mesh stiffness lowers the modes below 1.1 kHz by at most 2 %.
    p = bench.params()
    half = bench.with_params({f"{s}.k_mesh_{g}": p[f"{s}.k_mesh_{g}"] / 2 for s in "RT" for g in ("sun", "ring")})
    low = modes.freq_hz < 1100
    change = half.modes().freq_hz[low] / modes.freq_hz[low] - 1
    assert np.all(change <= 1e-12) and change.min() > -0.02
    # §9.1: the loop mode falls nearly as I_rR^(-1/2) with the reaction-ring inertia of Table 4 (by about a third;
    # the few per cent of its kinetic energy outside the ring make it fall 1.3 % less).
    heavy = gearoma.Bench.paper(800.0)
    ratio = np.sqrt(p["R.ring.inertia"] / heavy.params()["R.ring.inertia"])
    assert heavy.modes().freq_hz[0] / modes.freq_hz[0] == pytest.approx(ratio, rel=0.02)


def test_planar_stage_modes_are_the_in_plane_family_of_the_3d_stage():
    stage = gearoma.Stage.lin_parker_1999(4)
    flat, full = stage.modes(planar=True), stage.modes()
    inplane = full.freq_hz[full.in_plane]
    np.testing.assert_allclose(flat.freq_hz, inplane, rtol=1e-12)
    assert flat.shapes.shape == (3 * 7, 21 - 1) and len(stage.dof_labels(planar=True)) == 21
    assert set(full.kind[~full.in_plane]) <= {"axial", "tilting", "planet"}


def test_params_round_trip_and_overrides(bench):
    p = bench.params()
    assert p["R.z_sun"] == 16 and p["input_member"] == "sun" and p["T.flank"] == -1
    assert p["T.ring.k_rot_z"] == 8e10 and p["R.ring.k_rot_z"] == 1e-3
    again = bench.with_params(p)
    assert again.params() == p
    carrier = gearoma.Bench.paper(200.0, input_member="carrier", **{"T.planet.k_rot_x": 5e9})
    assert carrier.params()["T.planet.k_rot_x"] == 5e9
    assert carrier.gear_mesh_order() == pytest.approx(65.0, rel=1e-12)
    assert bench.gear_mesh_order() == pytest.approx(16 * 65 / 81, rel=1e-12)
    assert bench.gear_mesh_order("carrier") == pytest.approx(65.0, rel=1e-12)


def test_table4_is_interpolated_in_load():
    a, b, mid = (gearoma.Bench.paper(x).params() for x in (200.0, 400.0, 300.0))
    for name in ["R.k_mesh_sun", "T.k_mesh_ring", "R.ring.mass", "R.ring.inertia"]:
        assert mid[name] == pytest.approx((a[name] + b[name]) / 2, rel=1e-12)
    assert a["R.ring.mass"] == 38.1 and b["R.k_mesh_ring"] == 6.07e8
    assert gearoma.Bench.paper(100.0, extrapolate=True).params()["R.ring.mass"] == pytest.approx(33.1)


def test_orders_follow_the_kinematics(bench):
    k = bench.kinematics()
    o = bench.orders()
    assert k["ring"] == 0 and k["carrier"] == pytest.approx(16 / 81)
    # Mesh cycles counted from the sun, the ring and the planet agree (rolling without slip).
    assert 16 * (k["sun"] - k["carrier"]) == pytest.approx(k["mesh"])
    assert 65 * (k["carrier"] - k["ring"]) == pytest.approx(k["mesh"])
    assert 24 * (k["carrier"] - k["planet"]) == pytest.approx(k["mesh"])
    assert o["gmf"] == pytest.approx(12.840, abs=5e-4) and o["5gmf"] == pytest.approx(64.198, abs=5e-4)
    assert o["5gmf-carrier"] == pytest.approx(64.000, abs=5e-4) and o["planet_pass"] == pytest.approx(3 * 16 / 81)
    oc = bench.orders("carrier")
    assert oc["gmf"] == pytest.approx(65.0) and oc["carrier"] == pytest.approx(1.0)


def rectangle(x, d):
    return (np.mod(x, 1.0) < d).astype(float)


def test_mesh_stiffness_rectangle_levels_phasing_and_mean(bench):
    p = bench.params()
    phi = np.arange(3 * 600) / 600.0  # 3 mesh cycles, 600 points per cycle
    k = bench.mesh_stiffness(phi)
    assert k.shape == (12, phi.size)
    np.testing.assert_allclose(k.mean(axis=1), bench.mean_mesh_stiffness(), rtol=2e-3)
    # Independent rebuild of the wave of each mesh (docs/model.md §6.3–6.4).
    r = p["stiffness_ratio"]
    for j, label in enumerate(bench.mesh_labels):
        s, rest = label.split(".")
        gear, planet = rest.split("-planet")
        n = int(planet) - 1
        eps = p[f"{s}.contact_ratio_{gear}"]
        d = eps - np.floor(eps)
        kbar = p[f"{s}.k_mesh_{gear}"]
        k_lo = kbar / (1 + d * (r - 1))
        if gear == "sun":
            gamma = p[f"{s}.z_sun"] * n / 3
        else:
            gamma = -p[f"{s}.z_ring"] * n / 3 + p["gamma_rs"]
        x = phi - gamma + p[f"{s}.pitch_offset_{gear}"] + p[f"{s}.mesh_clocking"]
        want = k_lo * (1 + (r - 1) * rectangle(x, d))
        np.testing.assert_allclose(k[j], want, rtol=1e-12, err_msg=label)
    np.testing.assert_allclose(bench.mesh_stiffness_min(), k.min(axis=1), rtol=1e-12)


@pytest.mark.parametrize("wave", ["rectangular", "trapezoid"])
def test_step_centred_average_is_the_mean_of_the_point_wave(bench, wave):
    b = bench.with_params(mesh_wave=wave)
    width = 0.013
    centres = np.array([0.004, 0.31, 0.555, 7.91, 1234.567])
    avg = b.mesh_stiffness(centres, width=width)
    fine = np.linspace(-0.5, 0.5, 40_001)[:, None] * width  # trapezoidal rule on a dense grid
    for i, c in enumerate(centres):
        samples = b.mesh_stiffness(c + fine[:, 0])
        ref = np.trapezoid(samples, dx=width / 40_000, axis=1) / width
        np.testing.assert_allclose(avg[:, i], ref, rtol=5e-5)
    assert np.all(avg >= b.mesh_stiffness_min()[:, None])


def test_modes_table_has_one_row_per_multiplet_and_plots(modes):
    import matplotlib

    matplotlib.use("Agg")
    text = modes.table(max_hz=1200)
    rows = text.splitlines()[2:]
    below = [g for g in modes.multiplets() if modes.freq_hz[g[0]] < 1200]
    assert len(rows) == len(below) == 8
    first = rows[0].split()
    assert float(first[0]) == pytest.approx(modes.freq_hz[0], abs=0.01) and first[1] == "rotational"
    assert "R.ring" in rows[0]  # the loop mode moves the reaction ring
    ax = modes.plot()
    assert len(ax.collections) == sum(len(set(modes.kind[g])) for g in modes.multiplets())
    assert "Modes(71 elastic" in repr(modes)
    ax = gearoma.Bench.paper(200.0).static().plot()
    assert len(ax.patches) == 12


BAD_BENCH = [
    (dict(load=100.0), ValueError, "load"),
    (dict(load=float("nan")), ValueError, "load"),
    (dict(load="200"), TypeError, "load"),
    (dict(geometry="nominal"), ValueError, "geometry"),
    (dict(extrapolate=1), TypeError, "extrapolate"),
    ({"R.sun.mass": -0.48}, ValueError, r"R\.sun\.mass"),
    ({"T.planet.mass": float("nan")}, ValueError, r"T\.planet\.mass"),
    ({"T.ring.k_x": -1.0}, ValueError, r"T\.ring\.k_x"),
    ({"R.k_mesh_sun": 0.0}, ValueError, r"R\.k_mesh_sun"),
    ({"R.n_planets": 0}, ValueError, r"R\.n_planets"),
    ({"R.n_planets": 4}, ValueError, r"R\.n_planets"),  # (16 + 65)/4 is not an integer
    ({"R.n_planets": 3.0}, ValueError, r"R\.n_planets"),
    ({"T.z_sun": 17}, ValueError, r"T\.n_planets|T\.z_sun"),
    ({"R.pressure_angle_sun": 0.0}, ValueError, r"R\.pressure_angle_sun"),
    ({"R.pressure_angle_ring": np.pi / 2}, ValueError, r"R\.pressure_angle_ring"),
    ({"T.flank": 0}, ValueError, r"T\.flank"),
    ({"R.contact_ratio_sun": 0.8}, ValueError, r"R\.contact_ratio_sun"),
    ({"mesh_wave": "sine"}, ValueError, "mesh_wave"),
    ({"input_member": "ring"}, ValueError, "input_member"),
    ({"ramp_width": 1.5}, ValueError, "ramp_width"),
    ({"stiffness_ratio": 0.5}, ValueError, "stiffness_ratio"),
    ({"sun_shaft.k_torsion": -3.73e4}, ValueError, r"sun_shaft\.k_torsion"),
    ({"R.sun.k_xx": 1.0}, ValueError, r"R\.sun\.k_xx"),
    ({"R.sun.mass": True}, TypeError, r"R\.sun\.mass"),
    ({"R.sun.mass": "heavy"}, ValueError, r"R\.sun\.mass"),
]


@pytest.mark.parametrize("kwargs,exc,name", BAD_BENCH)
def test_bad_bench_input_raises_naming_the_parameter(kwargs, exc, name):
    kwargs = dict(kwargs)
    load = kwargs.pop("load", 200.0)
    with pytest.raises(exc, match=rf"^({name}):"):
        gearoma.Bench.paper(load, **kwargs)


BAD_STAGE = [
    ({"n_planets": 0}, "n_planets"),
    ({"z_sun": 17}, "n_planets"),  # (17 + 65)/3 is not an integer: no equal spacing
    ({"pressure_angle_sun": -0.1}, "pressure_angle_sun"),
    ({"planet.inertia": float("nan")}, r"planet\.inertia"),
    ({"carrier.k_rot_z": -1.0}, r"carrier\.k_rot_z"),
    ({"mesh_stiffness": 1e8}, "mesh_stiffness"),
]


@pytest.mark.parametrize("kwargs,name", BAD_STAGE)
def test_bad_stage_input_raises_naming_the_parameter(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name}:"):
        gearoma.Stage(**kwargs)


def test_other_bad_arguments(bench):
    with pytest.raises(ValueError, match="^stage:"):
        gearoma.Stage.paper("X")
    with pytest.raises(ValueError, match="^n_planets:"):
        gearoma.Stage.lin_parker_1999(0)
    with pytest.raises(ValueError, match="^reference:"):
        bench.gear_mesh_order("ring")
    with pytest.raises(ValueError, match="^label:"):
        bench.dof_index("T.ring.theta_z")
    with pytest.raises(ValueError, match="^multiplicity_tol:"):
        bench.modes(multiplicity_tol=-1.0)
    with pytest.raises(ValueError, match="^phi:"):
        bench.mesh_stiffness([0.0, np.nan])
    with pytest.raises(ValueError, match="^width:"):
        bench.mesh_stiffness([0.0], width=-0.1)
