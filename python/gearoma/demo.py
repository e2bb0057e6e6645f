"""A short demonstration on a synthetic run-up: no model needed, only the spectrogram."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .spectral import spectrogram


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
    f, t, s = spectrogram(x, fs, resolution=2.0, window="hamming", overlap=0.75)
    out_dir.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    band = f <= 1000.0
    db = 10 * np.log10(s[band] + 1e-12)
    mesh = ax.pcolormesh(t, f[band], db, shading="auto", vmin=db.max() - 60, vmax=db.max())
    ax.set(xlabel="time [s]", ylabel="frequency [Hz]", title="Synthetic 0→1000 rpm run-up: STFT (Hamming, 2 Hz/line)")
    fig.colorbar(mesh, ax=ax, label="power [dB re 1 (m/s²)²]")
    png = out_dir / "spectrogram.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png
