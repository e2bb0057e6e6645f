"""Type stubs of the Rust extension module `gearoma._core` (hand-written; checked by mypy.stubtest)."""

from typing import Any, TypeAlias, TypedDict, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "Bench",
    "MapOrders",
    "OrderFamilyFit",
    "RidgeTrack",
    "ShaftAngle",
    "Simulation",
    "Stage",
    "__version__",
    "detect_orders",
    "get_num_threads",
    "group_orders",
    "lsce",
    "lsfd",
    "order_function",
    "order_map",
    "plscf",
    "resample_to_angle",
    "set_num_threads",
    "spectrogram",
    "speed_trace_angle",
    "vibration_angle",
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

class _RunOptions(TypedDict):
    """What every run of a batch shares (see gearoma.simulate_runup)."""

    rpm: tuple[float, float] | None
    speed: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]] | None
    duration: float
    fs: float
    fs_out: float
    solver: str
    stiffness_sampling: str
    hht_alpha: float
    tacho: tuple[int, float, float, float, float, float]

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
        k_mean: npt.NDArray[np.float64],
        contact_ratio: npt.NDArray[np.float64],
        offset: npt.NDArray[np.float64],
        *,
        stiffness_ratio: float,
        mesh_wave: str,
        ramp_width: float,
        mesh_order: float,
        outputs: list[tuple[str, str, str, npt.NDArray[np.float64]]],
        mesh_forces: bool,
        q0: npt.NDArray[np.float64] | None,
        v0: npt.NDArray[np.float64] | None,
        run: _RunOptions,
    ) -> Simulation: ...
    @staticmethod
    def bench(benches: list[Bench], *, outputs: list[str], sensor_angle: float, run: _RunOptions) -> Simulation: ...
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
    def zero_known(self) -> bool: ...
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

@final
class RidgeTrack:
    """The ridge of a tacholess angle, frame by frame (Rust side of gearoma.tacholess.Ridge)."""

    @property
    def time(self) -> npt.NDArray[np.float64]: ...
    @property
    def rpm(self) -> npt.NDArray[np.float64]: ...
    @property
    def quality(self) -> npt.NDArray[np.float64]: ...
    @property
    def prominence(self) -> npt.NDArray[np.float64]: ...
    @property
    def used(self) -> npt.NDArray[np.bool_]: ...
    @property
    def at_bound(self) -> npt.NDArray[np.bool_]: ...
    @property
    def octave(self) -> npt.NDArray[np.bool_]: ...
    @property
    def members(self) -> npt.NDArray[np.float64]: ...
    @property
    def nperseg(self) -> int: ...
    @property
    def hop(self) -> int: ...
    @property
    def correction_time(self) -> npt.NDArray[np.float64]: ...
    @property
    def correction(self) -> npt.NDArray[np.float64]: ...

def vibration_angle(
    x: npt.NDArray[np.float64],
    fs: float,
    order: float,
    harmonics: list[int],
    sidebands: list[float],
    *,
    rpm_range: tuple[float, float],
    resolution: float,
    max_freq: float,
    max_rate: float,
    refine_revs: float | None,
    crossover: float,
    dynamic_db: float,
) -> tuple[ShaftAngle, RidgeTrack]: ...
def speed_trace_angle(
    trace: npt.NDArray[np.float64], fs: float, *, scale: float, min_speed: float, knot_every: int
) -> ShaftAngle: ...

@final
class MapOrders:
    """Orders found in an order map (Rust side of gearoma.detect_orders)."""

    @property
    def order(self) -> npt.NDArray[np.float64]: ...
    @property
    def level(self) -> npt.NDArray[np.float64]: ...
    @property
    def persistence(self) -> npt.NDArray[np.float64]: ...
    @property
    def channel(self) -> npt.NDArray[np.uint64]: ...

@final
class OrderFamilyFit:
    """A family l·f0 + s·c of grouped orders."""

    @property
    def fundamental(self) -> float: ...
    @property
    def sideband(self) -> float | None: ...
    @property
    def index(self) -> npt.NDArray[np.uint64]: ...
    @property
    def harmonic(self) -> npt.NDArray[np.uint64]: ...
    @property
    def side(self) -> npt.NDArray[np.int64]: ...

def detect_orders(
    orders: npt.NDArray[np.float64],
    values: npt.NDArray[np.float64],
    rpm: npt.NDArray[np.float64],
    *,
    snr_db: float,
    background: int,
    persistence: float,
    level_db: float,
) -> MapOrders: ...
def group_orders(orders: list[float], tol: float) -> list[OrderFamilyFit]: ...
