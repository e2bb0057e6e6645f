"""Modes tracked across loads (docs/algorithms.md §3.8): the identified modes of consecutive loads paired by MAC and
frequency with a linear assignment in the core, and the seed's Fig. 14 drawn from the tracks."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _core, _figures
from .._validate import real_scalar
from ..modal import mac
from . import seed


@dataclass(frozen=True)
class Track:
    """One mode followed across the loads of a study; NaN at the loads where it was not identified.

    `loads` (N·m), `freq_hz` (Hz), `damping` (ratio), `freq_std` (Hz) and `damping_std` (ratio, the noise σ of
    docs/algorithms.md §3.6), `mac` (MAC with the mode it was paired with at the previous identified load, NaN at
    its first load or where the two loads share no shape row).

    Examples
    --------
    A mode identified at two of three loads:

    >>> import numpy as np
    >>> from gearoma.study import Track
    >>> nan = np.nan
    >>> track = Track(loads=np.array([200.0, 400.0, 600.0]), freq_hz=np.array([811.0, nan, 809.0]),
    ...               damping=np.array([0.05, nan, 0.07]), freq_std=np.array([0.7, nan, 0.9]),
    ...               damping_std=np.array([0.001, nan, 0.002]), mac=np.array([nan, nan, 0.98]))
    >>> track.n_identified
    2

    :func:`gearoma.study.tracks` builds them from a study.
    """

    loads: np.ndarray
    freq_hz: np.ndarray
    damping: np.ndarray
    freq_std: np.ndarray
    damping_std: np.ndarray
    mac: np.ndarray

    @property
    def n_identified(self) -> int:
        """Loads at which the mode was identified."""
        return int(np.isfinite(self.freq_hz).sum())

    def plot(self, ax=None):
        """Frequency vs load with ±2σ error bars; returns the axes."""
        plt = _figures.plt()
        if ax is None:
            _, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
        ax.errorbar(self.loads, self.freq_hz, yerr=2 * self.freq_std, fmt="o-", capsize=3)
        ax.set(xlabel="load [N·m]", ylabel="natural frequency [Hz]", title="tracked mode (±2σ)")
        return ax


def _row_labels(result) -> list:
    return [(p.order, c) for p, c in result.analysis.shape_rows]


def _mac_common(a, rows_a, b, rows_b) -> float:
    """MAC of shapes `a`, `b` over the (order, channel) rows both loads fitted; NaN when they share none."""
    common = [r for r in rows_a if r in rows_b]
    if not common:
        return float("nan")
    ia = [rows_a.index(r) for r in common]
    ib = [rows_b.index(r) for r in common]
    return float(mac(a[ia], b[ib]))


def tracks(study, *, tol_freq: float = 0.15) -> tuple[Track, ...]:
    """The identified modes of `study` paired load by load.

    Each track's last identified mode is paired with a mode of the next load by a least-cost assignment
    (``gearoma._core.linear_assignment``) with cost (1 − MAC) + |f_b/f_a − 1|/`tol_freq`, MAC over the shape rows
    (order, channel) both loads fitted (0.5 when they share none); pairs more than `tol_freq` (relative) apart in
    frequency are not allowed. A mode left unpaired starts a new track; a track left unpaired keeps its gap and can
    be continued at a later load. By ascending frequency at the first identified load.

    Examples
    --------
    A short study at two loads (3 s run-ups at 20 kHz, to keep the example fast; a fixed model order 32, since
    the order chosen from the data overfits a run-up this short): the test ring's 811 Hz mode hardly
    moves with the load, the reaction ring's 718 Hz mode drops to 546 Hz and is only paired when the frequency
    tolerance allows it:

    >>> import gearoma
    >>> from gearoma.study import tracks
    >>> short = dict(duration=3.0, fs=20_000.0, map_revs=8.0, max_model_order=32, progress=False)
    >>> study = gearoma.paper_study([200.0, 800.0], **short)
    >>> [[round(f) if f == f else None for f in t.freq_hz] for t in tracks(study)]  # Hz at 200 and 800 N·m
    [[None, 547], [718, None], [811, 808], [892, 907], [929, None]]
    >>> [[round(f) if f == f else None for f in t.freq_hz] for t in tracks(study, tol_freq=0.3)][0]
    [718, 547]
    """
    tol = real_scalar(tol_freq, "tol_freq")
    if not tol > 0:
        raise ValueError(f"tol_freq: must be > 0, got {tol_freq}")
    loads = np.array(study.loads, float)
    n_loads = loads.size
    # Per track: per load index, (mode index) or None; and the (load index, mode index) of its last member.
    members: list[list] = []
    last: list[tuple[int, int]] = []
    macs: list[list] = []
    for li, res in enumerate(study.results):
        m = res.identified
        rows = _row_labels(res)
        cost = np.full((len(last), len(m)), np.inf)
        mac_ab = np.full((len(last), len(m)), np.nan)
        for t, (lj, k) in enumerate(last):
            prev = study.results[lj]
            fa = prev.identified.freq_hz[k]
            for j in range(len(m)):
                df = abs(m.freq_hz[j] / fa - 1)
                if df > tol:
                    continue
                mac_ab[t, j] = _mac_common(prev.identified.shapes[:, k], _row_labels(prev), m.shapes[:, j], rows)
                shape_term = 0.5 if np.isnan(mac_ab[t, j]) else 1 - mac_ab[t, j]
                cost[t, j] = shape_term + df / tol
        pairs = _core.linear_assignment(cost) if cost.size else np.full(len(last), -1)
        taken = set()
        for t, j in enumerate(pairs):
            if j >= 0:
                members[t][li] = int(j)
                macs[t][li] = mac_ab[t, j]
                last[t] = (li, int(j))
                taken.add(int(j))
        for j in range(len(m)):
            if j not in taken:
                members.append([None] * n_loads)
                macs.append([np.nan] * n_loads)
                members[-1][li] = j
                last.append((li, j))
    out = []
    for mem, mc in zip(members, macs):
        cols = {name: np.full(n_loads, np.nan) for name in ("freq_hz", "damping", "freq_std", "damping_std")}
        for li, j in enumerate(mem):
            if j is not None:
                r = study.results[li].identified
                for name in cols:
                    cols[name][li] = getattr(r, name)[j]
        out.append(Track(loads, mac=np.array(mc, float), **cols))
    first = [t.freq_hz[np.isfinite(t.freq_hz)][0] for t in out]
    return tuple(out[i] for i in np.argsort(first, kind="stable"))


def plot_tracks(study, axes=None, *, min_loads: int = 2):
    """The seed's Fig. 14 from the tracks: (a) tracked frequency vs load with ±2σ error bars, the seed's numerical
    (Num) and experimental (Exp) Table 5 frequencies overlaid; (b) each track's change of frequency from its first
    identified load, % with ±2σ; (c) tracked damping ±2σ with the seed's experimental damping. Tracks identified at
    fewer than `min_loads` loads are left out. Returns the three axes."""
    fig, axes = _figures.row_of_axes(axes, 3, (15, 4.6))
    sl = np.array(seed.LOADS)
    t5 = np.array([seed.table5(L)[:13] for L in sl])  # modes 1–13 are given at every load
    for k in range(t5.shape[1]):
        lab = k == 0
        axes[0].plot(sl, t5[:, k, 0], "x--", color="0.6", lw=0.7, ms=4, label="seed Num (Table 5)" if lab else None)
        axes[0].plot(sl, t5[:, k, 1], "+:", color="0.3", lw=0.7, ms=5, label="seed Exp (Table 5)" if lab else None)
        axes[2].plot(sl, t5[:, k, 3], "+:", color="0.3", lw=0.7, ms=5, label="seed Exp (Table 5)" if lab else None)
    shown = [t for t in tracks(study) if t.n_identified >= min_loads]
    for t in shown:
        ok = np.isfinite(t.freq_hz)
        f0 = t.freq_hz[ok][0]
        eb = axes[0].errorbar(
            t.loads[ok], t.freq_hz[ok], yerr=2 * t.freq_std[ok], fmt="o-", ms=4, capsize=3, label=f"{f0:.0f} Hz"
        )
        c = eb[0].get_color()
        axes[1].errorbar(
            t.loads[ok],
            100 * (t.freq_hz[ok] / f0 - 1),
            yerr=200 * t.freq_std[ok] / f0,
            fmt="o-",
            ms=4,
            capsize=3,
            color=c,
        )
        axes[2].errorbar(
            t.loads[ok], 100 * t.damping[ok], yerr=200 * t.damping_std[ok], fmt="o-", ms=4, capsize=3, color=c
        )
    axes[0].set(xlabel="load [N·m]", ylabel="natural frequency [Hz]", title="(a) tracked modes (±2σ) and the seed's")
    axes[1].set(xlabel="load [N·m]", ylabel="change from first load [%]", title="(b) frequency change with load (±2σ)")
    axes[2].set(xlabel="load [N·m]", ylabel="damping ratio [%]", title="(c) damping (±2σ)")
    axes[0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0), title="track (first load)")
    axes[2].legend(fontsize=7)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(f"Modes tracked across loads ({len(shown)} tracks; seed Fig. 14)")
    return axes
