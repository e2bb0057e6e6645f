"""gearoma: order-based operational modal analysis (OBMA) of planetary gearboxes.

A Rust core (model, Newmark run-up simulation, order tracking, poly-reference LSCF) behind a thin Python
package. SI units everywhere (Hz, s, N·m, N/m, kg, kg·m², rad); the time/frequency axis is the last axis.

A bad argument raises ``ValueError`` or ``TypeError`` with a message that starts with the argument's name; a
numerical failure on valid input (a run that diverged, a singular system) raises :class:`NumericalError`, a
subclass of ``ValueError``.
"""

from . import _core
from ._core import NumericalError
from ._spectrogram import Spectrogram
from ._validate import integer as _integer
from .analysis import Analysis, AnalysisSettings, analyze
from .batch import AnalysisBatch, analyze_many
from .calibration import Calibration, calibrate
from .detect import DetectedOrders, detect_orders
from .distributed import TaskError, TaskFailure
from .modal import (
    ModalResult,
    Refinement,
    Stabilization,
    SweepRateWarning,
    lsce,
    lsfd,
    mac,
    obma,
    plscf,
    refine_poles,
)
from .model import SEED_DAMPING, Bench, DampingLaw, Modes, Stage, StaticState
from .order import (
    CleaningReport,
    OrderFunction,
    OrderMap,
    ShaftAngle,
    order_function,
    order_map,
    resample_to_angle,
    vold_kalman,
)
from .recording import FrequencyResponse, Recording
from .sensitivity import Sensitivity
from .sim import RunUp, simulate_many, simulate_runup, simulate_system
from .spectral import spectrogram
from .study import Study, paper_study

__version__: str = _core.__version__


def set_num_threads(n: int) -> None:
    """Use `n` worker threads for gearoma's parallel work; ``n = 0`` restores the default (one per core).

    `n` is at most ``gearoma._core.MAX_THREADS`` (1024); on an error the pool in use stays. Results do not depend
    on `n` (docs/api.md, "Threads"). With ``n > 0`` every call into the core runs on a dedicated pool, which costs a
    thread hand-off (tens of µs) per call: keep it for long calls and benchmarks of 1 vs 2 cores, not for many tiny
    calls in a loop.

    Examples
    --------
    >>> import gearoma
    >>> gearoma.set_num_threads(1)
    >>> gearoma.get_num_threads()
    1
    >>> gearoma.set_num_threads(0)  # back to one thread per core
    """
    _core.set_num_threads(_integer(n, "n", minimum=0, maximum=_core.MAX_THREADS))


def get_num_threads() -> int:
    """Number of worker threads gearoma's next parallel call will use.

    Examples
    --------
    >>> import gearoma
    >>> gearoma.set_num_threads(2)
    >>> gearoma.get_num_threads()
    2
    >>> gearoma.set_num_threads(0)
    """
    return _core.get_num_threads()


def set_memory_limit(bytes: int) -> None:
    """Refuse, with a ``ValueError`` naming the argument that drives it, any array an input would make gearoma
    allocate above `bytes` bytes (default 16 GiB = 2**34; at least 1 MiB). Applies to every later call, in every
    thread (docs/api.md, "Limits").

    Examples
    --------
    With a 1 MiB limit, a spectrogram of 1 Hz lines at 1 MHz is refused before it allocates, naming the argument:

    >>> import numpy as np
    >>> import gearoma
    >>> default = gearoma.get_memory_limit()
    >>> gearoma.set_memory_limit(2**20)
    >>> try:
    ...     gearoma.spectrogram(np.zeros(100_000), 1e6, resolution=1.0)
    ... except ValueError as exc:
    ...     print(exc)  # doctest: +ELLIPSIS
    resolution: needs an array of 4.0000e6 values (30.5 MiB), above the memory limit of 1.0 MiB per array ...
    >>> gearoma.set_memory_limit(default)
    """
    _core.set_memory_limit(_integer(bytes, "bytes", minimum=1 << 20))


def get_memory_limit() -> int:
    """The largest array, in bytes, that an input may make gearoma allocate (see :func:`set_memory_limit`).

    Examples
    --------
    >>> import gearoma
    >>> gearoma.get_memory_limit() == 2**34  # the default, 16 GiB
    True
    """
    return _core.get_memory_limit()


__all__ = [
    "SEED_DAMPING",
    "Analysis",
    "AnalysisBatch",
    "AnalysisSettings",
    "Bench",
    "Calibration",
    "CleaningReport",
    "DampingLaw",
    "DetectedOrders",
    "FrequencyResponse",
    "ModalResult",
    "Modes",
    "NumericalError",
    "OrderFunction",
    "OrderMap",
    "Recording",
    "Refinement",
    "RunUp",
    "Sensitivity",
    "ShaftAngle",
    "Spectrogram",
    "Stabilization",
    "Stage",
    "StaticState",
    "Study",
    "SweepRateWarning",
    "TaskError",
    "TaskFailure",
    "__version__",
    "analyze",
    "analyze_many",
    "calibrate",
    "detect_orders",
    "get_memory_limit",
    "get_num_threads",
    "lsce",
    "lsfd",
    "mac",
    "obma",
    "order_function",
    "order_map",
    "paper_study",
    "plscf",
    "refine_poles",
    "resample_to_angle",
    "set_memory_limit",
    "set_num_threads",
    "simulate_many",
    "simulate_runup",
    "simulate_system",
    "spectrogram",
    "vold_kalman",
]
