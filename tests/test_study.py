"""The paper study end to end: the closed loop simulate → tacho → order tracking → OBMA → model, the report, the CLI."""

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest

import gearoma
from gearoma.study import OrderResponseModel, StudyConfig, paper_study, seed

slow = pytest.mark.slow


@pytest.fixture(scope="module")
def study(study_loads):
    # The defaults of `make demo` (10 s run-ups at 40 kHz); four loads, or two with GEAROMA_FAST.
    return paper_study(study_loads, progress=False)


@slow
def test_closed_loop_identifies_the_reaction_ring_pair_at_every_load(study):
    """The 10 s study does not identify every required mode (docs/science.md §6: the 900/933 Hz pairs and the
    1076 Hz mode fail); the reaction-ring translational pair (the lowest required one) passes at every load."""
    cfg = study.config
    for r in study.results:
        print(f"\n{r.load:g} N·m")
        for m in r.matches:
            print(
                f"  {m.model_freq_hz:8.1f} Hz {m.kind:>26s}: {m.status}"
                + (f" {100 * m.freq_error:+.2f} %, ζ {100 * m.damping_error:+.1f} %" if m.identified else "")
            )
        assert r.required, f"{r.load} N·m: no model mode qualifies for the closed loop"
        ring = min((m for m in r.required if m.kind == "translational"), key=lambda m: m.model_freq_hz)
        assert ring.identified, f"{r.load} N·m: the ring pair {ring.model_freq_hz:.1f} Hz not identified"
        assert abs(ring.freq_error) <= cfg.freq_tol, (r.load, ring)
        assert abs(ring.damping_error) <= cfg.damping_tol, (r.load, ring)
        assert ring.mac > 0.9, (r.load, ring)


@slow
def test_closed_loop_with_sensor_noise():
    """0.05 m/s² of white noise on every accelerometer (the reaction-ring order functions peak near 0.1 m/s²)."""
    s = paper_study(loads=(400.0,), noise=0.05, seed=1, progress=False)
    ring = min((m for m in s.results[0].required if m.kind == "translational"), key=lambda m: m.model_freq_hz)
    assert ring.identified and abs(ring.freq_error) <= 0.01 and abs(ring.damping_error) <= 0.10, ring


@slow
def test_required_modes_follow_the_model_physics(study):
    """The reaction-ring translational pair (its frequency falls with the Table 4 ring mass) is crossed by the
    4th/5th mesh harmonics, seen by the reaction-ring sensor and clear of neighbours at every load; out-of-plane
    modes are never visible to tangential sensors."""
    previous = math.inf
    for r in study.results:
        ring = [m for m in r.required if m.kind == "translational"]
        assert len(ring) >= 1
        f = min(m.model_freq_hz for m in ring)
        assert f < previous
        previous = f
        for m in r.matches:
            if "out of plane" in m.kind:
                assert not m.required and m.share < 1e-6


@slow
def test_identified_damping_rises_with_load_as_the_rayleigh_fit(study):
    ring = [min(r.required, key=lambda m: m.model_freq_hz) for r in study.results]
    z = [m.identified_damping for m in ring]
    assert all(b > a for a, b in zip(z, z[1:]))


@slow
def test_prediction_matches_the_simulated_order_functions():
    """First-order parametric theory vs the full chain (Newmark, tacho, COT) at a small stiffness modulation,
    where second-order terms vanish. The order function is phase-referenced to the tacho and the prediction to
    the mesh cycle, so they agree up to one complex factor c per order: |c| = 1 within 10 % and the residual
    ‖sim − c·pred‖ within 10 % of ‖sim‖ in 300–1000 Hz."""
    s = paper_study(loads=(400.0,), progress=False, bench_overrides={"stiffness_ratio": 1.05})
    r = s.results[0]
    pred = OrderResponseModel.of(r.bench, r.modes)
    checked = 0
    for p, fo in zip(r.orders, r.obma_inputs):
        if p.harmonic not in (4, 5):
            continue
        for i, sensor in enumerate(fo.channels):
            band = (fo.freq_hz > 300) & (fo.freq_hz < 1000)
            model = pred.response(p.harmonic, sensor, p.sideband, fo.freq_hz[band])[0]
            sim = fo.values[i, band]
            c = np.vdot(model, sim) / np.vdot(model, model)
            residual = np.linalg.norm(sim - c * model) / np.linalg.norm(sim)
            assert abs(abs(c) - 1) < 0.10 and residual < 0.10, (p.label, sensor, abs(c), residual)
            checked += 1
    assert checked >= 4


@slow
def test_analyze_on_the_run_as_a_recording_gives_the_study_bit_for_bit(study):
    """paper_study and analyze share one chain: each run-up as a recording (run.to_recording()), analysed with the
    study's settings for its bench, gives the study's orders, OBMA inputs and identified modes bit for bit."""
    for r in study.results:
        a = gearoma.analyze(r.runup.to_recording(), study.config.analysis_for(r.bench))
        assert a.settings == r.analysis.settings and a.settings.candidates
        assert a.orders == r.orders and len(a.obma_inputs) == len(r.obma_inputs) >= 2
        for mine, theirs in zip(a.obma_inputs, r.obma_inputs):
            assert mine.channels == theirs.channels
            np.testing.assert_array_equal(mine.freq_hz, theirs.freq_hz)
            np.testing.assert_array_equal(mine.values, theirs.values)
        assert len(a.modes) == len(r.identified) > 0
        for name in ("freq_hz", "damping", "shapes", "participation"):
            np.testing.assert_array_equal(getattr(a.modes, name), getattr(r.identified, name))


def test_moved_settings_and_modules_keep_working_with_a_deprecation_warning():
    cfg = StudyConfig(method="tvdft", tacho_ppr=2, extra_orders=(64.4,), band=(200.0, 900.0))
    a = cfg.analysis
    assert (a.method, a.ppr, a.orders, a.band) == ("tvdft", 2, (64.4,), (200.0, 900.0)) and cfg.tacho_ppr == 2
    assert a.frame == "carrier"  # the study's defaults stay for what was not given
    with pytest.warns(DeprecationWarning, match=r"StudyConfig\.analysis\.band"):
        assert cfg.band == (200.0, 900.0)
    with pytest.warns(DeprecationWarning, match=r"StudyConfig\.analysis\.orders"):
        assert cfg.extra_orders == (64.4,)
    assert dataclasses.replace(cfg, noise=0.1).analysis == a
    with pytest.warns(DeprecationWarning, match=r"gearoma\.study\.OrderResponseModel"):
        from gearoma.prediction import OrderResponseModel as Old
    assert Old is OrderResponseModel
    with pytest.raises(TypeError, match="^bogus: not a setting"):
        StudyConfig(bogus=1)
    with pytest.raises(TypeError, match="^analysis:"):
        StudyConfig(analysis={"method": "cot"})


@slow
def test_tables_and_the_seed_comparison(study):
    text = study.table()
    for load in study.loads:
        assert f"{load:g} N·m model Hz" in text
    paper = study.paper_table()
    # One to one per load (gearoma.study.table5): counts within 3 % of Num and Exp, then the identified modes.
    assert paper.count(" within 3 %: ") == len(study.loads)
    for load in study.loads:
        assert f"== {load:g} N·m" in paper and f"identified at {load:g} N·m" in paper
        assert f"/{np.sum(~np.isnan(seed.table5(load)[:, 0]))} Num, " in paper
    # Seed oracle: Table 5's mean damping is what docs/model.md §3.5 fits Rayleigh to.
    assert [round(100 * seed.mean_damping(L), 2) for L in seed.LOADS] == [3.36, 4.38, 5.29, 6.38]


@slow
def test_table_to_csv_round_trip(study, tmp_path):
    import csv

    with open(study.to_csv(tmp_path / "modes.csv")) as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == sum(len(r.matches) for r in study.results)
    flat = [(r.load, m) for r in study.results for m in r.matches]
    for row, (load, m) in zip(rows, flat):
        assert float(row["load_Nm"]) == load and float(row["model_hz"]) == m.model_freq_hz
        assert row["required"] == str(m.required)
        if m.identified:
            assert float(row["identified_hz"]) == m.identified_freq_hz
            assert float(row["damping_error"]) == pytest.approx(m.damping_error, rel=1e-15)
        else:
            assert math.isnan(float(row["identified_hz"]))


@slow
def test_report_writes_markdown_html_and_every_figure(study, tmp_path):
    md = study.report(tmp_path)
    text = md.read_text()
    html = md.with_suffix(".html").read_text()
    figures = sorted((tmp_path / "figures").glob("*.png"))
    names = {f.stem for f in figures}
    for stem in ("fig05_speed", "fig06_mesh_stiffness", "fig09_spectrograms", "fig11_order_maps", "fig14_load_trends"):
        assert stem in names
    assert sum(n.startswith("stabilization_") for n in names) == len(study.loads)
    assert all(f.stat().st_size > 10_000 for f in figures)
    for f in figures:
        assert f"figures/{f.name}" in text and f"figures/{f.name}" in html
    assert gearoma.__version__ in text and "Comparison with the seed's published Table 5" in text
    assert (tmp_path / "modes.csv").is_file()
    # The headline counts what it claims; the seed's 64.4 is discussed; no level reads like −6005 dB.
    req = sum(len(r.required) for r in study.results)
    assert f" of {req} required modes identified within " in text
    assert "The seed's order 64.4 (5·GMF + c)" in text
    # The closed-loop table: one row per load and model mode of Study.closed_loop(), the summary counts above it,
    # and the headline's count their sum.
    from gearoma.study.closed_loop import TABLE_HEADER, closed_loop_cells

    assert "| " + " | ".join(TABLE_HEADER) + " |" in text
    for cells in closed_loop_cells(study):
        assert "| " + " | ".join(cells) + " |" in text
    summary = study.closed_loop_summary()
    assert (
        "Required modes identified within the tolerances, per load: "
        + "; ".join(f"{load:g} N·m {ok}/{n}" for load, (ok, n) in summary.items())
        in text
    )
    ok_all, n_all = (sum(v[i] for v in summary.values()) for i in (0, 1))
    assert f"{ok_all} of {n_all} required modes identified within " in text
    from gearoma.study.report import seed_order_levels

    for r in study.results:
        levels = seed_order_levels(r, 5, 1)
        assert set(levels) == set(r.order_map.channels)
        assert all(v < -30.0 for v in levels.values())  # the symmetric model does not carry it
    assert not any(f"−{n}" in text for n in range(1000, 10000))


@pytest.mark.parametrize(
    "options,name",
    [
        (dict(loads=(-200.0,)), "loads"),
        (dict(band=(500.0, 100.0)), "band"),
        (dict(frame="rotating"), "frame"),
        (dict(method="fft"), "method"),
        (dict(duration=0.0), "duration"),
        (dict(max_model_order=1), "max_model_order"),
        (dict(tacho_ppr=2**63), "ppr"),
        (dict(max_harmonic=True), "max_harmonic"),
        (dict(calibration="table6"), "calibration"),
        (dict(tacho_rise_time=-1e-4), "tacho_rise_time"),
    ],
)
def test_bad_settings_name_the_setting(options, name):
    with pytest.raises((TypeError, ValueError), match=rf"^{name}:"):
        StudyConfig(**options).validate()


def test_the_study_angle_is_timed_to_a_small_fraction_of_a_sample_with_either_tacho_edge():
    """The analysis times a tacho edge by the linear interpolation of its mid-level crossing: exact on a straight
    ramp, 0.03 samples off (rms) on the raised-cosine edge the simulation draws across two output samples, 0.002 on
    one across eight. The edge correction (the default) removes that interpolation error from the pulse timing;
    the angle's error at the true pulse instants says how well (docs/science.md §6)."""
    from gearoma.study.paper import _simulation

    bench = gearoma.Bench.paper(400.0)
    errors = {}
    for rise in (None, 8e-4):  # two output samples (the default), eight
        cfg = StudyConfig(loads=(400.0,), duration=2.0, fs=20_000.0, tacho_ppr=8, tacho_rise_time=rise)
        run = gearoma.simulate_many([bench], seed=0, progress=False, **_simulation(cfg))[0]
        for corrected in (False, True):
            angle = gearoma.ShaftAngle.from_tacho(run.tacho, run.fs, ppr=8, edge_correction=corrected)
            t, true = np.asarray(run.pulse_times), np.asarray(run.pulse_angles)
            inside = (t > angle.span[0]) & (t < angle.span[1])
            e = angle.angle(t[inside]) - true[inside]
            # rms timing error in output samples: the angle error over the speed (rev/s) at each pulse
            rps = np.interp(t[inside], run.t, run.rpm) / 60
            errors[rise, corrected] = float(np.std((e - np.mean(e)) / rps * run.fs))
    assert 0.01 < errors[None, False] < 0.05, errors
    assert errors[8e-4, False] < 0.2 * errors[None, False], errors
    assert errors[None, True] < 0.002 and errors[8e-4, True] < 0.002, errors
    assert errors[None, True] < 0.1 * errors[None, False], errors


def test_cli_help_and_bad_arguments():
    run = lambda *a: subprocess.run([sys.executable, "-m", "gearoma", *a], capture_output=True, text=True)  # noqa: E731
    helped = run("--help")
    assert helped.returncode == 0 and "paper" in helped.stdout and "demo" in helped.stdout
    bad = run("paper", "--loads", "-5", "--out", "unused")
    assert bad.returncode == 2 and "loads:" in bad.stderr
    bad = run("paper", "--calibration", "table6", "--out", "unused")
    assert bad.returncode == 2 and "calibration: 'table6' is neither a preset" in bad.stderr
    bad = run("paper", "--duration", "soon")
    assert bad.returncode == 2 and "--duration" in bad.stderr


@slow
def test_cli_paper_writes_the_report(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "gearoma", "paper", "--out", str(tmp_path), "--loads", "200", "--no-progress"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    assert "required modes identified" in proc.stdout
    assert (tmp_path / "report.md").is_file() and (tmp_path / "report.html").is_file()
