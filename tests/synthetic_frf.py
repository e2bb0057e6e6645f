"""Synthetic FRFs and order functions from a known modal model (the truth for the modal tests and benchmark).

The structure has real normal modes (proportional damping): mode r has natural frequency f_r [Hz], damping
ratio ζ_r and a real shape ψ_r over the outputs; the references are a subset of the outputs (reciprocity), so
the residue matrix of mode r is ψ_r ψ_r[refs]ᵀ / (2j ω_d,r) in displacement per force (m/N). Accelerance
(m/s²/N) multiplies that by (jω)².
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# Nine modes over 58–575 Hz, damping 1–7 %; 205/212 Hz is the close pair (3.4 % apart, overlapping
# half-power bands of 10–12 Hz).
FREQ_HZ = np.array([58.0, 96.0, 141.0, 205.0, 212.0, 290.0, 372.0, 455.0, 575.0])
DAMPING = np.array([0.012, 0.02, 0.015, 0.03, 0.025, 0.04, 0.05, 0.06, 0.07])


@dataclass(frozen=True)
class ModalModel:
    """Poles, shapes and references of the synthetic structure."""

    freq_hz: np.ndarray
    damping: np.ndarray
    shapes: np.ndarray  # (n_out, n_modes), real
    refs: tuple[int, ...]

    @property
    def poles(self) -> np.ndarray:
        """λ_r = −ζω_n + jω_n√(1−ζ²), rad/s (Re λ < 0: stable)."""
        wn = 2 * np.pi * self.freq_hz
        return -self.damping * wn + 1j * wn * np.sqrt(1 - self.damping**2)

    def residues(self) -> np.ndarray:
        """Residue matrices A_r (n_modes, n_out, n_ref), displacement per force, for H = Σ A/(jω−λ) + c.c."""
        lam = self.poles
        q = 1.0 / (2j * lam.imag)
        psi = self.shapes
        return np.einsum("r,or,ir->roi", q, psi, psi[list(self.refs)])

    def frf(self, freq_hz, *, kind: str = "accelerance") -> np.ndarray:
        """FRF matrix (n_out, n_ref, n_freq) at `freq_hz`: "receptance" (m/N) or "accelerance" (m/s²/N)."""
        jw = 2j * np.pi * np.asarray(freq_hz, dtype=float)
        lam, a = self.poles, self.residues()
        h = (
            a[..., None] / (jw - lam[:, None, None, None])
            + a.conj()[..., None] / (jw - lam.conj()[:, None, None, None])
        ).sum(0)
        if kind == "receptance":
            return h
        if kind == "accelerance":
            return h * jw**2
        raise ValueError(f"kind: unknown {kind!r}")

    def rotating_force_response(self, freq_hz, *, x_dof: int, y_dof: int) -> np.ndarray:
        """Order function of a rotating unbalance at ω (seed eq. 4–6): ω²·(H_x − jH_y), (n_out, n_freq).

        H_x, H_y are the receptance columns for forces at outputs `x_dof` and `y_dof` (any outputs).
        """
        w = 2 * np.pi * np.asarray(freq_hz, dtype=float)
        full = ModalModel(self.freq_hz, self.damping, self.shapes, (x_dof, y_dof)).frf(freq_hz, kind="receptance")
        return w**2 * (full[:, 0] - 1j * full[:, 1])


def model(n_out: int = 6, refs: tuple[int, ...] = (0, 3), seed: int = 7) -> ModalModel:
    """The nine-mode structure with `n_out` outputs; shapes are random but every mode is seen by the references."""
    rng = np.random.default_rng(seed)
    shapes = rng.uniform(-1.0, 1.0, size=(n_out, FREQ_HZ.size))
    # Keep every mode observable and controllable from the references.
    for i in refs:
        shapes[i] = np.sign(shapes[i] + 1e-12) * np.maximum(np.abs(shapes[i]), 0.4)
    return ModalModel(FREQ_HZ.copy(), DAMPING.copy(), shapes, tuple(refs))


def add_noise(h: np.ndarray, level: float, seed: int = 0) -> np.ndarray:
    """Complex Gaussian noise of relative level `level` at each line: h + level·|h|·(n₁ + j n₂)/√2."""
    rng = np.random.default_rng(seed)
    n = (rng.standard_normal(h.shape) + 1j * rng.standard_normal(h.shape)) / np.sqrt(2)
    return h + level * np.abs(h) * n


def frf_case(n_lines: int = 2001, f_max: float = 1000.0, noise: float = 0.0, *, n_out: int = 6, seed: int = 0):
    """(freq_hz, accelerance (n_out, 2, n_lines), model) on a uniform grid 0…f_max."""
    m = model(n_out)
    f = np.linspace(0.0, f_max, n_lines)
    h = m.frf(f)
    if noise:
        h = add_noise(h, noise, seed)
    return f, h, m


@dataclass(frozen=True)
class SyntheticOrderFunction:
    """Duck type of the order-tracking area's OrderFunction: exactly the attributes obma reads."""

    order: float
    freq_hz: np.ndarray
    values: np.ndarray  # complex (n_channels, n)
    rpm: np.ndarray
    channels: tuple[str, ...] = field(default=())


def runup_order_function(
    m: ModalModel,
    order: float,
    rpm=(300.0, 6000.0),
    n: int = 1500,
    *,
    x_dof: int = 0,
    y_dof: int = 3,
    noise: float = 0.0,
    seed: int = 0,
) -> SyntheticOrderFunction:
    """Order `order` of a linear run-up over `rpm` sampled at `n` speeds: f = order·rpm/60 (Hz)."""
    r = np.linspace(rpm[0], rpm[1], n)
    f = order * r / 60.0
    v = m.rotating_force_response(f, x_dof=x_dof, y_dof=y_dof)
    if noise:
        v = add_noise(v, noise, seed)
    names = tuple(f"ch{i}" for i in range(v.shape[0]))
    return SyntheticOrderFunction(float(order), f, v, r, names)
