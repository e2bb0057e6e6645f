"""Type stubs of the Rust extension module `gearoma._core` (hand-written; checked by mypy.stubtest)."""

from typing import TypeAlias

import numpy as np
import numpy.typing as npt

__all__ = ["__version__", "get_num_threads", "lsce", "lsfd", "plscf", "set_num_threads", "spectrogram"]

__version__: str

def spectrogram(
    x: npt.NDArray[np.float64],
    fs: float,
    *,
    resolution: float,
    window: str,
    overlap: float,
    scaling: str,
    detrend: str,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

def set_num_threads(n: int) -> None: ...
def get_num_threads() -> int: ...

# modal: pLSCF / LSCE diagrams return (dt [s], orders, pole count per order, poles [rad/s], shapes (n_out, n_poles),
# participation (n_ref, n_poles)).
_Diagram: TypeAlias = tuple[
    float,
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
    npt.NDArray[np.complex128],
    npt.NDArray[np.complex128],
    npt.NDArray[np.complex128],
]

def plscf(
    groups: list[tuple[npt.NDArray[np.float64], npt.NDArray[np.complex128], npt.NDArray[np.float64] | None]],
    *,
    max_order: int,
    min_order: int,
    constraint: str,
    extra_numerator: int,
    mapping: str,
    band: tuple[float, float] | None,
) -> _Diagram: ...
def lsce(
    freq_hz: npt.NDArray[np.float64],
    frf: npt.NDArray[np.complex128],
    *,
    max_order: int,
    min_order: int,
    skip: int,
    n_samples: int,
) -> _Diagram: ...
def lsfd(
    freq_hz: npt.NDArray[np.float64],
    data: npt.NDArray[np.complex128],
    poles: npt.NDArray[np.complex128],
    *,
    conjugate: str,
    residuals: bool,
    weights: npt.NDArray[np.float64] | None,
) -> tuple[
    npt.NDArray[np.complex128],
    npt.NDArray[np.complex128],
    npt.NDArray[np.complex128],
    npt.NDArray[np.complex128],
]: ...
