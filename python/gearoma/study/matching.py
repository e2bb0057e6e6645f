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

    ``required`` modes are those the closed loop must identify, by the one rule of
    :func:`gearoma.study.closed_loop.requirements` (docs/science.md §6): crossed by an analysed order, seen by a
    sensor within ``visibility_level_db`` of the load's strongest predicted response, and swept slowly enough;
    ``reason`` says why a mode is not required (the same text as :class:`~gearoma.study.ClosedLoopRow`'s).
    ``overlapped_by`` lists the seen neighbours within the sum of the two half-power half-widths (a diagnostic:
    overlap does not excuse a mode).

    Examples
    --------
    A short study (one load, a 3 s run-up at 20 kHz instead of the seed's 10 s at 40 kHz, to keep the example fast;
    a fixed model order 32, since the order chosen from the data overfits a run-up this short):

    >>> import gearoma
    >>> short = dict(duration=3.0, fs=20_000.0, map_revs=8.0, max_model_order=32, progress=False)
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
    overlapped_by: tuple[float, ...]  # seen neighbours (Hz) within the sum of the half-power half-widths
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


def match_modes(bench: Bench, modes: Modes, run: RunUp, analysis: Analysis, cfg: StudyConfig) -> tuple[ModeMatch, ...]:
    """Every model multiplet of `modes` in the analysis band, whether the closed loop requires it
    (:func:`~gearoma.study.closed_loop.requirements`), and the identified mode paired with it within
    ``cfg.match_tol`` (one to one, least total relative distance, as :func:`~gearoma.study.closed_loop.closed_loop`).
    `run` gives the true speed (sweep rates), `cfg` the criteria (:class:`~gearoma.study.StudyConfig`; see
    :func:`~gearoma.paper_study`).

    Examples
    --------
    A short study (one load, a 3 s run-up at 20 kHz instead of the seed's 10 s at 40 kHz, to keep the example fast;
    a fixed model order 32, since the order chosen from the data overfits a run-up this short):

    >>> import gearoma
    >>> short = dict(duration=3.0, fs=20_000.0, map_revs=8.0, max_model_order=32, progress=False)
    >>> study = gearoma.paper_study([200.0], **short)
    >>> from dataclasses import replace
    >>> from gearoma.study import match_modes
    >>> r = study.results[0]
    >>> sum(m.identified for m in r.matches)  # model modes with an identified mode within 3 %
    4

    Stricter matching (0.2 % instead of 3 %) leaves the modes identified further off unmatched:

    >>> strict = match_modes(r.bench, r.modes, r.runup, r.analysis, replace(study.config, match_tol=0.002))
    >>> [round(m.model_freq_hz) for m in strict if m.identified]  # Hz
    [718, 811]
    """
    from .closed_loop import pair_modes, requirements

    reqs = requirements(bench, modes, run, analysis, cfg)
    ident, rows = analysis.modes, analysis.shape_rows
    pairs = pair_modes(reqs, ident, cfg.match_tol)
    pred = OrderResponseModel.of(bench, modes)
    out = []
    for i, q in enumerate(reqs):
        f, z = q.freq_hz, q.damping
        near = tuple(
            o.freq_hz
            for o in reqs
            if o is not q
            and o.level_db >= -cfg.visibility_level_db
            and abs(o.freq_hz - f) < z * f + o.damping * o.freq_hz
        )
        m = ModeMatch(
            f, q.kind, q.multiplicity, z, q.crossed_by, q.share, q.level_db, q.sweep_rate, near, q.required, q.reason
        )
        j = pairs.get(i)
        if j is not None:
            m = replace(
                m,
                identified_freq_hz=float(ident.freq_hz[j]),
                identified_damping=float(ident.damping[j]),
                mac=_mac(pred, modes, q.index, rows, ident, j),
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
        shape = ident.shapes[idx, j]
        if not np.all(np.isfinite(shape)):  # an order whose lines could not resolve the poles: shape unknown
            continue
        model = np.array([pred.modal_terms(p.harmonic, rows[i][1], p.sideband)[members].sum() for i in idx])
        weight = float(np.vdot(model, model).real)
        num += weight * float(np.real(mac(shape[:, None], model[:, None]))[0, 0])
        den += weight
    return num / den if den > 0 else math.nan
