"""The spectrogram as a result object: what :func:`gearoma.spectrogram` computes, with its channels, unit and a plot."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from ._figures import unit_label
from ._validate import integer
from .spectral import spectrogram

__all__ = ["Spectrogram"]


@dataclass(frozen=True, eq=False)
class Spectrogram:
    """An STFT spectrogram (see :func:`gearoma.spectrogram`) that unpacks as ``f, t, S = spec``.

    Attributes
    ----------
    freq_hz : ndarray, shape (n_freq,)
        Line frequencies, Hz.
    t : ndarray, shape (n_frames,)
        Frame centre times, s (0 at the first sample).
    values : ndarray, shape (n_freq, n_frames) or (n_channels, n_freq, n_frames)
        One-sided power per frame, unit² (``scaling="spectrum"``) or unit²/Hz (``"density"``).
    channels : tuple of str
        Name of each channel (empty for an unnamed single signal).
    unit : str
        Unit of the signal (the power is in unit² or unit²/Hz).
    scaling : str
        ``"spectrum"`` or ``"density"``.
    """

    freq_hz: np.ndarray
    t: np.ndarray
    values: np.ndarray
    channels: tuple[str, ...] = ()
    unit: str = ""
    scaling: str = "spectrum"

    @classmethod
    def compute(
        cls, x, fs: float, *, channels: Sequence[str] = (), unit: str = "", scaling: str = "spectrum", **options
    ) -> Spectrogram:
        """:func:`gearoma.spectrogram` of `x` sampled at `fs` Hz (``options``: resolution, window, overlap, detrend),
        labelled with the channel names and the signal's unit."""
        f, t, s = spectrogram(x, fs, scaling=scaling, **options)
        return cls(f, t, s, tuple(channels), unit, scaling)

    # --- unpacks as the (f, t, S) tuple that gearoma.spectrogram returns -------------------------------------------
    def __iter__(self) -> Iterator[np.ndarray]:
        return iter((self.freq_hz, self.t, self.values))

    def __len__(self) -> int:
        return 3

    def __getitem__(self, i: int) -> np.ndarray:
        return (self.freq_hz, self.t, self.values)[i]

    def _index(self, channel: int | str) -> int:
        n = self.values.shape[0] if self.values.ndim == 3 else 1
        if isinstance(channel, str):
            if channel not in self.channels:
                raise ValueError(f"channel: no channel named {channel!r}; channels: {list(self.channels)}")
            return self.channels.index(channel)
        return integer(channel, "channel", minimum=0, maximum=n - 1)

    def channel(self, channel: int | str = 0) -> np.ndarray:
        """Power of one channel (index or name), shape (n_freq, n_frames)."""
        i = self._index(channel)
        return self.values[i] if self.values.ndim == 3 else self.values

    def plot(self, ax=None, *, channel: int | str = 0, max_hz: float | None = None, dynamic_range_db: float = 70.0):
        """Colour map of one channel's power in dB (re 1 unit², the top `dynamic_range_db` dB), frequency up to
        `max_hz` Hz (default: all lines) vs time; returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
        i = self._index(channel)
        power = self.channel(i)
        band = slice(None) if max_hz is None else self.freq_hz <= max_hz
        db = 10 * np.log10(power[band] + 1e-300)
        top = float(db.max())
        mesh = ax.pcolormesh(
            self.t, self.freq_hz[band], db, shading="auto", vmin=top - dynamic_range_db, vmax=top, rasterized=True
        )
        unit = f"({unit_label(self.unit)})²" if self.unit else "unit²"
        ax.figure.colorbar(mesh, ax=ax, label=f"dB re 1 {unit}" + ("/Hz" if self.scaling == "density" else ""))
        ax.set(xlabel="time [s]", ylabel="frequency [Hz]")
        ax.set_title(f"spectrogram, {self.channels[i]}" if i < len(self.channels) else "spectrogram")
        return ax

    def __repr__(self) -> str:
        df = self.freq_hz[1] - self.freq_hz[0] if self.freq_hz.size > 1 else float("nan")
        chans = f", channels={self.channels}" if self.channels else ""
        return (
            f"Spectrogram({self.freq_hz.size} lines of {df:.3g} Hz × {self.t.size} frames "
            f"{self.t[0]:.3g}–{self.t[-1]:.3g} s{chans}, {self.scaling})"
        )
