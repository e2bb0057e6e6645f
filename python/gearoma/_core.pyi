"""Type stubs of the Rust extension module `gearoma._core` (hand-written; checked by mypy.stubtest).

Results cross the boundary as frozen records (read-only attributes), never as dicts or positional tuples."""

from collections.abc import Mapping
from typing import final

import numpy as np
import numpy.typing as npt

__all__ = [
    "MAX_THREADS",
    "OPTIONS",
    "BandRefinement",
    "Bench",
    "Blocks",
    "CalibrationLoad",
    "CalibrationUncertainty",
    "Calibrator",
    "CleaningReport",
    "Diagram",
    "FrfGroup",
    "LinearOutput",
    "MapOrders",
    "Modes",
    "NumericalError",
    "OrderFamilyFit",
    "OrderFunctions",
    "OrderMap",
    "Refinement",
    "Resampled",
    "Residues",
    "RidgeTrack",
    "RunRecord",
    "RunSpec",
    "Selection",
    "ShaftAngle",
    "Simulation",
    "Spectrogram",
    "Stage",
    "StaticSolution",
    "Tacho",
    "__version__",
    "bench_bearing_loads",
    "bench_damping_model",
    "bench_damping_ratios",
    "bench_sensitivity",
    "bench_with_damping",
    "check_alloc",
    "check_speed_span",
    "detect_orders",
    "get_memory_limit",
    "get_num_threads",
    "group_orders",
    "linear_assignment",
    "lsce",
    "lsfd",
    "order_function",
    "order_map",
    "plscf",
    "refine_bands",
    "refine_poles",
    "resample_to_angle",
    "select_modes",
    "set_memory_limit",
    "set_num_threads",
    "spectrogram",
    "speed_trace_angle",
    "stability_labels",
    "vibration_angle",
    "vold_kalman",
]

_F64 = npt.NDArray[np.float64]
_C128 = npt.NDArray[np.complex128]
_I64 = npt.NDArray[np.int64]

__version__: str
#: Every string option by its keyword ("solver", "window", "method", ...) and the names it takes, in the core's
#: order; read-only.
OPTIONS: Mapping[str, tuple[str, ...]]

class NumericalError(ValueError):
    """A numerical stage failed on valid input: a run that diverged, a singular system, no convergence."""

#: The largest pool set_num_threads builds.
MAX_THREADS: int

def set_num_threads(n: int) -> None: ...
def get_num_threads() -> int: ...
def set_memory_limit(bytes: int) -> None: ...
def get_memory_limit() -> int: ...
def check_alloc(name: str, n_elements: float, elem_bytes: int) -> int: ...

# --- signal (src/py/signal.rs) ---

@final
class Spectrogram:
    """Line frequencies f [Hz], frame centre times t [s], power s (channels, f, t)."""

    @property
    def f(self) -> _F64: ...
    @property
    def t(self) -> _F64: ...
    @property
    def s(self) -> _F64: ...

def spectrogram(
    x: _F64,
    fs: float,
    *,
    resolution: float,
    window: str,
    overlap: float,
    scaling: str,
    detrend: str,
) -> Spectrogram: ...

# --- simulation (src/py/sim.rs) ---

@final
class Tacho:
    """The tacho of a run: stripes per revolution, stripe fraction of a pitch, first rising edge (fraction of a
    pitch), edge duration [s], low and high levels [V]."""

    def __new__(cls, *, ppr: int, duty: float, phase: float, rise_time: float, low: float, high: float) -> Tacho: ...

@final
class RunSpec:
    """What every run of a batch shares: the speed (ramp `rpm` or samples `speed` = (t [s], rpm)) and the
    integration settings (see gearoma.simulate_runup)."""

    def __new__(
        cls,
        *,
        rpm: tuple[float, float] | None,
        speed: tuple[_F64, _F64] | None,
        duration: float,
        fs: float,
        fs_out: float,
        solver: str,
        stiffness_sampling: str,
        hht_alpha: float,
        tacho: Tacho,
    ) -> RunSpec: ...

@final
class LinearOutput:
    """A linear output row·z of a generic system, z the displacement, velocity or acceleration (`quantity`)."""

    def __new__(cls, name: str, quantity: str, row: _F64, unit: str | None = None) -> LinearOutput: ...

@final
class RunRecord:
    """One finished run at the output rate fs [Hz]; `channels` are in the order of `names`."""

    @property
    def fs(self) -> float: ...
    @property
    def t(self) -> _F64: ...
    @property
    def rpm(self) -> _F64: ...
    @property
    def angle(self) -> _F64: ...
    @property
    def tacho(self) -> _F64: ...
    @property
    def pulse_times(self) -> _F64: ...
    @property
    def pulse_angles(self) -> _F64: ...
    @property
    def names(self) -> list[str]: ...
    @property
    def units(self) -> list[str]: ...
    @property
    def channels(self) -> list[_F64]: ...
    @property
    def steps(self) -> int: ...
    @property
    def factors(self) -> int: ...

@final
class Simulation:
    """A batch of run-ups advanced in chunks (GIL released, runs in parallel)."""

    @staticmethod
    def linear(
        mass: _F64,
        damping: _F64 | tuple[float, float],
        stiffness: _F64,
        mesh_vectors: _F64,
        load: _F64,
        k_mean: _F64,
        contact_ratio: _F64,
        offset: _F64,
        *,
        stiffness_ratio: float,
        mesh_wave: str,
        ramp_width: float,
        mesh_order: float,
        outputs: list[LinearOutput],
        mesh_forces: bool,
        q0: _F64 | None,
        v0: _F64 | None,
        run: RunSpec,
    ) -> Simulation: ...
    @staticmethod
    def bench(benches: list[Bench], *, outputs: list[str], sensor_angle: float, run: RunSpec) -> Simulation: ...
    @property
    def total_steps(self) -> int: ...
    @property
    def steps_done(self) -> int: ...
    def advance(self, n_steps: int) -> int: ...
    def finish(self) -> list[RunRecord]: ...

# --- modal (src/py/modal.rs) ---

@final
class FrfGroup:
    """Outputs on one frequency grid: freq_hz (n,), frf (n_out, n_ref, n) complex, weights (n_out, n) or None."""

    def __new__(cls, freq_hz: _F64, frf: _C128, weights: _F64 | None = None) -> FrfGroup: ...

@final
class Diagram:
    """A stabilization diagram: dt [s] of the z-map, model orders, pole counts per order, and per pole (concatenated
    by order) λ [rad/s], its shape (n_out, n_poles) and participation (n_ref, n_poles)."""

    @property
    def dt(self) -> float: ...
    @property
    def orders(self) -> _I64: ...
    @property
    def counts(self) -> _I64: ...
    @property
    def poles(self) -> _C128: ...
    @property
    def shapes(self) -> _C128: ...
    @property
    def participation(self) -> _C128: ...
    def truncated(self, max_order: int) -> Diagram: ...

@final
class Residues:
    """LSFD residues of λ (a) and λ* (b), (n_rows, n_modes), and the lower and upper residuals (n_rows,)."""

    @property
    def a(self) -> _C128: ...
    @property
    def b(self) -> _C128: ...
    @property
    def lower(self) -> _C128: ...
    @property
    def upper(self) -> _C128: ...

def plscf(
    groups: list[FrfGroup],
    *,
    max_order: int,
    min_order: int,
    constraint: str,
    extra_numerator: int,
    mapping: str,
    band: tuple[float, float] | None,
) -> Diagram: ...
def lsce(
    freq_hz: _F64,
    frf: _C128,
    *,
    max_order: int,
    min_order: int,
    skip: int,
    n_samples: int,
) -> Diagram: ...
def lsfd(
    freq_hz: _F64,
    data: _C128,
    poles: _C128,
    *,
    conjugate: str,
    residuals: bool,
    weights: _F64 | None,
) -> Residues: ...

@final
class Refinement:
    """Poles refined on the LSFD model and their covariance (see gearoma.refine_poles)."""

    @property
    def poles(self) -> _C128: ...
    @property
    def converged(self) -> bool: ...
    @property
    def iterations(self) -> int: ...
    @property
    def cost_start(self) -> float: ...
    @property
    def cost(self) -> float: ...
    @property
    def freq_std(self) -> _F64: ...
    @property
    def damping_std(self) -> _F64: ...
    @property
    def cov(self) -> _F64: ...

def refine_poles(
    groups: list[tuple[_F64, _C128, _F64 | None]],
    poles: _C128,
    *,
    conjugate: str,
    residuals: bool,
    max_iter: int,
    noise_half_width: int,
    noise_max_lag: int,
) -> Refinement: ...

@final
class BandRefinement:
    """Poles refined band by band (the fallback of the joint refinement, see Stabilization.select)."""

    @property
    def poles(self) -> _C128: ...
    @property
    def refined(self) -> npt.NDArray[np.bool_]: ...
    @property
    def freq_std(self) -> _F64: ...
    @property
    def damping_std(self) -> _F64: ...

def refine_bands(
    groups: list[tuple[_F64, _C128, _F64 | None]],
    poles: _C128,
    *,
    conjugate: str,
    residuals: bool,
    max_iter: int,
    noise_half_width: int,
    noise_max_lag: int,
) -> BandRefinement: ...

# --- selection (src/py/selection.rs) ---

@final
class Selection:
    """Selected modes by ascending frequency: medians, spreads, cluster sizes, noise standard deviations (NaN without
    a fit), the representative pole (order index, pole index) per mode and every member (mode, order index, pole
    index)."""

    @property
    def freq_hz(self) -> _F64: ...
    @property
    def damping(self) -> _F64: ...
    @property
    def spread_freq_hz(self) -> _F64: ...
    @property
    def spread_damping(self) -> _F64: ...
    @property
    def cluster_size(self) -> _I64: ...
    @property
    def freq_std(self) -> _F64: ...
    @property
    def damping_std(self) -> _F64: ...
    @property
    def representative(self) -> _I64: ...
    @property
    def members(self) -> _I64: ...

def stability_labels(
    diagram: Diagram, *, tol_freq: float, tol_damping: float, tol_mac: float, levels: int
) -> npt.NDArray[np.uint8]: ...
def select_modes(
    diagram: Diagram,
    *,
    tol_freq: float,
    tol_damping: float,
    tol_mac: float,
    levels: int,
    min_fraction: float,
    pick_tol: float,
    freqs: _F64 | None,
    uncertainty: bool,
    noise_half_width: int,
    noise_max_lag: int,
) -> Selection: ...
def linear_assignment(cost: _F64) -> _I64: ...

# --- model (src/py/model.rs) ---

_Value = int | float | str

@final
class Modes:
    """Natural modes at mean mesh stiffness (see gearoma.Modes)."""

    @property
    def dof_labels(self) -> list[str]: ...
    @property
    def freq_hz(self) -> _F64: ...
    @property
    def shapes(self) -> _F64: ...
    @property
    def kind(self) -> list[str]: ...
    @property
    def in_plane(self) -> npt.NDArray[np.bool_]: ...
    @property
    def multiplicity(self) -> _I64: ...
    @property
    def multiplet(self) -> _I64: ...
    @property
    def strain_energy(self) -> _F64: ...
    @property
    def strain_energy_names(self) -> list[str]: ...
    @property
    def kinetic_energy(self) -> _F64: ...
    @property
    def kinetic_energy_names(self) -> list[str]: ...
    @property
    def rigid_freq_hz(self) -> _F64: ...
    @property
    def rigid_shapes(self) -> _F64: ...

@final
class StaticSolution:
    """The bench's static state under the arm torque (see gearoma.StaticState)."""

    @property
    def q(self) -> _F64: ...
    @property
    def mesh_force(self) -> _F64: ...
    @property
    def sun_shaft_torque(self) -> float: ...
    @property
    def carrier_shaft_torque(self) -> float: ...
    @property
    def test_ring_torque(self) -> float: ...
    @property
    def reaction_ring_rotation(self) -> float: ...
    @property
    def rigid_freq_hz(self) -> _F64: ...
    @property
    def rigid_modes(self) -> _F64: ...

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
    def mass(self) -> _F64: ...
    def k_fixed(self) -> _F64: ...
    def k_mean(self) -> _F64: ...
    def damping(self) -> _F64: ...
    def mesh_vectors(self) -> _F64: ...
    def mean_mesh_stiffness(self) -> _F64: ...
    def load_vector(self) -> _F64: ...
    def rayleigh(self) -> tuple[float, float]: ...
    def modes(self, rigid_below_hz: float, multiplicity_tol: float) -> Modes: ...
    def static_solution(self) -> StaticSolution: ...
    def gear_mesh_order(self, reference: str) -> float: ...
    def orders(self, reference: str) -> list[tuple[str, float]]: ...
    def kinematics(self) -> list[tuple[str, float]]: ...
    def mesh_stiffness(self, phi: _F64, width: float) -> _F64: ...
    def mesh_stiffness_min(self) -> _F64: ...

def bench_sensitivity(
    bench: Bench, groups: list[list[str]], rigid_below_hz: float, multiplicity_tol: float
) -> tuple[_F64, list[int], _F64]: ...
def bench_bearing_loads(bench: Bench) -> list[tuple[str, float, float, float, float]]: ...
def bench_with_damping(bench: Bench, zeta: list[float] | None) -> Bench: ...
def bench_damping_model(bench: Bench) -> tuple[str, list[float]]: ...
def bench_damping_ratios(bench: Bench) -> _F64: ...

@final
class CalibrationLoad:
    """One load's model at θ: multiplets, the model frequency paired with each target, unused ones in the band, Hz."""

    @property
    def multiplets_hz(self) -> _F64: ...
    @property
    def paired_hz(self) -> _F64: ...
    @property
    def unused_hz(self) -> _F64: ...

@final
class CalibrationUncertainty:
    """σ (ln units) and whether it was estimated, observed rows, covariance of θ, singular values and directions."""

    @property
    def sigma(self) -> float: ...
    @property
    def estimated(self) -> bool: ...
    @property
    def n_observed(self) -> int: ...
    @property
    def covariance(self) -> _F64: ...
    @property
    def singular_values(self) -> _F64: ...
    @property
    def directions(self) -> _F64: ...

_Shapes = tuple[list[int], list[list[float]], list[list[float]]] | None

@final
class Calibrator:
    """One calibration run from one start (see gearoma.calibrate)."""

    def __new__(
        cls,
        benches: list[Bench],
        targets: list[list[float]],
        bands: list[tuple[float, float]],
        shapes: list[_Shapes],
        groups: list[list[str]],
        *,
        pairing: str,
        family: str,
        sigma: float,
        prior: list[tuple[float, float] | None],
        method: str,
        lower: list[float],
        upper: list[float],
        start: list[float],
        max_evaluations: int,
        ftol: float,
        xtol: float,
        gtol: float,
    ) -> Calibrator: ...
    def advance(self, n: int) -> bool: ...
    @property
    def theta(self) -> _F64: ...
    @property
    def cost(self) -> float: ...
    @property
    def evaluations(self) -> int: ...
    @property
    def status(self) -> str: ...
    @property
    def residuals(self) -> _F64: ...
    def loads(self, theta: list[float] | _F64 | None = None) -> list[CalibrationLoad]: ...
    def uncertainty(self, sigma: float | None = None) -> CalibrationUncertainty: ...

@final
class Stage:
    @staticmethod
    def lin_parker_1999(n_planets: int) -> Stage: ...
    @staticmethod
    def paper(stage: str, load: float, extrapolate: bool) -> Stage: ...
    def with_params(self, overrides: list[tuple[str, _Value]]) -> Stage: ...
    def params(self) -> list[tuple[str, _Value]]: ...
    def dof_labels(self, planar: bool) -> list[str]: ...
    def matrices(self, planar: bool) -> tuple[_F64, _F64]: ...
    def modes(self, planar: bool, rigid_below_hz: float, multiplicity_tol: float) -> Modes: ...

# --- order tracking (src/py/order.rs) ---

@final
class CleaningReport:
    """What the tacho cleaning did: Schmitt-trigger levels (low, high; their median if they follow the baseline),
    the baseline drift, edges found, times [s] of the edges dropped, angle indices of the pulses inserted as
    missing, the worst and rms deviation of the kept pulses from a smooth timing (pulse periods), the duty cycle,
    the rms correction of the edge times for their interpolation error (samples)."""

    @property
    def levels(self) -> tuple[float, float]: ...
    @property
    def baseline_drift(self) -> float: ...
    @property
    def n_edges(self) -> int: ...
    @property
    def dropped(self) -> _F64: ...
    @property
    def inserted(self) -> _I64: ...
    @property
    def max_deviation(self) -> float: ...
    @property
    def rms_deviation(self) -> float: ...
    @property
    def duty(self) -> float: ...
    @property
    def edge_correction(self) -> float: ...

@final
class ShaftAngle:
    """The shaft-angle model t(θ) (Rust side of gearoma.ShaftAngle)."""

    @staticmethod
    def from_tacho(
        tacho: _F64,
        fs: float,
        *,
        ppr: int,
        levels: tuple[float, float] | None,
        edge: str,
        delay: float,
        smoothing: float | None,
        edge_correction: bool,
    ) -> ShaftAngle: ...
    @staticmethod
    def from_rpm(t: _F64, rpm: _F64) -> ShaftAngle: ...
    @staticmethod
    def from_pulse_times(times: _F64, ppr: int, *, smoothing: float | None) -> ShaftAngle: ...
    def angle(self, t: _F64) -> tuple[_F64, _F64]: ...
    def time_at(self, theta: _F64) -> tuple[_F64, _F64]: ...
    @property
    def span(self) -> tuple[float, float]: ...
    @property
    def top_rpm(self) -> float: ...
    @property
    def revolutions(self) -> tuple[float, float]: ...
    @property
    def pulse_times(self) -> _F64: ...
    @property
    def pulse_angles(self) -> _F64: ...
    @property
    def zero_known(self) -> bool: ...
    @property
    def n_samples(self) -> int | None: ...
    @property
    def fs(self) -> float | None: ...
    @property
    def report(self) -> CleaningReport | None: ...

@final
class Blocks:
    """Block centre times [s] and the window-weighted mean, min and max rpm of each block."""

    @property
    def time(self) -> _F64: ...
    @property
    def rpm(self) -> _F64: ...
    @property
    def rpm_min(self) -> _F64: ...
    @property
    def rpm_max(self) -> _F64: ...

@final
class OrderMap:
    """An rpm–order map: orders, blocks, values (channels, orders, blocks) and the grid used."""

    @property
    def orders(self) -> _F64: ...
    @property
    def blocks(self) -> Blocks: ...
    @property
    def values(self) -> _F64: ...
    @property
    def samples_per_rev(self) -> int: ...
    @property
    def revs_per_block(self) -> float: ...

@final
class OrderFunctions:
    """Complex order functions: blocks, values (channels, orders, blocks) in the peak convention, and the grid."""

    @property
    def blocks(self) -> Blocks: ...
    @property
    def values(self) -> _C128: ...
    @property
    def samples_per_rev(self) -> int: ...
    @property
    def max_order(self) -> float: ...

@final
class Resampled:
    """Signals on an angle grid: angles theta [rev] and samples y (channels, n)."""

    @property
    def theta(self) -> _F64: ...
    @property
    def y(self) -> _F64: ...

def resample_to_angle(
    x: _F64,
    fs: float,
    angle: ShaftAngle,
    *,
    samples_per_rev: int,
    max_order: float | None,
    speed_floor: float,
) -> Resampled: ...
def order_map(
    x: _F64,
    fs: float,
    angle: ShaftAngle,
    *,
    max_order: float,
    samples_per_rev: int | None,
    revs_per_block: float,
    overlap: float,
    amplitude: str,
    speed_floor: float,
) -> OrderMap: ...
def order_function(
    x: _F64,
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
) -> OrderFunctions: ...
def vold_kalman(
    x: _F64,
    fs: float,
    angle: ShaftAngle,
    orders: list[float],
    *,
    bandwidth_hz: float | None,
    bandwidth_orders: float | None,
    decimation: int | None,
) -> _C128: ...

@final
class RidgeTrack:
    """A tacholess angle and its ridge, frame by frame (Rust side of gearoma.tacholess.Ridge)."""

    @property
    def angle(self) -> ShaftAngle: ...
    @property
    def time(self) -> _F64: ...
    @property
    def rpm(self) -> _F64: ...
    @property
    def quality(self) -> _F64: ...
    @property
    def prominence(self) -> _F64: ...
    @property
    def used(self) -> npt.NDArray[np.bool_]: ...
    @property
    def at_bound(self) -> npt.NDArray[np.bool_]: ...
    @property
    def octave(self) -> npt.NDArray[np.bool_]: ...
    @property
    def members(self) -> _F64: ...
    @property
    def nperseg(self) -> int: ...
    @property
    def hop(self) -> int: ...
    @property
    def correction_time(self) -> _F64: ...
    @property
    def correction(self) -> _F64: ...

def vibration_angle(
    x: _F64,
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
) -> RidgeTrack: ...
def speed_trace_angle(trace: _F64, fs: float, *, scale: float, min_speed: float, knot_every: int) -> ShaftAngle: ...

@final
class MapOrders:
    """Orders found in an order map (Rust side of gearoma.detect_orders)."""

    @property
    def order(self) -> _F64: ...
    @property
    def level(self) -> _F64: ...
    @property
    def persistence(self) -> _F64: ...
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
    orders: _F64,
    values: _F64,
    rpm: _F64,
    *,
    snr_db: float,
    background: int,
    persistence: float,
    level_db: float,
) -> MapOrders: ...
def group_orders(orders: list[float], tol: float) -> list[OrderFamilyFit]: ...
def check_speed_span(rpm: _F64, over: str) -> None: ...
