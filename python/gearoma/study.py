"""The seed paper's study end to end: run-ups at several loads → tacho → order tracking → OBMA → model comparison.

``paper_study()`` is what ``python -m gearoma paper`` and ``make demo`` run. Per load it simulates the 0 → 1000 rpm
run-up of the bench (all loads in parallel), derives the shaft angle from the simulated tacho signal, computes the
spectrogram and the rpm–order map of the ring accelerometers, picks the orders that carry the response, extracts
their order functions, runs OBMA with automatic selection and compares the identified modes with the model's own
(eigen-analysis at mean stiffness, Rayleigh damping).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from . import _seed
from ._validate import real_scalar
from .modal import ModalResult, Stabilization, mac, obma
from .model import Bench, Modes
from .order import OrderFunction, OrderMap, ShaftAngle, order_function, order_map
from .prediction import OrderResponseModel
from .sim import RunUp, simulate_many
from .spectral import spectrogram

__all__ = ["LoadStudy", "ModeMatch", "Study", "StudyConfig", "paper_study"]


@dataclass(frozen=True)
class StudyConfig:
    """Every setting of a paper study (SI units). See :func:`paper_study` for their meaning."""

    loads: tuple[float, ...] = _seed.LOADS
    duration: float = 10.0
    fs: float = 40_000.0
    fs_out: float = 10_000.0
    rpm: tuple[float, float] = (0.0, 1000.0)
    sensors: tuple[str, ...] = ("T.ring.tangential", "R.ring.tangential")
    tacho_ppr: int = 1
    noise: float = 0.0
    seed: int = 0
    extra_orders: tuple[float, ...] = ()
    max_harmonic: int = 6
    order_level_db: float = 30.0
    family_level_db: float = 10.0
    channel_level_db: float = 20.0
    map_revs: float = 16.0
    method: str = "cot"
    revs_per_block: float = 1.0
    overlap: float = 0.75
    frame: str = "carrier"
    band: tuple[float, float] = (100.0, 1100.0)
    max_model_order: int = 32
    visibility_share: float = 0.5
    visibility_level_db: float = 40.0
    overlap_share: float = 0.25
    max_sweep_rate: float = 0.1
    freq_tol: float = 0.01
    damping_tol: float = 0.10
    match_tol: float = 0.03
    bench_overrides: dict = field(default_factory=dict)

    def validate(self) -> None:
        """ValueError naming the first bad setting."""
        if not self.loads:
            raise ValueError("loads: at least one load is needed")
        for load in self.loads:
            if not (math.isfinite(load) and load > 0):
                raise ValueError(f"loads: each load must be finite and > 0 N·m, got {load}")
        for name in (
            "duration",
            "fs",
            "fs_out",
            "revs_per_block",
            "map_revs",
            "freq_tol",
            "damping_tol",
            "match_tol",
            "max_sweep_rate",
        ):
            v = real_scalar(getattr(self, name), name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: must be finite and > 0, got {v}")
        lo, hi = self.band
        if not (0 <= lo < hi):
            raise ValueError(f"band: expected (low, high) Hz with 0 <= low < high, got {self.band}")
        if self.rpm[1] <= self.rpm[0] or self.rpm[0] < 0:
            raise ValueError(f"rpm: expected a run-up (start, end) with 0 <= start < end, got {self.rpm}")
        if self.max_harmonic < 1:
            raise ValueError(f"max_harmonic: must be >= 1, got {self.max_harmonic}")
        if self.max_model_order < 2:
            raise ValueError(f"max_model_order: must be >= 2, got {self.max_model_order}")
        if not self.sensors:
            raise ValueError("sensors: at least one sensor is needed")
        if self.frame not in ("carrier", "fixed"):
            raise ValueError(f"frame: expected 'carrier' or 'fixed', got {self.frame!r}")
        if self.method not in ("cot", "tvdft", "vold_kalman"):
            raise ValueError(f"method: expected 'cot', 'tvdft' or 'vold_kalman', got {self.method!r}")


@dataclass(frozen=True)
class AnalysedOrder:
    """An order analysed at one load: its value, where it comes from and how strongly it shows in the order map."""

    order: float
    harmonic: int | None  # mesh-cycle harmonic l (None for a user order that is no l·gmf + s·carrier)
    sideband: int | None  # s: 0 ring rotation, ±1 ring translation seen at l·f_m ± f_c
    level_db: float  # peak of the order cut over rpm and sensors, dB re the strongest candidate
    source: str  # "mesh harmonic" or "user"

    @property
    def label(self) -> str:
        if self.harmonic is None:
            return f"{self.order:.3f}"
        s = {0: "", 1: "+c", -1: "−c"}[self.sideband]
        return f"{self.order:.3f} ({self.harmonic}×GMF{s})"


@dataclass(frozen=True)
class ModeMatch:
    """One model mode (multiplet) in the band and what the identification made of it at one load.

    ``required`` modes are those the closed loop must identify: crossed by an analysed order, visible at a sensor,
    not overlapped there by a neighbour, and swept slowly enough (see :func:`paper_study`); ``reason`` says why a
    mode is not required."""

    model_freq_hz: float
    kind: str
    multiplicity: int
    model_damping: float  # Rayleigh ζ at this mode, ratio
    crossed_by: tuple[str, ...]  # analysed orders whose carrier-frame excitation sweeps through the mode
    share: float  # predicted share of the response at resonance, best (order, sensor)
    level_db: float  # predicted response at resonance, dB re the strongest predicted response
    sweep_rate: float  # η = (df/dt)/(2ζf)² at the crossing of that (order, sensor)
    overlapped_by: tuple[float, ...]  # neighbours (Hz) within the half-power bands there
    required: bool
    reason: str
    identified_freq_hz: float = math.nan
    identified_damping: float = math.nan
    mac: float = math.nan  # identified shape vs the model's predicted order-function residues

    @property
    def identified(self) -> bool:
        return not math.isnan(self.identified_freq_hz)

    @property
    def freq_error(self) -> float:
        """(identified − model) / model."""
        return (self.identified_freq_hz - self.model_freq_hz) / self.model_freq_hz

    @property
    def damping_error(self) -> float:
        """(identified − model) / model damping."""
        return (self.identified_damping - self.model_damping) / self.model_damping

    @property
    def status(self) -> str:
        if self.required:
            return "identified" if self.identified else "missed"
        return f"not required ({self.reason})" + (", identified" if self.identified else "")


@dataclass(frozen=True, eq=False)
class LoadStudy:
    """Everything computed at one load."""

    load: float
    bench: Bench
    modes: Modes
    runup: RunUp
    angle: ShaftAngle
    spectrogram: tuple[np.ndarray, np.ndarray, np.ndarray]  # (f Hz, t s, S (n_sensors, n_f, n_t) (m/s²)²)
    order_map: OrderMap
    orders: tuple[AnalysedOrder, ...]
    order_functions: tuple[OrderFunction, ...]
    obma_inputs: tuple  # FrameOrderFunction per analysed order: what OBMA fitted
    stabilization: Stabilization
    identified: ModalResult
    matches: tuple[ModeMatch, ...]

    @property
    def required(self) -> tuple[ModeMatch, ...]:
        """Modes the closed loop must identify (see :func:`paper_study`)."""
        return tuple(m for m in self.matches if m.required)

    @property
    def rpm_from_tacho(self) -> tuple[np.ndarray, np.ndarray]:
        """(t s, rpm) on the tacho's span, from the spline angle model."""
        t0, t1 = self.angle.span
        t = np.linspace(t0, t1, 500)
        return t, self.angle.rpm(t)


@dataclass(frozen=True, eq=False)
class Study:
    """The result of :func:`paper_study`: per-load results, the settings and wall times."""

    config: StudyConfig
    results: tuple[LoadStudy, ...]
    timings: dict = field(default_factory=dict)

    @property
    def loads(self) -> tuple[float, ...]:
        return tuple(r.load for r in self.results)

    def table_rows(self) -> list[list[str]]:
        """Rows of :meth:`table`: mode, class, then per load model Hz, identified Hz, error %, damping %, model
        damping %."""
        n = max(len(r.matches) for r in self.results)
        rows = []
        for i in range(n):
            first = next(r.matches[i] for r in self.results if i < len(r.matches))
            row = [str(i + 1), f"{first.kind} ×{first.multiplicity}"]
            for r in self.results:
                if i >= len(r.matches):
                    row += ["", "", "", "", ""]
                    continue
                m = r.matches[i]
                ident = not math.isnan(m.identified_freq_hz)
                row += [
                    f"{m.model_freq_hz:.1f}",
                    f"{m.identified_freq_hz:.1f}" if ident else "–",
                    f"{100 * m.freq_error:+.2f}" if ident else "–",
                    f"{100 * m.identified_damping:.2f}" if ident else "–",
                    f"{100 * m.model_damping:.2f}",
                ]
            rows.append(row)
        return rows

    def table_header(self) -> list[str]:
        head = ["mode", "class"]
        for load in self.loads:
            head += [f"{load:g} N·m model Hz", "ident. Hz", "error %", "damping %", "model damping %"]
        return head

    def table(self) -> str:
        """The seed's Table 5 layout for our data, as printable text: per mode and load, the model frequency
        (eigen-analysis), the identified one, their error in %, the identified damping % and the model's own
        (Rayleigh) damping %. Modes are the in-plane and out-of-plane multiplets of the model inside the band."""
        head, rows = self.table_header(), self.table_rows()
        widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]
        fmt = lambda cells: "  ".join(c.rjust(w) for c, w in zip(cells, widths))  # noqa: E731
        return "\n".join([fmt(head), "-" * len(fmt(head))] + [fmt(r) for r in rows])

    STATUS_HEADER = (
        "load N·m",
        "model Hz",
        "class",
        "status",
        "crossed by",
        "share",
        "level dB",
        "η sweep",
        "overlapped by Hz",
        "ident. Hz",
        "error %",
        "ζ error %",
        "MAC",
    )

    def status_rows(self) -> list[list[str]]:
        """Per load and model mode (columns :attr:`STATUS_HEADER`): whether the closed loop requires it and why
        not, the crossing orders, the predicted share, level and sweep rate, overlapping neighbours, the result."""
        rows = []
        for r in self.results:
            for m in r.matches:
                ident = m.identified
                rows.append(
                    [
                        f"{r.load:g}",
                        f"{m.model_freq_hz:.1f}",
                        f"{m.kind} ×{m.multiplicity}",
                        m.status,
                        ", ".join(m.crossed_by) or "–",
                        f"{m.share:.2f}",
                        f"{m.level_db:.0f}",
                        "–" if math.isnan(m.sweep_rate) else f"{m.sweep_rate:.3g}",
                        ", ".join(f"{v:.0f}" for v in m.overlapped_by) or "–",
                        f"{m.identified_freq_hz:.1f}" if ident else "–",
                        f"{100 * m.freq_error:+.2f}" if ident else "–",
                        f"{100 * m.damping_error:+.1f}" if ident else "–",
                        "–" if math.isnan(m.mac) else f"{m.mac:.2f}",
                    ]
                )
        return rows

    def paper_table(self) -> str:
        """The seed's published Table 5 beside our model: per seed mode its numerical and experimental frequency and
        damping, the nearest in-plane mode of our model and the difference, then per load the mean absolute
        difference and our identified modes."""
        lines = []
        for r in self.results:
            if float(r.load) not in _seed.TABLE5:
                lines.append(f"== {r.load:g} N·m: the seed's Table 5 has no column for this load")
                continue
            keep = r.modes.in_plane & (r.modes.freq_hz < 1200)
            ours = np.unique(np.round(r.modes.freq_hz[keep], 6))
            lines += [
                f"== {r.load:g} N·m",
                " mode  seed num Hz  seed exp Hz  seed ζ %   nearest model Hz   model − seed num Hz",
            ]
            diffs = []
            for k, (num, exp, _, zeta) in enumerate(_seed.table5(r.load)):
                if math.isnan(num):
                    lines.append(f" {k + 1:4d}  {'–':>11s}  {exp:11.0f}  {zeta:8.2f}   {'–':>16s}   {'–':>19s}")
                    continue
                near = float(ours[np.argmin(np.abs(ours - num))])
                diffs.append(abs(near - num))
                lines.append(f" {k + 1:4d}  {num:11.0f}  {exp:11.0f}  {zeta:8.2f}   {near:16.1f}   {near - num:+19.1f}")
            ident = ", ".join(
                f"{m.identified_freq_hz:.1f} Hz (ζ {100 * m.identified_damping:.2f} %)"
                for m in r.matches
                if m.identified
            )
            lines += [
                f" mean |model − seed num| = {np.mean(diffs):.1f} Hz over {len(diffs)} modes; the model has "
                f"{int(np.sum(ours < 550))} in-plane mode(s) below 550 Hz where the seed lists 13",
                f" identified here: {ident or 'none'}",
            ]
        return "\n".join(lines)

    CSV_HEADER = (
        "load_Nm",
        "model_hz",
        "class",
        "multiplicity",
        "model_damping",
        "required",
        "status",
        "crossed_by",
        "share",
        "level_db",
        "sweep_rate",
        "identified_hz",
        "identified_damping",
        "freq_error",
        "damping_error",
        "mac",
    )

    def to_csv(self, path) -> Path:
        """Write one row per load and model mode (columns :attr:`CSV_HEADER`; frequencies Hz, damping and errors
        as ratios, NaN where a mode is not identified) to `path`; returns the path."""
        import csv

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(self.CSV_HEADER)
            for r in self.results:
                for m in r.matches:
                    w.writerow(
                        [
                            r.load,
                            m.model_freq_hz,
                            m.kind,
                            m.multiplicity,
                            m.model_damping,
                            m.required,
                            m.status,
                            "; ".join(m.crossed_by),
                            m.share,
                            m.level_db,
                            m.sweep_rate,
                            m.identified_freq_hz,
                            m.identified_damping,
                            m.freq_error,
                            m.damping_error,
                            m.mac,
                        ]
                    )
        return path

    def plot(self, axes=None):
        """Frequency, frequency error and damping of the identified modes vs load, with the model's values and the
        seed's Table 5 mean damping (the seed's Fig. 14); returns the three axes."""
        from ._study_report import plot_load_trends

        return plot_load_trends(self, axes)

    def report(self, out_dir) -> Path:
        """Write ``report.md`` and ``report.html`` with the figures (PNG) and tables, and the table as
        ``modes.csv`` (:meth:`to_csv`), into `out_dir`; returns the Markdown path."""
        from ._study_report import write_report

        return write_report(self, out_dir)

    def summary(self) -> str:
        """A few lines per load: the required modes and their result, the other identified modes."""
        cfg = self.config
        lines = [
            repr(self),
            f"(tolerances {100 * cfg.freq_tol:g} % in frequency, {100 * cfg.damping_tol:g} % in damping; "
            f"wall time {self.timings.get('total_s', math.nan):.1f} s)",
        ]
        for r in self.results:
            lines.append(f"{r.load:g} N·m: analysed orders {', '.join(p.label for p in r.orders)}")
            for m in r.matches:
                if not (m.required or m.identified):
                    continue
                res = (
                    (
                        f"{m.identified_freq_hz:8.1f} Hz ({100 * m.freq_error:+.2f} %), "
                        f"ζ {100 * m.identified_damping:5.2f} % "
                        f"({100 * m.damping_error:+.1f} % re {100 * m.model_damping:.2f} %)"
                    )
                    if m.identified
                    else "not found"
                )
                lines.append(f"   model {m.model_freq_hz:7.1f} Hz {m.kind:>16s}: {res}  [{m.status}]")
        return "\n".join(lines)

    def __repr__(self) -> str:
        req = sum(len(r.required) for r in self.results)
        ok = sum(1 for r in self.results for m in r.required if m.status == "identified")
        return f"Study(loads {list(self.loads)} N·m, {ok}/{req} required modes identified)"


# --- the pipeline ---------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class FrameOrderFunction:
    """An order function on the frequency axis of the frame where its excitation lives (what OBMA fits).

    A mesh harmonic l seen through a carrier sideband s (order l·gmf + s·c) is excited at the carrier-frame
    frequency l·f_m, where the model's modes are; its housing-frame frequency is (l·gmf + s·c)·rpm/60."""

    order: float
    freq_hz: np.ndarray
    values: np.ndarray
    rpm: np.ndarray
    channels: tuple[str, ...]


def _candidates(bench: Bench, cfg: StudyConfig, max_order: float) -> list[tuple[float, int, int]]:
    """Mesh harmonics l·gmf and their carrier sidebands l·gmf ± c whose excitation reaches the band."""
    gmf, fc = bench.gear_mesh_order(), bench.orders()["carrier"]
    out = []
    for l in range(1, cfg.max_harmonic + 1):
        for s in (-1, 0, 1):
            o = l * gmf + s * fc
            if o <= max_order and l * gmf * cfg.rpm[1] / 60 >= cfg.band[0]:
                out.append((o, l, s))
    return out


def _level(om: OrderMap, order: float) -> float:
    # Three lines: narrower than the carrier-sideband spacing (0.1975) on the selection map.
    return float(np.nanmax(om.order_cut(order, width=3.0 / om.revs_per_block)))


def _pick_orders(bench: Bench, om: OrderMap, cfg: StudyConfig) -> list[AnalysedOrder]:
    """Candidate orders that carry the response in the order map: within `order_level_db` of the strongest and
    within `family_level_db` of the strongest member of their harmonic family; plus the user's orders."""
    max_order = float(om.orders[-1])
    cands = _candidates(bench, cfg, max_order)
    levels = np.array([_level(om, o) for o, _, _ in cands])
    ref = levels.max()
    family_best = {l: max(lv for (_, ll, _), lv in zip(cands, levels) if ll == l) for _, l, _ in cands}
    picked = [
        AnalysedOrder(o, l, s, 20 * np.log10(lv / ref), "mesh harmonic")
        for (o, l, s), lv in zip(cands, levels)
        if lv >= ref * 10 ** (-cfg.order_level_db / 20) and lv >= family_best[l] * 10 ** (-cfg.family_level_db / 20)
    ]
    for o in cfg.extra_orders:
        if not (0 < o <= max_order):
            raise ValueError(f"orders: {o} is outside the analysed order range (0, {max_order:.1f}]")
        near = sorted((abs(o - c), l, s) for c, l, s in cands if abs(o - c) < 0.01)
        l, s = (near[0][1], near[0][2]) if near else (None, None)
        picked = [p for p in picked if abs(p.order - o) > 0.01]
        picked.append(AnalysedOrder(float(o), l, s, 20 * np.log10(_level(om, o) / ref), "user"))
    return sorted(picked, key=lambda p: p.order)


def _order_functions(x, fs, angle, picked: list[AnalysedOrder], cfg: StudyConfig, bench: Bench) -> list[OrderFunction]:
    """The order function of every picked order, all sensors. With "tvdft"/"vold_kalman" the other members of
    the harmonic family are estimated jointly (the carrier sidebands are 0.1975 orders apart)."""
    gmf, fc = bench.gear_mesh_order(), bench.orders()["carrier"]
    out = []
    for p in picked:
        kw = dict(method=cfg.method, revs_per_block=cfg.revs_per_block, overlap=cfg.overlap, channels=cfg.sensors)
        if cfg.method != "cot" and p.harmonic is not None:
            kw["compensate"] = [p.harmonic * gmf + s * fc for s in (-1, 0, 1) if s != p.sideband]
        if cfg.method == "vold_kalman":
            kw["bandwidth_orders"] = 0.05
        out.append(order_function(x, fs, angle, p.order, **kw))
    return out


def _obma_inputs(picked, ofs, cfg: StudyConfig, bench: Bench) -> list[tuple[AnalysedOrder, FrameOrderFunction]]:
    """The analysed orders that enter OBMA, each on its frame's frequency axis with only the sensors within
    `channel_level_db` of that order's strongest sensor (a sensor that does not see an order adds only noise).

    COT blocks of N revolutions cannot tell apart orders closer than their Hann main lobe (2/N orders): of such a
    group only the strongest enters the fit (the others would be copies of it, leaked). TVDFT and Vold–Kalman
    estimate a harmonic family jointly, so its members stay."""
    gmf = bench.gear_mesh_order()
    resolution = 2.0 / cfg.revs_per_block if cfg.method == "cot" else 0.0
    chosen: list[tuple[AnalysedOrder, OrderFunction]] = []
    for p, of in sorted(zip(picked, ofs), key=lambda po: -po[0].level_db):
        if all(abs(p.order - q.order) >= resolution for q, _ in chosen):
            chosen.append((p, of))
    out = []
    for p, of in sorted(chosen, key=lambda po: po[0].order):
        peak = np.nanmax(np.abs(of.values), axis=1)
        keep = peak >= peak.max() * 10 ** (-cfg.channel_level_db / 20)
        excitation = p.harmonic * gmf if (cfg.frame == "carrier" and p.harmonic is not None) else p.order
        out.append(
            (
                p,
                FrameOrderFunction(
                    p.order,
                    excitation * of.rpm / 60,
                    of.values[keep],
                    of.rpm,
                    tuple(c for c, k in zip(of.channels, keep) if k),
                ),
            )
        )
    return out


def _matches(
    bench: Bench, modes: Modes, run: RunUp, picked, ofs, ident: ModalResult, rows, cfg: StudyConfig
) -> list[ModeMatch]:
    """Compare every model multiplet in the band with the identified modes (criteria: see :func:`paper_study`)."""
    gmf = bench.gear_mesh_order()
    pred = OrderResponseModel.of(bench, modes)
    zeta = pred.damping()
    lo, hi = cfg.band
    heads = [int(np.flatnonzero(modes.multiplet == j)[0]) for j in np.unique(modes.multiplet)]
    heads = [k for k in heads if lo <= modes.freq_hz[k] <= hi]
    drpm = np.gradient(run.rpm, run.t)
    # Predicted multiplet responses at resonance for every (order, sensor): |own| and Σ_k |contribution_k|.
    table = {}
    for p in picked:
        if p.harmonic is None:
            continue
        for sensor in cfg.sensors:
            table[(p.order, sensor)] = pred.resonance_levels(p.harmonic, sensor, p.sideband)
    strongest = max((own[k] for own, _ in table.values() for k in heads), default=1.0)
    # The fit is joint over every analysed (order, sensor): a neighbour that shows anywhere can bias a mode.
    seen = {j: max((own[j] / total[j] for own, total in table.values() if total[j] > 0), default=0.0) for j in heads}
    out, used = [], set()
    for k in heads:
        f, z = modes.freq_hz[k], zeta[k]
        crossing, best = [], None
        for p, of in zip(picked, ofs):
            if p.harmonic is None:
                continue
            f_lo, f_hi = p.harmonic * gmf * np.nanmin(of.rpm) / 60, p.harmonic * gmf * np.nanmax(of.rpm) / 60
            if not (f_lo <= f <= f_hi):
                continue
            crossing.append(p.label)
            t_cross = np.interp(60 * f / (p.harmonic * gmf), run.rpm, run.t)
            eta = p.harmonic * gmf / 60 * np.interp(t_cross, run.t, drpm) / (2 * z * f) ** 2
            for sensor in cfg.sensors:
                own, total = table[(p.order, sensor)]
                share = own[k] / total[k] if total[k] > 0 else 0.0
                level = 20 * np.log10(max(own[k], 1e-300) / strongest)
                overl = tuple(
                    float(modes.freq_hz[j])
                    for j in heads
                    if j != k
                    and seen[j] >= cfg.overlap_share
                    and abs(modes.freq_hz[j] - f) < z * f + zeta[j] * modes.freq_hz[j]
                )
                reason = (
                    "not visible"
                    if share < cfg.visibility_share or level < -cfg.visibility_level_db
                    else "overlapping"
                    if overl
                    else "swept too fast"
                    if eta > cfg.max_sweep_rate
                    else ""
                )
                cand = (reason == "", share, float(share), float(level), float(eta), overl, reason)
                if best is None or cand[:2] > best[:2]:
                    best = cand
        kind = str(modes.kind[k]) if modes.in_plane[k] else f"{modes.kind[k]} (out of plane)"
        if best is None:
            best = (False, 0.0, 0.0, -np.inf, math.nan, (), "not crossed")
        ok, _, share, level, eta, overl, reason = best
        m = ModeMatch(
            float(f), kind, int(modes.multiplicity[k]), float(z), tuple(crossing), share, level, eta, overl, ok, reason
        )
        if ident.freq_hz.size:
            j = int(np.argmin(np.abs(ident.freq_hz - f)))
            if abs(ident.freq_hz[j] - f) <= cfg.match_tol * f and j not in used:
                used.add(j)
                m = replace(
                    m,
                    identified_freq_hz=float(ident.freq_hz[j]),
                    identified_damping=float(ident.damping[j]),
                    mac=_mac(pred, modes, k, rows, ident, j),
                )
        out.append(m)
    return out


def _mac(pred: OrderResponseModel, modes: Modes, k: int, rows, ident: ModalResult, j: int) -> float:
    """MAC between identified shape j and the model's predicted residues of multiplet k at the same outputs
    (`rows`: the (analysed order, sensor) of each shape row).

    Each order has its own unknown excitation (amplitude and phase re the tacho), so OBMA's shapes are defined up to
    a complex factor per order: the MAC is taken per order over its sensors (orders seen by two or more) and
    averaged with the weights ‖predicted residues‖² of each order."""
    if ident.shapes is None:
        return math.nan
    members = modes.multiplet == modes.multiplet[k]
    num = den = 0.0
    for p in dict.fromkeys(p for p, _ in rows):
        idx = [i for i, (q, _) in enumerate(rows) if q is p]
        if p.harmonic is None or len(idx) < 2:
            continue
        model = np.array([pred.modal_terms(p.harmonic, rows[i][1], p.sideband)[members].sum() for i in idx])
        weight = float(np.vdot(model, model).real)
        num += weight * float(np.real(mac(ident.shapes[idx, j][:, None], model[:, None]))[0, 0])
        den += weight
    return num / den if den > 0 else math.nan


def paper_study(
    loads: Sequence[float] = _seed.LOADS,
    *,
    duration: float = 10.0,
    fs: float = 40_000.0,
    orders: Sequence[float] | None = None,
    progress: bool = True,
    **options,
) -> Study:
    """The seed's workflow at each load: simulate, track orders from the tacho, OBMA, compare with the model.

    Parameters
    ----------
    loads : sequence of float
        Arm torques on the reaction ring, N·m (the seed's 200, 400, 600, 800 by default).
    duration : float
        Length of the linear 0 → 1000 rpm run-up, s.
    fs : float
        Integration rate of the Newmark run-up, Hz (outputs are decimated to ``fs_out`` = 10 kHz).
    orders : sequence of float, optional
        Orders to analyse in addition to those found in the order map (e.g. the seed's 64.4).
    progress : bool
        Progress bars (simulation and per-load analysis).
    **options
        Any field of :class:`StudyConfig`, e.g. ``sensors`` (default the test and reaction rings' tangential
        accelerometers), ``tacho_ppr``, ``noise`` (sensor noise, m/s²), ``method``/``revs_per_block``/``overlap``
        (order functions: COT on 1-revolution blocks, 75 % overlap), ``frame`` ("carrier": OBMA on the frequency
        of the excitation l·f_m, where the model's modes live; "fixed": on the housing-frame frequency),
        ``band`` (100–1100 Hz), ``max_model_order`` (32), ``bench_overrides`` (model parameters).

    Orders: the mesh harmonics l·gmf (l ≤ ``max_harmonic``) and their carrier sidebands l·gmf ± c are candidates;
    one is analysed when its order cut in a ``map_revs``-revolution order map peaks within ``order_level_db``
    (30 dB) of the strongest candidate and within ``family_level_db`` (10 dB) of its family's strongest member.

    Which model modes the closed loop must identify (``ModeMatch.required``), decided from the model's own
    first-order prediction of the order functions (:class:`gearoma.prediction.OrderResponseModel`), for some
    analysed order and sensor:

    - **crossed**: the order's excitation frequency l·f_m sweeps through the mode in the analysed speed range;
    - **visible**: the mode's multiplet carries at least ``visibility_share`` (0.5) of Σ|modal contributions| of
      the response at its own frequency, within ``visibility_level_db`` (40 dB) of the strongest one;
    - **not overlapped**: no other mode with a share ≥ ``overlap_share`` (0.25) at any analysed order and sensor
      (the fit is joint over all of them) lies within the sum of the two half-power half-widths
      (|f_k − f_j| < ζ_k f_k + ζ_j f_j): such modes bias each other's poles beyond the tolerances;
    - **swept slowly**: η = (df/dt)/(2ζf)² ≤ ``max_sweep_rate`` (0.1) at the crossing, i.e. quasi-stationary.

    A required mode is identified when an identified mode lies within ``match_tol`` (3 %) of it; the closed-loop
    tolerances are ``freq_tol`` (1 %) and ``damping_tol`` (10 %) against the model's Rayleigh damping.

    Returns
    -------
    Study
    """
    cfg = StudyConfig(
        loads=tuple(float(v) for v in loads),
        duration=float(duration),
        fs=float(fs),
        extra_orders=tuple(float(o) for o in (orders or ())),
        **options,
    )
    cfg.validate()
    timings = {}
    t0 = time.perf_counter()
    benches = [Bench.paper(load, **cfg.bench_overrides) for load in cfg.loads]
    runs = simulate_many(
        benches,
        rpm=cfg.rpm,
        duration=cfg.duration,
        fs=cfg.fs,
        fs_out=cfg.fs_out,
        outputs=list(cfg.sensors),
        tacho_ppr=cfg.tacho_ppr,
        noise=cfg.noise if cfg.noise > 0 else None,
        seed=cfg.seed,
        progress=progress,
    )
    timings["simulation_s"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    results = []
    with tqdm(total=len(benches), desc="analysis", disable=not progress, leave=False) as bar:
        for bench, run in zip(benches, runs):
            results.append(_analyse(bench, run, cfg))
            bar.update(1)
    timings["analysis_s"] = time.perf_counter() - t1
    timings["total_s"] = time.perf_counter() - t0
    return Study(cfg, tuple(results), timings)


def _analyse(bench: Bench, run: RunUp, cfg: StudyConfig) -> LoadStudy:
    fs = run.fs
    x = np.vstack([run.channels[s] for s in cfg.sensors])
    angle = ShaftAngle.from_tacho(run.tacho, fs, ppr=cfg.tacho_ppr)
    spec = spectrogram(x, fs, resolution=2.0, window="hamming", overlap=0.5)
    top_order = 0.4 * fs * 60 / cfg.rpm[1]  # alias-free at top speed
    om = order_map(
        x,
        fs,
        angle,
        max_order=min(top_order, cfg.max_harmonic * bench.gear_mesh_order() + 5.0),
        revs_per_block=cfg.map_revs,
        channels=cfg.sensors,
    )
    picked = _pick_orders(bench, om, cfg)
    ofs = _order_functions(x, fs, angle, picked, cfg, bench)
    pairs = _obma_inputs(picked, ofs, cfg, bench)
    inputs = [fo for _, fo in pairs]
    stab, ident = obma(inputs, max_order=cfg.max_model_order, band=cfg.band, compensate=False, tol_mac=0.1)
    # Which (order, sensor) each identified shape row belongs to, for the MAC against the model.
    rows = [(p, c) for p, fo in pairs for c in fo.channels]
    modes = bench.modes()
    matches = _matches(bench, modes, run, picked, ofs, ident, rows, cfg)
    return LoadStudy(
        float(run.metadata["load"]),
        bench,
        modes,
        run,
        angle,
        spec,
        om,
        tuple(picked),
        tuple(ofs),
        tuple(inputs),
        stab,
        ident,
        tuple(matches),
    )
