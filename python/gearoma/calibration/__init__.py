"""Model updating (docs/calibration.md): :func:`calibrate` fits log factors of groups of the bench's parameters to
identified natural frequencies and returns a :class:`Calibration` with the factors, their uncertainty, the modes
before and after, and the calibrated bench.

Modules: :mod:`~gearoma.calibration.inputs` (targets, bands, bounds, priors), :mod:`~gearoma.calibration.fit`
(:func:`calibrate`), :mod:`~gearoma.calibration.result` (:class:`Calibration`)."""

from .fit import calibrate
from .result import Calibration, Direction, LoadFit

__all__ = ["Calibration", "Direction", "LoadFit", "calibrate"]
