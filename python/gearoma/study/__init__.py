"""The seed paper's study: simulated run-ups of the back-to-back planetary bench at several loads, analysed as
recordings by :func:`gearoma.analyze` and compared with the model's own modes.

Modules: :mod:`~gearoma.study.config` (:class:`StudyConfig`), :mod:`~gearoma.study.orders` (the orders the model
predicts), :mod:`~gearoma.study.paper` (:func:`paper_study`, :class:`Study`, :class:`LoadStudy`),
:mod:`~gearoma.study.matching` (:class:`ModeMatch`: model vs identified modes), :mod:`~gearoma.study.prediction`
(:class:`OrderResponseModel`: the model's order functions), :mod:`~gearoma.study.tables`,
:mod:`~gearoma.study.report` and :mod:`~gearoma.study.seed` (the seed paper's published numbers).
"""

from ..analysis import AnalysedOrder, FrameOrderFunction
from .config import STUDY_ANALYSIS, StudyConfig
from .matching import ModeMatch, match_modes
from .orders import mesh_candidates
from .paper import LoadStudy, Study, paper_study
from .prediction import OrderResponseModel, ring_sensor_row

__all__ = [
    "STUDY_ANALYSIS",
    "AnalysedOrder",
    "FrameOrderFunction",
    "LoadStudy",
    "ModeMatch",
    "OrderResponseModel",
    "Study",
    "StudyConfig",
    "match_modes",
    "mesh_candidates",
    "paper_study",
    "ring_sensor_row",
]
