"""The closed loop of a paper study, mode by mode: every model mode in the band at every load, whether the
identification must find it (an analysed order crosses it, the sensors see it, the run-up sweeps it slowly enough)
and what it found (docs/science.md §6).

"Crossed" means the whole half-power band f ± ζf of the resonance lies inside the span of an analysed order's
function (its speed range times the order, cut to the analysis band): with one flank outside, the data do not hold
the mode's damping, and the mode is "half-power band not swept".

"Seen" is decided from the model alone, per analysed order and sensor, with the first-order prediction of the
order functions (:class:`~gearoma.study.OrderResponseModel`): at its own resonance mode k responds with
|(c·φ_k)(φ_kᵀF_l)|/(2ζ_k) (c the sensor's row, so c·φ_k is the mode shape at the sensor DOFs; F_l the order's
mesh-harmonic excitation; a multiplet's members summed). A mode is seen when, for some crossing order and sensor,
that response is within ``visibility_level_db`` (40 dB, the study's config) of the strongest such response of the
load (over every in-band mode, analysed order and sensor), i.e. inside the dynamic range of the data. Modes with
c·φ_k = 0 or φ_kᵀF_l = 0 (the out-of-plane modes under spur-gear mesh forces) are "not excited or not observed".
Overlap with neighbours does not excuse a mode: the share of the response a mode carries at its resonance is
reported (``share``), not used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _core

__all__ = [
    "TABLE_HEADER",
    "ClosedLoopRow",
    "Requirement",
    "closed_loop",
    "closed_loop_cells",
    "closed_loop_summary",
    "closed_loop_table",
    "pair_modes",
    "requirements",
]


@dataclass(frozen=True)
class ClosedLoopRow:
    """One model mode (multiplet) in the band at one load, and what the identification made of it.

    Attributes
    ----------
    load : float
        Arm torque, N·m.
    model_freq_hz : float
        The model's natural frequency (eigen-analysis at mean stiffness), Hz.
    kind : str
        The mode's class (``"translational"``, ``"rotational"``, ...; ``"(out of plane)"`` appended for those).
    required : bool
        Crossed by an analysed order, seen by a sensor there and swept slowly enough (module docstring).
    reason : str
        Why a mode is not required (``""`` when it is): ``"not crossed"``, ``"half-power band not swept (A–B Hz;
        data C–D Hz)"`` (f ± ζf against the span of the order function that comes nearest to holding it),
        ``"not excited or not observed"``, ``"too weak (L dB)"`` or ``"swept too fast (η …, needs T s)"``.
    identified_freq_hz, identified_damping : float
        The identified mode paired with it (within ``match_tol`` of the model frequency, one to one), Hz and
        ratio; NaN when none.
    freq_error, damping_error : float
        (identified − model)/model of frequency and of damping ratio (the model's Rayleigh or modal ζ); NaN.
    freq_std, damping_std : float
        Noise standard deviation of the identified frequency (Hz) and damping ratio; NaN.
    model_damping : float
        The model's damping ratio of the mode.
    multiplicity : int
        Modes in the multiplet.
    crossed_by : tuple of str
        Analysed orders whose excitation sweeps through the mode in the analysed speed range.
    level_db, share : float
        The best (crossing order, sensor)'s predicted resonance response, dB re the load's strongest, and the share
        of Σ_j |contribution of mode j| the mode carries there (1: alone; small: under a neighbour's flank).
    sweep_rate : float
        η = (df/dt)/(2ζf)² at the crossing of the slowest order that sees the mode (the fastest crossing order if
        none sees it); NaN when not crossed.
    min_duration_s : float
        Run-up length (the same speed profile, stretched) at which η = ``max_sweep_rate``, s.
    refined : bool
        The identified frequency, damping and σ are those of the nonlinear refinement on the LSFD model
        (``ModalResult.refined``, docs/algorithms.md §3.3); False: the pLSCF diagram's (the refinement was not
        accepted, or no mode was paired), whose σ is the linearised estimator's (§3.6).

    Examples
    --------
    >>> from gearoma.study import ClosedLoopRow
    >>> row = ClosedLoopRow(200.0, 717.8, "translational", True, "", 718.4, 0.0446, 8e-4, 0.006, 3.4, 0.008)
    >>> row.passed(0.01, 0.10)
    True
    """

    load: float
    model_freq_hz: float
    kind: str
    required: bool
    reason: str
    identified_freq_hz: float
    identified_damping: float
    freq_error: float
    damping_error: float
    freq_std: float
    damping_std: float
    model_damping: float = math.nan
    multiplicity: int = 1
    crossed_by: tuple[str, ...] = ()
    level_db: float = -math.inf
    share: float = 0.0
    sweep_rate: float = math.nan
    min_duration_s: float = math.nan
    refined: bool = False

    @property
    def identified(self) -> bool:
        """An identified mode was paired with this one."""
        return not math.isnan(self.identified_freq_hz)

    def passed(self, freq_tol: float, damping_tol: float) -> bool:
        """Identified within `freq_tol` (relative frequency error) and `damping_tol` (relative damping error)."""
        return self.identified and abs(self.freq_error) <= freq_tol and abs(self.damping_error) <= damping_tol


def _pair(model_hz: np.ndarray, ident_hz: np.ndarray, tol: float) -> dict[int, int]:
    """Model index → identified index, one to one, by least total relative distance within `tol`."""
    if model_hz.size == 0 or ident_hz.size == 0:
        return {}
    rel = np.abs(ident_hz[None, :] / model_hz[:, None] - 1)
    cost = np.where(rel <= tol, rel, np.inf)
    pairs = _core.linear_assignment(cost)
    return {i: int(j) for i, j in enumerate(pairs) if j >= 0}


@dataclass(frozen=True)
class Requirement:
    """The model's verdict on one multiplet at one load: whether the closed loop requires it (the one rule of
    docs/science.md §6, decided from the model alone) and the figures it is decided from.

    Attributes
    ----------
    index : int
        The multiplet's first mode in the model's :class:`~gearoma.Modes`.
    freq_hz, damping : float
        The model's natural frequency, Hz, and damping ratio (Rayleigh or modal).
    kind : str
        The mode's class, ``"(out of plane)"`` appended for those.
    multiplicity : int
        Modes in the multiplet.
    crossed_by : tuple of str
        Analysed orders whose excitation sweeps through the mode in their analysed speed range.
    share, level_db : float
        At the best (crossing order, sensor): the mode's share of Σ|modal contributions| at its resonance, and
        its predicted resonance response in dB re the load's strongest.
    sweep_rate, min_duration_s : float
        η at the crossing of the slowest order that sees the mode, and the run-up length for η = ``max_sweep_rate``
        (s); NaN when not crossed.
    reason : str
        ``""`` when required, else why not (:class:`ClosedLoopRow`).

    Examples
    --------
    >>> from gearoma.study.closed_loop import Requirement
    >>> req = Requirement(3, 717.8, 0.0446, "translational", 2, ("51.358 (4×GMF)",), 0.97, 0.0, 0.002, 6.0, "")
    >>> req.required
    True
    """

    index: int
    freq_hz: float
    damping: float
    kind: str
    multiplicity: int
    crossed_by: tuple[str, ...]
    share: float
    level_db: float
    sweep_rate: float
    min_duration_s: float
    reason: str

    @property
    def required(self) -> bool:
        """Crossed, seen and swept slowly enough: :attr:`reason` is empty."""
        return self.reason == ""


def requirements(bench, modes, run, analysis, cfg) -> tuple[Requirement, ...]:
    """Every model multiplet of `modes` (of `bench`) in the band of `analysis` and whether the closed loop
    requires it (module docstring): crossed by an analysed order of `analysis` in its analysed speed range (the
    half-power band f ± ζf inside the order function's span within the analysis band), seen by a sensor within
    ``cfg.visibility_level_db`` of the strongest predicted response, swept at η ≤ ``cfg.max_sweep_rate`` (`run`'s
    true speed). The one rule behind :class:`ClosedLoopRow` and
    :class:`~gearoma.study.ModeMatch`; by ascending frequency.

    Examples
    --------
    >>> import gearoma
    >>> from gearoma.study.closed_loop import requirements
    >>> study = gearoma.paper_study([200.0], duration=3.0, fs=20_000.0, map_revs=8.0, max_model_order=32,
    ...                             progress=False)
    >>> r = study.results[0]
    >>> [(round(q.freq_hz), q.required) for q in requirements(r.bench, r.modes, r.runup, r.analysis, study.config)][:4]
    [(80, False), (258, False), (300, False), (718, True)]
    """
    from .prediction import OrderResponseModel

    model = OrderResponseModel.of(bench, modes)
    zeta = model.damping()
    lo, hi = analysis.settings.band or (0.0, math.inf)
    heads = [int(np.flatnonzero(modes.multiplet == j)[0]) for j in np.unique(modes.multiplet)]
    heads = [k for k in heads if lo <= modes.freq_hz[k] <= hi]
    gmf = bench.gear_mesh_order()
    sensors = analysis.settings.channels or ()
    levels = {}
    for p in analysis.orders:
        if p.harmonic is not None and p.sideband is not None:
            for sensor in sensors:
                levels[(p.order, sensor)] = model.resonance_levels(p.harmonic, sensor, p.sideband)
    strongest = max((own[k] for own, _ in levels.values() for k in heads), default=1.0)
    drpm = np.gradient(run.rpm, run.t)
    duration = float(np.ptp(run.t))
    out = []
    for k in heads:
        f, z = float(modes.freq_hz[k]), float(zeta[k])
        h = z * f  # half-power half-width, Hz
        crossed, best, eta_seen, eta_any, spans = [], None, math.inf, math.nan, []
        for p, of in zip(analysis.orders, analysis.order_functions):
            if p.harmonic is None or p.sideband is None:
                continue
            # the order function's frequency span inside the band, Hz (what the fit sees of it)
            f_lo = max(p.harmonic * gmf * float(np.nanmin(of.rpm)) / 60, lo)
            f_hi = min(p.harmonic * gmf * float(np.nanmax(of.rpm)) / 60, hi)
            if not f_lo <= f <= f_hi:
                continue
            crossed.append(p.label)
            spans.append((f_lo, f_hi))
            if not (f_lo <= f - h and f + h <= f_hi):
                continue  # crossed, but one flank of the resonance lies outside: its damping is not in the data
            t_cross = np.interp(60 * f / (p.harmonic * gmf), run.rpm, run.t)
            eta = float(p.harmonic * gmf / 60 * np.interp(t_cross, run.t, drpm) / (2 * z * f) ** 2)
            eta_any = eta if math.isnan(eta_any) else max(eta_any, eta)
            for sensor in sensors:
                own, total = levels[(p.order, sensor)]
                share = float(own[k] / total[k]) if total[k] > 0 else 0.0
                level = float(20 * np.log10(max(own[k], 1e-300) / strongest))
                seen = level >= -cfg.visibility_level_db
                if seen:
                    eta_seen = min(eta_seen, eta)
                cand = (seen, level, share)
                if best is None or cand[:2] > best[:2]:
                    best = cand
        if not crossed:
            reason, share, level, eta = "not crossed", 0.0, -math.inf, math.nan
        elif best is None:
            a, b = max(spans, key=lambda s: min(f - s[0], s[1] - f))
            reason = f"half-power band not swept ({f - h:.0f}–{f + h:.0f} Hz; data {a:.0f}–{b:.0f} Hz)"
            share, level, eta = 0.0, -math.inf, math.nan
        else:
            seen, level, share = best
            eta = eta_seen if seen else eta_any
            if seen:
                reason = (
                    ""
                    if eta <= cfg.max_sweep_rate
                    else f"swept too fast (η {eta:.2g}, needs {duration * eta / cfg.max_sweep_rate:.0f} s)"
                )
            elif level < -300:  # c·φ_k or φ_kᵀF_l zero to rounding
                reason, level = "not excited or not observed", -math.inf
            else:
                reason = f"too weak ({level:.0f} dB)"
        kind = str(modes.kind[k]) if modes.in_plane[k] else f"{modes.kind[k]} (out of plane)"
        need = duration * eta / cfg.max_sweep_rate if math.isfinite(eta) else math.nan
        out.append(
            Requirement(k, f, z, kind, int(modes.multiplicity[k]), tuple(crossed), share, level, eta, need, reason)
        )
    return tuple(out)


#: Modes the order functions cannot contain: no analysed order sweeps through them, or their excitation or
#: observation is zero to rounding. An identified mode is never paired with one of them.
_ABSENT = ("not crossed", "not excited or not observed")


def pair_modes(reqs, ident, tol: float) -> dict[int, int]:
    """Row index in `reqs` → index of the identified mode (of :class:`~gearoma.ModalResult` `ident`) paired with
    it: one to one, least total relative distance, within `tol` (relative), among the model modes the data can
    contain (not those "not crossed" or "not excited or not observed": an out-of-plane mode 0.05 % from an
    in-plane pair would otherwise take the pair's identified mode)."""
    present = [i for i, q in enumerate(reqs) if q.reason not in _ABSENT]
    pairs = _pair(np.array([reqs[i].freq_hz for i in present]), np.asarray(ident.freq_hz, float), tol)
    return {present[i]: j for i, j in pairs.items()}


def _load_rows(r, cfg) -> list[ClosedLoopRow]:
    reqs = requirements(r.bench, r.modes, r.runup, r.analysis, cfg)
    ident = r.analysis.modes
    pairs = pair_modes(reqs, ident, cfg.match_tol)
    out = []
    for i, q in enumerate(reqs):
        j = pairs.get(i)
        fi, zi, sf, sz = (
            (float(ident.freq_hz[j]), float(ident.damping[j]), float(ident.freq_std[j]), float(ident.damping_std[j]))
            if j is not None
            else (math.nan,) * 4
        )
        refined = j is not None and bool(ident.refined[j])
        f, z = q.freq_hz, q.damping
        out.append(
            ClosedLoopRow(
                load=float(r.load),
                model_freq_hz=f,
                kind=q.kind,
                required=q.required,
                reason=q.reason,
                identified_freq_hz=fi,
                identified_damping=zi,
                freq_error=(fi - f) / f,
                damping_error=(zi - z) / z,
                freq_std=sf,
                damping_std=sz,
                model_damping=z,
                multiplicity=q.multiplicity,
                crossed_by=q.crossed_by,
                level_db=q.level_db,
                share=q.share,
                sweep_rate=q.sweep_rate,
                min_duration_s=q.min_duration_s,
                refined=refined,
            )
        )
    return out


def closed_loop(study) -> tuple[ClosedLoopRow, ...]:
    """Every model mode in the analysis band at every load of `study` (a :class:`~gearoma.study.Study`), load by
    load and by ascending frequency, with whether the closed loop requires it and what was identified.

    Required: crossed by an analysed order in its analysed speed range (the whole half-power band), seen by a
    sensor there (the module docstring; threshold ``visibility_level_db`` of the study's config) and swept at
    η ≤ ``max_sweep_rate`` (0.1) by the slowest order that sees it. Identified modes are paired with model modes
    one to one within ``match_tol`` (3 %) by least relative distance (a linear assignment).

    Examples
    --------
    A soft-support bench on a 30 s run-up (about a minute): which modes below 420 Hz it must find, and the result.

    >>> import gearoma
    >>> from gearoma.study import closed_loop, paper_study
    >>> p = gearoma.Bench.paper(800.0).params()
    >>> soft = {n: 0.1 * v for n, v in p.items() if n.endswith((".k_x", ".k_y", ".k_z"))}
    >>> study = paper_study([800.0], duration=30.0, band=(50.0, 420.0),  # doctest: +SKIP
    ...                     bench_overrides=soft, progress=False)
    >>> rows = closed_loop(study)  # doctest: +SKIP
    >>> sum(r.required for r in rows), sum(r.passed(0.01, 0.10) for r in rows)  # doctest: +SKIP
    (4, 4)
    >>> sorted({r.reason for r in rows if not r.required})  # doctest: +SKIP
    ['not excited or not observed']
    """
    return tuple(row for r in study.results for row in _load_rows(r, study.config))


def closed_loop_summary(study, rows=None) -> dict[float, tuple[int, int]]:
    """Per load: (required modes identified within the study's ``freq_tol`` and ``damping_tol``, required modes)."""
    cfg = study.config
    rows = closed_loop(study) if rows is None else rows
    out: dict[float, tuple[int, int]] = {}
    for load in study.loads:
        req = [r for r in rows if r.load == load and r.required]
        out[load] = (sum(r.passed(cfg.freq_tol, cfg.damping_tol) for r in req), len(req))
    return out


#: The columns of :func:`closed_loop_cells` and :func:`closed_loop_table`.
TABLE_HEADER = (
    "load N·m",
    "model Hz",
    "model ζ %",
    "class",
    "required / reason",
    "η",
    "needs s",
    "ident. Hz ± σ",
    "ζ % ± σ",
    "poles",
    "f err %",
    "ζ err %",
    "pass",
)


def closed_loop_cells(study, rows=None) -> list[list[str]]:
    """The closed-loop rows as text cells (columns :data:`TABLE_HEADER`): model Hz and ζ %, class, required or why
    not, η and the needed run-up length (s), the identified Hz ± σ, ζ % ± σ, whose poles they are (``refined`` or
    ``pLSCF``), the errors in % and whether it passed
    (``yes``; ``NO`` for a required mode that did not; ``–`` for a mode not required)."""
    cfg = study.config
    rows = closed_loop(study) if rows is None else rows
    out = []
    for r in rows:
        ok = r.passed(cfg.freq_tol, cfg.damping_tol)
        ident = (
            [
                f"{r.identified_freq_hz:.1f} ± {r.freq_std:.1f}",
                f"{100 * r.identified_damping:.2f} ± {100 * r.damping_std:.2f}",
                "refined" if r.refined else "pLSCF",
                f"{100 * r.freq_error:+.2f}",
                f"{100 * r.damping_error:+.1f}",
            ]
            if r.identified
            else ["–"] * 5
        )
        out.append(
            [
                f"{r.load:g}",
                f"{r.model_freq_hz:.1f}",
                f"{100 * r.model_damping:.2f}",
                f"{r.kind} ×{r.multiplicity}",
                "required" if r.required else r.reason,
                "–" if math.isnan(r.sweep_rate) else f"{r.sweep_rate:.3g}",
                "–" if math.isnan(r.min_duration_s) else f"{r.min_duration_s:.2g}",
                *ident,
                "yes" if ok else ("NO" if r.required else "–"),
            ]
        )
    return out


def closed_loop_table(study, rows=None) -> str:
    """The closed-loop rows as a Markdown table (columns :data:`TABLE_HEADER`, cells :func:`closed_loop_cells`)."""
    lines = ["| " + " | ".join(TABLE_HEADER) + " |", "|" + "---|" * len(TABLE_HEADER)]
    lines += ["| " + " | ".join(c) + " |" for c in closed_loop_cells(study, rows)]
    return "\n".join(lines)
