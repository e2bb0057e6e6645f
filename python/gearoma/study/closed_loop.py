"""The closed loop of a paper study, mode by mode: every model mode in the band at every load, whether the
identification must find it (an analysed order crosses it, the sensors see it, the run-up sweeps it slowly enough)
and what it found (docs/science.md §6).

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

__all__ = ["ClosedLoopRow", "closed_loop", "closed_loop_summary", "closed_loop_table"]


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
        Why a mode is not required (``""`` when it is): ``"not crossed"``, ``"not excited or not observed"``,
        ``"too weak (L dB)"`` or ``"swept too fast (η …, needs T s)"``.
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


def _load_rows(r, cfg) -> list[ClosedLoopRow]:
    from .prediction import OrderResponseModel

    bench, modes, run, analysis = r.bench, r.modes, r.runup, r.analysis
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
    rows_model = []
    for k in heads:
        f, z = float(modes.freq_hz[k]), float(zeta[k])
        crossed, best, eta_seen, eta_any = [], None, math.inf, math.nan
        for p, of in zip(analysis.orders, analysis.order_functions):
            if p.harmonic is None or p.sideband is None:
                continue
            f_lo, f_hi = (p.harmonic * gmf * np.nanmin(of.rpm) / 60, p.harmonic * gmf * np.nanmax(of.rpm) / 60)
            if not f_lo <= f <= f_hi:
                continue
            crossed.append(p.label)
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
        if best is None:
            reason, share, level, eta = "not crossed", 0.0, -math.inf, math.nan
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
                reason = "not excited or not observed"
            else:
                reason = f"too weak ({level:.0f} dB)"
        kind = str(modes.kind[k]) if modes.in_plane[k] else f"{modes.kind[k]} (out of plane)"
        rows_model.append((k, f, z, kind, tuple(crossed), share, level, eta, reason))
    ident = analysis.modes
    pairs = _pair(np.array([m[1] for m in rows_model]), np.asarray(ident.freq_hz, float), cfg.match_tol)
    out = []
    for i, (k, f, z, kind, crossed_by, share, level, eta, reason) in enumerate(rows_model):
        j = pairs.get(i)
        fi, zi, sf, sz = (
            (float(ident.freq_hz[j]), float(ident.damping[j]), float(ident.freq_std[j]), float(ident.damping_std[j]))
            if j is not None
            else (math.nan,) * 4
        )
        out.append(
            ClosedLoopRow(
                load=float(r.load),
                model_freq_hz=f,
                kind=kind,
                required=reason == "",
                reason=reason,
                identified_freq_hz=fi,
                identified_damping=zi,
                freq_error=(fi - f) / f,
                damping_error=(zi - z) / z,
                freq_std=sf,
                damping_std=sz,
                model_damping=z,
                multiplicity=int(modes.multiplicity[k]),
                crossed_by=crossed_by,
                level_db=level,
                share=share,
                sweep_rate=eta,
                min_duration_s=duration * eta / cfg.max_sweep_rate if math.isfinite(eta) else math.nan,
            )
        )
    return out


def closed_loop(study) -> tuple[ClosedLoopRow, ...]:
    """Every model mode in the analysis band at every load of `study` (a :class:`~gearoma.study.Study`), load by
    load and by ascending frequency, with whether the closed loop requires it and what was identified.

    Required: crossed by an analysed order in its analysed speed range, seen by a sensor there (the module
    docstring; threshold ``visibility_level_db`` of the study's config) and swept at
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


def closed_loop_table(study, rows=None) -> str:
    """The closed-loop rows as a Markdown table: model Hz and ζ, class, required or why not, the needed run-up
    length, the identified Hz ± σ, ζ % ± σ and the errors."""
    cfg = study.config
    rows = closed_loop(study) if rows is None else rows
    head = "| load N·m | model Hz | model ζ % | class | required / reason | η | needs s | ident. Hz ± σ | ζ % ± σ | f err % | ζ err % | pass |"  # noqa: E501
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        ok = r.passed(cfg.freq_tol, cfg.damping_tol)
        lines.append(
            f"| {r.load:g} | {r.model_freq_hz:.1f} | {100 * r.model_damping:.2f} | {r.kind} ×{r.multiplicity} | "
            f"{'required' if r.required else r.reason} | "
            + ("–" if math.isnan(r.sweep_rate) else f"{r.sweep_rate:.3g}")
            + " | "
            + ("–" if math.isnan(r.min_duration_s) else f"{r.min_duration_s:.0f}")
            + " | "
            + (
                f"{r.identified_freq_hz:.1f} ± {r.freq_std:.1f} | {100 * r.identified_damping:.2f} ± "
                f"{100 * r.damping_std:.2f} | {100 * r.freq_error:+.2f} | {100 * r.damping_error:+.1f}"
                if r.identified
                else "– | – | – | –"
            )
            + f" | {'yes' if ok else ('NO' if r.required else '–')} |"
        )
    return "\n".join(lines)
