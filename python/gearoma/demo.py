"""A short demonstration on a synthetic run-up: no model needed, only the spectrogram."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._spectrogram import Spectrogram


def synthetic_runup(duration: float = 10.0, fs: float = 10_000.0, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A 0 → 1000 rpm linear run-up seen by an accelerometer: orders 12.84 and 25.68 (the sun-referenced gear-mesh
    order and its 2nd harmonic) through a 300 Hz, 3 % resonance, plus white noise.

    Returns (t [s], x [m/s²]).
    """
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * fs)) / fs
    rev = 0.5 * (1000.0 / 60.0) * t**2 / duration  # input-shaft revolutions
    f_res, zeta = 300.0, 0.03
    x = np.zeros_like(t)
    for order, amp in ((12.84, 1.0), (25.68, 0.5)):
        f = order * 1000.0 / 60.0 * t / duration  # instantaneous frequency, Hz
        r = f / f_res
        gain = 1.0 / np.sqrt((1 - r**2) ** 2 + (2 * zeta * r) ** 2)
        phase = -np.arctan2(2 * zeta * r, 1 - r**2)
        x += amp * r**2 * gain * np.cos(2 * np.pi * order * rev + phase)
    x += 0.05 * rng.standard_normal(t.size)
    return t, x


def spectrogram_demo(out_dir: Path) -> Path:
    """Write the spectrogram of :func:`synthetic_runup` as a PNG in `out_dir`; returns its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fs = 10_000.0
    _, x = synthetic_runup(fs=fs)
    spec = Spectrogram.compute(x, fs, channels=("accelerometer",), unit="m/s²", resolution=2.0, overlap=0.75)
    out_dir.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    spec.plot(ax, max_hz=1000.0, dynamic_range_db=60.0)
    ax.set_title("Synthetic 0→1000 rpm run-up: STFT (Hamming, 2 Hz/line)")
    png = out_dir / "spectrogram.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png
