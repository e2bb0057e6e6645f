"""Time–frequency analysis: the STFT spectrogram, in ``scipy.signal.spectrogram``'s conventions."""

from __future__ import annotations

import numpy as np

from . import _core
from ._validate import real_array, real_scalar

__all__ = ["spectrogram"]


def spectrogram(
    x,
    fs: float,
    *,
    resolution: float = 2.0,
    window: str = "hamming",
    overlap: float = 0.5,
    scaling: str = "spectrum",
    detrend: str | None = "constant",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """STFT spectrogram (one-sided power per frame), computed in Rust over frames in parallel.

    Parameters
    ----------
    x : array_like, shape (n_samples,) or (n_channels, n_samples)
        Real signal(s), any unit u; time is the last axis.
    fs : float
        Sampling rate, Hz.
    resolution : float
        Frequency resolution, Hz per line (the seed uses 2 Hz/line). The frame length is
        ``nperseg = round(fs / resolution)`` (half away from zero), so the realised resolution is
        ``fs / nperseg`` and equals ``f[1] - f[0]``.
    window : str
        ``"hamming"`` (default, as in the seed), ``"hann"``, ``"blackman"``, ``"boxcar"`` or ``"flattop"``;
        periodic windows as scipy's ``get_window``.
    overlap : float
        Fraction of a frame shared with the next, in [0, 1); ``noverlap = round(overlap * nperseg)``.
    scaling : str
        ``"spectrum"`` (power, u²) or ``"density"`` (power spectral density, u²/Hz), as scipy.
    detrend : str or None
        Per-frame trend removal: ``"constant"`` (scipy's default), ``"linear"`` or ``None``.

    Returns
    -------
    f : ndarray, shape (nperseg // 2 + 1,)
        Line frequencies, Hz.
    t : ndarray, shape (n_frames,)
        Frame centre times, s (time 0 at the first sample).
    S : ndarray, shape (n_freq, n_frames) or (n_channels, n_freq, n_frames)
        One-sided power in u² (spectrum) or u²/Hz (density); equal to
        ``scipy.signal.spectrogram(x, fs, window, nperseg, noverlap, scaling=scaling)[2]``.

    Raises
    ------
    ValueError
        Non-finite or empty ``x``, time not on the last axis, ``fs <= 0``, ``resolution <= 0`` or finer than the
        record allows (a frame longer than ``x``), ``overlap`` outside [0, 1), unknown ``window``/``scaling``.
    """
    arr = real_array(x, "x", ndim=(1, 2))
    fs = real_scalar(fs, "fs")
    resolution = real_scalar(resolution, "resolution")
    overlap = real_scalar(overlap, "overlap")
    for name, value in (("window", window), ("scaling", scaling)):
        if not isinstance(value, str):
            raise TypeError(f"{name}: expected a string, got {type(value).__name__}")
    detrend = "none" if detrend is None or detrend is False else detrend
    if not isinstance(detrend, str):
        raise TypeError(f"detrend: expected a string or None, got {type(detrend).__name__}")
    out = _core.spectrogram(
        arr.reshape(1, -1) if arr.ndim == 1 else arr,
        fs,
        resolution=resolution,
        window=window,
        overlap=overlap,
        scaling=scaling,
        detrend=detrend,
    )
    return out.f, out.t, (out.s[0] if arr.ndim == 1 else out.s)
