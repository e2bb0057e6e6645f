"""Angle-domain resampling against scipy.signal.resample, and its angle-domain anti-aliasing."""

import numpy as np
import pytest
import scipy.signal as ss

import gearoma


def periodic_signal(fs, duration, fmax, seed):
    """A random band-limited signal with whole cycles in the record (so scipy's FFT resampling is exact)."""
    rng = np.random.default_rng(seed)
    n = int(fs * duration)
    spec = np.zeros(n // 2 + 1, complex)
    k = np.arange(1, int(fmax * duration))  # lines k/duration Hz, below fmax
    spec[k] = rng.standard_normal(k.size) * np.exp(2j * np.pi * rng.uniform(size=k.size))
    x = np.fft.irfft(spec, n)
    return np.arange(n) / fs, x / x.std()


# Down from 1 kHz (angle-domain anti-aliasing active), up from 1 kHz, and down from 8 kHz (the record is first
# halved three times, since the kernel's rate, 640 Hz, is far below fs).
@pytest.mark.parametrize("spr,fmax,fs", [(64, 250.0, 1000.0), (256, 400.0, 1000.0), (64, 250.0, 8000.0)])
def test_constant_speed_resampling_equals_scipy_resample(spr, fmax, fs):
    duration, rev_s = 4.0, 10.0
    t, x = periodic_signal(fs, duration, fmax, seed=spr)
    angle = gearoma.ShaftAngle.from_rpm(t, np.full(t.size, 60.0 * rev_s))
    theta, y = gearoma.resample_to_angle(x, fs, angle, samples_per_rev=spr)
    ref = ss.resample(x, round(spr * rev_s * duration))
    idx = np.round(theta * spr).astype(int)
    np.testing.assert_allclose(theta, idx / spr, rtol=0, atol=1e-12)
    err_db = 20 * np.log10(np.sqrt(np.mean((y - ref[idx]) ** 2)) / np.sqrt(np.mean(ref[idx] ** 2)))
    assert err_db < -80.0, err_db
    # The grid stops where the kernel (and the halfband stages) would leave the record, not much earlier.
    assert 0.0 <= theta[0] / rev_s < 0.1 and duration - 0.1 < theta[-1] / rev_s <= duration


def test_orders_above_max_order_are_rejected_in_the_angle_domain():
    # At 10 rev/s with 64 samples/rev a 500 Hz tone is order 50, above the angle-domain Nyquist (32): without
    # anti-aliasing in angle it would fold onto order 14. The kernel stops it (>= 95 dB from 1.5 × max_order).
    fs, duration, rev_s = 4000.0, 4.0, 10.0
    t = np.arange(int(fs * duration)) / fs
    angle = gearoma.ShaftAngle.from_rpm(t, np.full(t.size, 60.0 * rev_s))
    theta, y = gearoma.resample_to_angle(np.cos(2 * np.pi * 500.0 * t), fs, angle, samples_per_rev=64)
    assert np.max(np.abs(y)) < 10 ** (-95 / 20)
    # The same tone inside the band passes untouched.
    theta, y = gearoma.resample_to_angle(np.cos(2 * np.pi * 200.0 * t), fs, angle, samples_per_rev=64)
    np.testing.assert_allclose(y, np.cos(2 * np.pi * 20.0 * theta), atol=1e-5)


def test_anti_aliasing_follows_the_speed_in_a_run_up():
    # A fixed 1 kHz tone under a 5 → 25 rev/s run-up: its order falls from 200 to 40. With max_order 20 it is
    # out of band throughout and must vanish from the angle signal at every speed.
    fs, duration = 8000.0, 4.0
    t = np.arange(int(fs * duration)) / fs
    angle = gearoma.ShaftAngle.from_rpm(t, 60.0 * (5.0 + 5.0 * t))
    _theta, y = gearoma.resample_to_angle(np.cos(2 * np.pi * 1000.0 * t), fs, angle, samples_per_rev=64, max_order=20.0)
    assert np.max(np.abs(y)) < 10 ** (-90 / 20)


def test_multichannel_resampling_is_row_by_row():
    fs, duration = 1000.0, 3.0
    t, x = periodic_signal(fs, duration, 100.0, seed=1)
    angle = gearoma.ShaftAngle.from_rpm(t, 600.0 + 100.0 * t)
    x2 = np.vstack([x, 2 * x[::-1]])
    theta, y2 = gearoma.resample_to_angle(x2, fs, angle, samples_per_rev=32)
    assert y2.shape == (2, theta.size)
    np.testing.assert_array_equal(y2[1], gearoma.resample_to_angle(2 * x[::-1], fs, angle, samples_per_rev=32)[1])
