"""gearoma.analyze and `python -m gearoma analyze`: the study's chain on recordings read from files."""

import subprocess
import sys

import numpy as np
import pytest

import gearoma
from gearoma import io


@pytest.fixture(scope="module")
def recording():
    run = gearoma.simulate_runup(
        200.0, outputs=["T.ring.tangential", "R.ring.tangential"], noise=0.01, seed=5, progress=False
    )
    return run.to_recording()


@pytest.mark.slow
def test_analysis_finds_the_reaction_ring_mode(recording):
    """Orders 4·GMF + c and 5·GMF − c, housing frame: the reaction-ring translational pair of the model (717.8 Hz,
    Rayleigh ζ 4.43 %) within the carrier-sideband frame shift (≈ 0.4 %) plus 0.5 %, damping within 10 %."""
    bench = gearoma.Bench.paper(200.0)
    gmf, c = bench.gear_mesh_order(), bench.orders()["carrier"]
    a = gearoma.analyze(recording, orders=[4 * gmf + c, 5 * gmf - c])
    j = int(np.argmin(np.abs(a.modes.freq_hz - 717.8)))
    assert abs(a.modes.freq_hz[j] / 717.8 - 1) < 0.009
    assert abs(a.modes.damping[j] / 0.0443 - 1) < 0.10
    assert a.angle.report.n_edges == 84


@pytest.mark.slow
def test_obma_from_uff58_equals_obma_in_memory(recording, tmp_path):
    back = io.read_uff(io.write_uff(recording, tmp_path / "run.uff"))
    a, b = gearoma.analyze(recording), gearoma.analyze(back)
    assert a.orders == b.orders
    np.testing.assert_array_equal(a.modes.freq_hz, b.modes.freq_hz)
    np.testing.assert_array_equal(a.modes.damping, b.modes.damping)


def test_bad_input_names_the_argument(recording):
    with pytest.raises(ValueError, match="channel: no channel named 'nope'"):
        gearoma.analyze(recording, channels=["nope"])
    with pytest.raises(TypeError, match="recording:"):
        gearoma.analyze(np.zeros((2, 100)))
    with pytest.raises(ValueError, match="max_order:"):
        gearoma.analyze(recording, max_order=1e4)


@pytest.mark.slow
def test_the_model_s_candidate_orders_put_the_modes_in_the_carrier_frame(recording):
    """With the bench's mesh harmonics as candidates (what paper_study passes), analyze picks the orders from the
    order map itself and fits the carrier-frame frequency l·f_m, where the model's modes are: the reaction-ring
    pair within 0.3 % and 10 % (the housing-frame fit above is off by the sideband shift)."""
    bench = gearoma.Bench.paper(200.0)
    cands = gearoma.study.mesh_candidates(bench, top_rpm=1000.0, min_hz=100.0)
    assert {c.harmonic for c in cands} == set(range(1, 7)) and len(cands) == 18
    a = gearoma.analyze(recording, candidates=cands, frame="carrier", band=(100.0, 1100.0))
    labels = [p.label for p in a.orders]
    assert "51.556 (4×GMF+c)" in labels and "64.000 (5×GMF−c)" in labels, labels
    assert all(p.source == "mesh harmonic" for p in a.orders)
    assert len(a.shape_rows) == a.modes.shapes.shape[0]
    j = int(np.argmin(np.abs(a.modes.freq_hz - 717.8)))
    assert abs(a.modes.freq_hz[j] / 717.8 - 1) < 0.003
    assert abs(a.modes.damping[j] / 0.0443 - 1) < 0.10
    # The study's chain, given those settings back, repeats itself bit for bit.
    b = gearoma.analyze(recording, a.settings)
    np.testing.assert_array_equal(a.modes.freq_hz, b.modes.freq_hz)


@pytest.mark.parametrize(
    "options,exc,name",
    [
        (dict(frame="rotating"), ValueError, "frame"),
        (dict(frame="carrier"), ValueError, "frame"),  # needs candidates: their excitation order
        (dict(method="fft"), ValueError, "method"),
        (dict(ppr=0), ValueError, "ppr"),
        (dict(overlap=1.0), ValueError, "overlap"),
        (dict(band=(500.0, 100.0)), ValueError, "band"),
        (dict(orders=[-1.0]), ValueError, "orders"),
        (dict(orders=[1e4]), ValueError, "orders"),  # beyond the order map
        (dict(channels="T.ring.tangential"), TypeError, "channels"),
        (dict(candidates=[51.5]), TypeError, "candidates"),
        (dict(max_model_order=2**63), ValueError, "max_model_order"),
        (dict(bogus=1), TypeError, "bogus"),
    ],
)
def test_bad_settings_name_the_setting(recording, options, exc, name):
    with pytest.raises(exc, match=rf"^{name}:"):
        gearoma.analyze(recording, **options)


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "gearoma", "analyze", *args], capture_output=True, text=True)


@pytest.mark.slow
def test_cli_analyze_uff_writes_a_report(recording, tmp_path):
    path = io.write_uff(recording, tmp_path / "run.uff")
    proc = run_cli(
        str(path),
        "--tacho",
        "tacho",
        "--channel",
        "T.ring.tangential",
        "--channel",
        "R.ring.tangential",
        "--order",
        "51.556",
        "--order",
        "64.0",
        "--out",
        str(tmp_path / "out"),
    )
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "out" / "report.md").is_file() and (tmp_path / "out" / "modes.csv").is_file()
    assert "freq [Hz]" in proc.stdout


def test_cli_analyze_errors(recording, tmp_path):
    path = io.write_uff(recording, tmp_path / "run.uff")
    proc = run_cli(str(path), "--tacho", "zebra", "--out", str(tmp_path / "o"))
    assert proc.returncode == 2 and "tacho: no channel named 'zebra'" in proc.stderr
    proc = run_cli(str(tmp_path / "missing.uff"), "--tacho", "tacho", "--out", str(tmp_path / "o"))
    assert proc.returncode == 2 and "missing.uff: no such file" in proc.stderr
    proc = run_cli(str(path.with_suffix(".wav")), "--tacho", "tacho", "--out", str(tmp_path / "o"))
    assert proc.returncode == 2 and "unknown format" in proc.stderr
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("overlap", "method", "lags"),
    [
        (0.75, "cot", 3),
        (0.5, "cot", 1),
        (0.0, "cot", 0),
        (0.7, "tvdft", 3),
        (0.8, "cot", 4),
        (0.75, "vold_kalman", None),
    ],
)
def test_the_noise_lags_are_the_lags_at_which_blocks_share_samples(overlap, method, lags):
    """Blocks hop by (1 − overlap) of their length: two blocks d hops apart share samples while d·(1 − overlap) < 1.
    OBMA estimates the noise correlation only up to that lag (docs/algorithms.md §3.6); Vold–Kalman lines are not
    blocks."""
    from gearoma.analysis import AnalysisSettings, _block_lags

    assert _block_lags(AnalysisSettings(overlap=overlap, method=method)) == lags
    if lags is not None:
        assert lags * (1 - overlap) < 1 - 1e-9 <= (lags + 1) * (1 - overlap)
