"""Measured (or simulated) multichannel time records: the one input type of the analysis chain."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ._validate import finite, numeric_array

__all__ = ["FrequencyResponse", "Recording", "canonical_unit"]

STANDARD_GRAVITY = 9.80665  # m/s² per g
#: Units of a speed-trace channel (rev/min, rev/s).
SPEED_UNITS = ("rpm", "Hz")

# Unit spellings seen in DAQ exports → (canonical spelling, factor to the SI unit of that quantity).
_UNITS: dict[str, tuple[str, str, float]] = {
    # spelling: (canonical, SI unit, factor to SI)
    "m/s^2": ("m/s^2", "m/s^2", 1.0),
    "m/s2": ("m/s^2", "m/s^2", 1.0),
    "m/s²": ("m/s^2", "m/s^2", 1.0),
    "m/s**2": ("m/s^2", "m/s^2", 1.0),
    "mm/s^2": ("mm/s^2", "m/s^2", 1e-3),
    "mm/s2": ("mm/s^2", "m/s^2", 1e-3),
    "g": ("g", "m/s^2", STANDARD_GRAVITY),
    "m/s": ("m/s", "m/s", 1.0),
    "mm/s": ("mm/s", "m/s", 1e-3),
    "m": ("m", "m", 1.0),
    "mm": ("mm", "m", 1e-3),
    "um": ("um", "m", 1e-6),
    "µm": ("um", "m", 1e-6),
    "v": ("V", "V", 1.0),
    "mv": ("mV", "V", 1e-3),
    "n": ("N", "N", 1.0),
    "n·m": ("N·m", "N·m", 1.0),
    "nm": ("N·m", "N·m", 1.0),
    "n*m": ("N·m", "N·m", 1.0),
    "rad": ("rad", "rad", 1.0),
    "rad/s^2": ("rad/s^2", "rad/s^2", 1.0),
    "rpm": ("rpm", "rpm", 1.0),
    "hz": ("Hz", "Hz", 1.0),
    "pa": ("Pa", "Pa", 1.0),
    "": ("", "", 1.0),
    "none": ("", "", 1.0),
}


def canonical_unit(unit: str) -> str:
    """The canonical spelling of a unit label (``"m/s²"`` → ``"m/s^2"``, ``"G"`` → ``"g"``); unknown labels pass."""
    key = unit.strip().lower()
    return _UNITS[key][0] if key in _UNITS else unit.strip()


def _si(unit: str) -> tuple[str, float]:
    key = unit.strip().lower()
    if key not in _UNITS:
        return unit, 1.0
    _, si, factor = _UNITS[key]
    return si, factor


@dataclass(frozen=True, eq=False, repr=False)
class Recording:
    """A multichannel time record sampled at one rate, as a DAQ stores it.

    Attributes
    ----------
    data : ndarray, shape (n_channels, n_samples)
        Samples in the physical unit of each channel (``units``), time on the last axis.
    fs : float
        Sampling rate, Hz.
    names : tuple of str
        Unique channel names.
    units : tuple of str
        Unit label of each channel (``"m/s^2"``, ``"g"``, ``"V"`` for a tacho, ...), canonical spelling.
    sensitivity : ndarray, shape (n_channels,)
        Transducer sensitivity of each channel in V per unit of ``units`` (e.g. 0.1016 V/g), NaN where unknown.
        Informative: ``data`` is already in physical units.
    tacho_channel : str or None
        Name of the channel holding the tachometer pulse signal.
    speed_channel : str or None
        Name of a channel holding a speed trace of the reference shaft, unit ``"rpm"`` or ``"Hz"`` (rev/s).
    start_time : float
        Time of the first sample, s.
    metadata : dict
        Free-form information (source file, test conditions, simulation parameters).

    Examples
    --------
    Two seconds at 1 kHz of an accelerometer in g (10.2 V/g) and a 1 Hz tacho in V: the tacho channel is marked,
    the others are responses, and ``to_si()`` converts g to m/s²:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 1000.0
    >>> t = np.arange(2000) / fs
    >>> acc = 0.01 * np.sin(2 * np.pi * 5.0 * t)  # g
    >>> tacho = 5.0 * (np.sin(2 * np.pi * t) > 0)  # V
    >>> data = np.vstack([acc, tacho])
    >>> rec = gearoma.Recording(data, fs, ["ring", "tacho"], ["g", "V"], [10.2, np.nan], tacho_channel="tacho")
    >>> rec
    Recording(2 channels × 2000 samples at 1000 Hz, 2.000 s: ring [g], tacho [V] (tacho))
    >>> rec.response_channels, rec.duration  # names, s
    (('ring',), 2.0)
    >>> si = rec.to_si()
    >>> si.units, round(float(si.channel("ring").max()), 4)  # 0.01 g peak in m/s²
    (('m/s^2', 'V'), 0.0981)
    """

    data: np.ndarray
    fs: float
    names: tuple[str, ...]
    units: tuple[str, ...]
    sensitivity: np.ndarray = None  # type: ignore[assignment]
    tacho_channel: str | None = None
    start_time: float = 0.0
    metadata: Mapping[str, Any] = field(default_factory=dict)
    speed_channel: str | None = None

    def __post_init__(self) -> None:
        data = np.asarray(self.data)
        if np.iscomplexobj(data) or data.dtype.kind not in "biuf":
            raise TypeError(f"data: expected a real numeric array, got dtype {data.dtype}")
        if data.ndim == 1:
            data = data[None, :]
        if data.ndim != 2:
            raise ValueError(f"data: expected shape (n_channels, n_samples), got {data.shape}")
        if data.shape[1] == 0:
            raise ValueError("data: has no samples")
        bad = np.argwhere(~np.isfinite(data))
        if bad.size:
            ch, i = bad[0]
            raise ValueError(f"data: channel {ch} has a non-finite sample at index {i}")
        object.__setattr__(self, "data", np.ascontiguousarray(data, dtype=np.float64))
        fs = float(self.fs)
        if not (math.isfinite(fs) and fs > 0):
            raise ValueError(f"fs: must be finite and > 0, got {self.fs}")
        object.__setattr__(self, "fs", fs)
        n = data.shape[0]
        names = tuple(str(s) for s in self.names)
        if len(names) != n:
            raise ValueError(f"names: {len(names)} names for {n} channels")
        dup = sorted({s for s in names if names.count(s) > 1})
        if dup:
            raise ValueError(f"names: duplicate channel names {dup}")
        object.__setattr__(self, "names", names)
        units = tuple(canonical_unit(str(u)) for u in self.units)
        if len(units) != n:
            raise ValueError(f"units: {len(units)} units for {n} channels")
        object.__setattr__(self, "units", units)
        sens = np.full(n, np.nan) if self.sensitivity is None else np.asarray(self.sensitivity, dtype=float).reshape(-1)
        if sens.shape != (n,):
            raise ValueError(f"sensitivity: expected {n} values, got {sens.size}")
        if np.any(sens[np.isfinite(sens)] <= 0):
            raise ValueError("sensitivity: values must be > 0 (or NaN where unknown)")
        object.__setattr__(self, "sensitivity", sens)
        if self.tacho_channel is not None and self.tacho_channel not in names:
            raise ValueError(f"tacho_channel: no channel named {self.tacho_channel!r}; channels: {list(names)}")
        if self.speed_channel is not None:
            if self.speed_channel not in names:
                raise ValueError(f"speed_channel: no channel named {self.speed_channel!r}; channels: {list(names)}")
            if self.speed_channel == self.tacho_channel:
                raise ValueError(f"speed_channel: {self.speed_channel!r} is the tacho channel")
            unit = units[names.index(self.speed_channel)]
            if unit not in SPEED_UNITS:
                raise ValueError(
                    f"speed_channel: {self.speed_channel!r} is in {unit!r}; a speed trace is in 'rpm' or 'Hz'"
                )
        if not math.isfinite(float(self.start_time)):
            raise ValueError(f"start_time: must be finite, got {self.start_time}")
        object.__setattr__(self, "start_time", float(self.start_time))
        object.__setattr__(self, "metadata", dict(self.metadata))

    # --- access -------------------------------------------------------------------------------------------------
    @property
    def n_channels(self) -> int:
        """Number of channels."""
        return self.data.shape[0]

    @property
    def n_samples(self) -> int:
        """Samples per channel."""
        return self.data.shape[1]

    @property
    def duration(self) -> float:
        """Record length, s (n_samples / fs)."""
        return self.n_samples / self.fs

    @property
    def t(self) -> np.ndarray:
        """Sample times, s."""
        return self.start_time + np.arange(self.n_samples) / self.fs

    def index(self, name: str) -> int:
        """Row of channel `name` in ``data``; ValueError listing the channels if there is none."""
        try:
            return self.names.index(name)
        except ValueError:
            raise ValueError(f"channel: no channel named {name!r}; channels: {list(self.names)}") from None

    def channel(self, name: str) -> np.ndarray:
        """Samples of channel `name`, in its unit (``units[index(name)]``)."""
        return self.data[self.index(name)]

    @property
    def tacho(self) -> np.ndarray:
        """The tachometer signal (usually V); ValueError if the recording names no tacho channel."""
        if self.tacho_channel is None:
            raise ValueError(
                "tacho_channel: this recording has no tacho channel; set tacho_channel= (or tacho= when reading)"
            )
        return self.channel(self.tacho_channel)

    @property
    def response_channels(self) -> tuple[str, ...]:
        """Every channel except the tacho and the speed trace."""
        return tuple(n for n in self.names if self.role(n) == "response")

    def role(self, name: str) -> str:
        """What channel `name` holds: ``"tacho"``, ``"speed"`` (a speed trace) or ``"response"``."""
        self.index(name)
        return "tacho" if name == self.tacho_channel else "speed" if name == self.speed_channel else "response"

    @property
    def roles(self) -> dict[str, str]:
        """Every channel's :meth:`role`, by name."""
        return {n: self.role(n) for n in self.names}

    def select(self, names: Sequence[str]) -> Recording:
        """A recording of the named channels only (the tacho and speed channels keep their role if among them)."""
        rows = [self.index(n) for n in names]
        tacho = self.tacho_channel if self.tacho_channel in names else None
        speed = self.speed_channel if self.speed_channel in names else None
        return replace(
            self,
            data=self.data[rows],
            names=tuple(names),
            units=tuple(self.units[i] for i in rows),
            sensitivity=self.sensitivity[rows],
            tacho_channel=tacho,
            speed_channel=speed,
        )

    def to_si(self) -> Recording:
        """The same record with every channel in its SI unit (g → m/s², mV → V, mm → m, ...).

        Sensitivities are rescaled so that they still describe the same transducer (V per new unit)."""
        data = self.data.copy()
        units, sens = [], self.sensitivity.copy()
        for i, u in enumerate(self.units):
            si, factor = _si(u)
            data[i] *= factor
            sens[i] /= factor
            units.append(si)
        return replace(self, data=data, units=tuple(units), sensitivity=sens)

    # --- display ------------------------------------------------------------------------------------------------
    def __repr__(self) -> str:
        chans = ", ".join(
            f"{n} [{u}]" + ("" if self.role(n) == "response" else f" ({self.role(n)})")
            for n, u in zip(self.names, self.units)
        )
        size = f"{self.n_channels} channels × {self.n_samples} samples at {self.fs:g} Hz, {self.duration:.3f} s"
        return f"Recording({size}: {chans})"

    def plot(self, channels: Sequence[str] | None = None, ax=None):
        """Channels vs time, one axis per channel (stacked); returns the axes (an array if several)."""
        import matplotlib.pyplot as plt

        names = list(channels) if channels is not None else list(self.names)
        if ax is None:
            _, ax = plt.subplots(
                len(names), 1, sharex=True, figsize=(8, 1.8 * len(names) + 0.8), constrained_layout=True, squeeze=False
            )
            axes = ax[:, 0]
        else:
            axes = np.atleast_1d(ax)
            if axes.size != len(names):
                raise ValueError(f"ax: {axes.size} axes for {len(names)} channels")
        t = self.t
        for a, name in zip(axes, names):
            i = self.index(name)
            a.plot(t, self.data[i], lw=0.5)
            a.set_ylabel(f"{name}\n[{self.units[i]}]")
        axes[-1].set_xlabel("time [s]")
        return axes if len(axes) > 1 else axes[0]


@dataclass(frozen=True, eq=False, repr=False)
class FrequencyResponse:
    """Measured FRFs on a frequency grid, ready for :func:`gearoma.plscf` (``plscf(fr.freq_hz, fr.frf, ...)``).

    Attributes
    ----------
    freq_hz : ndarray, shape (n_freq,)
        Strictly increasing line frequencies, Hz.
    frf : ndarray, shape (n_out, n_ref, n_freq), complex
        H[o, r, k] = response o / reference r at line k, in ``unit``.
    outputs, references : tuple of str
        Names of the response and reference DOFs.
    unit : str
        Unit label of the FRF ordinate (e.g. ``"m/s^2/N"``).
    metadata : dict
        Free-form information.

    Examples
    --------
    The receptance (m/N) of a 100 Hz mode with 2 % damping at one output for one force, and the mode fitted from it:

    >>> import numpy as np
    >>> import gearoma
    >>> f = np.linspace(50.0, 150.0, 201)
    >>> wn, w = 2 * np.pi * 100.0, 2 * np.pi * f
    >>> h = 1 / (wn**2 - w**2 + 0.04j * wn * w)
    >>> fr = gearoma.FrequencyResponse(f, h[None, None, :], ["x"], ["F"], unit="m/N")
    >>> fr
    FrequencyResponse(1 outputs × 1 references, 201 lines 50–150 Hz, unit 'm/N')
    >>> modes = gearoma.plscf(fr.freq_hz, fr.frf, max_order=8).select()
    >>> modes.freq_hz.round(2).tolist(), (100 * modes.damping).round(2).tolist()
    ([100.0], [2.0])
    """

    freq_hz: np.ndarray
    frf: np.ndarray
    outputs: tuple[str, ...]
    references: tuple[str, ...]
    unit: str = ""
    metadata: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        f = finite(numeric_array(self.freq_hz, "freq_hz"), "freq_hz")
        h = finite(numeric_array(self.frf, "frf", ndim=(3,), complex_ok=True), "frf")
        if h.shape[2] != f.size:
            raise ValueError(f"frf: expected shape (n_out, n_ref, {f.size}), got {h.shape}")
        if f.size == 0 or f[0] < 0 or np.any(np.diff(f) <= 0):
            raise ValueError("freq_hz: must be non-empty, >= 0 Hz and strictly increasing")
        if len(self.outputs) != h.shape[0] or len(self.references) != h.shape[1]:
            raise ValueError(
                f"outputs/references: {len(self.outputs)} × {len(self.references)} names for frf of shape {h.shape}"
            )
        object.__setattr__(self, "freq_hz", f)
        object.__setattr__(self, "frf", h)
        object.__setattr__(self, "outputs", tuple(self.outputs))
        object.__setattr__(self, "references", tuple(self.references))
        object.__setattr__(self, "metadata", dict(self.metadata))

    def __repr__(self) -> str:
        return (
            f"FrequencyResponse({len(self.outputs)} outputs × {len(self.references)} references, "
            f"{self.freq_hz.size} lines {self.freq_hz[0]:g}–{self.freq_hz[-1]:g} Hz, unit {self.unit!r})"
        )
