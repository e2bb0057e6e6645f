"""The figures of the analysis chain, drawn once for both reports (:meth:`gearoma.Analysis.report` and the paper
study's): spectrogram, order map with the analysed orders, order functions and stabilization diagram."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

DB_RANGE = 70.0  # dynamic range of the spectrograms, dB
MAP_RANGE_DB = 60.0  # dynamic range of the order maps, dB re each map's maximum
PHASE_FLOOR_DB = 30.0  # an order's phase is drawn where its amplitude is within this of the order's maximum
NOISE_FLOOR_DB = 60.0  # ... and within this of the strongest order at the channel
ORDER_MARGIN = 2.0  # the order maps show the analysed orders ± this many orders


def masked_phase_deg(values, *, floor_db: float = PHASE_FLOOR_DB, reference: float | None = None,
                     reference_floor_db: float = NOISE_FLOOR_DB) -> np.ndarray:  # fmt: skip
    """Phase [°] of complex order-function values (last axis: rpm), NaN where the amplitude lies more than
    `floor_db` dB below the maximum of its row, or more than `reference_floor_db` dB below `reference` (the
    strongest order at the channel, standing for the noise floor of the record), unwrapped only within each
    stretch of unmasked points (each stretch starts in (−180°, 180°]): the phase of noise is not drawn, nor
    carried across gaps."""
    v = np.asarray(values)
    amp = np.abs(v)
    top = np.nanmax(amp, axis=-1, keepdims=True) if amp.size else amp
    keep = np.isfinite(v) & (amp > 0) & (amp >= top * 10 ** (-floor_db / 20))
    if reference is not None:
        keep &= amp >= reference * 10 ** (-reference_floor_db / 20)
    out = np.full(v.shape, np.nan)
    width = v.shape[-1] if v.ndim else 1
    for row, ok, res in zip(v.reshape(-1, width), keep.reshape(-1, width), out.reshape(-1, width)):
        edges = np.flatnonzero(np.diff(np.r_[0, ok.astype(np.int8), 0]))
        for a, b in zip(edges[::2], edges[1::2]):
            res[a:b] = np.degrees(np.unwrap(np.angle(row[a:b])))
    return out


def db_text(level_db: float, digits: int = 0) -> str:
    """A level in dB as a table shows it: −∞ for a zero amplitude, – for NaN."""
    if math.isnan(level_db):
        return "–"
    if math.isinf(level_db):
        return "−∞" if level_db < 0 else "+∞"
    return f"{level_db:.{digits}f}".replace("-", "−")


def analysed_order_range(analysis, margin: float = ORDER_MARGIN) -> tuple[float, float] | None:
    """(low, high) orders around the analysed ones, within the order map, or None without analysed orders."""
    if not analysis.orders:
        return None
    om = analysis.order_map.orders
    lo = max(min(p.order for p in analysis.orders) - margin, float(om[0]))
    hi = min(max(p.order for p in analysis.orders) + margin, float(om[-1]))
    return (lo, hi) if hi > lo else None


def unit_label(unit: str) -> str:
    """A unit as a figure shows it: the canonical ``m/s^2`` reads m/s²."""
    return unit.replace("^2", "²")


def plt():
    import matplotlib.pyplot as pyplot  # headless sessions fall back to Agg by themselves

    return pyplot


def row_of_axes(axes, n: int, figsize: tuple[float, float]):
    """`axes` as a flat array of `n` axes (a new figure with one row of them when None); returns (figure, axes).
    ValueError naming `axes` when it holds another number."""
    if axes is None:
        fig, axes = plt().subplots(1, n, figsize=figsize, constrained_layout=True)
        return fig, np.asarray(axes).ravel()
    axes = np.asarray(axes).ravel()
    if axes.size != n:
        raise ValueError(f"axes: expected {n} axes, got {axes.size}")
    return axes[0].figure, axes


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
    """The analysis' rpm–order map of one channel on `ax`: dB re the map's maximum over :data:`MAP_RANGE_DB`,
    zoomed on the analysed orders (± :data:`ORDER_MARGIN`), which are drawn as white dashed lines and named inside
    the axes."""
    analysis.order_map.plot(
        ax=ax,
        channel=channel,
        dynamic_range_db=MAP_RANGE_DB,
        relative=True,
        order_range=analysed_order_range(analysis),
    )
    for p in analysis.orders:
        ax.axvline(p.order, color="w", lw=0.6, ls="--", alpha=0.8)
        ax.annotate(
            p.label, (p.order, 0.98), xycoords=("data", "axes fraction"), xytext=(2, 0), textcoords="offset points",
            ha="left", va="top", fontsize=6, rotation=90, color="w",
        )  # fmt: skip
    ax.set(xlabel="order [tacho-shaft revolutions⁻¹]", ylabel="speed [rpm]")
    ax.set_title(title or f"rpm–order map of {analysis.order_map.channels[channel]} (dashed: analysed orders)")
    return ax


def order_functions(analysis, *, channel: int = 0, unit: str = "", title: str | None = None):
    """Amplitude and phase vs rpm of every analysed order at one channel; returns the figure. Phases are drawn
    only where the order's amplitude is within :data:`PHASE_FLOOR_DB` of its maximum and within
    :data:`NOISE_FLOOR_DB` of the strongest order there (:func:`masked_phase_deg`); orders that do not enter OBMA
    at this channel are dotted."""
    fig, (a, p) = plt().subplots(2, 1, figsize=(9, 6.5), sharex=True, constrained_layout=True)
    name = analysis.order_functions[0].channels[channel]
    fitted = {round(fo.order, 9): fo.channels for fo in getattr(analysis, "obma_inputs", ())}
    strongest = max(float(np.nanmax(np.abs(of.values[channel]))) for of in analysis.order_functions)
    for ao, of in zip(analysis.orders, analysis.order_functions):
        v = of.values[channel]
        used = name in fitted.get(round(ao.order, 9), ())
        label = ao.label if used else f"{ao.label}, not in OBMA here"
        (line,) = a.semilogy(of.rpm, np.abs(v), lw=1, ls="-" if used else ":", label=label)
        p.plot(of.rpm, masked_phase_deg(v, reference=strongest), lw=1, color=line.get_color())
    a.set(
        ylabel=f"{analysis.order_functions[0].amplitude} amplitude [{unit_label(unit)}]",
        title=title or f"Order functions of {name}",
    )
    a.legend(fontsize=7, ncol=2)
    p.set(xlabel="speed [rpm]", ylabel="phase re the tacho zero [°]")
    p.set_title(
        f"phase drawn where the amplitude is within {PHASE_FLOOR_DB:g} dB of the order's maximum and within "
        f"{NOISE_FLOOR_DB:g} dB of the strongest order\n(blank: masked as noise; unwrapped within each stretch)",
        fontsize=8,
    )
    for ax in (a, p):
        ax.grid(alpha=0.3)
    return fig


def displacement_unit(unit: str) -> str:
    """The unit of an acceleration order function divided by (jω)², as OBMA fits it: m/s² → m, g → g·s²."""
    u = unit_label(unit)
    if u in ("m/s²", "m s⁻²"):
        return "m"
    return f"{u}·s²" if u else ""


def stabilization(analysis, *, model_hz: Sequence[float] = (), unit: str = "", title: str | None = None):
    """The stabilization diagram (legend beside the axes, markers and the indicator curve explained), with the
    model's modes as dotted lines if given; `unit` is the unit of the order functions (their Σ |·/(jω)²|, what
    OBMA fits, is drawn on the right axis). Returns the figure."""
    fig, ax = plt().subplots(figsize=(11, 4.8), constrained_layout=True)
    disp = displacement_unit(unit)
    analysis.stabilization.plot(ax, unit=disp)
    for i, f in enumerate(model_hz):
        ax.axvline(f, color="k", lw=0.6, ls=":", label="model mode" if i == 0 else None)
    handles, labels = ax.get_legend_handles_labels()
    for other in [a for a in fig.axes if a is not ax and a.get_shared_x_axes().joined(a, ax)]:
        other.set_ylabel(f"Σ |order function/(jω)²| [{disp or 'data unit'}]")
        for line in other.get_lines():
            handles.append(line)
            labels.append("Σ |order function/(jω)²| (right axis)")
    old = ax.get_legend()
    ax.legend(
        handles, labels, loc="upper left", bbox_to_anchor=(1.1, 1.0), fontsize=8, title_fontsize=8,
        title=old.get_title().get_text() if old is not None else None,
    )  # fmt: skip
    ax.set_title(title or "Stabilization diagram" + (" (dotted: model modes)" if len(model_hz) else ""))
    return fig


STABILIZATION_CAPTION = (
    "Stabilization diagram: each marker is a pole of the fit at model order n (left axis) and frequency |λ|/2π, "
    "its symbol the stability against order n − 1 (legend); the grey curve, on the right axis, is the sum over "
    "the fitted order functions and sensors of |order function/(jω)²|, what OBMA fits."
)


def add_analysis_figures(rep, analysis, *, channel: int = 0, unit: str = "") -> None:
    """The four figures of one analysis, added to report `rep`."""
    name = analysis.settings.channels[channel]
    fig, (ax,) = grid(1, width=9.0, row_height=3.6)
    spectrogram(ax, analysis, channel=channel, title=f"STFT of {name}, Hamming, 2 Hz/line")
    rep.figure(fig, "spectrogram", f"Spectrogram of {name}.")
    fig, (ax,) = grid(1, width=9.0, row_height=3.6)
    order_map(ax, analysis, channel=channel)
    rep.figure(
        fig,
        "order_map",
        f"rpm–order map of {name}, dB re its maximum ({MAP_RANGE_DB:g} dB shown), zoomed on the analysed orders.",
    )
    rep.figure(
        order_functions(analysis, channel=channel, unit=unit),
        "order_functions",
        f"Order functions of {name}; phases masked where the amplitude is more than {PHASE_FLOOR_DB:g} dB below the "
        "order's maximum.",
    )
    rep.figure(stabilization(analysis, unit=unit), "stabilization", STABILIZATION_CAPTION)
