"""gearoma.calibrate against synthetic truth (docs/calibration.md): recovery of known factors from the nominal
start, a Monte-Carlo check of the reported σ, the result object, and the errors of bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import gearoma
from gearoma import Bench, Calibration, calibrate

LOADS = (200.0, 400.0, 600.0, 800.0)
GROUPS = {
    "ring_radial": ["R.ring.k_x", "R.ring.k_y", "T.ring.k_x", "T.ring.k_y"],
    "axial": ["R.ring.k_z", "T.ring.k_z"],
    "planets": ["R.planet.k_x", "R.planet.k_y", "T.planet.k_x", "T.planet.k_y"],
    "shafts": ["sun_shaft.k_torsion", "carrier_shaft.k_torsion"],
    "carrier_mass": ["R.carrier.mass", "T.carrier.mass"],
}
#: Accelerometer-like sensors: the translations of every body.
SENSORS = [d for d in Bench.paper(200.0).dof_labels if d.endswith((".x", ".y", ".z"))]


def truth_bench(load: float, truth: dict, groups=GROUPS, **options) -> Bench:
    base = Bench.paper(load, **options)
    p = base.params()
    return base.with_params({n: p[n] * truth[g] for g, names in groups.items() for n in names})


def synthetic(truth: dict, n_modes: int, loads=LOADS, shapes=False, groups=GROUPS) -> dict:
    """The lowest `n_modes` multiplets of the truth bench at each load (frequencies, and shapes at SENSORS)."""
    out = {}
    for load in loads:
        m = truth_bench(load, truth, groups).modes()
        mults = m.multiplets()[:n_modes]
        f = m.multiplet_freq_hz()[:n_modes]
        if shapes:
            rows = [m.dof_labels.index(d) for d in SENSORS]
            out[load] = {"freq_hz": f, "shapes": np.array([m.shapes[rows, g[0]] for g in mults]).T, "dofs": SENSORS}
        else:
            out[load] = f
    return out


@pytest.mark.parametrize("draw", range(3))
def test_known_factors_are_recovered_from_the_nominal_start_with_mac_pairing(draw):
    # Factors ×0.3…×3 on five groups, drawn log-uniformly; 12 multiplets per load with their shapes at the
    # translational DOFs. Modes change order on the way (see docs/calibration.md §5 for how often 'order' stalls).
    rng = np.random.default_rng(1)
    truths = [{g: float(np.exp(rng.uniform(np.log(0.3), np.log(3)))) for g in GROUPS} for _ in range(3)]
    truth = truths[draw]
    cal = calibrate(synthetic(truth, 12, shapes=True), GROUPS, pairing="mac", progress=False)
    for g, v in truth.items():
        assert cal.factors[g] == pytest.approx(v, rel=0.01), g
    assert cal.options["status"] in ("gtol", "ftol", "xtol")


ORDERED_GROUPS = {
    "shafts": ["sun_shaft.k_torsion", "carrier_shaft.k_torsion"],
    "reaction_axial": ["R.ring.k_z"],
    "test_axial": ["T.ring.k_z"],
    "ring_radial": ["R.ring.k_x", "R.ring.k_y", "T.ring.k_x", "T.ring.k_y"],
}
#: ×0.3 … ×3 that keep the nominal order of the five lowest multiplets (loop, two ring-axial, two ring-radial) all
#: the way from the nominal bench (the path in ln factors crosses no two of them).
ORDERED_TRUTH = {"shafts": 0.3, "reaction_axial": 2.0, "test_axial": 3.0, "ring_radial": 0.6}


#: Every multiplet of the truth in this band is a target (the 'order' rule expects a complete spectrum).
BAND = (10.0, 640.0)


def _ordered_targets(truth, loads=LOADS):
    out = {}
    for load in loads:
        m = truth_bench(load, truth, ORDERED_GROUPS).modes()
        f = m.multiplet_freq_hz(BAND[1])
        out[load] = f[f >= BAND[0]]
        assert out[load].size == 5
    return out


@pytest.mark.parametrize("method", ["trf", "lm"])
def test_order_pairing_recovers_factors_that_keep_the_mode_order(method):
    cal = calibrate(_ordered_targets(ORDERED_TRUTH), ORDERED_GROUPS, method=method, band=BAND, progress=False)
    for g, v in ORDERED_TRUTH.items():
        assert cal.factors[g] == pytest.approx(v, rel=0.01), g
    assert all(fit.within(1e-6) == 5 and not fit.unused_hz for fit in cal.fits)


def test_reported_standard_deviations_cover_the_errors_of_noisy_targets():
    # 0.5 % Gaussian noise on the targets, 50 draws: each factor's error within its reported 2σ (σ estimated from
    # the residuals) in at least 90 % of the draws.
    clean = _ordered_targets(ORDERED_TRUTH)
    rng = np.random.default_rng(7)
    inside = dict.fromkeys(ORDERED_GROUPS, 0)
    draws = 50
    for _ in range(draws):
        noisy = {load: f * np.exp(0.005 * rng.standard_normal(f.size)) for load, f in clean.items()}
        cal = calibrate(noisy, ORDERED_GROUPS, band=BAND, progress=False)
        for g, v in ORDERED_TRUTH.items():
            inside[g] += abs(cal.factors[g] - v) <= 2 * cal.std[g]
    assert cal.sigma_estimated and cal.sigma == pytest.approx(0.005, rel=0.5)
    for g, n in inside.items():
        assert n >= 0.9 * draws, f"{g}: {n}/{draws}"


def test_the_result_object_round_trips_and_rebuilds_the_calibrated_bench(tmp_path):
    targets = _ordered_targets(ORDERED_TRUTH, loads=(200.0, 800.0))
    targets = {load: {"freq_hz": f, "damping": np.full(f.size, 0.02 + 1e-5 * load)} for load, f in targets.items()}
    cal = calibrate(targets, ORDERED_GROUPS, band=BAND, prior={"shafts": (0.5, 2.0)}, progress=False)
    # The calibrated bench has the fitted modes and the fitted damping law.
    for fit in cal.fits:
        b = cal.bench(fit.load)
        m = b.modes()
        f = m.multiplet_freq_hz()[:5]
        np.testing.assert_allclose(f, fit.after_hz, rtol=1e-12)
        assert b.damping_model[1] == pytest.approx([0.02 + 1e-5 * fit.load])
    assert cal.damping_law == pytest.approx((0.02, 1e-5))
    path = tmp_path / "cal.json"
    cal.to_json(path)
    back = Calibration.from_json(path)
    assert back.factors == cal.factors and back.std == cal.std and back.fits == cal.fits
    np.testing.assert_array_equal(back.covariance, cal.covariance)
    assert back.table() == cal.table()
    assert json.loads(cal.to_json())["format"] == "gearoma.calibration/1"
    # Bench.paper(calibration=...) is the same bench.
    np.testing.assert_array_equal(
        Bench.paper(800.0, calibration=path).modes().freq_hz, cal.bench(800.0).modes().freq_hz
    )
    ax = cal.plot()
    assert len(ax.collections) == 2 * len(cal.fits)  # before and after per load
    import matplotlib.pyplot as plt

    plt.close(ax.figure)


def test_ring_masses_and_supports_are_only_determined_as_a_ratio():
    # Scaling a ring's mass and its support stiffness together leaves its own modes unchanged: with both as groups
    # the data determine the ratio well and the product poorly (a large condition number, a poorly determined
    # direction along mass + support).
    groups = {
        "ring_mass": ["R.ring.mass", "T.ring.mass"],
        "ring_support": ["R.ring.k_x", "R.ring.k_y", "R.ring.k_z", "T.ring.k_x", "T.ring.k_y", "T.ring.k_z"],
        "shafts": ["sun_shaft.k_torsion", "carrier_shaft.k_torsion"],
    }
    truth = {"ring_mass": 1.0, "ring_support": 1.0, "shafts": 1.0}
    targets = synthetic(truth, 7, groups=groups)
    cal = calibrate(targets, groups, sigma=0.005, band={load: (1.0, 1.05 * max(f)) for load, f in targets.items()},
                    progress=False)  # fmt: skip
    assert cal.condition_number > 20
    worst = cal.directions[-1]
    assert abs(worst.weights["ring_mass"]) > 0.5 and np.sign(worst.weights["ring_mass"]) == np.sign(
        worst.weights["ring_support"]
    )
    assert worst in cal.poorly_determined(threshold=worst.std / 2)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"parameters": {"rings": ["R.ring.kx"]}}, ValueError, r"did you mean 'R\.ring\.k_x'"),
        ({"targets": {}}, ValueError, "^targets: empty"),
        ({"targets": {200.0: [80.0, -3.0]}}, ValueError, "^targets: frequencies must be > 0"),
        ({"targets": {200.0: [300.0, 80.0]}}, ValueError, "strictly increasing"),
        ({"bounds": (2.0, 5.0)}, ValueError, "^bounds: .* excludes the nominal factor 1"),
        ({"bounds": (0.5, 2.0), "method": "lm"}, ValueError, "^bounds: method 'lm' is unbounded"),
        ({"pairing": "mac"}, ValueError, "^pairing: 'mac' needs target shapes"),
        ({"pairing": "closest"}, ValueError, "^pairing: unknown value"),
        ({"targets": {200.0: list(np.linspace(80.0, 200.0, 60))}}, ValueError, "^targets: at 200 N·m: pairing"),
        ({"band": (100.0, 50.0)}, ValueError, "^band"),
        ({"prior": {"nope": 0.1}}, ValueError, "^prior: unknown group"),
        ({"parameters": {"mesh_wave": ["mesh_wave"]}}, ValueError, "^mesh_wave: is not a real parameter"),
        ({"parameters": {"g": ["R.planet.k_rot_z"]}}, ValueError, "^R.planet.k_rot_z: is 0"),
        ({"parameters": {"a": ["R.ring.k_x"], "b": ["R.ring.k_x"]}}, ValueError, "two groups"),
        ({"n_starts": 0}, ValueError, "^n_starts"),
    ],
)
def test_bad_input_is_refused_with_a_clear_error(kwargs, error, match):
    args = {"targets": {200.0: [80.0, 260.0]}, "parameters": {"rings": ["R.ring.k_z"]}, "progress": False}
    args.update(kwargs)
    targets, parameters = args.pop("targets"), args.pop("parameters")
    with pytest.raises(error, match=match):
        calibrate(targets, parameters, **args)


def test_multiple_starts_are_deterministic_and_keep_the_best():
    targets = _ordered_targets(ORDERED_TRUTH, loads=(200.0, 800.0))
    runs = [
        calibrate(targets, ORDERED_GROUPS, band=BAND, bounds=(0.1, 10.0), n_starts=3, seed=5, progress=False)
        for _ in range(2)
    ]
    assert runs[0].factors == runs[1].factors
    gearoma.set_num_threads(1)
    try:
        one = calibrate(targets, ORDERED_GROUPS, band=BAND, bounds=(0.1, 10.0), n_starts=3, seed=5,
                        progress=False)  # fmt: skip
    finally:
        gearoma.set_num_threads(0)
    assert one.factors == runs[0].factors
    assert math.isfinite(runs[0].options["cost"])


def test_the_table5_preset_is_package_data_and_reproduces_its_recorded_fit():
    # The shipped preset (python/gearoma/data/table5.json) rebuilds, through Bench.paper(calibration="table5"),
    # the benches whose paired modes it recorded; and the one-to-one Table 5 comparison of the study (Python)
    # pairs the same multiplets as the fit's 'order' pairing (Rust).
    from importlib.resources import files

    from gearoma.study import seed
    from gearoma.study.table5 import compare_table5

    assert files("gearoma").joinpath("data", "table5.json").is_file()
    cal = Calibration.load("table5")
    assert cal.options["pairing"] == "order" and cal.loads == seed.LOADS
    assert all(0.1 <= v <= 10.0 for v in cal.factors.values())
    cmp = compare_table5(lambda load: Bench.paper(load, calibration="table5"), family=cal.options["family"])
    for i, fit in enumerate(cal.fits):
        np.testing.assert_array_equal(fit.target_hz, cmp.num[i])
        np.testing.assert_allclose(cmp.model_num[i], fit.after_hz, rtol=1e-9)
        assert cmp.within("num")[i] == fit.within(0.03)
    with pytest.raises(ValueError, match="calibration"):
        Bench.paper(200.0, calibration="table6")
