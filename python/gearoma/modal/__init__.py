"""Modal parameter estimation: poly-reference LSCF (PolyMAX) on any frequency grid, LSCE, stabilization
diagrams with automatic selection and the noise uncertainty of each mode, LSFD, MAC, and order-based modal
analysis (OBMA) with the sweep rate of each mode.

Conventions: poles λ in rad/s with Re λ < 0 for a stable mode, natural frequency |λ|/2π in Hz, damping ratio
ζ = −Re λ/|λ| (a ratio, not %). FRFs have shape (n_out, n_ref, n_freq) or (n_out, n_freq): frequency last.

Modules: :mod:`~gearoma.modal.estimators` (:func:`plscf`, :func:`lsce`, the model order chosen from the data),
:mod:`~gearoma.modal.diagram` (:class:`Stabilization`), :mod:`~gearoma.modal.result` (:class:`ModalResult`,
:func:`lsfd`), :mod:`~gearoma.modal.refine` (:func:`refine_poles`, the nonlinear least-squares refinement of
selected poles) and :mod:`~gearoma.modal.obma` (:func:`obma`).
"""

from ._arrays import mac
from .diagram import LETTERS, Stabilization
from .estimators import lsce, plscf
from .obma import MAX_SWEEP_RATE, SweepRateWarning, obma
from .refine import Refinement, refine_poles
from .result import Lsfd, ModalResult, lsfd

__all__ = [
    "LETTERS",
    "MAX_SWEEP_RATE",
    "Lsfd",
    "ModalResult",
    "Refinement",
    "Stabilization",
    "SweepRateWarning",
    "lsce",
    "lsfd",
    "mac",
    "obma",
    "plscf",
    "refine_poles",
]
