"""Deprecated: the model's prediction of the order functions moved to :mod:`gearoma.study.prediction`."""

from __future__ import annotations

import warnings

from .study import prediction as _moved

_MOVED = ("OrderResponseModel", "ring_sensor_row")


def __getattr__(name: str):
    if name in _MOVED:
        warnings.warn(
            f"gearoma.prediction.{name} is deprecated; use gearoma.study.{name}", DeprecationWarning, stacklevel=2
        )
        return getattr(_moved, name)
    raise AttributeError(f"module 'gearoma.prediction' has no attribute {name!r}")
