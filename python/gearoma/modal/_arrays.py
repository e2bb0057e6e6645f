"""Array checks and small vector helpers shared by the modal wrappers."""

from __future__ import annotations

import numpy as np

from .._validate import finite, numeric_array, pair, real_array


def complex_array(x, name: str, ndim: tuple[int, ...]) -> np.ndarray:
    return numeric_array(x, name, ndim=ndim, complex_ok=True)


def band_of(band, name: str = "band"):
    """(low, high) Hz, finite with 0 <= low < high, or None; errors name `name`."""
    if band is None:
        return None
    lo, hi = pair(band, name, increasing=True)
    if lo < 0:
        raise ValueError(f"{name}: expected (low, high) Hz with 0 <= low < high, got {band!r}")
    return lo, hi


def frf3(freq_hz, frf):
    """(freq_hz (n,), frf (n_out, n_ref, n)) from FRFs of shape (n_out, n_ref, n) or (n_out, n)."""
    f = real_array(freq_hz, "freq_hz")
    h = complex_array(frf, "frf", (2, 3))
    if h.ndim == 2:
        h = h[:, None, :]
    if h.shape[-1] != f.size:
        raise ValueError(
            f"frf: last axis has {h.shape[-1]} lines but freq_hz has {f.size}; frequency must be the last axis"
        )
    return f, h


def mac(a, b=None) -> np.ndarray:
    """Modal assurance criterion between the columns of `a` (n_dof, n_a) and `b` (n_dof, n_b), in [0, 1].

    MAC_ij = |a_iᴴ b_j|² / ((a_iᴴ a_i)(b_jᴴ b_j)); `b` defaults to `a`. 1-D inputs are single vectors.

    Examples
    --------
    MAC is 1 for proportional shapes (whatever the complex scale) and 0 for orthogonal ones:

    >>> import numpy as np
    >>> import gearoma
    >>> a = np.array([[1.0, 1.0], [1.0, -1.0], [0.0, 0.5]])  # two orthogonal shapes at three outputs
    >>> gearoma.mac(a, 2j * a).round(3).tolist()
    [[1.0, 0.0], [0.0, 1.0]]
    >>> round(float(gearoma.mac([1.0, 0.5, 0.0], [1.0, 0.6, 0.1])), 3)  # two close shapes
    0.987
    """
    a = finite(complex_array(a, "a", (1, 2)), "a")
    b = a if b is None else finite(complex_array(b, "b", (1, 2)), "b")
    a2, b2 = (a[:, None] if a.ndim == 1 else a), (b[:, None] if b.ndim == 1 else b)
    for name, v in (("a", a2), ("b", b2)):
        if v.size == 0:
            raise ValueError(f"{name}: is empty (shape {v.shape}); give at least one shape of at least one DOF")
    if a2.shape[0] != b2.shape[0]:
        raise ValueError(f"b: has {b2.shape[0]} degrees of freedom, a has {a2.shape[0]}")
    # MAC does not depend on the scale of a shape: each column to unit largest modulus first, so that the squares
    # neither overflow (entries near 1e155) nor underflow (near 1e-160).
    a2, b2 = unit_max(a2), unit_max(b2)
    num = np.abs(a2.conj().T @ b2) ** 2
    den = np.outer(np.sum(np.abs(a2) ** 2, 0), np.sum(np.abs(b2) ** 2, 0))
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
    return out[0, 0] if a.ndim == 1 and b.ndim == 1 else out


def unit_max(s: np.ndarray) -> np.ndarray:
    """Each column scaled so its entry of largest modulus is 1 (zero columns stay zero, NaN entries stay NaN)."""
    mag = np.abs(s)
    idx = np.argmax(np.where(np.isnan(mag), -1.0, mag), axis=0)
    big = s[idx, np.arange(s.shape[1])]
    with np.errstate(invalid="ignore"):  # a column of unknown (NaN) entries: complex NaN / NaN flags invalid
        return s / np.where(big == 0, 1.0, big)
