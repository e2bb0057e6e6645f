"""NumPy/SciPy reference of gearoma's poly-reference LSCF (the "same algorithm" baseline of bench_modal).

Same formulation as the Rust core (z = e^{jωΔt}, Δt = π/ω_max, real coefficients, moments computed once at the
highest order, reduced normal equations, α₀ = I, block companion in 1/z), written plainly with NumPy so a reader
can check the core against it. One frequency grid shared by all outputs; unit weights.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sl


def moments(freq_hz, frf, max_order):
    """r(d), s_o(d), t(d) for d = −n…n: Σ_k z_k^d, Σ_k z_k^d H_o(k), Σ_o Σ_k z_k^d H_o(k)ᴴ H_o(k)."""
    w = 2 * np.pi * np.asarray(freq_hz)
    dt = np.pi / w.max()
    d = np.arange(-max_order, max_order + 1)
    zd = np.exp(1j * np.outer(d, w * dt))  # (2n+1, nf)
    r = zd.sum(1)
    s = np.einsum("dk,oik->doi", zd, frf)  # (2n+1, n_out, n_ref)
    g = np.einsum("oik,ojk->kij", frf.conj(), frf)  # Σ_o H_oᴴ H_o per line
    t = np.einsum("dk,kij->dij", zd, g)
    return dt, r, s, t


def poles_at_order(n, dt, r, s, t, max_order):
    """Stable poles λ (rad/s, Im λ > 0) of the order-n model from the moments of order max_order."""
    n_out, ni = s.shape[1], s.shape[2]
    c = max_order  # index of d = 0
    jj = np.arange(n + 1)
    dd = jj[None, :] - jj[:, None] + c  # d = j' − j
    rmat = r[dd].real
    # S_o[j, (j', i)] = −Re s_o(j' − j)[i]; T[(j, i), (j', i')] = Re t(j' − j)[i, i'].
    smat = -s[dd].real.transpose(2, 0, 1, 3).reshape(n_out, n + 1, (n + 1) * ni)
    tmat = t[dd].real.transpose(0, 2, 1, 3).reshape((n + 1) * ni, (n + 1) * ni)
    cf = sl.cho_factor(rmat, lower=True)
    m = tmat.copy()
    for o in range(n_out):
        m -= smat[o].T @ sl.cho_solve(cf, smat[o])
    # α₀ = I: solve M[rest, rest] α_rest = −M[rest, 0].
    a_rest = np.linalg.solve(m[ni:, ni:], -m[ni:, :ni])
    alpha = np.vstack([np.eye(ni), a_rest]).reshape(n + 1, ni, ni)
    # A(z) = z^n Σ_m α_{n−m} u^m with u = 1/z: monic in u (leading α₀ = I). Companion in u.
    comp = np.zeros((n * ni, n * ni))
    comp[:-ni, ni:] = np.eye((n - 1) * ni)
    for m_ in range(n):
        comp[-ni:, m_ * ni:(m_ + 1) * ni] = -alpha[n - m_].T
    u = np.linalg.eigvals(comp)
    u = u[np.abs(u) > 1e-300]
    lam = -np.log(u) / dt
    keep = (lam.imag > 0) & (lam.real < 0)
    return lam[keep]


def plscf_numpy(freq_hz, frf, max_order):
    """{order: poles} for orders 1…max_order."""
    dt, r, s, t = moments(freq_hz, frf, max_order)
    return {n: poles_at_order(n, dt, r, s, t, max_order) for n in range(1, max_order + 1)}
