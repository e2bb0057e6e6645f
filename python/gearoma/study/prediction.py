"""What the model predicts an order function to be: first-order parametric response to the mesh-stiffness harmonics.

With K(t) = K̄ + V diag(δk(t)) Vᵀ and the static deflection q_s, the first-order response to the varying part obeys
M q̈ + C q̇ + K̄ q = −V diag(δk(t)) Vᵀ q_s. Harmonic l of the mesh cycle (carrier-frame frequency ω = l·ω_m) is the
force F_l = −V diag(2 k̂_l) Vᵀ q_s with k̂_{j,l} the l-th Fourier coefficient of mesh j's stiffness (phasing
included), and with Rayleigh damping the response is modal:

    A(ω) = Σ_k (−ω²) φ_k (φ_kᵀ F_l) / (ω_k² − ω² + 2jζ_kω_kω)       (acceleration, carrier frame)

A housing-fixed ring sensor sees the ring's rotation at ω (order l·gmf, "s = 0") and its carrier-frame translation
shifted by the carrier rotation to ω ± Ω_c (orders l·gmf ± carrier, "s = ±1"). This module evaluates that prediction
per mode, so the paper study can say which modes an analysed order can show at a sensor (and compare shapes).
It neglects the parametric coupling between harmonics (the simulated order functions read ≈ 10–30 % higher).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model import Bench, Modes

__all__ = ["OrderResponseModel", "ring_sensor_row"]

_N_PHASE = 4096  # samples of one mesh cycle for the Fourier coefficients (rectangular waves converge as 1/l)


def ring_sensor_row(bench: Bench, sensor: str, sideband: int) -> np.ndarray:
    """Complex row c (n_dof,) with c·A = the sensor's complex amplitude for one sideband.

    `sensor` is ``"<S>.ring.tangential[@deg]"`` or ``"<S>.ring.radial[@deg]"`` (S = R or T, angle from the fixed
    x axis); `sideband` is 0 (ring rotation, tangential only), +1 or −1 (ring translation seen at ω ± Ω_c).

    Examples
    --------
    The test ring's tangential sensor sees the ring's rotation through its base radius (m) at the order itself, and
    its translation (half of it each) at the carrier sidebands:

    >>> import numpy as np
    >>> import gearoma
    >>> from gearoma.study import ring_sensor_row
    >>> bench = gearoma.Bench.paper(200.0)
    >>> c = ring_sensor_row(bench, "T.ring.tangential", 0)
    >>> [bench.dof_labels[i] for i in np.flatnonzero(c)], c[np.flatnonzero(c)].real.tolist()
    (['T.ring.rot_z'], [0.1247])
    >>> c = ring_sensor_row(bench, "T.ring.tangential", +1)
    >>> [bench.dof_labels[i] for i in np.flatnonzero(c)], np.abs(c[np.flatnonzero(c)]).tolist()
    (['T.ring.x', 'T.ring.y'], [0.5, 0.5])
    """
    name, _, deg = sensor.partition("@")
    parts = name.split(".")
    if len(parts) != 3 or parts[0] not in ("R", "T") or parts[1] != "ring" or parts[2] not in ("tangential", "radial"):
        raise ValueError(f"sensor: expected '<R|T>.ring.<tangential|radial>[@deg]', got {sensor!r}")
    stage, kind = parts[0], parts[2]
    phi_s = np.deg2rad(float(deg)) if deg else 0.0
    labels = bench.dof_labels
    ix, iy, iz = (labels.index(f"{stage}.ring.{d}") for d in ("x", "y", "rot_z"))
    c = np.zeros(bench.n_dof, complex)
    if sideband == 0:
        if kind == "tangential":
            c[iz] = bench.params()[f"{stage}.r_base_ring"]
        return c
    if sideband not in (1, -1):
        raise ValueError(f"sideband: expected -1, 0 or +1, got {sideband}")
    # Fixed-frame projection u(φ_s − θ_c) of a carrier-frame vector (A_x, A_y)e^{jωt}: the e^{j(ω ± Ω)t} parts.
    rot = np.exp(-1j * sideband * phi_s) / 2
    if kind == "tangential":  # −sin u·a_x + cos u·a_y
        c[ix], c[iy] = -1j * sideband * rot, rot
    else:  # cos u·a_x + sin u·a_y
        c[ix], c[iy] = rot, 1j * sideband * rot
    return c


@dataclass(frozen=True, eq=False)
class OrderResponseModel:
    """The linear prediction of the order functions of one bench (see the module docstring).

    Examples
    --------
    The fifth mesh harmonic's lower carrier sideband (order 64) at the test ring's tangential accelerometer, predicted
    around the ring's 811.5 Hz translational mode, whose Rayleigh damping is 4.94 %:

    >>> import numpy as np
    >>> import gearoma
    >>> from gearoma.study import OrderResponseModel
    >>> model = OrderResponseModel.of(gearoma.Bench.paper(200.0))
    >>> round(float(model.modes.freq_hz[5]), 1), round(100 * float(model.damping()[5]), 2)  # Hz, %
    (811.5, 4.94)
    >>> total, per_mode = model.response(5, "T.ring.tangential", -1, [700.0, 811.5, 900.0])
    >>> per_mode.shape, np.abs(total).round(2).tolist()  # (n_freq, n_modes); m/s² peak
    ((3, 71), [0.07, 0.99, 1.19])
    """

    bench: Bench
    modes: Modes
    _forces: dict = field(default_factory=dict, repr=False)  # harmonic → F_l, computed once

    @classmethod
    def of(cls, bench: Bench, modes: Modes | None = None) -> OrderResponseModel:
        """Prediction model of `bench` (modes at mean stiffness computed if not given)."""
        return cls(bench, modes if modes is not None else bench.modes())

    def damping(self) -> np.ndarray:
        """Damping ratio of each mode: Rayleigh's ζ = α/(2ω) + βω/2, or the bench's modal ratios."""
        if self.bench.damping_model[0] == "modal":
            return self.bench.damping_ratios()
        alpha, beta = self.bench.rayleigh
        w = 2 * np.pi * self.modes.freq_hz
        return alpha / (2 * w) + beta * w / 2

    def harmonic_force(self, harmonic: int) -> np.ndarray:
        """F_l (n_dof,) complex, N and N·m: the l-th mesh-cycle harmonic of −V diag(δk) Vᵀ q_s."""
        if harmonic < 1:
            raise ValueError(f"harmonic: must be >= 1, got {harmonic}")
        if harmonic not in self._forces:
            phi = (np.arange(_N_PHASE) + 0.5) / _N_PHASE
            k = self.bench.mesh_stiffness(phi)
            k_hat = (k * np.exp(-2j * np.pi * harmonic * phi)).mean(axis=1)
            v = self.bench.mesh_vectors()
            self._forces[harmonic] = -v @ (2 * k_hat * (v.T @ self.bench.static().q))
        return self._forces[harmonic]

    def modal_terms(self, harmonic: int, sensor: str, sideband: int) -> np.ndarray:
        """(c·φ_k)(φ_kᵀ F_l) per mode, m/s² per unit of the dimensionless modal FRF (n_modes,)."""
        c = ring_sensor_row(self.bench, sensor, sideband)
        phi = self.modes.shapes
        return (c @ phi) * (phi.T @ self.harmonic_force(harmonic))

    def response(self, harmonic: int, sensor: str, sideband: int, freq_hz) -> tuple[np.ndarray, np.ndarray]:
        """Predicted complex acceleration amplitude (peak, m/s²) at carrier-frame frequencies `freq_hz` [Hz].

        Returns (total (n,), per mode (n, n_modes))."""
        w = 2 * np.pi * np.asarray(freq_hz, dtype=float)[:, None]
        wk = 2 * np.pi * self.modes.freq_hz[None, :]
        zk = self.damping()[None, :]
        per_mode = self.modal_terms(harmonic, sensor, sideband)[None, :] * (-(w**2)) / (wk**2 - w**2 + 2j * zk * wk * w)
        return per_mode.sum(axis=1), per_mode

    def resonance_levels(self, harmonic: int, sensor: str, sideband: int) -> tuple[np.ndarray, np.ndarray]:
        """At each mode's own frequency: |response of its multiplet| and Σ_k |contribution of mode k| (m/s², n_modes
        each). Their ratio (0–1) is the mode's share of the response there; a multiplet (repeated frequency) counts
        as one unit, since its basis is arbitrary."""
        _, per_mode = self.response(harmonic, sensor, sideband, self.modes.freq_hz)
        mult = self.modes.multiplet
        own = np.array([abs(per_mode[k, mult == mult[k]].sum()) for k in range(mult.size)])
        return own, np.abs(per_mode).sum(axis=1)
