"""Type stubs of the Rust extension module `gearoma._core` (hand-written; checked by mypy.stubtest)."""

from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = ["Simulation", "__version__", "get_num_threads", "set_num_threads", "spectrogram"]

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

@final
class Simulation:
    """A batch of run-ups advanced in chunks (GIL released, runs in parallel)."""

    @staticmethod
    def linear(
        mass: npt.NDArray[np.float64],
        damping: npt.NDArray[np.float64] | None,
        rayleigh: tuple[float, float] | None,
        stiffness: npt.NDArray[np.float64],
        mesh_vectors: npt.NDArray[np.float64],
        load: npt.NDArray[np.float64],
        k_low: npt.NDArray[np.float64],
        k_high: npt.NDArray[np.float64],
        duty: npt.NDArray[np.float64],
        offset: npt.NDArray[np.float64],
        *,
        ramp: float,
        mesh_order: float,
        rpm: tuple[float, float] | None,
        speed: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]] | None,
        duration: float,
        fs: float,
        fs_out: float,
        solver: str,
        stiffness_sampling: str,
        hht_alpha: float,
        outputs: list[tuple[str, str, str, npt.NDArray[np.float64]]],
        mesh_forces: bool,
        q0: npt.NDArray[np.float64] | None,
        v0: npt.NDArray[np.float64] | None,
        tacho: tuple[int, float, float, float, float, float],
    ) -> Simulation: ...
    @property
    def total_steps(self) -> int: ...
    @property
    def steps_done(self) -> int: ...
    def advance(self, n_steps: int) -> int: ...
    def finish(self) -> list[dict[str, Any]]: ...
