"""Type stubs of the Rust extension module `gearoma._core` (hand-written; checked by mypy.stubtest)."""

from typing import Any, TypeAlias, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "Bench",
    "Simulation",
    "Stage",
    "__version__",
    "get_num_threads",
    "lsce",
    "lsfd",
    "plscf",
    "set_num_threads",
    "spectrogram",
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
    @staticmethod
    def bench(
        benches: list[Bench],
        *,
        outputs: list[str],
        sensor_angle: float,
        rpm: tuple[float, float] | None,
        speed: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]] | None,
        duration: float,
        fs: float,
        fs_out: float,
        solver: str,
        stiffness_sampling: str,
        hht_alpha: float,
        tacho: tuple[int, float, float, float, float, float],
    ) -> Simulation: ...
    @property
    def total_steps(self) -> int: ...
    @property
    def steps_done(self) -> int: ...
    def advance(self, n_steps: int) -> int: ...
    def finish(self) -> list[dict[str, Any]]: ...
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
_Value = int | float | str

@final
class Bench:
    @staticmethod
    def paper(load: float, extrapolate: bool, geometry: str, overrides: list[tuple[str, _Value]]) -> Bench: ...
    def with_params(self, overrides: list[tuple[str, _Value]]) -> Bench: ...
    def params(self) -> list[tuple[str, _Value]]: ...
    @property
    def n_dof(self) -> int: ...
    @property
    def dof_labels(self) -> list[str]: ...
    @property
    def mesh_labels(self) -> list[str]: ...
    def dof_index(self, label: str) -> int: ...
    def mass(self) -> npt.NDArray[np.float64]: ...
    def k_fixed(self) -> npt.NDArray[np.float64]: ...
    def k_mean(self) -> npt.NDArray[np.float64]: ...
    def damping(self) -> npt.NDArray[np.float64]: ...
    def mesh_vectors(self) -> npt.NDArray[np.float64]: ...
    def mean_mesh_stiffness(self) -> npt.NDArray[np.float64]: ...
    def load_vector(self) -> npt.NDArray[np.float64]: ...
    def rayleigh(self) -> tuple[float, float]: ...
    def modes(self, rigid_below_hz: float, multiplicity_tol: float) -> dict[str, Any]: ...
    def static_solution(self) -> dict[str, Any]: ...
    def gear_mesh_order(self, reference: str) -> float: ...
    def orders(self, reference: str) -> list[tuple[str, float]]: ...
    def kinematics(self) -> list[tuple[str, float]]: ...
    def mesh_stiffness(self, phi: npt.NDArray[np.float64], width: float) -> npt.NDArray[np.float64]: ...
    def mesh_stiffness_min(self) -> npt.NDArray[np.float64]: ...

@final
class Stage:
    @staticmethod
    def lin_parker_1999(n_planets: int) -> Stage: ...
    @staticmethod
    def paper(stage: str, load: float, extrapolate: bool) -> Stage: ...
    def with_params(self, overrides: list[tuple[str, _Value]]) -> Stage: ...
    def params(self) -> list[tuple[str, _Value]]: ...
    def dof_labels(self, planar: bool) -> list[str]: ...
    def matrices(self, planar: bool) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def modes(self, planar: bool, rigid_below_hz: float, multiplicity_tol: float) -> dict[str, Any]: ...
