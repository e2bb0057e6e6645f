"""gearoma.spectrogram against scipy.signal.spectrogram, and its argument errors."""

import numpy as np
import pytest
import scipy.signal as ss
from hypothesis import given, settings
from hypothesis import strategies as st

import gearoma


def scipy_reference(x, fs, nperseg, noverlap, window, scaling, detrend="constant"):
    return ss.spectrogram(x, fs, window=window, nperseg=nperseg, noverlap=noverlap, scaling=scaling, detrend=detrend)


@pytest.mark.parametrize("scaling", ["spectrum", "density"])
@pytest.mark.parametrize("nperseg", [256, 255])  # even and odd frames (Nyquist line or not)
@pytest.mark.parametrize("n", [5000, 5001])  # even and odd records
@pytest.mark.parametrize("window", ["hamming", "hann", "blackman", "boxcar", "flattop"])
def test_matches_scipy(scaling, nperseg, n, window):
    rng = np.random.default_rng(n + nperseg)
    fs = 1000.0
    x = rng.standard_normal(n) + 0.3
    f, t, s = gearoma.spectrogram(x, fs, resolution=fs / nperseg, window=window, overlap=0.5, scaling=scaling)
    noverlap = int(np.floor(0.5 * nperseg + 0.5))  # round half away from zero, as documented
    fr, tr, sr = scipy_reference(x, fs, nperseg, noverlap, window, scaling)
    assert s.shape == sr.shape
    np.testing.assert_allclose(f, fr, rtol=1e-12)
    np.testing.assert_allclose(t, tr, rtol=1e-12)
    np.testing.assert_allclose(s, sr, rtol=1e-10, atol=1e-10 * np.abs(sr).max())


@pytest.mark.parametrize("detrend", [None, "linear"])
def test_detrend_options_match_scipy(detrend):
    rng = np.random.default_rng(1)
    x = rng.standard_normal(3000) + np.linspace(0, 5, 3000)
    _f, _t, s = gearoma.spectrogram(x, 100.0, resolution=1.0, overlap=0.25, detrend=detrend)
    _, _, sr = scipy_reference(x, 100.0, 100, 25, "hamming", "spectrum", detrend=detrend if detrend else False)
    np.testing.assert_allclose(s, sr, rtol=1e-10, atol=1e-12 * sr.max())


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(min_value=64, max_value=3000),
    nperseg=st.integers(min_value=2, max_value=64),
    overlap=st.floats(min_value=0.0, max_value=0.95),
    seed=st.integers(0, 2**31),
)
def test_matches_scipy_on_random_shapes(n, nperseg, overlap, seed):
    x = np.random.default_rng(seed).standard_normal(n)
    fs = 2000.0
    noverlap = int(np.floor(overlap * nperseg + 0.5))  # round half away from zero, as documented
    if noverlap >= nperseg:
        with pytest.raises(ValueError, match="overlap"):
            gearoma.spectrogram(x, fs, resolution=fs / nperseg, overlap=overlap)
        return
    _f, _t, s = gearoma.spectrogram(x, fs, resolution=fs / nperseg, overlap=overlap, scaling="density")
    _, _, sr = scipy_reference(x, fs, nperseg, noverlap, "hamming", "density")
    np.testing.assert_allclose(s, sr, rtol=1e-10, atol=1e-10 * sr.max())


def test_multichannel_rows_equal_single_channel_calls():
    rng = np.random.default_rng(2)
    x = rng.standard_normal((3, 4000))
    f, t, s = gearoma.spectrogram(x, 1000.0, resolution=5.0)
    assert s.shape == (3, f.size, t.size)
    for i in range(3):
        np.testing.assert_array_equal(s[i], gearoma.spectrogram(x[i], 1000.0, resolution=5.0)[2])


def test_tone_reads_its_power_and_resolution_rounds_to_whole_samples():
    fs, amp = 1000.0, 2.0
    x = amp * np.sin(2 * np.pi * 100.0 * np.arange(10_000) / fs)
    # 3 Hz/line → nperseg = round(333.33) = 333 → realised 3.003 Hz/line.
    f, _, s = gearoma.spectrogram(x, fs, resolution=3.0, window="flattop")
    assert f[1] == pytest.approx(fs / 333)
    # A flat-top window reads a sinusoid's power within 0.01 dB whatever its bin offset.
    assert 10 * np.log10(s.max(axis=0).mean() / (amp**2 / 2)) == pytest.approx(0.0, abs=0.01)


BAD = [
    (dict(x=np.array([1.0, np.nan] * 500)), ValueError, "x"),
    (dict(x=np.array([1.0, np.inf] * 500)), ValueError, "x"),
    (dict(x=np.array([])), ValueError, "x"),
    (dict(x=np.zeros((2000, 3))), ValueError, "x"),  # time on the wrong axis
    (dict(x=np.zeros((2, 2, 600))), ValueError, "x"),
    (dict(x=np.zeros(1000) + 1j), TypeError, "x"),
    (dict(x="signal"), TypeError, "x"),
    (dict(fs=0.0), ValueError, "fs"),
    (dict(fs=-10.0), ValueError, "fs"),
    (dict(fs=np.nan), ValueError, "fs"),
    (dict(fs="1000"), TypeError, "fs"),
    (dict(resolution=0.0), ValueError, "resolution"),
    (dict(resolution=-2.0), ValueError, "resolution"),
    (dict(resolution=0.5), ValueError, "resolution"),  # 2000-sample frames on a 1000-sample record
    (dict(resolution=800.0), ValueError, "resolution"),  # coarser than fs/2: < 2 samples per frame
    (dict(overlap=1.0), ValueError, "overlap"),
    (dict(overlap=-0.1), ValueError, "overlap"),
    (dict(window="kaiserr"), ValueError, "window"),
    (dict(window=3), TypeError, "window"),
    (dict(scaling="psd"), ValueError, "scaling"),
    (dict(detrend="quadratic"), ValueError, "detrend"),
]


@pytest.mark.parametrize("bad,exc,name", BAD)
def test_bad_input_raises_naming_the_argument(bad, exc, name):
    kwargs = dict(x=np.random.default_rng(0).standard_normal(1000), fs=1000.0, resolution=10.0)
    kwargs.update(bad)
    x, fs = kwargs.pop("x"), kwargs.pop("fs")
    with pytest.raises(exc, match=rf"^{name}:"):
        gearoma.spectrogram(x, fs, **kwargs)


def test_signal_shorter_than_one_frame_raises():
    with pytest.raises(ValueError, match="resolution: .* needs frames of 500 samples at fs = 1000 Hz but x has only"):
        gearoma.spectrogram(np.ones(499), 1000.0, resolution=2.0)


def test_version_comes_from_the_crate():
    import re
    from pathlib import Path

    cargo = (Path(__file__).parents[1] / "Cargo.toml").read_text()
    assert gearoma.__version__ == re.search(r'^version = "([^"]+)"', cargo, re.M).group(1)


def test_the_spectrogram_object_unpacks_as_the_tuple_and_plots_the_channel_it_is_asked():
    fs = 2000.0
    t = np.arange(8000) / fs
    x = np.vstack([np.sin(2 * np.pi * 100 * t), 0.1 * np.sin(2 * np.pi * 300 * t)])
    spec = gearoma.Spectrogram.compute(x, fs, channels=("a", "b"), unit="m/s^2", resolution=10.0)
    f, tt, s = spec
    rf, rt, rs = gearoma.spectrogram(x, fs, resolution=10.0)
    np.testing.assert_array_equal(f, rf)
    np.testing.assert_array_equal(tt, rt)
    np.testing.assert_array_equal(s, rs)
    assert len(spec) == 3 and spec[2] is spec.values
    np.testing.assert_array_equal(spec.channel("b"), rs[1])
    ax = spec.plot(channel="b", max_hz=500.0)
    mesh = ax.collections[0]
    band = f <= 500.0
    assert np.asarray(mesh.get_array()).size == band.sum() * tt.size  # only the lines up to max_hz
    # The colour scale tops at the strongest line of channel b (300 Hz, amplitude 0.1: power 0.005 (m/s²)²).
    assert mesh.norm.vmax == pytest.approx(10 * np.log10(rs[1][band].max()))
    assert abs(f[np.argmax(rs[1].max(axis=1))] - 300.0) <= 5.0
    assert "b" in ax.get_title() and "(m/s²)²" in ax.figure.axes[-1].get_ylabel()
    with pytest.raises(ValueError, match="^channel: no channel named 'c'"):
        spec.channel("c")
    with pytest.raises(ValueError, match="^channel:"):
        spec.channel(2)
    with pytest.raises(TypeError, match="^channel:"):
        spec.channel(True)
