"""The study's chain on any recording, measured or simulated: tacho → angle → spectrogram, order map, order
functions → OBMA. This is what ``python -m gearoma analyze FILE`` runs; without a model, the orders come from the
user or from the order map's strongest lines, and the modes are identified in the housing frame."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .modal import ModalResult, Stabilization, obma
from .order import OrderFunction, OrderMap, ShaftAngle, order_function, order_map
from .recording import Recording
from .spectral import spectrogram

__all__ = ["Analysis", "AnalysisSettings", "analyze"]


@dataclass(frozen=True)
class AnalysisSettings:
    """Settings of :func:`analyze` (see there)."""

    channels: tuple[str, ...]
    orders: tuple[float, ...]
    ppr: int = 1
    n_orders: int = 3
    map_revs: float = 16.0
    revs_per_block: float = 1.0
    overlap: float = 0.75
    band: tuple[float, float] | None = None
    max_model_order: int = 32
    max_order: float | None = None


@dataclass(frozen=True, eq=False)
class Analysis:
    """Everything :func:`analyze` computed on one recording."""

    recording: Recording
    settings: AnalysisSettings
    angle: ShaftAngle
    spectrogram: tuple[np.ndarray, np.ndarray, np.ndarray]  # (f Hz, t s, S (n_channels, n_f, n_t) unit²)
    order_map: OrderMap
    orders: tuple[float, ...]
    order_functions: tuple[OrderFunction, ...]
    stabilization: Stabilization
    modes: ModalResult
    notes: tuple[str, ...] = field(default=())

    def summary(self) -> str:
        """The analysed orders and the identified modes, as printable text."""
        lines = [
            f"{self.recording!r}",
            f"tacho: {self.angle}",
            f"cleaning: {self.angle.report}",
            "orders: " + ", ".join(f"{o:.3f}" for o in self.orders),
            self.modes.table(),
        ]
        return "\n".join(lines + list(self.notes))

    def report(self, out_dir) -> Path:
        """Write ``report.md``/``report.html`` with the spectrogram, order map, order functions, stabilization
        diagram and the modes (also as ``modes.csv``) into `out_dir`; returns the Markdown path."""
        import matplotlib.pyplot as plt

        from . import __version__
        from ._report import Report

        out = Path(out_dir)
        rep = Report(out, f"gearoma analysis of {self.recording.metadata.get('source', 'a recording')}")
        rep.paragraph(f"gearoma {__version__}. {self.recording!r}")
        rep.heading("Identified modes")
        rep.code(self.modes.table())
        self.modes.to_csv(out / "modes.csv")
        rep.paragraph("Also in modes.csv.")
        rep.heading("Tacho")
        rep.code(f"{self.angle}\n{self.angle.report}")
        f, t, s = self.spectrogram
        unit = self.recording.units[self.recording.index(self.settings.channels[0])]
        fig, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
        db = 10 * np.log10(s[0] + 1e-300)
        mesh = ax.pcolormesh(t, f, db, shading="auto", vmin=db.max() - 70, vmax=db.max(), rasterized=True)
        ax.set(
            xlabel="time [s]", ylabel="frequency [Hz]", title=f"STFT of {self.settings.channels[0]}, Hamming, 2 Hz/line"
        )
        fig.colorbar(mesh, ax=ax, label=f"dB re 1 {unit}²")
        rep.figure(fig, "spectrogram", "Spectrogram of the first analysed channel.")
        ax = self.order_map.plot(channel=0)
        ax.figure.set_size_inches(9, 4)
        rep.figure(ax.figure, "order_map", "rpm–order map of the first analysed channel.")
        fig, (a, p) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, constrained_layout=True)
        for of in self.order_functions:
            a.semilogy(of.rpm, np.abs(of.values[0]), lw=1, label=f"order {of.order:.3f}")
            p.plot(of.rpm, np.degrees(np.angle(of.values[0])), lw=1)
        a.set(ylabel=f"{self.order_functions[0].amplitude} amplitude [{unit}]")
        p.set(xlabel="speed [rpm]", ylabel="phase re the tacho zero [°]")
        a.legend(fontsize=8)
        rep.figure(fig, "order_functions", "Order functions of the first analysed channel.")
        ax = self.stabilization.plot()
        ax.figure.set_size_inches(9, 4.5)
        rep.figure(ax.figure, "stabilization", "Stabilization diagram.")
        rep.heading("Settings")
        rep.code("\n".join(f"{k} = {v}" for k, v in asdict(self.settings).items()))
        return rep.write()


def _strongest_orders(om: OrderMap, n: int, spacing: float) -> list[float]:
    """The `n` strongest lines of the order map (max over channels of the mean over rpm), at least `spacing` apart."""
    level = np.nanmean(np.abs(om.values), axis=2).max(axis=0)
    level[om.orders < spacing] = 0.0  # the DC line and its neighbours carry no order
    picked: list[float] = []
    for i in np.argsort(level)[::-1]:
        if level[i] <= 0 or len(picked) == n:
            break
        if all(abs(om.orders[i] - o) >= spacing for o in picked):
            picked.append(float(om.orders[i]))
    return sorted(picked)


def analyze(
    recording: Recording,
    *,
    channels: Sequence[str] | None = None,
    orders: Sequence[float] | None = None,
    ppr: int = 1,
    n_orders: int = 3,
    map_revs: float = 16.0,
    revs_per_block: float = 1.0,
    overlap: float = 0.75,
    band: tuple[float, float] | None = None,
    max_model_order: int = 32,
    max_order: float | None = None,
) -> Analysis:
    """Order-based modal analysis of a recording: tacho → shaft angle, spectrogram, order map, order functions,
    OBMA with automatic selection.

    Parameters
    ----------
    recording : Recording
        With a tacho channel (``recording.tacho_channel``).
    channels : sequence of str, optional
        Response channels to analyse (default: every channel but the tacho).
    orders : sequence of float, optional
        Orders to analyse (cycles per tacho-shaft revolution); default the `n_orders` strongest lines of a
        `map_revs`-revolution order map, at least 2/`revs_per_block` orders apart.
    ppr : int
        Tacho pulses per revolution.
    revs_per_block, overlap : float
        Order-function blocks (COT) in revolutions, and their overlap fraction.
    band : (float, float), optional
        OBMA band, Hz (default: the span of the order functions).
    max_model_order : int
        Highest pLSCF model order.
    max_order : float, optional
        Highest order of the map (default: the alias-free limit 0.4·fs at top speed, at most 200).

    Returns
    -------
    Analysis
    """
    if not isinstance(recording, Recording):
        raise TypeError(f"recording: expected a Recording, got {type(recording).__name__}")
    chans = tuple(recording.response_channels if channels is None else channels)
    if not chans:
        raise ValueError("channels: no response channel to analyse")
    x = np.vstack([recording.channel(c) for c in chans])
    fs = recording.fs
    angle = ShaftAngle.from_tacho(recording.tacho, fs, ppr=ppr)
    spec = spectrogram(x, fs, resolution=2.0, window="hamming", overlap=0.5)
    top_rpm = float(np.max(angle.rpm(np.linspace(*angle.span, 400))))
    limit = min(0.4 * fs * 60 / top_rpm, 200.0)
    max_order = limit if max_order is None else float(max_order)
    if not (0 < max_order <= limit):
        raise ValueError(f"max_order: must be in (0, {limit:.1f}] (0.4·fs at the top speed of {top_rpm:.0f} rpm)")
    om = order_map(x, fs, angle, max_order=max_order, revs_per_block=map_revs, channels=chans)
    notes = []
    if orders is None:
        orders = _strongest_orders(om, n_orders, 2.0 / revs_per_block)
        notes.append("orders picked from the order map's strongest lines")
    orders = tuple(float(o) for o in orders)
    if not orders:
        raise ValueError("orders: none to analyse")
    ofs = tuple(
        order_function(x, fs, angle, o, revs_per_block=revs_per_block, overlap=overlap, channels=chans) for o in orders
    )
    stab, modes = obma(list(ofs), max_order=max_model_order, band=band, compensate=False, tol_mac=0.1)
    settings = AnalysisSettings(
        chans, orders, ppr, n_orders, map_revs, revs_per_block, overlap, band, max_model_order, max_order
    )
    return Analysis(recording, settings, angle, spec, om, orders, ofs, stab, modes, tuple(notes))
