"""Type stubs of the Rust extension module `gearoma._core` (hand-written; checked by mypy.stubtest)."""

import numpy as np
import numpy.typing as npt

__all__ = ["__version__", "get_num_threads", "set_num_threads", "spectrogram"]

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
