"""Model modes vs identified ones: which modes the closed loop must identify (from the model's own prediction of the
order functions), and what the identification made of each."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..analysis import AnalysedOrder, Analysis
from ..modal import ModalResult, mac
from ..model import Bench, Modes
from ..sim import RunUp
from .config import StudyConfig
from .prediction import OrderResponseModel

__all__ = ["ModeMatch", "match_modes"]


@dataclass(frozen=True)
class ModeMatch:
    """One model mode (multiplet) in the band and what the identification made of it at one load.

    ``required`` modes are those the closed loop must identify: crossed by an analysed order, visible at a sensor,
    not overlapped there by a neighbour, and swept slowly enough (see :func:`~gearoma.paper_study`); ``reason``
    says why a mode is not required.

    Examples
    --------
    A short study (one load, a 3 s run-up at 20 kHz instead of the seed's 10 s at 40 kHz, to keep the example fast):

    >>> import gearoma
    >>> short = dict(duration=3.0, fs=20_000.0, map_revs=8.0, progress=False)
    >>> study = gearoma.paper_study([200.0], **short)
    >>> matches = study.results[0].matches
    >>> [(round(m.model_freq_hz), m.kind) for m in matches][:4]  # Hz
    [(80, 'rotational'), (258, 'axial (out of plane)'), (300, 'axial (out of plane)'), (718, 'translational')]
    >>> ring = matches[3]
    >>> ring.required, ring.multiplicity, bool(abs(ring.freq_error) < 0.01), ring.status
    (True, 2, True, 'identified')
    >>> matches[0].reason  # the 80 Hz torsion mode: no analysed order sweeps through it
    'not crossed'
    """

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
class _Prediction:
    """The model's first-order prediction at the analysed outputs of one analysis."""

    model: OrderResponseModel
    zeta: np.ndarray  # Rayleigh ζ of each model mode
    heads: list[int]  # the first mode of each multiplet in the band
    levels: dict  # (order, sensor) → (|multiplet response| at resonance, Σ_k |contribution_k| there), per mode
    strongest: float  # the largest |multiplet response| over heads and outputs, m/s²
    seen: dict  # head → its largest share over every analysed output


def _predict(bench: Bench, modes: Modes, analysis: Analysis) -> _Prediction:
    model = OrderResponseModel.of(bench, modes)
    lo, hi = analysis.settings.band or (0.0, math.inf)
    heads = [int(np.flatnonzero(modes.multiplet == j)[0]) for j in np.unique(modes.multiplet)]
    heads = [k for k in heads if lo <= modes.freq_hz[k] <= hi]
    levels = {}
    for p in analysis.orders:
        if p.harmonic is None or p.sideband is None:
            continue
        for sensor in analysis.settings.channels or ():
            levels[(p.order, sensor)] = model.resonance_levels(p.harmonic, sensor, p.sideband)
    strongest = max((own[k] for own, _ in levels.values() for k in heads), default=0.0) or 1.0
    # The fit is joint over every analysed (order, sensor): a neighbour that shows anywhere can bias a mode.
    seen = {j: max((own[j] / total[j] for own, total in levels.values() if total[j] > 0), default=0.0) for j in heads}
    return _Prediction(model, model.damping(), heads, levels, strongest, seen)


def _requirement(k: int, pr: _Prediction, modes: Modes, run: RunUp, analysis: Analysis, cfg: StudyConfig) -> ModeMatch:
    """Model multiplet `k` and whether the closed loop requires it: its best (analysed order, sensor), where best
    is required first, then the largest share."""
    gmf = pr.model.bench.gear_mesh_order()
    f, z = modes.freq_hz[k], pr.zeta[k]
    drpm = np.gradient(run.rpm, run.t)
    crossing, best = [], None
    for p, of in zip(analysis.orders, analysis.order_functions):
        if p.harmonic is None:
            continue
        f_lo, f_hi = p.harmonic * gmf * np.nanmin(of.rpm) / 60, p.harmonic * gmf * np.nanmax(of.rpm) / 60
        if not (f_lo <= f <= f_hi):
            continue
        crossing.append(p.label)
        t_cross = np.interp(60 * f / (p.harmonic * gmf), run.rpm, run.t)
        eta = p.harmonic * gmf / 60 * np.interp(t_cross, run.t, drpm) / (2 * z * f) ** 2
        for sensor in analysis.settings.channels or ():
            own, total = pr.levels[(p.order, sensor)]
            share = own[k] / total[k] if total[k] > 0 else 0.0
            with np.errstate(divide="ignore"):  # a mode the output does not see: −inf dB
                level = 20 * np.log10(own[k] / pr.strongest)
            overl = tuple(
                float(modes.freq_hz[j])
                for j in pr.heads
                if j != k
                and pr.seen[j] >= cfg.overlap_share
                and abs(modes.freq_hz[j] - f) < z * f + pr.zeta[j] * modes.freq_hz[j]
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
    return ModeMatch(
        float(f), kind, int(modes.multiplicity[k]), float(z), tuple(crossing), share, level, eta, overl, ok, reason
    )


def match_modes(bench: Bench, modes: Modes, run: RunUp, analysis: Analysis, cfg: StudyConfig) -> tuple[ModeMatch, ...]:
    """Every model multiplet of `modes` in the analysis band, whether the closed loop requires it, and the identified
    mode within ``cfg.match_tol`` of it (each identified mode matches one model mode at most). `run` gives the
    true speed (sweep rates), `cfg` the criteria (:class:`~gearoma.study.StudyConfig`; see
    :func:`~gearoma.paper_study`).

    Examples
    --------
    A short study (one load, a 3 s run-up at 20 kHz instead of the seed's 10 s at 40 kHz, to keep the example fast):

    >>> import gearoma
    >>> short = dict(duration=3.0, fs=20_000.0, map_revs=8.0, progress=False)
    >>> study = gearoma.paper_study([200.0], **short)
    >>> from dataclasses import replace
    >>> from gearoma.study import match_modes
    >>> r = study.results[0]
    >>> sum(m.identified for m in r.matches)  # model modes with an identified mode within 3 %
    4

    Stricter matching (0.2 % instead of 3 %) leaves the modes identified further off unmatched:

    >>> strict = match_modes(r.bench, r.modes, r.runup, r.analysis, replace(study.config, match_tol=0.002))
    >>> [round(m.model_freq_hz) for m in strict if m.identified]  # Hz
    [718]
    """
    pr = _predict(bench, modes, analysis)
    ident, rows = analysis.modes, analysis.shape_rows
    out, used = [], set()
    for k in pr.heads:
        m = _requirement(k, pr, modes, run, analysis, cfg)
        f = m.model_freq_hz
        if ident.freq_hz.size:
            j = int(np.argmin(np.abs(ident.freq_hz - f)))
            if abs(ident.freq_hz[j] - f) <= cfg.match_tol * f and j not in used:
                used.add(j)
                m = replace(
                    m,
                    identified_freq_hz=float(ident.freq_hz[j]),
                    identified_damping=float(ident.damping[j]),
                    mac=_mac(pr.model, modes, k, rows, ident, j),
                )
        out.append(m)
    return tuple(out)


def _mac(
    pred: OrderResponseModel, modes: Modes, k: int, rows: list[tuple[AnalysedOrder, str]], ident: ModalResult, j: int
) -> float:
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
        if p.harmonic is None or p.sideband is None or len(idx) < 2:
            continue
        model = np.array([pred.modal_terms(p.harmonic, rows[i][1], p.sideband)[members].sum() for i in idx])
        weight = float(np.vdot(model, model).real)
        num += weight * float(np.real(mac(ident.shapes[idx, j][:, None], model[:, None]))[0, 0])
        den += weight
    return num / den if den > 0 else math.nan
