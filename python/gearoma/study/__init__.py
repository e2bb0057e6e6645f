"""The seed paper's study: simulated run-ups of the back-to-back planetary bench at several loads, analysed as
recordings by :func:`gearoma.analyze` and compared with the model's own modes.

Modules: :mod:`~gearoma.study.config` (:class:`StudyConfig`), :mod:`~gearoma.study.orders` (the orders the model
predicts), :mod:`~gearoma.study.paper` (:func:`paper_study`, :class:`Study`, :class:`LoadStudy`),
:mod:`~gearoma.study.matching` (:class:`ModeMatch`: model vs identified modes), :mod:`~gearoma.study.prediction`
(:class:`OrderResponseModel`: the model's order functions), :mod:`~gearoma.study.tables`,
:mod:`~gearoma.study.tracks` (:class:`Track`: modes across loads), :mod:`~gearoma.study.closed_loop`
(:class:`ClosedLoopRow`: every model mode, required or why not, and what was identified),
:mod:`~gearoma.study.report` and :mod:`~gearoma.study.seed` (the seed paper's published numbers).
"""

from ..analysis import AnalysedOrder, FrameOrderFunction
from .closed_loop import ClosedLoopRow, closed_loop
from .config import FOUR_RING_SENSORS, STUDY_ANALYSIS, StudyConfig
from .matching import ModeMatch, match_modes
from .orders import mesh_candidates
from .paper import LoadStudy, Study, paper_study
from .prediction import OrderResponseModel, ring_sensor_row
from .tracks import Track, tracks

__all__ = [
    "FOUR_RING_SENSORS",
    "STUDY_ANALYSIS",
    "AnalysedOrder",
    "ClosedLoopRow",
    "FrameOrderFunction",
    "LoadStudy",
    "ModeMatch",
    "OrderResponseModel",
    "Study",
    "StudyConfig",
    "Track",
    "closed_loop",
    "match_modes",
    "mesh_candidates",
    "paper_study",
    "ring_sensor_row",
    "tracks",
]
