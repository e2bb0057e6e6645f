"""The settings of a paper study: the simulation, the analysis (an :class:`~gearoma.AnalysisSettings`), the orders
the model predicts, and how identified modes are matched with the model's."""

from __future__ import annotations

import math
import warnings
from dataclasses import MISSING, dataclass, field, fields, replace
from typing import Any

from .._validate import choice, integer, pair, positive
from ..analysis import AnalysisSettings
from ..model import Bench
from . import seed as _seed
from .orders import mesh_candidates

__all__ = ["FOUR_RING_SENSORS", "STUDY_ANALYSIS", "StudyConfig"]

#: The two rings' tangential accelerometers (the default) plus a radial one on each ring at the same angle, for
#: ``sensors=``: the radial ones see the rings' translation a quarter period apart from the tangential ones, which
#: separates overlapping translational pairs better (docs/science.md §6). Axial ones would see nothing here: the
#: spur-gear mesh forces do not excite the out-of-plane modes.
FOUR_RING_SENSORS = ("T.ring.tangential", "R.ring.tangential", "T.ring.radial", "R.ring.radial")

#: The study's analysis: the shared defaults, OBMA in the carrier frame on 50–1100 Hz with the model order chosen
#: from the data (docs/science.md §6).
STUDY_ANALYSIS = AnalysisSettings(frame="carrier", band=(50.0, 1100.0), max_model_order="auto")

#: Settings of an earlier rule for "required", accepted and unused (a DeprecationWarning when not the default).
_UNUSED = {"visibility_share": 0.5, "overlap_share": 0.25}

# Names a StudyConfig took before the analysis settings moved into `StudyConfig.analysis`.
_RENAMED = {"tacho_ppr": "ppr", "extra_orders": "orders"}
_ANALYSIS_FIELDS = frozenset(f.name for f in fields(AnalysisSettings))


class _Moved:
    """Read access to a setting that moved into ``StudyConfig.analysis`` (deprecated)."""

    def __init__(self, old: str, new: str):
        self.old, self.new = old, new

    def __get__(self, obj, owner=None) -> Any:
        if obj is None:
            return self
        warnings.warn(
            f"StudyConfig.{self.old} is deprecated; use StudyConfig.analysis.{self.new}",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(obj.analysis, self.new)


@dataclass(frozen=True, init=False)
class StudyConfig:
    """Every setting of a paper study (SI units). See :func:`~gearoma.paper_study` for their meaning.

    ``StudyConfig(**settings)`` takes its own fields and, flat, any field of :class:`~gearoma.AnalysisSettings`
    (``method``, ``band``, ``revs_per_block``, ...; also ``tacho_ppr`` for ``ppr`` and ``extra_orders`` for
    ``orders``), which go into :attr:`analysis` (default :data:`STUDY_ANALYSIS`). The simulated tacho has
    ``analysis.ppr`` pulses per revolution.

    Examples
    --------
    >>> import gearoma
    >>> from gearoma.study import StudyConfig
    >>> cfg = StudyConfig(loads=(200.0, 800.0), duration=5.0, method="tvdft", tacho_ppr=2)
    >>> cfg.loads, cfg.duration, cfg.analysis.method, cfg.tacho_ppr  # N·m, s
    ((200.0, 800.0), 5.0, 'tvdft', 2)

    The analysis of a run-up gets the candidate orders the bench's kinematics predicts:

    >>> settings = cfg.analysis_for(gearoma.Bench.paper(200.0))
    >>> len(settings.candidates), [round(c.order, 3) for c in settings.candidates[:3]]  # orders of the input shaft
    (18, [12.642, 12.84, 13.037])
    >>> StudyConfig(loads=())
    Traceback (most recent call last):
    ValueError: loads: at least one load is needed
    """

    # The simulation.
    loads: tuple[float, ...] = _seed.LOADS
    duration: float = 10.0
    fs: float = 40_000.0
    fs_out: float = 10_000.0
    rpm: tuple[float, float] = (0.0, 1000.0)
    sensors: tuple[str, ...] = ("T.ring.tangential", "R.ring.tangential")
    # Duration of the simulated tacho's edges (0 → 100 %), s; None: two output samples (2/fs_out). The analysis
    # times each edge by the linear interpolation of its mid-level crossing, which misses a two-sample raised-cosine
    # edge by 0.03 samples rms and an eight-sample one by 0.002 (docs/science.md §6).
    tacho_rise_time: float | None = None
    noise: float = 0.0
    seed: int = 0
    bench_overrides: dict = field(default_factory=dict)
    # The model: a calibration of Bench.paper ("table5", a path or a Calibration; docs/calibration.md), and which
    # model modes the one-to-one comparison with the seed's Table 5 counts.
    calibration: Any = None
    table5_family: str = "all"
    # The analysis of each run-up, and the orders the model predicts (mesh harmonics l <= max_harmonic).
    analysis: AnalysisSettings = STUDY_ANALYSIS
    max_harmonic: int = 6
    # Which model modes the closed loop requires (docs/science.md §6), and the tolerances. visibility_share and
    # overlap_share belonged to an earlier rule (share at resonance, overlapping neighbours); they are accepted,
    # deprecated and unused.
    visibility_share: float = 0.5
    visibility_level_db: float = 40.0
    overlap_share: float = 0.25
    max_sweep_rate: float = 0.1
    freq_tol: float = 0.01
    damping_tol: float = 0.10
    match_tol: float = 0.03

    def __init__(self, **settings: Any) -> None:
        given = set(settings)
        routed = {}
        for name in list(settings):
            new = _RENAMED.get(name, name)
            if new in _ANALYSIS_FIELDS and name not in _OWN_FIELDS:
                routed[new] = settings.pop(name)
        for f in fields(self):
            if f.name in settings:
                value = settings.pop(f.name)
            elif f.default_factory is not MISSING:
                value = f.default_factory()
            else:
                value = f.default
            object.__setattr__(self, f.name, value)
        if settings:
            raise TypeError(f"{', '.join(sorted(settings))}: not a setting of the paper study")
        for name in sorted(n for n in given if n in _UNUSED and getattr(self, n) != _UNUSED[n]):
            warnings.warn(
                f"StudyConfig.{name} is deprecated and unused: a mode is required when an analysed order crosses "
                "it, a sensor sees it within visibility_level_db and it is swept at η <= max_sweep_rate "
                "(docs/science.md §6)",
                DeprecationWarning,
                stacklevel=2,
            )
        if not isinstance(self.analysis, AnalysisSettings):
            raise TypeError(f"analysis: expected AnalysisSettings, got {type(self.analysis).__name__}")
        if routed:
            object.__setattr__(self, "analysis", replace(self.analysis, **routed))
        self.validate()

    @property
    def tacho_ppr(self) -> int:
        """Pulses per revolution of the simulated tacho (= ``analysis.ppr``)."""
        return self.analysis.ppr

    method = _Moved("method", "method")
    revs_per_block = _Moved("revs_per_block", "revs_per_block")
    overlap = _Moved("overlap", "overlap")
    frame = _Moved("frame", "frame")
    band = _Moved("band", "band")
    max_model_order = _Moved("max_model_order", "max_model_order")
    map_revs = _Moved("map_revs", "map_revs")
    order_level_db = _Moved("order_level_db", "order_level_db")
    family_level_db = _Moved("family_level_db", "family_level_db")
    channel_level_db = _Moved("channel_level_db", "channel_level_db")
    extra_orders = _Moved("extra_orders", "orders")

    def validate(self) -> None:
        """ValueError naming the first bad setting (the analysis settings check themselves)."""
        if not self.loads:
            raise ValueError("loads: at least one load is needed")
        for load in self.loads:
            if not (math.isfinite(load) and load > 0):
                raise ValueError(f"loads: each load must be finite and > 0 N·m, got {load}")
        for name in (
            "duration",
            "fs",
            "fs_out",
            "freq_tol",
            "damping_tol",
            "match_tol",
            "max_sweep_rate",
            "visibility_level_db",
        ):
            positive(getattr(self, name), name)
        positive(self.noise, "noise", allow_zero=True)
        if self.tacho_rise_time is not None:
            positive(self.tacho_rise_time, "tacho_rise_time")
        start, end = pair(self.rpm, "rpm")
        if end <= start or start < 0:
            raise ValueError(f"rpm: expected a run-up (start, end) with 0 <= start < end, got {self.rpm}")
        integer(self.max_harmonic, "max_harmonic", minimum=1)
        integer(self.seed, "seed", minimum=0)
        if isinstance(self.sensors, str) or not all(isinstance(s, str) for s in self.sensors):
            raise TypeError(f"sensors: expected a sequence of output names, got {self.sensors!r}")
        if not self.sensors:
            raise ValueError("sensors: at least one sensor is needed")
        if not isinstance(self.bench_overrides, dict):
            raise TypeError(
                f"bench_overrides: expected a dict of parameter names, got {type(self.bench_overrides).__name__}"
            )
        choice(self.table5_family, "table5_family", option="family")
        if self.calibration is not None:
            from ..calibration import Calibration

            Calibration.load(self.calibration)  # a preset name, a Calibration or a readable file

    def analysis_for(self, bench: Bench) -> AnalysisSettings:
        """The settings :func:`~gearoma.analyze` gets for a run-up of `bench`: :attr:`analysis` with the model's
        candidate orders (mesh harmonics l <= ``max_harmonic`` and their carrier sidebands whose excitation
        reaches the band) and an order map up to ``max_harmonic``·gmf + 5 (if alias-free at the top speed)."""
        a = self.analysis
        candidates = a.candidates or mesh_candidates(
            bench, max_harmonic=self.max_harmonic, top_rpm=self.rpm[1], min_hz=a.band[0] if a.band else 0.0
        )
        max_order = a.max_order
        if max_order is None:
            model_top = self.max_harmonic * bench.gear_mesh_order() + 5.0
            max_order = model_top if model_top < 0.4 * self.fs_out * 60 / self.rpm[1] else None
        return replace(a, candidates=candidates, max_order=max_order)


_OWN_FIELDS = frozenset(f.name for f in fields(StudyConfig))
