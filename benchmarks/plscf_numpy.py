"""NumPy/SciPy reference of gearoma's poly-reference LSCF (the "same algorithm" baseline of bench_modal).

Same formulation as the Rust core (bilinear map z = (1 + jωT/2)/(1 − jωT/2), 2/T = ω_min + (ω_max − ω_min)/4,
real coefficients, moments computed once at the highest order, reduced normal equations, α₀ = I, block companion in
1/z), written plainly with NumPy so a reader can check the core against it. One frequency grid shared by all
outputs; unit weights.
"""

from __future__ import annotations

import numpy as np


def moments(freq_hz, frf, max_order):
    """r(d), s_o(d), t(d) for d = −n…n: Σ_k z_k^d, Σ_k z_k^d H_o(k), Σ_o Σ_k z_k^d H_o(k)ᴴ H_o(k)."""
    w = 2 * np.pi * np.asarray(freq_hz)
    t_map = 2 / (w.min() + 0.25 * (w.max() - w.min()))
    d = np.arange(-max_order, max_order + 1)
    zd = np.exp(1j * np.outer(d, 2 * np.arctan(w * t_map / 2)))  # (2n+1, nf)
    r = zd.sum(1)
    s = np.einsum("dk,oik->doi", zd, frf)  # (2n+1, n_out, n_ref)
    g = np.einsum("oik,ojk->kij", frf.conj(), frf)  # Σ_o H_oᴴ H_o per line
    t = np.einsum("dk,kij->dij", zd, g)
    return t_map, r, s, t


def poles_at_order(n, t_map, r, s, t, max_order):
    """Stable poles λ (rad/s, Im λ > 0) of the order-n model from the moments of order max_order."""
    n_out, ni = s.shape[1], s.shape[2]
    c = max_order  # index of d = 0
    jj = np.arange(n + 1)
    dd = jj[None, :] - jj[:, None] + c  # d = j' − j
    rmat = r[dd].real
    # S_o[j, (j', i)] = −Re s_o(j' − j)[i]; T[(j, i), (j', i')] = Re t(j' − j)[i, i'].
    smat = -s[dd].real.transpose(2, 0, 1, 3).reshape(n_out, n + 1, (n + 1) * ni)
    tmat = t[dd].real.transpose(0, 2, 1, 3).reshape((n + 1) * ni, (n + 1) * ni)
    # R is a Gram matrix of z^j on an arc of the circle: at high orders numerically singular, so its inverse
    # is taken on its range (the numerators' projection, as the core's Cholesky that skips dependent columns).
    e, v = np.linalg.eigh(rmat)
    keep = e > 1e-14 * e.max()
    vk, ek = v[:, keep], e[keep]
    m = tmat.copy()
    for o in range(n_out):
        p = vk.T @ smat[o]
        m -= p.T @ (p / ek[:, None])
    # α₀ = I: solve M[rest, rest] α_rest = −M[rest, 0].
    a_rest = np.linalg.solve(m[ni:, ni:], -m[ni:, :ni])
    alpha = np.vstack([np.eye(ni), a_rest]).reshape(n + 1, ni, ni)
    # A(z) = z^n Σ_m α_{n−m} u^m with u = 1/z: monic in u (leading α₀ = I). Companion in u.
    comp = np.zeros((n * ni, n * ni))
    comp[:-ni, ni:] = np.eye((n - 1) * ni)
    for m_ in range(n):
        comp[-ni:, m_ * ni : (m_ + 1) * ni] = -alpha[n - m_].T
    u = np.linalg.eigvals(comp)
    z = 1 / u[np.abs(u) > 1e-300]
    lam = (2 / t_map) * (z - 1) / (z + 1)
    keep = (lam.imag > 0) & (lam.real < 0)
    return lam[keep]


def plscf_numpy(freq_hz, frf, max_order):
    """{order: poles} for orders 1…max_order."""
    t_map, r, s, t = moments(freq_hz, frf, max_order)
    return {n: poles_at_order(n, t_map, r, s, t, max_order) for n in range(1, max_order + 1)}
