"""Automatic order detection: the significant orders of a recording, from its rpm–order map, grouped into harmonic
families and sideband pairs (docs/algorithms.md §4.4). The numerics are in the Rust core."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._validate import integer, optional, positive
from .order import OrderMap, ShaftAngle, order_map

__all__ = ["DetectedOrder", "DetectedOrders", "OrderFamily", "SidebandPair", "detect_orders"]

_MAX_MAP_ORDER = 200.0  # default ceiling of the map, orders


@dataclass(frozen=True)
class DetectedOrder:
    """One significant order.

    Attributes
    ----------
    order : float
        Cycles per reference revolution (the median of its peaks' positions, refined off the map's lines).
    level : float
        Highest band reading (three lines) over the blocks and channels, peak amplitude in the unit of x (an order
        of another shaft crossing it adds to it where it passes).
    level_db : float
        ``level`` in dB re the strongest detected order.
    persistence : float
        Largest fraction of the map's blocks it peaks in, over the channels.
    channel : str
        The channel of that fraction.
    family : int or None
        Index of its family in :attr:`DetectedOrders.families`.
    harmonic, sideband : int or None
        Its place l·f₀ + s·c in the family (s = −1, 0 or +1).
    """

    order: float
    level: float
    level_db: float
    persistence: float
    channel: str
    family: int | None = None
    harmonic: int | None = None
    sideband: int | None = None

    @property
    def label(self) -> str:
        """``"51.556 (F0: 4·f0+c)"``-style text."""
        if self.family is None or self.harmonic is None:
            return f"{self.order:.3f}"
        side = {0: "", 1: "+c", -1: "−c"}[self.sideband or 0]
        return f"{self.order:.3f} (F{self.family}: {self.harmonic}·f0{side})"


@dataclass(frozen=True)
class OrderFamily:
    """Orders l·f₀ + s·c: a fundamental with its harmonics and, if ``sideband`` is set, their sidebands.

    ``members`` are indices into :attr:`DetectedOrders.orders`."""

    fundamental: float
    sideband: float | None
    members: tuple[int, ...]


@dataclass(frozen=True)
class SidebandPair:
    """Two detected orders at ``centre ± spacing`` (the centre itself need not be detected); ``lower`` and
    ``upper`` index :attr:`DetectedOrders.orders`; ``family`` is set when both belong to one."""

    lower: int
    upper: int
    centre: float
    spacing: float
    family: int | None


@dataclass(frozen=True, eq=False)
class DetectedOrders:
    """What :func:`detect_orders` found: the orders (ascending), their families and sideband pairs, and the map.

    Examples
    --------
    A run-up from 600 to 3000 rpm in 8 s at 4 kHz, a signal of orders 10 (1 m/s² peak) and 20 (0.5 m/s²) with
    sidebands 10 ± 0.5 (0.2 m/s², a modulation at half the shaft speed), and a one-pulse-per-revolution tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev
    >>> x = np.cos(20 * np.pi * theta) + 0.5 * np.cos(40 * np.pi * theta)
    >>> x += 0.2 * (np.cos(19 * np.pi * theta) + np.cos(21 * np.pi * theta))
    >>> tacho = 5.0 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)
    >>> angle = gearoma.ShaftAngle.from_tacho(tacho, fs)
    >>> found = gearoma.detect_orders(x, fs, angle, max_order=25.0)
    >>> found
    DetectedOrders(4 orders within 40 dB, families: f0=10.0000±0.5000 (4), 1 sideband pairs)
    >>> found.values.round(3).tolist(), [round(d.level_db, 1) for d in found.orders]  # orders, dB re the strongest
    ([9.5, 10.0, 10.5, 20.0], [-14.0, 0.0, -14.0, -6.0])
    >>> [d.label for d in found.strongest(2)]
    ['10.000 (F0: 1·f0)', '20.000 (F0: 2·f0)']
    """

    orders: tuple[DetectedOrder, ...]
    families: tuple[OrderFamily, ...]
    pairs: tuple[SidebandPair, ...]
    order_map: OrderMap = field(repr=False)
    level_db: float = 40.0
    persistence: float = 0.5

    @property
    def values(self) -> np.ndarray:
        """The orders as an array, ascending."""
        return np.array([d.order for d in self.orders])

    def strongest(self, n: int) -> tuple[DetectedOrder, ...]:
        """The `n` strongest orders, ascending."""
        n = integer(n, "n", minimum=1)
        return tuple(sorted(sorted(self.orders, key=lambda d: -d.level)[:n], key=lambda d: d.order))

    def table(self) -> str:
        """The orders as text: order, level, persistence, channel, family membership."""
        lines = [f"{'order':>9}  {'level':>8}  {'persist':>7}  {'channel':<20} family"]
        for d in self.orders:
            fam = "" if d.family is None else d.label.split(" ", 1)[1]
            lines.append(f"{d.order:9.3f}  {d.level_db:6.1f} dB  {d.persistence:7.2f}  {d.channel:<20} {fam}")
        for i, f in enumerate(self.families):
            sb = "" if f.sideband is None else f", sidebands ±{f.sideband:.4f}"
            lines.append(f"F{i}: f0 = {f.fundamental:.4f}{sb}, {len(f.members)} members")
        for p in self.pairs:
            lines.append(
                f"pair {self.orders[p.lower].order:.3f} / {self.orders[p.upper].order:.3f} around {p.centre:.3f}"
            )
        return "\n".join(lines)

    def plot(self, ax=None, *, channel: int | None = None):
        """Each channel's order spectrum (highest over the blocks, dB re the strongest order) with the detected
        orders marked by family, and the detection level; returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
        om = self.order_map
        ref = max((d.level for d in self.orders), default=1.0)
        rows = range(om.values.shape[0]) if channel is None else [channel]
        with np.errstate(divide="ignore"):
            for c in rows:
                ax.plot(om.orders, 20 * np.log10(om.values[c].max(axis=1) / ref), lw=0.6, label=om.channels[c])
        colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        for d in self.orders:
            col = "k" if d.family is None else colours[(d.family + 2) % len(colours)]
            ax.plot(d.order, d.level_db, "v", color=col, ms=6)
        ax.axhline(-self.level_db, color="0.5", ls=":", lw=0.8, label=f"level −{self.level_db:g} dB")
        ax.set_ylim(-self.level_db - 30, 5)
        ax.set_xlabel("order")
        ax.set_ylabel("dB re the strongest order")
        n_fam = len(self.families)
        ax.set_title(
            f"{len(self.orders)} orders in {n_fam} famil{'y' if n_fam == 1 else 'ies'} (▼ by family; black: none)"
        )
        ax.legend(loc="upper right", fontsize="small")
        return ax

    def __len__(self) -> int:
        return len(self.orders)

    def __repr__(self) -> str:
        fams = ", ".join(
            f"f0={f.fundamental:.4f}" + ("" if f.sideband is None else f"±{f.sideband:.4f}") + f" ({len(f.members)})"
            for f in self.families
        )
        return (
            f"DetectedOrders({len(self.orders)} orders within {self.level_db:g} dB, "
            f"families: {fams or 'none'}, {len(self.pairs)} sideband pairs)"
        )


def _pairs(orders: list[float], fams: list[OrderFamily], family_of: list[int | None], tol: float):
    """Sideband pairs: l·f₀ − c and l·f₀ + c of a family, and, among the other orders, two around a third."""
    out: list[SidebandPair] = []
    for fi, f in enumerate(fams):
        if f.sideband is None:
            continue
        for i in f.members:
            for j in f.members:
                if orders[j] > orders[i] and abs(orders[j] - orders[i] - 2 * f.sideband) <= 2 * tol:
                    out.append(SidebandPair(i, j, 0.5 * (orders[i] + orders[j]), 0.5 * (orders[j] - orders[i]), fi))
    loose = [i for i in range(len(orders)) if family_of[i] is None]
    for m in range(len(orders)):
        for i in loose:
            for j in loose:
                lo, mid, hi = orders[i], orders[m], orders[j]
                if lo < mid < hi and abs((mid - lo) - (hi - mid)) <= tol and hi - mid <= 0.25 * mid:
                    out.append(SidebandPair(i, j, mid, 0.5 * (hi - lo), None))
    return out


def detect_orders(
    x,
    fs: float,
    angle: ShaftAngle,
    *,
    max_order: float | None = None,
    n: int | None = None,
    level_db: float = 40.0,
    persistence: float = 0.5,
    snr_db: float = 10.0,
    revs_per_block: float = 20.0,
    channels=None,
) -> DetectedOrders:
    """The significant orders of a run-up or run-down: lines of the rpm–order map that stay put while the speed
    changes, grouped into harmonic families and sideband pairs.

    The map has Hann blocks of ``revs_per_block`` revolutions (lines 1/revs_per_block apart: 0.05 orders by
    default, so 4·f₀ and 4·f₀ + c 0.2 orders apart are four lines apart). In each block and channel a peak is a
    local maximum ``snr_db`` above the median of the lines within ±1 order; its order is refined off the lines.
    An order is a cluster of peaks that, in some channel, shows in at least ``persistence`` of the blocks (a
    resonance, a fixed frequency, moves across orders and does not), kept if its highest band reading is
    within ``level_db`` of the strongest order's. Families l·f₀ + s·c (s = −1, 0, +1) are fitted to the orders
    (docs/algorithms.md §4.4) within 0.4 lines.

    Parameters
    ----------
    x : array_like, shape (n,) or (n_channels, n)
        Signal(s), any unit.
    fs : float
        Sampling rate, Hz.
    angle : ShaftAngle
        Reference-shaft angle (tacho, speed trace or tacholess); its speed must vary by at least 10 %.
    max_order : float, optional
        Highest order searched (default: the alias-free 0.4·fs at the top speed, at most 200).
    n : int, optional
        Keep only the `n` strongest orders (default: all significant ones).
    level_db : float
        Orders more than this far below the strongest are dropped, dB.
    persistence : float
        Fraction of the blocks an order must peak in, (0, 1].
    snr_db : float
        Height of a peak above the local median level, dB.
    revs_per_block : float
        Block length of the map, revolutions (its order resolution is the inverse).
    channels : sequence of str, optional
        Channel names.

    Returns
    -------
    DetectedOrders

    Raises
    ------
    ValueError
        ``angle``: a constant speed (orders cannot be told from fixed frequencies); ``revs_per_block``: fewer than
        four blocks in the record; or any bad argument, named.

    Examples
    --------
    A run-up from 600 to 3000 rpm in 8 s at 4 kHz, a signal of orders 10 (1 m/s² peak) and 20 (0.5 m/s²) with
    sidebands 10 ± 0.5 (0.2 m/s², a modulation at half the shaft speed), and a one-pulse-per-revolution tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev
    >>> x = np.cos(20 * np.pi * theta) + 0.5 * np.cos(40 * np.pi * theta)
    >>> x += 0.2 * (np.cos(19 * np.pi * theta) + np.cos(21 * np.pi * theta))
    >>> tacho = 5.0 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)
    >>> angle = gearoma.ShaftAngle.from_tacho(tacho, fs)
    >>> found = gearoma.detect_orders(x, fs, angle, max_order=25.0)
    >>> print(found.table())
        order     level  persist  channel              family
        9.500   -14.0 dB     1.00  ch0                  (F0: 1·f0−c)
       10.000     0.0 dB     1.00  ch0                  (F0: 1·f0)
       10.500   -14.0 dB     1.00  ch0                  (F0: 1·f0+c)
       20.000    -6.0 dB     1.00  ch0                  (F0: 2·f0)
    F0: f0 = 10.0000, sidebands ±0.5000, 4 members
    pair 9.500 / 10.500 around 10.000
    """
    level_db = positive(level_db, "level_db")
    revs_per_block = positive(revs_per_block, "revs_per_block")
    n = optional(integer, n, "n", minimum=1)
    if not isinstance(angle, ShaftAngle):
        raise TypeError(f"angle: expected a gearoma.ShaftAngle, got {type(angle).__name__}")
    fs = positive(fs, "fs")
    if max_order is None:
        # The exact top speed, not a sampled one: the order map refuses any order above 0.4·fs at it.
        max_order = min(0.4 * fs * 60 / angle.top_rpm, _MAX_MAP_ORDER)
    om = order_map(
        x, fs, angle, max_order=positive(max_order, "max_order"), revs_per_block=revs_per_block, channels=channels
    )
    found = _core.detect_orders(
        om.orders,
        om.values,
        om.rpm,
        snr_db=positive(snr_db, "snr_db"),
        background=max(8, round(om.revs_per_block)),
        persistence=positive(persistence, "persistence"),
        level_db=level_db,
    )
    keep = np.argsort(-found.level, kind="stable")[: n if n is not None else found.level.size]
    keep = np.sort(keep)
    orders = [float(o) for o in found.order[keep]]
    tol = 0.4 / om.revs_per_block
    fits = _core.group_orders(orders, tol)
    family_of: list[int | None] = [None] * len(orders)
    place: list[tuple[int | None, int | None]] = [(None, None)] * len(orders)
    fams: list[OrderFamily] = []
    for fi, f in enumerate(fits):
        members = tuple(int(i) for i in f.index)
        fams.append(OrderFamily(float(f.fundamental), f.sideband, members))
        for i, l, s in zip(members, f.harmonic, f.side):
            family_of[i] = fi
            place[i] = (int(l), int(s))
    ref = float(found.level.max()) if found.level.size else 1.0
    detected = tuple(
        DetectedOrder(
            o,
            float(found.level[k]),
            float(20 * np.log10(found.level[k] / ref)),
            float(found.persistence[k]),
            om.channels[int(found.channel[k])],
            family_of[i],
            *place[i],
        )
        for i, (o, k) in enumerate(zip(orders, keep))
    )
    pairs = tuple(_pairs(orders, fams, family_of, tol))
    return DetectedOrders(detected, tuple(fams), pairs, om, level_db, float(persistence))
