"""The analysis chain on any recording, measured or simulated: tacho (or speed trace, or the vibration's own ridge)
→ shaft angle → spectrogram and order map → the orders to analyse → their order functions → OBMA with automatic
selection.

``python -m gearoma analyze FILE`` runs it on a measurement; :func:`gearoma.paper_study` runs the same function on
each simulated run-up (``run.to_recording()``), with candidate orders that its model predicts
(:func:`gearoma.study.mesh_candidates`) and OBMA in the carrier frame. Without candidates, the orders come from the
user or from :func:`gearoma.detect_orders`, and the modes are identified in the housing frame.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from . import _core
from ._spectrogram import Spectrogram
from ._validate import choice, flag, integer, optional, pair, positive, real_scalar
from .detect import DetectedOrders, detect_orders
from .modal import ModalResult, Stabilization, SweepRateWarning, obma
from .modal.obma import supported_order
from .order import METHODS, OrderFunction, OrderMap, ShaftAngle, order_function, order_map
from .recording import SPEED_UNITS, Recording

__all__ = ["AnalysedOrder", "Analysis", "AnalysisSettings", "FrameOrderFunction", "OrderCandidate", "analyze"]

#: The display spectrogram of the chain: Hamming frames of 2 Hz/line, half overlapping (the seed's Fig. 9/10).
SPECTROGRAM: dict[str, Any] = {"resolution": 2.0, "window": "hamming", "overlap": 0.5}
FRAMES = ("fixed", "carrier")
_MAX_MAP_ORDER = 200.0  # default ceiling of the order map, orders
_SAME_ORDER = 0.01  # a user order this close to a candidate is that candidate, orders


@dataclass(frozen=True)
class OrderCandidate:
    """An order that the machine's kinematics says may carry the response, e.g. a gear-mesh harmonic.

    ``order`` is in cycles per tacho-shaft revolution (what a housing sensor sees); ``harmonic`` l groups a family
    (mesh-cycle harmonic l and its sidebands), ``sideband`` s is 0 (l·gmf) or ±1 (l·gmf ± carrier) and
    ``excitation`` is the order of the exciting harmonic in the frame where the modes live (l·gmf in the carrier
    frame), used by ``frame="carrier"``."""

    order: float
    harmonic: int
    sideband: int
    excitation: float


@dataclass(frozen=True)
class AnalysedOrder:
    """An order the chain analysed: its value, where it comes from and how strongly it shows in the order map.

    Examples
    --------
    A recording of a run-up from 600 to 3000 rpm in 8 s: an accelerometer whose order 10 drives a 300 Hz mode with
    5 % damping (the steady response of a single-mode accelerance), and a one-pulse-per-revolution tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs  # 8 s
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev: 600 → 3000 rpm
    >>> r = 10 * (10 + 5 * t) / 300.0  # order 10's frequency over the mode's
    >>> h = r**2 / (1 - r**2 + 0.1j * r)  # the mode's accelerance, 5 % damping
    >>> x = np.real(h * np.exp(20j * np.pi * theta))  # its response to order 10, m/s²
    >>> tacho = 5 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)  # V, 1 pulse/rev
    >>> data, names, units = np.vstack([x, tacho]), ["acc", "tacho"], ["m/s^2", "V"]
    >>> rec = gearoma.Recording(data, fs, names, units, tacho_channel="tacho")
    >>> first = gearoma.analyze(rec, orders=[10.0], max_model_order=16).orders[0]
    >>> first
    AnalysedOrder(order=10.0, harmonic=None, sideband=None, level_db=0.0, source='user', excitation=10.0)
    >>> first.label
    '10.000'

    A mesh harmonic of the paper bench, as :func:`gearoma.study.mesh_candidates` names it:

    >>> from gearoma.study import AnalysedOrder
    >>> AnalysedOrder(64.197, 5, 0, -3.0, "mesh harmonic").label
    '64.197 (5×GMF)'
    """

    order: float
    harmonic: int | None  # mesh-cycle harmonic l (None for an order that is no candidate)
    sideband: int | None  # s: 0 ring rotation, ±1 ring translation seen at l·f_m ± f_c
    level_db: float  # peak of the order cut over rpm and channels, dB re the strongest candidate (or analysed order)
    source: str  # "mesh harmonic" (a candidate), "user" or "detected"
    excitation: float = math.nan  # order of the excitation in the modes' frame (default: `order`)

    def __post_init__(self) -> None:
        if math.isnan(self.excitation):
            object.__setattr__(self, "excitation", float(self.order))

    @property
    def label(self) -> str:
        if self.harmonic is None or self.sideband is None:
            return f"{self.order:.3f}"
        s = {0: "", 1: "+c", -1: "−c"}[self.sideband]
        return f"{self.order:.3f} ({self.harmonic}×GMF{s})"


@dataclass(frozen=True, eq=False)
class FrameOrderFunction:
    """An order function on the frequency axis of the frame where its excitation lives (what OBMA fits).

    A mesh harmonic l seen through a carrier sideband s (order l·gmf + s·c) is excited at the carrier-frame
    frequency l·f_m, where the model's modes are; its housing-frame frequency is (l·gmf + s·c)·rpm/60.

    ``order`` in cycles per tacho-shaft revolution, ``freq_hz`` in Hz, ``values`` (n_channels, n) complex peak
    amplitudes in the unit of the recording's channels, ``rpm`` in rev/min and ``time`` in s, per block.

    Examples
    --------
    A recording of a run-up from 600 to 3000 rpm in 8 s: an accelerometer whose order 10 drives a 300 Hz mode with
    5 % damping (the steady response of a single-mode accelerance), and a one-pulse-per-revolution tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs  # 8 s
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev: 600 → 3000 rpm
    >>> r = 10 * (10 + 5 * t) / 300.0  # order 10's frequency over the mode's
    >>> h = r**2 / (1 - r**2 + 0.1j * r)  # the mode's accelerance, 5 % damping
    >>> x = np.real(h * np.exp(20j * np.pi * theta))  # its response to order 10, m/s²
    >>> tacho = 5 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)  # V, 1 pulse/rev
    >>> data, names, units = np.vstack([x, tacho]), ["acc", "tacho"], ["m/s^2", "V"]
    >>> rec = gearoma.Recording(data, fs, names, units, tacho_channel="tacho")
    >>> fitted = gearoma.analyze(rec, orders=[10.0], max_model_order=16).obma_inputs[0]
    >>> fitted.order, fitted.channels, fitted.values.shape
    (10.0, ('acc',), (1, 949))
    >>> bool(np.allclose(fitted.freq_hz, fitted.order * fitted.rpm / 60))  # fixed frame: order·rpm/60, Hz
    True
    """

    order: float
    freq_hz: np.ndarray
    values: np.ndarray
    rpm: np.ndarray
    channels: tuple[str, ...]
    time: np.ndarray | None = None  # s, for the sweep rate of each mode (docs/algorithms.md §3.7)


def _floats(x, name: str) -> tuple[float, ...]:
    if isinstance(x, (str, bytes)) or not isinstance(x, (Sequence, np.ndarray)):
        raise TypeError(f"{name}: expected a sequence of numbers, got {type(x).__name__}")
    return tuple(real_scalar(v, name) for v in x)


@dataclass(frozen=True)
class AnalysisSettings:
    """Every setting of :func:`analyze` (SI units, orders in cycles per tacho-shaft revolution).

    Attributes
    ----------
    channels : tuple of str, optional
        Response channels (default: every channel but the tacho).
    orders : tuple of float, optional
        Orders to analyse. Without ``candidates``: exactly these (default: the ``n_orders`` strongest orders that
        :func:`gearoma.detect_orders` finds). With candidates: analysed besides the picked ones.
    candidates : tuple of OrderCandidate
        Orders the kinematics predicts (:func:`gearoma.study.mesh_candidates`): each is analysed when its order cut
        in the order map peaks within ``order_level_db`` of the strongest candidate and within ``family_level_db``
        of the strongest member of its harmonic family.
    ppr : int
        Tacho pulses per revolution.
    speed_channel : str, optional
        Take the shaft angle from this speed-trace channel (unit ``"rpm"`` or ``"Hz"``) instead of the tacho
        (default: the recording's tacho, else its ``speed_channel``).
    tacholess : float, optional
        Take the shaft angle from the ridge of this order in the analysed channels
        (:meth:`gearoma.ShaftAngle.from_vibration`, with ``rpm_range`` and ``sidebands``); the angle zero is then
        unknown and order phases are relative.
    rpm_range : (float, float), optional
        Speed range of the tacholess ridge, rpm.
    sidebands : tuple of float
        Sideband spacings of the tacholess ridge's family, orders (e.g. the carrier order).
    n_orders : int
        Number of detected orders analysed without orders or candidates.
    map_revs : float
        Blocks of the order map, revolutions.
    max_order : float, optional
        Highest order of the map (default: the alias-free 0.4·fs at the top speed, at most 200).
    order_level_db, family_level_db : float
        Candidate picking thresholds, dB.
    method : str
        Order functions: ``"cot"``, ``"tvdft"`` or ``"vold_kalman"`` (the last two estimate a harmonic family
        jointly; orders without a family are estimated jointly with each other).
    revs_per_block, overlap : float
        Order-function blocks in revolutions and their overlap fraction. With COT, orders closer than the blocks'
        Hann main lobe (2/``revs_per_block``) cannot be told apart: only the strongest of them enters OBMA.
    bandwidth_orders : float
        Vold–Kalman bandwidth, orders.
    channel_level_db : float, optional
        A channel enters OBMA for an order only within this many dB of that order's strongest channel (None: all).
    frame : str
        ``"fixed"``: OBMA on the housing-frame frequency order·rpm/60; ``"carrier"``: on the frequency of each
        candidate's excitation (needs candidates).
    band : (float, float), optional
        OBMA band, Hz (default: the span of the order functions).
    max_model_order : int or "auto"
        Highest pLSCF model order; ``"auto"``: the order at which the count of stable clusters saturates, up to
        128 (:func:`gearoma.obma`). An order that a short record's order functions cannot support (fewer
        equations than unknowns) is lowered to the highest they do, with a ``UserWarning`` and a note.
    refine : bool
        True (default): the selected poles refined by nonlinear least squares on the LSFD model
        (:func:`gearoma.obma`'s `refine`, docs/algorithms.md §3.3); False: the pLSCF cluster medians.

    Examples
    --------
    >>> import gearoma
    >>> s = gearoma.AnalysisSettings(orders=[64.0], band=(300.0, 1100.0), max_model_order=24)
    >>> s.orders, s.band, s.method
    ((64.0,), (300.0, 1100.0), 'cot')

    A bad setting raises at once, naming it:

    >>> gearoma.AnalysisSettings(overlap=1.5)
    Traceback (most recent call last):
    ValueError: overlap: must be in [0, 1), got 1.5
    """

    channels: tuple[str, ...] | None = None
    orders: tuple[float, ...] | None = None
    candidates: tuple[OrderCandidate, ...] = ()
    ppr: int = 1
    speed_channel: str | None = None
    tacholess: float | None = None
    rpm_range: tuple[float, float] | None = None
    sidebands: tuple[float, ...] = ()
    n_orders: int = 3
    map_revs: float = 16.0
    max_order: float | None = None
    order_level_db: float = 30.0
    family_level_db: float = 10.0
    method: str = "cot"
    revs_per_block: float = 1.0
    overlap: float = 0.75
    bandwidth_orders: float = 0.05
    channel_level_db: float | None = 20.0
    frame: str = "fixed"
    band: tuple[float, float] | None = None
    max_model_order: int | str = 32
    refine: bool = True

    def __post_init__(self) -> None:
        """Normalise (sequences to tuples) and check every setting: TypeError/ValueError naming it."""
        put = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        if self.channels is not None:
            if isinstance(self.channels, str) or not all(isinstance(c, str) for c in self.channels):
                raise TypeError(f"channels: expected a sequence of channel names, got {self.channels!r}")
            if not self.channels:
                raise ValueError("channels: at least one channel is needed")
            put("channels", tuple(self.channels))
        if self.orders is not None:
            put("orders", tuple(positive(o, "orders") for o in _floats(self.orders, "orders")))
        if not all(isinstance(c, OrderCandidate) for c in self.candidates):
            raise TypeError("candidates: expected OrderCandidate objects")
        put("candidates", tuple(self.candidates))
        put("ppr", integer(self.ppr, "ppr", minimum=1))
        if self.speed_channel is not None and not isinstance(self.speed_channel, str):
            raise TypeError(f"speed_channel: expected a channel name, got {type(self.speed_channel).__name__}")
        put("tacholess", optional(positive, self.tacholess, "tacholess"))
        rpm_range = optional(pair, self.rpm_range, "rpm_range", increasing=True)
        if rpm_range is not None and rpm_range[0] <= 0:
            raise ValueError(f"rpm_range: expected (low, high) rpm with 0 < low < high, got {self.rpm_range}")
        if self.tacholess is not None and rpm_range is None:
            raise ValueError("rpm_range: a tacholess analysis needs the speed range (low, high) rpm to search")
        if self.tacholess is not None and self.speed_channel is not None:
            raise ValueError("tacholess: give either tacholess or speed_channel, not both")
        put("rpm_range", rpm_range)
        put("sidebands", tuple(positive(c, "sidebands") for c in _floats(self.sidebands, "sidebands")))
        put("n_orders", integer(self.n_orders, "n_orders", minimum=1))
        if not (isinstance(self.max_model_order, str) and self.max_model_order == "auto"):
            if isinstance(self.max_model_order, str):
                raise ValueError(f"max_model_order: expected an integer >= 2 or 'auto', got {self.max_model_order!r}")
            put("max_model_order", integer(self.max_model_order, "max_model_order", minimum=2))
        for name in ("map_revs", "revs_per_block", "bandwidth_orders"):
            put(name, positive(getattr(self, name), name))
        for name in ("order_level_db", "family_level_db"):
            put(name, positive(getattr(self, name), name, allow_zero=True))
        put("channel_level_db", optional(positive, self.channel_level_db, "channel_level_db", allow_zero=True))
        put("max_order", optional(positive, self.max_order, "max_order"))
        overlap = real_scalar(self.overlap, "overlap")
        if not 0 <= overlap < 1:
            raise ValueError(f"overlap: must be in [0, 1), got {overlap}")
        put("overlap", overlap)
        choice(self.method, "method", METHODS)
        choice(self.frame, "frame", FRAMES)
        band = optional(pair, self.band, "band", increasing=True)
        if band is not None and band[0] < 0:
            raise ValueError(f"band: expected (low, high) Hz with 0 <= low < high, got {self.band}")
        put("band", band)
        put("refine", flag(self.refine, "refine"))


@dataclass(frozen=True, eq=False)
class Analysis:
    """Everything :func:`analyze` computed on one recording.

    Examples
    --------
    A recording of a run-up from 600 to 3000 rpm in 8 s: an accelerometer whose order 10 drives a 300 Hz mode with
    5 % damping (the steady response of a single-mode accelerance), and a one-pulse-per-revolution tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs  # 8 s
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev: 600 → 3000 rpm
    >>> r = 10 * (10 + 5 * t) / 300.0  # order 10's frequency over the mode's
    >>> h = r**2 / (1 - r**2 + 0.1j * r)  # the mode's accelerance, 5 % damping
    >>> x = np.real(h * np.exp(20j * np.pi * theta))  # its response to order 10, m/s²
    >>> tacho = 5 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)  # V, 1 pulse/rev
    >>> data, names, units = np.vstack([x, tacho]), ["acc", "tacho"], ["m/s^2", "V"]
    >>> rec = gearoma.Recording(data, fs, names, units, tacho_channel="tacho")
    >>> a = gearoma.analyze(rec, orders=[10.0], max_model_order=16)
    >>> a.angle
    ShaftAngle(238.00 rev over 0.0976–7.9800 s, ppr=1, 239 knots)
    >>> [p.label for p in a.orders], a.order_functions[0].values.shape
    (['10.000'], (1, 949))
    >>> a.modes.freq_hz.round(1).tolist(), (100 * a.modes.damping).round(1).tolist()
    ([300.0], [5.0])
    >>> a.shape_rows  # the (order, channel) of each row of the mode shapes
    [(AnalysedOrder(order=10.0, harmonic=None, sideband=None, level_db=0.0, source='user', excitation=10.0), 'acc')]
    >>> print(a.summary().splitlines()[0])
    Recording(2 channels × 32000 samples at 4000 Hz, 8.000 s: acc [m/s^2], tacho [V] (tacho))
    """

    recording: Recording
    settings: AnalysisSettings  # as used: channels and max_order resolved
    angle: ShaftAngle
    spectrogram: Spectrogram  # unpacks as (f Hz, t s, S (n_channels, n_f, n_t) unit²)
    order_map: OrderMap
    orders: tuple[AnalysedOrder, ...]
    order_functions: tuple[OrderFunction, ...]  # one per analysed order, every channel
    obma_inputs: tuple[FrameOrderFunction, ...]  # what OBMA fitted: on the frame's axis, channels that see the order
    stabilization: Stabilization
    modes: ModalResult
    notes: tuple[str, ...] = field(default=())
    detection: DetectedOrders | None = None  # what detect_orders found, when it chose the orders

    @property
    def shape_rows(self) -> list[tuple[AnalysedOrder, str]]:
        """The (analysed order, channel) of each row of ``modes.shapes``."""
        by_order = {p.order: p for p in self.orders}
        return [(by_order[fo.order], c) for fo in self.obma_inputs for c in fo.channels]

    def summary(self) -> str:
        """The analysed orders and the identified modes, as printable text."""
        lines = [
            f"{self.recording!r}",
            f"angle: {self.angle}",
            *([] if self.angle.report is None else [f"cleaning: {self.angle.report}"]),
            *([] if self.angle.ridge is None else [f"ridge: {self.angle.ridge}"]),
            "orders: " + ", ".join(p.label for p in self.orders),
            self.modes.table(),
        ]
        return "\n".join(lines + list(self.notes))

    def report(self, out_dir) -> Path:
        """Write ``report.md``/``report.html`` with the spectrogram, order map, order functions, stabilization
        diagram and the modes (also as ``modes.csv``) into `out_dir`; returns the Markdown path."""
        from . import __version__, _figures
        from ._report import Report

        out = Path(out_dir)
        rep = Report(out, f"gearoma analysis of {self.recording.metadata.get('source', 'a recording')}")
        rep.paragraph(f"gearoma {__version__}. {self.recording!r}")
        rep.heading("Identified modes")
        rep.code(self.modes.table())
        self.modes.to_csv(out / "modes.csv")
        rep.paragraph("Also in modes.csv.")
        rep.heading("Shaft angle")
        rep.code("\n".join(str(v) for v in (self.angle, self.angle.report, self.angle.ridge) if v is not None))
        if self.detection is not None:
            rep.heading("Detected orders")
            rep.code(self.detection.table())
        first = self.settings.channels[0] if self.settings.channels else ""
        unit = self.recording.units[self.recording.index(first)]
        _figures.add_analysis_figures(rep, self, channel=0, unit=unit)
        rep.heading("Settings")
        rep.code("\n".join(f"{k} = {v}" for k, v in asdict(self.settings).items()))
        return rep.write()


def _level(om: OrderMap, order: float) -> float:
    # Three lines: narrower than the carrier-sideband spacing (0.1975) on a 16-revolution map.
    return float(np.nanmax(om.order_cut(order, width=3.0 / om.revs_per_block)))


def _db(level: float, ref: float) -> float:
    with np.errstate(divide="ignore"):
        return float(20 * np.log10(level / ref))


def _strongest_lines(om: OrderMap, n: int, spacing: float) -> list[float]:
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


def _pick_orders(
    om: OrderMap, s: AnalysisSettings, notes: list[str], detection: DetectedOrders | None
) -> list[AnalysedOrder]:
    """The candidates that carry the response in the order map, else the strongest detected orders; plus the
    user's orders."""
    top = float(om.orders[-1])
    cands = [c for c in s.candidates if c.order <= top]
    picked: list[AnalysedOrder] = []
    ref = math.nan
    if cands:
        levels = [_level(om, c.order) for c in cands]
        ref = max(levels)
        family_best: dict[int, float] = {}
        for c, lv in zip(cands, levels):
            family_best[c.harmonic] = max(family_best.get(c.harmonic, 0.0), lv)
        picked = [
            AnalysedOrder(c.order, c.harmonic, c.sideband, _db(lv, ref), "mesh harmonic", c.excitation)
            for c, lv in zip(cands, levels)
            if lv >= ref * 10 ** (-s.order_level_db / 20)
            and lv >= family_best[c.harmonic] * 10 ** (-s.family_level_db / 20)
        ]
    own: list[tuple[float, str]] = [(o, "user") for o in s.orders or ()]
    if not cands and s.orders is None and detection is not None:
        own = [(d.order, "detected") for d in detection.strongest(s.n_orders)]
        notes.append(f"orders: the {len(own)} strongest of the {len(detection)} that detect_orders found")
    elif not cands and s.orders is None:
        own = [(o, "strongest line") for o in _strongest_lines(om, s.n_orders, 2.0 / s.revs_per_block)]
    if not (own or picked):
        raise ValueError("orders: none to analyse")
    # A user's order may lie up to max_order (the band the map was asked for), above the map's top line (max_order
    # rounded down to the line spacing): its three-line reading still has lines.
    limit = top if s.max_order is None else max(top, s.max_order)
    for o, _ in own:
        if not o <= limit:
            raise ValueError(f"orders: {o} is outside the analysed order range (0, max_order = {limit:g}]")
    own_levels = [_level(om, o) for o, _ in own]
    if not cands:
        ref = max(own_levels)
    for (o, source), lv in zip(own, own_levels):
        near = min(cands, key=lambda c: abs(c.order - o), default=None)
        picked = [p for p in picked if abs(p.order - o) > _SAME_ORDER]
        if near is not None and abs(near.order - o) < _SAME_ORDER:
            picked.append(AnalysedOrder(o, near.harmonic, near.sideband, _db(lv, ref), source, near.excitation))
        else:
            picked.append(AnalysedOrder(o, None, None, _db(lv, ref), source))
    return sorted(picked, key=lambda p: p.order)


def _order_functions(x, fs, angle, picked: list[AnalysedOrder], s: AnalysisSettings) -> list[OrderFunction]:
    """The order function of every picked order, all channels. With "tvdft"/"vold_kalman" the other members of a
    harmonic family are estimated jointly (carrier sidebands are 0.1975 orders apart), and orders without a family
    jointly with each other."""
    out = []
    loose = [p.order for p in picked if p.harmonic is None]
    for p in picked:
        kw: dict = dict(method=s.method, revs_per_block=s.revs_per_block, overlap=s.overlap, channels=s.channels)
        if s.method != "cot":
            if p.harmonic is not None:
                kw["compensate"] = [
                    c.order for c in s.candidates if c.harmonic == p.harmonic and c.sideband != p.sideband
                ]
            else:
                kw["compensate"] = [o for o in loose if o != p.order]
        if s.method == "vold_kalman":
            kw["bandwidth_orders"] = s.bandwidth_orders
        out.append(order_function(x, fs, angle, p.order, **kw))
    return out


def _block_lags(s: AnalysisSettings) -> int | None:
    """Lags (in blocks) at which two order-function blocks share samples: ⌈1/(1 − overlap)⌉ − 1; beyond them the
    noise of the lines is uncorrelated. None for Vold–Kalman, whose envelope lines are not blocks."""
    if s.method == "vold_kalman":
        return None
    return math.ceil(1.0 / (1.0 - s.overlap) - 1e-9) - 1


def _block_means(a: np.ndarray, where: np.ndarray, count: np.ndarray) -> np.ndarray:
    """The mean of the columns of `a` (rows × blocks) over the blocks that share a group `where` (count each)."""
    return np.stack([np.bincount(where, r.real) + 1j * np.bincount(where, r.imag) for r in a]) / count


def _obma_inputs(
    picked: list[AnalysedOrder], ofs: list[OrderFunction], s: AnalysisSettings, notes: list[str]
) -> list[FrameOrderFunction]:
    """The analysed orders that enter OBMA, each on its frame's frequency axis with only the channels within
    `channel_level_db` of that order's strongest channel (a channel that does not see an order adds only noise).

    COT blocks of N revolutions cannot tell apart orders closer than their Hann main lobe (2/N orders): of such a
    group only the strongest enters the fit (the others would be copies of it, leaked). TVDFT and Vold–Kalman
    estimate them jointly, so they stay."""
    resolution = 2.0 / s.revs_per_block if s.method == "cot" else 0.0
    chosen: list[tuple[AnalysedOrder, OrderFunction]] = []
    for p, of in sorted(zip(picked, ofs), key=lambda po: -po[0].level_db):
        if all(abs(p.order - q.order) >= resolution for q, _ in chosen):
            chosen.append((p, of))
        else:
            notes.append(f"order {p.label}: within the COT main lobe of a stronger order, not fitted")
    out = []
    for p, of in sorted(chosen, key=lambda po: po[0].order):
        keep = np.ones(len(of.channels), bool)
        if s.channel_level_db is not None:
            peak = np.nanmax(np.abs(of.values), axis=1)
            keep = peak >= peak.max() * 10 ** (-s.channel_level_db / 20)
        excitation = p.excitation if s.frame == "carrier" else p.order
        channels = tuple(c for c, k in zip(of.channels, keep) if k)
        freq, values, rpm, time = excitation * of.rpm / 60, of.values[keep], of.rpm, of.time
        uniq, where, count = np.unique(freq, return_inverse=True, return_counts=True)
        if uniq.size < freq.size:
            # Blocks at one speed (a plateau, or a speed trace that repeats a value) share a frequency, which OBMA
            # cannot take twice: their mean enters, once.
            notes.append(f"order {p.label}: {freq.size - uniq.size} blocks repeat a frequency, averaged")
            values = _block_means(values, where, count)
            rpm = _block_means(rpm[None, :], where, count)[0].real
            time = None if time is None else _block_means(time[None, :], where, count)[0].real
            freq = uniq
        out.append(FrameOrderFunction(p.order, freq, values, rpm, channels, time))
    return out


def settings_of(settings: AnalysisSettings | None, options: dict) -> AnalysisSettings:
    """`settings` (default :class:`AnalysisSettings`) with the fields in `options` replaced, checked."""
    if settings is not None and not isinstance(settings, AnalysisSettings):
        raise TypeError(f"settings: expected AnalysisSettings, got {type(settings).__name__}")
    known = {f.name for f in fields(AnalysisSettings)}
    for name in options:
        if name not in known:
            raise TypeError(f"{name}: not a setting of analyze; settings: {', '.join(sorted(known))}")
    s = replace(settings or AnalysisSettings(), **options)
    if s.frame == "carrier" and not s.candidates:
        raise ValueError("frame: 'carrier' needs candidates (their excitation order in the carrier frame)")
    return s


def analyze(recording: Recording, settings: AnalysisSettings | None = None, **options) -> Analysis:
    """Order-based modal analysis of a recording: tacho → shaft angle, spectrogram, order map, the orders to analyse,
    their order functions, OBMA with automatic selection.

    Parameters
    ----------
    recording : Recording
        With a tacho channel (``recording.tacho_channel``) or a speed trace (``recording.speed_channel``), or
        analysed tacholess (settings ``tacholess`` and ``rpm_range``).
    settings : AnalysisSettings, optional
        Every setting (defaults: :class:`AnalysisSettings`).
    **options
        Any field of :class:`AnalysisSettings`, overriding `settings`: e.g. ``channels``, ``orders``, ``ppr``,
        ``speed_channel``, ``tacholess`` and ``rpm_range``, ``revs_per_block``, ``band`` (Hz), ``max_model_order``,
        ``max_order``, ``method``, ``candidates``.

    Returns
    -------
    Analysis
        With ``settings`` as used (channels and max_order resolved): ``analyze(recording, result.settings)``
        repeats the analysis bit for bit.

    Examples
    --------
    A recording of a run-up from 600 to 3000 rpm in 8 s: an accelerometer whose order 10 drives a 300 Hz mode with
    5 % damping (the steady response of a single-mode accelerance), and a one-pulse-per-revolution tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs  # 8 s
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev: 600 → 3000 rpm
    >>> r = 10 * (10 + 5 * t) / 300.0  # order 10's frequency over the mode's
    >>> h = r**2 / (1 - r**2 + 0.1j * r)  # the mode's accelerance, 5 % damping
    >>> x = np.real(h * np.exp(20j * np.pi * theta))  # its response to order 10, m/s²
    >>> tacho = 5 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)  # V, 1 pulse/rev
    >>> data, names, units = np.vstack([x, tacho]), ["acc", "tacho"], ["m/s^2", "V"]
    >>> rec = gearoma.Recording(data, fs, names, units, tacho_channel="tacho")
    >>> a = gearoma.analyze(rec, orders=[10.0], max_model_order=16)
    >>> a.modes.freq_hz.round(1).tolist(), (100 * a.modes.damping).round(1).tolist()
    ([300.0], [5.0])

    Without ``orders`` the chain finds them (:func:`gearoma.detect_orders`) and says so in its notes:

    >>> auto = gearoma.analyze(rec, max_model_order=16)
    >>> [round(p.order, 2) for p in auto.orders], auto.notes
    ([10.0], ('orders: the 1 strongest of the 1 that detect_orders found',))
    >>> auto.modes.freq_hz.round(0).tolist()
    [300.0]
    """
    if not isinstance(recording, Recording):
        raise TypeError(f"recording: expected a Recording, got {type(recording).__name__}")
    s = settings_of(settings, options)
    chans = tuple(recording.response_channels if s.channels is None else s.channels)
    if not chans:
        raise ValueError("channels: no response channel to analyse")
    x = np.vstack([recording.channel(c) for c in chans])
    fs = recording.fs
    notes: list[str] = []
    angle = _shaft_angle(recording, s, x, notes)
    # OBMA needs the orders to sweep: at one speed an order cannot be told from a resonance and its order function
    # covers no band. The 10 % rule of detect_orders (one check in the core), over the whole record.
    _core.check_speed_span(np.append(angle.rpm(np.linspace(*angle.span, 401)), angle.top_rpm), "recording")
    units = {recording.units[recording.index(c)] for c in chans}
    # The report's spectrogram: 2 Hz lines, coarser on a record shorter than 8 frames of them (4 s).
    view = {**SPECTROGRAM, "resolution": max(SPECTROGRAM["resolution"], 8 * fs / x.shape[1])}
    spec = Spectrogram.compute(x, fs, channels=chans, unit=units.pop() if len(units) == 1 else "", **view)
    top_rpm = angle.top_rpm  # the exact maximum: the order map refuses any order above 0.4·fs at it
    limit = min(0.4 * fs * 60 / top_rpm, _MAX_MAP_ORDER)
    max_order = limit if s.max_order is None else s.max_order
    if not max_order <= limit:
        raise ValueError(f"max_order: must be in (0, {limit:.1f}] (0.4·fs at the top speed of {top_rpm:.0f} rpm)")
    s = replace(s, channels=chans, max_order=max_order)
    om = order_map(x, fs, angle, max_order=max_order, revs_per_block=s.map_revs, channels=chans)
    detection = None
    if not s.candidates and s.orders is None:
        try:
            detection = detect_orders(x, fs, angle, max_order=max_order, channels=chans)
        except ValueError as exc:
            # Too few revolutions for the detector's 0.05-order lines, too few lines below max_order, or too few
            # of its blocks to see the speed change (checked over the whole record above): the strongest lines of
            # the map instead.
            if not str(exc).startswith(("revs_per_block:", "max_order:", "angle: the speed only spans")):
                raise
            notes.append(f"orders: the order map's strongest lines, detect_orders cannot search this record ({exc})")
    picked = _pick_orders(om, s, notes, detection)
    ofs = _order_functions(x, fs, angle, picked, s)
    inputs = _obma_inputs(picked, ofs, s, notes)
    model_order = s.max_model_order
    if isinstance(model_order, int):
        # A short record's order functions may give fewer equations than the model order has unknowns: fit the
        # highest order they support (what "auto" starts from), and say so.
        top = supported_order(inputs, band=s.band, compensate=False)
        if 1 <= top < model_order:
            msg = (
                f"max_model_order: lowered from {model_order} to {top}, the highest the order functions' lines "
                "support (a longer record or more orders allow more)"
            )
            notes.append(msg)
            warnings.warn(msg, UserWarning, stacklevel=2)
            model_order = top
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SweepRateWarning)
        try:
            stab, modes = obma(
                inputs,
                max_order=model_order,
                band=s.band,
                compensate=False,
                tol_mac=0.1,
                refine=s.refine,
                noise_lags=_block_lags(s),
            )
        except ValueError as exc:  # obma's max_order is analyze's max_model_order
            if str(exc).startswith("max_order:"):
                raise ValueError(f"max_model_order:{str(exc)[len('max_order:') :]}") from None
            raise
    for w in caught:
        if issubclass(w.category, SweepRateWarning):
            notes.append(f"OBMA: {w.message}")
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    if modes.freq_hz.size == 0:
        lo, hi = s.band or (min(i.freq_hz.min() for i in inputs), max(i.freq_hz.max() for i in inputs))
        msg = (
            f"no stable mode in {lo:.1f}–{hi:.1f} Hz: no pole of the diagram stabilizes across model orders, so the "
            "result has no modes (result.stabilization.plot() shows the poles)"
        )
        notes.append(msg)
        warnings.warn(msg, UserWarning, stacklevel=2)
    return Analysis(
        recording, s, angle, spec, om, tuple(picked), tuple(ofs), tuple(inputs), stab, modes, tuple(notes), detection
    )


def _shaft_angle(recording: Recording, s: AnalysisSettings, x: np.ndarray, notes: list[str]) -> ShaftAngle:
    """The reference-shaft angle: the tacholess ridge, the speed channel, or the tacho (in this order of choice)."""
    if s.tacholess is not None:
        assert s.rpm_range is not None  # checked by AnalysisSettings
        angle = ShaftAngle.from_vibration(
            x, recording.fs, order=s.tacholess, rpm_range=s.rpm_range, sidebands=s.sidebands or None
        )
        notes.append(f"angle: tacholess, from the ridge of order {s.tacholess:g}; its zero is unknown")
        return angle
    speed = s.speed_channel
    if speed is None and recording.tacho_channel is not None:
        return ShaftAngle.from_tacho(recording.tacho, recording.fs, ppr=s.ppr)
    speed = speed or recording.speed_channel
    if speed is None:
        raise ValueError(
            "recording: has neither a tacho nor a speed channel; set tacho_channel or speed_channel, or analyse "
            "it tacholess (tacholess=ORDER, rpm_range=(LOW, HIGH))"
        )
    if speed not in recording.names:
        raise ValueError(f"speed_channel: no channel named {speed!r}; channels: {list(recording.names)}")
    unit = recording.units[recording.index(speed)]
    if unit not in SPEED_UNITS:
        raise ValueError(f"speed_channel: {speed!r} is in {unit!r}; a speed trace is in 'rpm' or 'Hz'")
    notes.append(f"angle: from the speed trace {speed!r}; its zero is unknown")
    return ShaftAngle.from_speed(recording.channel(speed), recording.fs, unit=unit)
