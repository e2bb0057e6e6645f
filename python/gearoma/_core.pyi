"""Type stubs of the Rust extension module `gearoma._core` (hand-written; checked by mypy.stubtest)."""

import numpy as np
import numpy.typing as npt
from typing import final

__all__ = [
    "ShaftAngle",
    "__version__",
    "get_num_threads",
    "order_function",
    "order_map",
    "resample_to_angle",
    "set_num_threads",
    "spectrogram",
    "vold_kalman",
]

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

# --- order tracking (src/py/order.rs) ---

@final
class ShaftAngle:
    """The shaft-angle model t(θ) (Rust side of gearoma.ShaftAngle)."""

    @staticmethod
    def from_tacho(
        tacho: npt.NDArray[np.float64],
        fs: float,
        *,
        ppr: int,
        levels: tuple[float, float] | None,
        edge: str,
        delay: float,
        smoothing: float | None,
    ) -> ShaftAngle: ...
    @staticmethod
    def from_rpm(t: npt.NDArray[np.float64], rpm: npt.NDArray[np.float64]) -> ShaftAngle: ...
    @staticmethod
    def from_pulse_times(times: npt.NDArray[np.float64], ppr: int, *, smoothing: float | None) -> ShaftAngle: ...
    def angle(self, t: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def time_at(self, theta: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    @property
    def span(self) -> tuple[float, float]: ...
    @property
    def revolutions(self) -> tuple[float, float]: ...
    @property
    def pulse_times(self) -> npt.NDArray[np.float64]: ...
    @property
    def pulse_angles(self) -> npt.NDArray[np.float64]: ...
    @property
    def record(self) -> tuple[int, float] | None: ...
    @property
    def report(self) -> tuple[float, float, int, list[float], list[int]] | None: ...

_Labels = tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]

def resample_to_angle(
    x: npt.NDArray[np.float64],
    fs: float,
    angle: ShaftAngle,
    *,
    samples_per_rev: int,
    max_order: float | None,
    speed_floor: float,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def order_map(
    x: npt.NDArray[np.float64],
    fs: float,
    angle: ShaftAngle,
    *,
    max_order: float,
    samples_per_rev: int | None,
    revs_per_block: float,
    overlap: float,
    amplitude: str,
    speed_floor: float,
) -> tuple[npt.NDArray[np.float64], _Labels, npt.NDArray[np.float64], int, float]: ...
def order_function(
    x: npt.NDArray[np.float64],
    fs: float,
    angle: ShaftAngle,
    orders: list[float],
    *,
    method: str,
    samples_per_rev: int | None,
    max_order: float | None,
    revs_per_block: float,
    overlap: float,
    compensate: bool,
    bandwidth_hz: float | None,
    bandwidth_orders: float | None,
    decimation: int | None,
    speed_floor: float,
) -> tuple[_Labels, npt.NDArray[np.complex128], int, float]: ...
def vold_kalman(
    x: npt.NDArray[np.float64],
    fs: float,
    angle: ShaftAngle,
    orders: list[float],
    *,
    bandwidth_hz: float | None,
    bandwidth_orders: float | None,
    decimation: int | None,
) -> npt.NDArray[np.complex128]: ...
