"""Modal parameter estimation: poly-reference LSCF (PolyMAX) on any frequency grid, LSCE, stabilization
diagrams with automatic selection, LSFD, MAC, and order-based modal analysis (OBMA).

Conventions: poles λ in rad/s with Re λ < 0 for a stable mode, natural frequency |λ|/2π in Hz, damping ratio
ζ = −Re λ/|λ| (a ratio, not %). FRFs have shape (n_out, n_ref, n_freq) or (n_out, n_freq): frequency last.
"""

from __future__ import annotations

import csv
import statistics
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._validate import choice, finite, flag, integer, numeric_array, pair, real_array, real_scalar

__all__ = ["Lsfd", "ModalResult", "Stabilization", "lsce", "lsfd", "mac", "obma", "plscf"]

LETTERS = "ofdvs"  # new/unstable, frequency, frequency+damping, frequency+vector, all three


def _complex_array(x, name: str, ndim: tuple[int, ...]) -> np.ndarray:
    return numeric_array(x, name, ndim=ndim, complex_ok=True)


def _band(band, name: str = "band"):
    """(low, high) Hz, finite with 0 <= low < high, or None; errors name `name`."""
    if band is None:
        return None
    lo, hi = pair(band, name, increasing=True)
    if lo < 0:
        raise ValueError(f"{name}: expected (low, high) Hz with 0 <= low < high, got {band!r}")
    return lo, hi


def _frf3(freq_hz, frf):
    f = real_array(freq_hz, "freq_hz")
    h = _complex_array(frf, "frf", (2, 3))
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
    """
    a = finite(_complex_array(a, "a", (1, 2)), "a")
    b = a if b is None else finite(_complex_array(b, "b", (1, 2)), "b")
    a2, b2 = (a[:, None] if a.ndim == 1 else a), (b[:, None] if b.ndim == 1 else b)
    if a2.shape[0] != b2.shape[0]:
        raise ValueError(f"b: has {b2.shape[0]} degrees of freedom, a has {a2.shape[0]}")
    num = np.abs(a2.conj().T @ b2) ** 2
    den = np.outer(np.sum(np.abs(a2) ** 2, 0), np.sum(np.abs(b2) ** 2, 0))
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
    return out[0, 0] if a.ndim == 1 and b.ndim == 1 else out


def _mac_columns(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC between a[:, i] and b[:, i] for every column i (0 where a vector is zero)."""
    num = np.abs(np.sum(a.conj() * b, axis=0)) ** 2
    den = np.sum(np.abs(a) ** 2, axis=0) * np.sum(np.abs(b) ** 2, axis=0)
    return np.divide(num, den, out=np.zeros_like(num), where=den > 0)


@dataclass(frozen=True)
class Lsfd:
    """LSFD residues: D(ω) = Σ_r [A_r/(jω − λ_r) + B_r/(jω − λ_r*)] + LR/(jω)² + UR.

    `residues` A (n_out, n_ref, n_modes), `residues_conj` B (A* for a real structure), `lower`/`upper`
    (n_out, n_ref), all in the data's unit × rad/s (residues) or the data's unit × (rad/s)² (`lower`).
    `shapes` (n_out, n_modes): the residue column of the reference that sees each mode best, largest entry 1.
    """

    poles: np.ndarray
    residues: np.ndarray
    residues_conj: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    @property
    def shapes(self) -> np.ndarray:
        a = self.residues
        best = np.argmax(np.sum(np.abs(a) ** 2, axis=0), axis=0)  # reference per mode
        s = a[:, best, np.arange(a.shape[2])]
        return _unit_max(s)

    def synthesize(self, freq_hz) -> np.ndarray:
        """The fitted model at `freq_hz` (Hz), shape (n_out, n_ref, n_freq)."""
        jw = 2j * np.pi * np.asarray(freq_hz, dtype=float)
        lam = self.poles
        with np.errstate(divide="ignore", invalid="ignore"):
            low = np.where(jw != 0, 1.0 / np.where(jw != 0, jw, 1.0) ** 2, 0.0)
        return (
            np.einsum("oir,rk->oik", self.residues, 1.0 / (jw[None] - lam[:, None]))
            + np.einsum("oir,rk->oik", self.residues_conj, 1.0 / (jw[None] - lam.conj()[:, None]))
            + self.lower[..., None] * low
            + self.upper[..., None]
        )


def _unit_max(s: np.ndarray) -> np.ndarray:
    idx = np.argmax(np.abs(s), axis=0)
    big = s[idx, np.arange(s.shape[1])]
    return s / np.where(big == 0, 1.0, big)


def lsfd(freq_hz, frf, poles, *, residuals: bool = True, conjugate: str = "real", weights=None) -> Lsfd:
    """Least-squares frequency-domain residues for known poles (the mode-shape step after pLSCF).

    Parameters
    ----------
    freq_hz : array_like (n_freq,)
        Strictly increasing line frequencies, Hz (any grid).
    frf : array_like (n_out, n_ref, n_freq) or (n_out, n_freq), complex
        Data in any unit u.
    poles : array_like (n_modes,), complex
        λ_r in rad/s with Im λ > 0 (e.g. ``ModalResult.poles``).
    residuals : bool
        Fit the lower LR/(jω)² and upper UR residuals (lines at 0 Hz are then left out).
    conjugate : "real" or "independent"
        "real": B_r = A_r* and real residuals (FRFs of a real structure). "independent": A_r, B_r and the
        residuals are independent complex numbers (order functions of a rotating force, seed eq. 6).
    weights : array_like (n_freq,), optional
        Weight per line (≥ 0).
    """
    f, h = _frf3(freq_hz, frf)
    p = _complex_array(poles, "poles", (1,))
    choice(conjugate, "conjugate")
    w = None if weights is None else real_array(weights, "weights")
    no, ni, nf = h.shape
    r = _core.lsfd(f, h.reshape(no * ni, nf), p, conjugate=conjugate, residuals=flag(residuals, "residuals"), weights=w)
    nm = p.size
    return Lsfd(p, r.a.reshape(no, ni, nm), r.b.reshape(no, ni, nm), r.lower.reshape(no, ni), r.upper.reshape(no, ni))


@dataclass(frozen=True)
class ModalResult:
    """Selected modes. `freq_hz` (Hz) and `damping` (ratio) are cluster medians; `spread_freq_hz` and
    `spread_damping` their standard deviations over the cluster; `cluster_size` the number of model orders
    in each cluster; `poles` λ (rad/s) rebuilt from frequency and damping; `shapes` (n_out, n_modes) complex,
    largest entry 1 (from LSFD when the data are at hand, else from the cluster's median pole)."""

    freq_hz: np.ndarray
    damping: np.ndarray
    spread_freq_hz: np.ndarray
    spread_damping: np.ndarray
    cluster_size: np.ndarray
    shapes: np.ndarray
    participation: np.ndarray

    @property
    def spread(self) -> np.ndarray:
        """(n_modes, 2): standard deviation of frequency (Hz) and of damping ratio over each cluster."""
        return np.column_stack([self.spread_freq_hz, self.spread_damping])

    @property
    def poles(self) -> np.ndarray:
        wn = 2 * np.pi * self.freq_hz
        return -self.damping * wn + 1j * wn * np.sqrt(np.clip(1 - self.damping**2, 0, None))

    def __len__(self) -> int:
        return int(self.freq_hz.size)

    def table(self) -> str:
        """The modes as a fixed-width text table."""
        lines = [f"{'mode':>4} {'freq [Hz]':>11} {'±':>9} {'damping [%]':>11} {'±':>8} {'orders':>6}"]
        for i in range(len(self)):
            lines.append(
                f"{i + 1:>4} {self.freq_hz[i]:>11.4f} {self.spread_freq_hz[i]:>9.4f} {100 * self.damping[i]:>11.4f}"
                f" {100 * self.spread_damping[i]:>8.4f} {self.cluster_size[i]:>6d}"
            )
        return "\n".join(lines)

    def to_csv(self, path) -> None:
        """Write mode, frequency [Hz], its spread, damping ratio, its spread and cluster size to `path`."""
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["mode", "freq_hz", "spread_freq_hz", "damping", "spread_damping", "cluster_size"])
            for i in range(len(self)):
                w.writerow(
                    [
                        i + 1,
                        self.freq_hz[i],
                        self.spread_freq_hz[i],
                        self.damping[i],
                        self.spread_damping[i],
                        int(self.cluster_size[i]),
                    ]
                )

    def __repr__(self) -> str:
        return f"ModalResult({len(self)} modes)\n{self.table()}"


@dataclass(frozen=True)
class Stabilization:
    """Poles of every model order of one estimation (a stabilization diagram).

    `orders` (int), `dt` (s) of the map between frequency and z (T of the bilinear map for `plscf`, Δt of
    z = e^{sΔt} for `lsce` and `obma`), `method` ("plscf" or "lsce"); per order, `.poles(n)`
    (rad/s, Re λ < 0), `.freq_hz(n)`, `.damping(n)`, `.shapes(n)` (n_out, n_poles) and `.participation(n)`
    (n_ref, n_poles). Keeps the data it came from for `.plot()` and for LSFD shapes in `.select()`.
    """

    orders: np.ndarray
    dt: float
    method: str
    _poles: tuple
    _shapes: tuple
    _participation: tuple
    _data: tuple = field(default=(), repr=False)  # ((freq_hz, frf (n_out, n_ref, n)), ...) groups
    _lsfd_conjugate: str = "real"

    def __repr__(self) -> str:
        n = sum(p.size for p in self._poles)
        return f"Stabilization({self.method}, orders {self.orders.min()}…{self.orders.max()}, {n} poles)"

    def _index(self, order: int) -> int:
        hits = np.flatnonzero(self.orders == order)
        if hits.size == 0:
            raise ValueError(f"order: {order} is not in the diagram (orders {self.orders.min()}…{self.orders.max()})")
        return int(hits[0])

    def poles(self, order: int) -> np.ndarray:
        """Poles λ (rad/s) of model `order`, Im λ > 0 and Re λ < 0, by ascending frequency."""
        return self._poles[self._index(order)]

    def freq_hz(self, order: int) -> np.ndarray:
        """Natural frequencies |λ|/2π (Hz) of model `order`."""
        return np.abs(self.poles(order)) / (2 * np.pi)

    def damping(self, order: int) -> np.ndarray:
        """Damping ratios −Re λ/|λ| of model `order`."""
        p = self.poles(order)
        return -p.real / np.abs(p)

    def shapes(self, order: int) -> np.ndarray:
        """Mode-shape estimates (n_out, n_poles) of model `order` from the fitted numerators (empty for LSCE)."""
        return self._shapes[self._index(order)]

    def participation(self, order: int) -> np.ndarray:
        """Participation factors (n_ref, n_poles) of model `order`."""
        return self._participation[self._index(order)]

    def _vectors(self, k: int) -> np.ndarray:
        s = self._shapes[k]
        return s if s.shape[0] > 0 else self._participation[k]

    def _row_spans(self, n_rows: int):
        """(low, high) Hz of the data behind each shape row, or None when rows and data groups do not line up
        (participation vectors, or no stored data)."""
        if not self._data or sum(h.shape[0] for _, h in self._data) != n_rows:
            return None
        lo = np.concatenate([np.full(h.shape[0], f.min()) for f, h in self._data])
        hi = np.concatenate([np.full(h.shape[0], f.max()) for f, h in self._data])
        return lo, hi

    def _vector_mac(self, v: np.ndarray, w: np.ndarray, f_hz: np.ndarray) -> np.ndarray:
        """MAC of v[:, i] and w[:, i] over the rows whose data span the pole frequency f_hz[i]: an output
        measured on another frequency range (an order function that never reaches the pole) says nothing about
        the pole's shape, only its extrapolated numerator, which wanders from order to order."""
        spans = self._row_spans(v.shape[0])
        if spans is None:
            return _mac_columns(v, w)
        cover = (spans[0][:, None] <= f_hz[None, :]) & (f_hz[None, :] <= spans[1][:, None])
        out = _mac_columns(v, w)
        for i in np.flatnonzero(~cover.all(axis=0) & cover.any(axis=0)):
            r = cover[:, i]
            out[i] = _mac_columns(v[r, i : i + 1], w[r, i : i + 1])[0]
        return out

    def labels(
        self, *, tol_freq: float = 0.01, tol_damping: float = 0.05, tol_mac: float = 0.02, levels: int = 1
    ) -> list:
        """Stability letter of every pole of every order, against the nearest pole of each of the `levels`
        previous orders: "s" frequency, damping and vector stable; "v" frequency and vector; "d" frequency and
        damping; "f" frequency only; "o" none (and every pole of the first `levels` orders).

        tol_freq, tol_damping: relative changes (0.01 = 1 %); tol_mac: 1 − MAC of the shapes (participation
        vectors for LSCE). Returns a list with one array of letters per order.
        """
        for name, tol in (("tol_freq", tol_freq), ("tol_damping", tol_damping), ("tol_mac", tol_mac)):
            if not (real_scalar(tol, name) > 0):
                raise ValueError(f"{name}: must be > 0, got {tol}")
        levels = integer(levels, "levels", minimum=1)
        out = []
        for k in range(len(self.orders)):
            p = self._poles[k]
            lab = np.full(p.size, "o", dtype="<U1")
            if k < levels or p.size == 0:
                out.append(lab)
                continue
            ok_f = np.ones(p.size, bool)
            ok_d = np.ones(p.size, bool)
            ok_v = np.ones(p.size, bool)
            f, z, v = np.abs(p), -p.real / np.abs(p), self._vectors(k)
            for lvl in range(1, levels + 1):
                q = self._poles[k - lvl]
                if q.size == 0:
                    ok_f[:] = False
                    continue
                fq, zq, vq = np.abs(q), -q.real / np.abs(q), self._vectors(k - lvl)
                j = np.argmin(np.abs(f[:, None] - fq[None, :]), axis=1)
                ok_f &= np.abs(f - fq[j]) <= tol_freq * fq[j]
                ok_d &= np.abs(z - zq[j]) <= tol_damping * zq[j]
                m = self._vector_mac(v, vq[:, j], f / (2 * np.pi)) if v.shape[0] else np.ones(p.size)
                ok_v &= 1 - m <= tol_mac
            lab[ok_f] = "f"
            lab[ok_f & ok_d] = "d"
            lab[ok_f & ok_v] = "v"
            lab[ok_f & ok_d & ok_v] = "s"
            out.append(lab)
        return out

    def _stable_table(self, labels):
        rows = []
        for k, lab in enumerate(labels):
            for i in np.flatnonzero(lab == "s"):
                rows.append((k, i))
        return rows

    def select(
        self,
        freqs=None,
        *,
        tol_freq: float = 0.01,
        tol_damping: float = 0.05,
        tol_mac: float = 0.02,
        levels: int = 1,
        min_fraction: float = 0.3,
        pick_tol: float = 0.02,
    ) -> ModalResult:
        """Modes from the diagram.

        Automatic (``freqs=None``): the stable poles ("s", see `labels`) of all orders are clustered by
        frequency (a pole joins the cluster whose running median frequency is within `tol_freq` and whose
        median shape has MAC ≥ 1 − 5·`tol_mac`, else starts a new one), each cluster keeps one pole per order
        (the nearest to its median), and clusters present in at least `min_fraction` of the orders are modes.
        Manual (``freqs=[...]`` in Hz): for each frequency, the stable poles within `pick_tol` (relative) of it,
        one per order; if there are none, the poles of any label.

        Frequency and damping are the cluster medians, `spread` their standard deviations; shapes come from an
        LSFD on the stored data (with residuals) when the diagram has them.
        """
        labels = self.labels(tol_freq=tol_freq, tol_damping=tol_damping, tol_mac=tol_mac, levels=levels)
        if not (0 < real_scalar(min_fraction, "min_fraction") <= 1):
            raise ValueError(f"min_fraction: must be in (0, 1], got {min_fraction}")
        clusters = (
            self._pick(freqs, labels, pick_tol)
            if freqs is not None
            else self._cluster(labels, tol_freq, tol_mac, min_fraction)
        )
        return self._result(clusters)

    def _members(self, rows):
        k = np.array([r[0] for r in rows], int)
        lam = np.array([self._poles[r[0]][r[1]] for r in rows])
        return k, lam

    def _one_per_order(self, rows):
        k, lam = self._members(rows)
        fm = np.median(np.abs(lam))
        best: dict[int, tuple[int, int]] = {}
        for kk, r, lm in zip(k, rows, lam):
            if kk not in best or abs(abs(lm) - fm) < abs(abs(self._poles[best[kk][0]][best[kk][1]]) - fm):
                best[kk] = r
        return [best[kk] for kk in sorted(best)]

    def _cluster(self, labels, tol_freq, tol_mac, min_fraction):
        rows = self._stable_table(labels)
        rows.sort(key=lambda r: abs(self._poles[r[0]][r[1]]))
        clusters: list[list] = []
        moduli: list[list] = []  # |λ| of each cluster's members
        for r in rows:
            f = abs(self._poles[r[0]][r[1]])
            v = self._vectors(r[0])[:, r[1]][:, None]
            placed = False
            for c, fs in list(zip(clusters[-3:], moduli[-3:]))[::-1]:  # by frequency: only the latest can be near
                fm = statistics.median(fs)
                if abs(f - fm) > tol_freq * fm:
                    continue
                last = self._vectors(c[-1][0])[:, c[-1][1]][:, None]
                if v.size and self._vector_mac(v, last, np.array([f / (2 * np.pi)]))[0] < 1 - 5 * tol_mac:
                    continue
                c.append(r)
                fs.append(f)
                placed = True
                break
            if not placed:
                clusters.append([r])
                moduli.append([f])
        need = max(3, int(np.ceil(min_fraction * len(self.orders))))
        kept = [self._one_per_order(c) for c in clusters]
        return [c for c in kept if len(c) >= need]

    def _pick(self, freqs, labels, pick_tol):
        fr = real_array(freqs, "freqs")
        if fr.size == 0 or np.any(fr <= 0):
            raise ValueError("freqs: expected one or more frequencies > 0 Hz")
        out = []
        for f0 in fr:
            w0 = 2 * np.pi * f0
            rows = []
            for want_stable in (True, False):
                for k, lab in enumerate(labels):
                    p = self._poles[k]
                    if p.size == 0:
                        continue
                    d = np.abs(np.abs(p) - w0)
                    ok = (d <= pick_tol * w0) & ((lab == "s") if want_stable else True)
                    if ok.any():
                        i = int(np.argmin(np.where(ok, d, np.inf)))
                        rows.append((k, i))
                if rows:
                    break
            if not rows:
                raise ValueError(f"freqs: no pole within {100 * pick_tol:g} % of {f0} Hz in any order")
            out.append(rows)
        return out

    def _result(self, clusters) -> ModalResult:
        fr, zr, sf, sz, size, reps = [], [], [], [], [], []
        for c in clusters:
            _, lam = self._members(c)
            f, z = np.abs(lam) / (2 * np.pi), -lam.real / np.abs(lam)
            fr.append(np.median(f))
            zr.append(np.median(z))
            sf.append(np.std(f))
            sz.append(np.std(z))
            size.append(len(c))
            reps.append(c[int(np.argmin(np.abs(f - np.median(f))))])
        order = np.argsort(fr)
        freq, zeta, spread_f, spread_z, sizes = (np.asarray(x)[order] for x in (fr, zr, sf, sz, size))
        reps = [reps[i] for i in order]
        ni = self._participation[0].shape[0] if self._participation else 0
        part = np.array([self._participation[k][:, i] for k, i in reps]).T if reps else np.zeros((ni, 0), complex)
        wn = 2 * np.pi * freq
        poles = -zeta * wn + 1j * wn * np.sqrt(np.clip(1 - zeta**2, 0, None))
        shapes = self._lsfd_shapes(poles) if len(reps) else np.zeros((0, 0), complex)
        if shapes is None:
            shapes = np.array([self._vectors(k)[:, i] for k, i in reps]).T
        return ModalResult(freq, zeta, spread_f, spread_z, sizes.astype(int), shapes, part)

    def _lsfd_shapes(self, poles):
        if not self._data:
            return None
        parts = []
        for f, h in self._data:
            fit = lsfd(f, h, poles, residuals=True, conjugate=self._lsfd_conjugate)
            parts.append(fit.shapes if self._lsfd_conjugate == "real" else _unit_max(fit.residues[:, 0, :]))
        return _unit_max(np.vstack(parts))

    def indicator(self):
        """(freq_hz, value) of the curve drawn under the diagram: the largest singular value of the FRF
        matrix at each line (CMIF) for one grid, the sum of |data| per group otherwise."""
        if not self._data:
            return None
        if len(self._data) == 1:
            f, h = self._data[0]
            return f, np.linalg.svd(np.moveaxis(h, -1, 0), compute_uv=False)[:, 0]
        # Groups on their own grids: sum their |data| interpolated on one grid over the whole span.
        grid = np.linspace(min(g[0].min() for g in self._data), max(g[0].max() for g in self._data), 2000)
        total = np.zeros_like(grid)
        for f, h in self._data:
            o = np.argsort(f)
            inside = (grid >= f.min()) & (grid <= f.max())
            total[inside] += np.interp(grid[inside], f[o], np.abs(h).sum(axis=(0, 1))[o])
        return grid, total

    def plot(
        self, ax=None, *, tol_freq: float = 0.01, tol_damping: float = 0.05, tol_mac: float = 0.02, levels: int = 1
    ):
        """Classic stabilization diagram (order vs frequency, markers by label) over the CMIF/sum of the data."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(9, 5))
        labels = self.labels(tol_freq=tol_freq, tol_damping=tol_damping, tol_mac=tol_mac, levels=levels)
        style = {
            "o": ("o", "0.6", "new"),
            "f": ("x", "tab:orange", "f"),
            "d": ("d", "tab:blue", "f+d"),
            "v": ("^", "tab:purple", "f+v"),
            "s": ("s", "tab:green", "stable"),
        }
        for letter, (mk, col, name) in style.items():
            empty = [np.empty(0)]
            xs = np.concatenate(
                [np.abs(p[lab == letter]) / (2 * np.pi) for p, lab in zip(self._poles, labels)] or empty
            )
            ys = np.concatenate([np.full(np.sum(lab == letter), n) for n, lab in zip(self.orders, labels)] or empty)
            ax.plot(xs, ys, mk, ms=4, mfc="none" if letter != "s" else col, color=col, ls="none", label=name)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("model order")
        ind = self.indicator()
        if ind is not None:
            ax2 = ax.twinx()
            ax2.semilogy(ind[0], ind[1], color="k", lw=0.8)
            ax2.set_ylabel("CMIF" if len(self._data) == 1 else "sum |data|")
        ax.legend(loc="upper left", fontsize=8)
        return ax


def _diagram(raw: _core.Diagram, method: str, data=(), conjugate: str = "real") -> Stabilization:
    idx = np.concatenate([[0], np.cumsum(raw.counts)]).astype(int)
    sl = [slice(idx[i], idx[i + 1]) for i in range(len(raw.orders))]
    return Stabilization(
        np.asarray(raw.orders, int),
        raw.dt,
        method,
        tuple(raw.poles[s] for s in sl),
        tuple(raw.shapes[:, s] for s in sl),
        tuple(raw.participation[:, s] for s in sl),
        tuple(data),
        conjugate,
    )


def plscf(
    freq_hz, frf, *, max_order: int, band=None, constraint: str = "a0", weights=None, min_order: int = 1
) -> Stabilization:
    """Poly-reference least-squares complex frequency-domain estimator (PolyMAX) on any frequency grid.

    Real-coefficient right matrix-fraction model in z on the unit circle, solved for every model order
    `min_order…max_order` from moments computed once (Rust, parallel over orders). The frequency axis is mapped
    bilinearly, z = (1 + jωT/2)/(1 − jωT/2) with 2/T = ω_min + (ω_max − ω_min)/4 of the lines used: a rational
    H(s) stays rational of the same degree in z, without the aliased images of z = e^{jωΔt} that bias modes
    near the top of a band.

    Parameters
    ----------
    freq_hz : array_like (n_freq,)
        Strictly increasing line frequencies, Hz, ≥ 0. Uniform spacing is not required.
    frf : array_like (n_out, n_ref, n_freq) or (n_out, n_freq), complex
        FRFs (any unit: receptance, mobility, accelerance) or any responses sharing the poles.
    max_order : int
        Highest model order n (each order has up to n·n_ref poles).
    band : (float, float), optional
        Use only the lines in [low, high] Hz; must lie inside the data.
    constraint : "a0" or "an"
        Denominator coefficient fixed to the identity (α₀ = I gives fewer spurious stable poles on noise).
    weights : array_like (n_freq,) or (n_out, n_freq), optional
        Weight per line (and output), ≥ 0; e.g. 1/σ of the FRF. Default 1.
    min_order : int
        Lowest model order computed.

    Returns
    -------
    Stabilization
        Per-order poles (rad/s), shapes and participation factors; `.select()` gives the modes.
    """
    f, h = _frf3(freq_hz, frf)
    max_order = integer(max_order, "max_order", minimum=1)
    min_order = integer(min_order, "min_order", minimum=1)
    choice(constraint, "constraint")
    w = None
    if weights is not None:
        w = real_array(weights, "weights", ndim=(1, 2))
        if w.shape not in ((f.size,), (h.shape[0], f.size)):
            raise ValueError(f"weights: expected shape ({f.size},) or ({h.shape[0]}, {f.size}), got {w.shape}")
        w = np.ascontiguousarray(np.broadcast_to(w, (h.shape[0], f.size)))
    band = _band(band)
    raw = _core.plscf(
        [_core.FrfGroup(f, h, w)],
        max_order=max_order,
        min_order=min_order,
        constraint=constraint,
        extra_numerator=0,
        mapping="bilinear",
        band=band,
    )
    if band is not None:
        keep = (f >= band[0]) & (f <= band[1])
        f, h = f[keep], h[..., keep]
    return _diagram(raw, "plscf", [(f, h)])


def lsce(freq_hz, frf, *, max_order: int, min_order: int = 1, skip: int = 1, n_samples: int = 0) -> Stabilization:
    """Poly-reference least-squares complex exponential (time domain) from the FRFs' impulse responses.

    For cross-checks of `plscf` on uniform grids. Parameters as `plscf`; `freq_hz` must be a uniform grid of
    whole multiples of its spacing Δf (lines below the first are taken as zero); the impulse responses have
    Δt = 1/(2 f_max). `skip` leading IRF samples are left out (the t = 0 impulse of accelerance); `n_samples`
    IRF samples are used (0: half of them). Shapes are empty: labels use participation vectors.
    """
    f, h = _frf3(freq_hz, frf)
    raw = _core.lsce(
        f,
        h,
        max_order=integer(max_order, "max_order", minimum=1),
        min_order=integer(min_order, "min_order", minimum=1),
        skip=integer(skip, "skip", minimum=0),
        n_samples=integer(n_samples, "n_samples", minimum=0),
    )
    return _diagram(raw, "lsce", [(f, h)])


def _order_function_arrays(of, i):
    name = f"order_functions[{i}]"
    for attr in ("order", "freq_hz", "values"):
        if not hasattr(of, attr):
            raise TypeError(f"{name}: has no attribute {attr!r} (expected an OrderFunction)")
    f = real_array(of.freq_hz, f"{name}.freq_hz")
    v = _complex_array(of.values, f"{name}.values", (1, 2))
    v = v[None, :] if v.ndim == 1 else v
    if v.shape[-1] != f.size:
        raise ValueError(f"{name}.values: has {v.shape[-1]} points but freq_hz has {f.size}")
    rpm = None if getattr(of, "rpm", None) is None else real_array(of.rpm, f"{name}.rpm")
    if rpm is not None and rpm.size != f.size:
        raise ValueError(f"{name}.rpm: has {rpm.size} points but freq_hz has {f.size}")
    o = np.argsort(f, kind="stable")  # a run-down comes in decreasing frequency
    f, v = f[o], v[:, o]
    rpm = None if rpm is None else rpm[o]
    if np.any(np.diff(f) == 0):
        k = int(np.flatnonzero(np.diff(f) == 0)[0])
        raise ValueError(
            f"{name}.freq_hz: duplicate frequency {f[k]} Hz (a speed held constant?); average or drop the repeats"
        )
    return name, f, v, rpm


def obma(
    order_functions,
    *,
    max_order: int,
    band=None,
    compensate: bool = True,
    cap_hz=None,
    mask_ends: float = 0.02,
    mask_hz=(),
    constraint: str = "a0",
    min_order: int = 1,
    freqs=None,
    **select_options,
):
    """Order-based modal analysis: pLSCF on order functions, then LSFD with complex participation.

    A rotating force at ω = o·Ω gives O_p(ω) ∝ ω²(H_px(ω) − jH_py(ω)) (seed eq. 4–6). Every channel of
    every order function is an output of one common-denominator fit on its own frequency grid.

    Parameters
    ----------
    order_functions : OrderFunction or sequence of them
        Objects with `order`, `freq_hz` (n,) [Hz], `values` complex (n_channels, n), optionally `rpm` (n,).
        Unsorted frequencies (a run-down) are sorted; duplicate frequencies are rejected.
    max_order : int
        Highest model order.
    band : (float, float), optional
        Frequency band, Hz.
    compensate : bool
        True: fit O/(jω)² with weight min(1, (f/cap_hz)²) per line (the division would amplify the low lines'
        noise). False: keep the ω² factor and give the numerator 2 extra degrees.
    cap_hz : float, optional
        With `compensate`, lines below `cap_hz` get weight (f/cap_hz)² (the division by (jω)² amplifies their
        noise by 1/ω²); lines above keep weight 1. Default: the lowest line used, i.e. unit weights.
    mask_ends : float
        Fraction of each order function's speed range (of its frequency range when it has no `rpm`) dropped at
        both ends, where a resonance is only partly swept.
    mask_hz : sequence of (float, float)
        Frequency bands (Hz) to drop, e.g. where another order or a fixed-frequency component crosses.
    constraint, min_order :
        As `plscf`.
    freqs : sequence of float, optional
        Manual selection at these frequencies (Hz) instead of automatic clustering.
    **select_options :
        Passed to `Stabilization.select` (tol_freq, tol_damping, tol_mac, levels, min_fraction).

    Returns
    -------
    (Stabilization, ModalResult)
        The diagram, and the selected modes with shapes (n_order_functions·n_channels, n_modes) from an LSFD
        with independent complex residues of the λ and λ* terms.
    """
    if hasattr(order_functions, "values"):
        ofs = [order_functions]
    elif isinstance(order_functions, (list, tuple)):
        ofs = list(order_functions)
    else:
        raise TypeError(
            f"order_functions: expected an OrderFunction or a sequence of them, got {type(order_functions).__name__}"
        )
    if not ofs:
        raise ValueError("order_functions: is empty")
    if not (0 <= real_scalar(mask_ends, "mask_ends") < 0.5):
        raise ValueError(f"mask_ends: must be in [0, 0.5), got {mask_ends}")
    band = _band(band)
    if isinstance(mask_hz, (str, bytes)) or not isinstance(mask_hz, (list, tuple, np.ndarray)):
        raise TypeError(f"mask_hz: expected a sequence of (low, high) bands in Hz, got {type(mask_hz).__name__}")
    masks = [_band(m, "mask_hz") for m in mask_hz]
    compensate = flag(compensate, "compensate")
    groups = []
    for i, of in enumerate(ofs):
        name, f, v, rpm = _order_function_arrays(of, i)
        axis = rpm if rpm is not None else f
        lo, hi = axis.min(), axis.max()
        keep = (axis >= lo + mask_ends * (hi - lo)) & (axis <= hi - mask_ends * (hi - lo)) & (f > 0)
        for mlo, mhi in masks:
            keep &= ~((f >= mlo) & (f <= mhi))
        if band is not None:
            keep &= (f >= band[0]) & (f <= band[1])
        if keep.sum() >= 2:
            groups.append((name, f[keep], v[:, keep]))
    if not groups:
        raise ValueError("order_functions: no order function keeps 2 or more lines after band and masks")
    fall = np.concatenate([g[1] for g in groups])
    cap = fall.min() if cap_hz is None else real_scalar(cap_hz, "cap_hz")
    if not cap > 0:
        raise ValueError(f"cap_hz: must be > 0, got {cap_hz}")
    fit_groups, lsfd_data = [], []
    for _, f, v in groups:
        jw2 = (2j * np.pi * f) ** 2
        comp = v / jw2
        lsfd_data.append((f, comp[:, None, :]))
        if compensate:
            w = np.broadcast_to(np.minimum(1.0, (f / cap) ** 2), v.shape).copy()
            fit_groups.append(_core.FrfGroup(f, np.ascontiguousarray(comp[:, None, :]), w))
        else:
            fit_groups.append(_core.FrfGroup(f, np.ascontiguousarray(v[:, None, :])))
    # The sampled map z = e^{jωΔt}: order functions have independent λ and λ* residues, so the bilinear map's
    # exactness for a real H(s) does not apply to them, and measured it let spare poles into the span.
    raw = _core.plscf(
        fit_groups,
        max_order=integer(max_order, "max_order", minimum=1),
        min_order=integer(min_order, "min_order", minimum=1),
        constraint=choice(constraint, "constraint"),
        extra_numerator=0 if compensate else 2,
        mapping="sampled",
        band=None,
    )
    diagram = _diagram(raw, "plscf", lsfd_data, conjugate="independent")
    return diagram, diagram.select(freqs, **select_options)
