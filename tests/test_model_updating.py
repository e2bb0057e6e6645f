"""The physics the calibration builds on (docs/model.md §3.6, §5.10, §9.4): Hertzian bearings against the static load
path, modal damping seen in a simulated free decay, and the energy sensitivities against central finite
differences."""

from __future__ import annotations

import numpy as np
import pytest

import gearoma
from gearoma import Bench


def test_planet_bearings_carry_the_vector_sum_of_their_mesh_forces():
    # F = 2 F_mesh cos((α_sp + α_rp)/2): about 1.02 kN at 200 N·m and 4.07 kN at 800 N·m (the 1.1 and
    # 4.3 kN are the scalar sums 2 F_mesh); the central members of the symmetric bench carry none.
    for load in (200.0, 800.0):
        b = Bench.paper(load, bearings="hertz")
        p = b.params()
        f_mesh = b.static().mesh_force[0]
        expect = 2 * f_mesh * np.cos((p["R.pressure_angle_sun"] + p["R.pressure_angle_ring"]) / 2)
        loads = b.bearing_loads()
        planets = [v["force"] for k, v in loads.items() if "planet" in k]
        assert len(planets) == 6
        np.testing.assert_allclose(planets, expect, rtol=1e-6)
        assert expect == pytest.approx({200.0: 1018.0, 800.0: 4072.0}[load], rel=1e-3)
        central = [v["force"] for k, v in loads.items() if "planet" not in k]
        assert max(central) < 1e-6 * expect


def test_hertz_stiffens_the_planet_bearings_as_the_load_rises():
    lin, hz = Bench.paper(800.0), Bench.paper(800.0, bearings="hertz")
    scale = hz.bearing_loads()["T.planet1"]["scale"]
    # Ball bearings (e = 1/3), F_pre = 100 N, F_ref the 200 N·m load: ((4072 + 100)/(1018 + 100))^(1/3).
    assert scale == pytest.approx(((4072.0 + 100) / (1018.0 + 100)) ** (1 / 3), rel=1e-3)
    # K grows by (scale − 1)·K_planet-bearings ≤ (scale − 1)·K, so by the min–max principle each sorted frequency
    # rises, by at most ½ ln(scale); the mode most held by the planet bearings comes close to that bound.
    rise = np.log(np.sort(hz.modes().freq_hz) / np.sort(lin.modes().freq_hz))
    assert rise.min() >= -1e-12
    assert rise.max() <= 0.5 * np.log(scale) + 1e-12
    s = lin.sensitivity({"planets": ["R.planet.k_x", "R.planet.k_y", "T.planet.k_x", "T.planet.k_y"]})
    assert s.values[:, 0].max() > 0.4 and rise.max() > 0.8 * 0.5 * np.log(scale)
    # At the reference torque (200 N·m) the Hertz bench is Table 1's.
    np.testing.assert_array_equal(
        Bench.paper(200.0, bearings="hertz").modes().freq_hz, Bench.paper(200.0).modes().freq_hz
    )


def test_bearing_options_are_checked():
    with pytest.raises(ValueError, match="bearings"):
        Bench.paper(200.0, bearings="rubber")
    with pytest.raises(ValueError, match="^bearing_preload:"):
        Bench.paper(200.0, bearings="hertz", bearing_preload=0.0)
    with pytest.raises(ValueError, match="^zeta"):
        Bench.paper(200.0, zeta=0.02)
    with pytest.raises(ValueError, match="^zeta"):
        Bench.paper(200.0, damping="modal", zeta=[0.02, 1.5])


def _peaks_decay(y: np.ndarray, fs: float) -> tuple[float, float]:
    """(ζ, f_d Hz) of a free decay from its positive peaks: ln(peak) falls as −ζω_n t, the peaks are 1/f_d apart."""
    i = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]) & (y[1:-1] > 0)) + 1
    # Parabolic interpolation of each peak (time and height).
    a, b, c = y[i - 1], y[i], y[i + 1]
    d = 0.5 * (a - c) / (a - 2 * b + c)
    t = (i + d) / fs
    h = b - 0.25 * (a - c) * d
    slope = np.polyfit(t, np.log(h), 1)[0]
    wd = 2 * np.pi / np.mean(np.diff(t))
    return -slope / np.hypot(slope, wd), wd / (2 * np.pi)


def test_a_simulated_free_decay_shows_the_modal_damping_of_each_mode():
    zeta = [0.02, 0.05, 0.035]
    b = Bench.paper(400.0, damping="modal", zeta=zeta)
    assert b.damping_model[0] == "modal"
    m = b.modes()
    np.testing.assert_allclose(b.damping_ratios()[:3], zeta)
    mass, k, c = b.matrices()
    phi = m.shapes[:, :3]
    q0 = phi @ np.array([1e-4, 1e-4, 1e-4])
    n = b.n_dof
    fs = 40_000.0
    run = gearoma.simulate_system(
        mass, c, k, np.zeros((n, 1)), np.zeros(n),
        k_mean=[1.0], contact_ratio=[1.5], offset=[0.0], mesh_order=1.0, rpm=0.0, duration=0.6, fs=fs, fs_out=fs,
        outputs={f"mode{j}": ("displacement", phi[:, j] @ mass) for j in range(3)},
        mesh_forces=False, q0=q0, v0=np.zeros(n), solver="dense", progress=False,
    )  # fmt: skip
    for j in range(3):
        z, fd = _peaks_decay(run.channels[f"mode{j}"], fs)
        assert z == pytest.approx(zeta[j], rel=5e-3), f"mode {j}"
        assert fd == pytest.approx(m.freq_hz[j] * np.sqrt(1 - zeta[j] ** 2), rel=1e-3)


def test_the_seed_damping_law_and_its_use_in_the_study_prediction():
    b = Bench.paper(600.0, damping="modal")
    assert b.damping_model[1] == pytest.approx([0.0236 + 4.985e-5 * 600])
    np.testing.assert_allclose(b.damping_ratios(), gearoma.SEED_DAMPING(600.0))
    from gearoma.study import OrderResponseModel

    np.testing.assert_allclose(OrderResponseModel.of(b).damping(), gearoma.SEED_DAMPING(600.0))
    # A callable law of load.
    law = gearoma.DampingLaw(0.01, 1e-5)
    assert Bench.paper(400.0, damping="modal", zeta=law).damping_model[1] == pytest.approx([0.014])


@pytest.mark.parametrize("bearings", ["linear", "hertz"])
def test_group_sensitivities_match_central_finite_differences(bearings):
    b = Bench.paper(800.0, bearings=bearings)
    groups = {
        "rings": ["R.ring.k_x", "R.ring.k_y", "T.ring.k_x", "T.ring.k_y"],
        "planets": ["R.planet.k_x", "R.planet.k_y", "T.planet.k_x", "T.planet.k_y", "T.planet.k_z"],
        "shafts": ["sun_shaft.k_torsion", "carrier_shaft.k_torsion"],
        "masses": ["R.carrier.mass", "T.carrier.mass", "R.sun.inertia"],
        "law": ["R.planet.hertz_exponent", "bearing_preload"],
    }
    s = b.sensitivity(groups, max_hz=2500)
    p = b.params()
    h = 1e-4
    for g, names in groups.items():
        fd = []
        for sign in (1, -1):
            f = b.with_params({n: p[n] * np.exp(sign * h) for n in names}).modes().freq_hz
            fd.append(np.log(np.sort(f)))
        d = (fd[0] - fd[1]) / (2 * h)
        mult = b.modes().multiplet
        per_multiplet = np.array([d[mult == j].mean() for j in range(len(s.freq_hz))])
        np.testing.assert_allclose(s.values[:, list(groups).index(g)], per_multiplet, atol=1e-4, err_msg=g)
    if bearings == "linear":
        assert np.all(s.values[:, -1] == 0.0)  # the Hertz law's parameters do nothing on linear bearings


def test_sensitivity_refuses_unknown_and_geometric_parameters():
    b = Bench.paper(200.0)
    with pytest.raises(ValueError, match=r"did you mean 'R\.ring\.k_x'"):
        b.sensitivity(["R.ring.kx"])
    with pytest.raises(ValueError, match="geometry"):
        b.sensitivity(["R.r_base_sun"])
