"""The figures of the analysis chain, drawn once for both reports (:meth:`gearoma.Analysis.report` and the paper
study's): spectrogram, order map with the analysed orders, order functions and stabilization diagram."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

DB_RANGE = 70.0  # dynamic range of the colour maps, dB


def unit_label(unit: str) -> str:
    """A unit as a figure shows it: the canonical ``m/s^2`` reads m/s²."""
    return unit.replace("^2", "²")


def plt():
    import matplotlib.pyplot as pyplot  # headless sessions fall back to Agg by themselves

    return pyplot


def grid(n: int, *, width: float = 11.0, row_height: float = 3.2, **kw):
    """A figure with `n` axes on two columns (one if n = 1); returns (figure, flat axes)."""
    cols = 2 if n > 1 else 1
    rows = math.ceil(n / cols)
    fig, axes = plt().subplots(
        rows, cols, squeeze=False, constrained_layout=True, figsize=(width, row_height * rows + 0.6), **kw
    )
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, axes.flat


def spectrogram(ax, analysis, *, channel: int = 0, max_hz: float | None = None, title: str | None = None):
    """The analysis' spectrogram of one channel on `ax`."""
    analysis.spectrogram.plot(ax, channel=channel, max_hz=max_hz, dynamic_range_db=DB_RANGE)
    if title is not None:
        ax.set_title(title)
    return ax


def order_map(ax, analysis, *, channel: int = 0, title: str | None = None):
    """The analysis' rpm–order map of one channel on `ax`, the analysed orders as white lines."""
    analysis.order_map.plot(ax=ax, channel=channel, dynamic_range_db=DB_RANGE)
    for p in analysis.orders:
        ax.axvline(p.order, color="w", lw=0.4, alpha=0.6)
    ax.set(xlabel="order [tacho-shaft revolutions⁻¹]", ylabel="speed [rpm]")
    ax.set_title(title or f"rpm–order map of {analysis.order_map.channels[channel]} (white: analysed orders)")
    return ax


def order_functions(analysis, *, channel: int = 0, unit: str = "", title: str | None = None):
    """Amplitude and unwrapped phase vs rpm of every analysed order at one channel; returns the figure."""
    fig, (a, p) = plt().subplots(2, 1, figsize=(9, 6), sharex=True, constrained_layout=True)
    for ao, of in zip(analysis.orders, analysis.order_functions):
        v = of.values[channel]
        a.semilogy(of.rpm, np.abs(v), lw=1, label=ao.label)
        p.plot(of.rpm, np.degrees(np.unwrap(np.angle(v))), lw=1)
    name = analysis.order_functions[0].channels[channel]
    a.set(
        ylabel=f"{analysis.order_functions[0].amplitude} amplitude [{unit_label(unit)}]",
        title=title or f"Order functions of {name}",
    )
    a.legend(fontsize=7, ncol=3)
    p.set(xlabel="speed [rpm]", ylabel="phase re the tacho zero, unwrapped [°]")
    for ax in (a, p):
        ax.grid(alpha=0.3)
    return fig


def stabilization(analysis, *, model_hz: Sequence[float] = (), title: str | None = None):
    """The stabilization diagram, with the model's modes as dotted lines if given; returns the figure."""
    ax = analysis.stabilization.plot()
    fig = ax.figure
    fig.set_size_inches(9, 4.5)
    for f in model_hz:
        ax.axvline(f, color="k", lw=0.6, ls=":")
    ax.set_title(title or "Stabilization diagram" + (" (dotted: model modes)" if len(model_hz) else ""))
    return fig


def add_analysis_figures(rep, analysis, *, channel: int = 0, unit: str = "") -> None:
    """The four figures of one analysis, added to report `rep`."""
    name = analysis.settings.channels[channel]
    fig, (ax,) = grid(1, width=9.0, row_height=3.6)
    spectrogram(ax, analysis, channel=channel, title=f"STFT of {name}, Hamming, 2 Hz/line")
    rep.figure(fig, "spectrogram", f"Spectrogram of {name}.")
    fig, (ax,) = grid(1, width=9.0, row_height=3.6)
    order_map(ax, analysis, channel=channel)
    rep.figure(fig, "order_map", f"rpm–order map of {name}.")
    rep.figure(order_functions(analysis, channel=channel, unit=unit), "order_functions", f"Order functions of {name}.")
    rep.figure(stabilization(analysis), "stabilization", "Stabilization diagram.")
