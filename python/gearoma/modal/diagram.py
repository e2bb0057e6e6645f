"""The stabilization diagram: poles of every model order, their stability labels and the selection of modes (the
labels, the clustering, the picking and the uncertainty run in the core, docs/algorithms.md §3.2 and §3.6)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .. import _core
from .._validate import flag, integer, real_array, real_scalar
from ._arrays import unit_max
from .refine import NOISE_HALF_WIDTH, _refine_in_bands, noise_max_lag, refine_poles
from .result import ModalResult, lsfd

LETTERS = "ofdvs"  # new/unstable, frequency, frequency+damping, frequency+vector, all three


def _tolerances(tol_freq, tol_damping, tol_mac, levels) -> dict:
    for name, tol in (("tol_freq", tol_freq), ("tol_damping", tol_damping), ("tol_mac", tol_mac)):
        if not (real_scalar(tol, name) > 0):
            raise ValueError(f"{name}: must be > 0, got {tol}")
    return dict(
        tol_freq=float(tol_freq),
        tol_damping=float(tol_damping),
        tol_mac=float(tol_mac),
        levels=integer(levels, "levels", minimum=1),
    )


@dataclass(frozen=True)
class Stabilization:
    """Poles of every model order of one estimation (a stabilization diagram).

    `orders` (int), `dt` (s) of the map between frequency and z (T of the bilinear map for `plscf`, Δt of
    z = e^{sΔt} for `lsce` and `obma`), `method` ("plscf" or "lsce"); per order, `.poles(n)`
    (rad/s, Re λ < 0), `.freq_hz(n)`, `.damping(n)`, `.shapes(n)` (n_out, n_poles) and `.participation(n)`
    (n_ref, n_poles). Keeps the data it came from for `.plot()` and for LSFD shapes in `.select()`, and the core's
    diagram for the selection.

    Examples
    --------
    The diagram of receptances (m/N) of two modes (100 Hz at 2 %, 180 Hz at 1 %) at two outputs: the poles of one
    model order, their stability letters, and the modes selected from all orders:

    >>> import numpy as np
    >>> import gearoma
    >>> f = np.linspace(50.0, 250.0, 401)
    >>> fn, zeta = np.array([100.0, 180.0]), np.array([0.02, 0.01])
    >>> phi = np.array([[1.0, 1.0], [0.5, -1.0]])  # mode shapes at the two outputs
    >>> w, wn = 2 * np.pi * f[:, None], 2 * np.pi * fn
    >>> frf = phi @ (1 / (wn**2 - w**2 + 2j * zeta * wn * w)).T  # m/N, (2, 401)
    >>> stab = gearoma.plscf(f, frf, max_order=8)
    >>> stab.orders.tolist()
    [1, 2, 3, 4, 5, 6, 7, 8]
    >>> stab.freq_hz(4).round(3).tolist(), stab.labels()[4].tolist()
    ([100.0, 180.0], ['s', 's'])
    >>> stab.select().freq_hz.round(3).tolist()
    [100.0, 180.0]
    """

    orders: np.ndarray
    dt: float
    method: str
    _poles: tuple
    _shapes: tuple
    _participation: tuple
    _data: tuple = field(default=(), repr=False)  # ((freq_hz, frf (n_out, n_ref, n)), ...) groups
    _lsfd_conjugate: str = "real"
    _raw: Any = field(default=None, repr=False)  # the _core.Diagram (None after unpickling until it is needed)
    # How the core diagram was computed: (estimator, groups, keywords, truncation order). A pickle (a Dask task's
    # result, docs/distributed.md) carries this instead of the core's fits and recomputes them, bit for bit, when
    # they are first needed (labels, select, truncated): a result that is only read costs its receiver nothing.
    _recipe: Any = field(default=None, repr=False, compare=False)

    @property
    def _diagram(self):
        """The core diagram: kept, or recomputed from the recipe on first use after unpickling."""
        if self._raw is None:
            object.__setattr__(self, "_raw", core_diagram(self._recipe))
        return self._raw

    def __reduce__(self):
        if self._recipe is None:
            raise TypeError("Stabilization: only diagrams made by plscf, lsce or obma pickle")
        fields = (self.orders, self.dt, self.method, self._poles, self._shapes, self._participation, self._data)
        return (_unpickled, (*fields, self._lsfd_conjugate, self._recipe))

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

    def truncated(self, max_order: int) -> Stabilization:
        """The same diagram with only its orders ≤ `max_order` (the model order :func:`gearoma.obma` chose)."""
        max_order = integer(max_order, "max_order", minimum=int(self.orders.min()))
        k = int(np.sum(self.orders <= max_order))
        return Stabilization(
            self.orders[:k],
            self.dt,
            self.method,
            self._poles[:k],
            self._shapes[:k],
            self._participation[:k],
            self._data,
            self._lsfd_conjugate,
            self._diagram.truncated(max_order),
            None if self._recipe is None else (*self._recipe[:3], max_order),
        )

    def labels(
        self, *, tol_freq: float = 0.01, tol_damping: float = 0.05, tol_mac: float = 0.02, levels: int = 1
    ) -> list:
        """Stability letter of every pole of every order, against the nearest pole of each of the `levels`
        previous orders: "s" frequency, damping and vector stable; "v" frequency and vector; "d" frequency and
        damping; "f" frequency only; "o" none (and every pole of the first `levels` orders).

        tol_freq, tol_damping: relative changes (0.01 = 1 %); tol_mac: 1 − MAC of the shapes (participation
        vectors for LSCE), over the outputs whose data reach the pole's frequency. Returns a list with one array of
        letters per order.
        """
        flat = _core.stability_labels(self._diagram, **_tolerances(tol_freq, tol_damping, tol_mac, levels))
        letters = flat.view("S1").astype("<U1")
        return np.split(letters, np.cumsum([p.size for p in self._poles])[:-1])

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
        uncertainty: bool = True,
        refine: bool = False,
        noise_lags: int | None = None,
    ) -> ModalResult:
        """Modes from the diagram.

        Automatic (``freqs=None``): the stable poles ("s", see `labels`) of all orders are clustered by frequency (a
        pole joins the latest of the last three clusters whose running median frequency is within `tol_freq` and whose
        last member's shape has MAC ≥ 1 − 5·`tol_mac`, else starts a new one; clusters within `tol_freq` of each other
        that share no model order are then merged, as fragments of one mode whose shape estimate drifts with the order),
        each cluster keeps one pole per order (the nearest to its median), and clusters present in at least
        `min_fraction` of the orders (and in 3) are modes. Manual (``freqs=[...]`` in Hz): for each frequency, the
        stable poles within `pick_tol` (relative) of it, one per order; if there are none, the poles of any label.

        Frequency and damping are the cluster medians, `spread` their standard deviations over the cluster; with
        `uncertainty`, `freq_std` and `damping_std` are the noise standard deviations of the cluster: the median over
        up to 5 members spread over its model orders, with the noise from the fitted order of least output error
        (docs/algorithms.md §3.6); `noise_lags` (optional) is the lag beyond which the lines'
        noise is uncorrelated (:func:`gearoma.obma`). Shapes come from an LSFD on the stored data (with residuals).

        With `refine`, the selected poles are refined by nonlinear least squares on the LSFD model of the stored data
        (:func:`refine_poles`, docs/algorithms.md §3.3): frequency, damping, `freq_std` and `damping_std` are then the
        refined model's, and the shapes its residues. Where that joint fit is rejected (a pole leaves: a spurious
        pole of the selection has nothing to fit), the modes are refined band by band (groups of modes within two
        half-power half-widths of each other, each on its own lines after the other modes' LSFD terms are
        subtracted), and a band is kept only where a fit on a narrower band agrees; the modes of the other bands
        keep the pLSCF result. `refined` says which modes were refined.
        """
        if not (0 < real_scalar(min_fraction, "min_fraction") <= 1):
            raise ValueError(f"min_fraction: must be in (0, 1], got {min_fraction}")
        if freqs is not None:
            freqs = real_array(freqs, "freqs")
        lags = noise_max_lag(noise_lags)
        sel = _core.select_modes(
            self._diagram,
            **_tolerances(tol_freq, tol_damping, tol_mac, levels),
            min_fraction=float(min_fraction),
            pick_tol=real_scalar(pick_tol, "pick_tol"),
            freqs=freqs,
            uncertainty=bool(uncertainty),
            noise_half_width=NOISE_HALF_WIDTH,
            noise_max_lag=lags,
        )
        modes = self._result(sel)
        return self._refined(modes, noise_lags) if flag(refine, "refine") and len(modes) else modes

    def _refined(self, modes: ModalResult, noise_lags: int | None = None) -> ModalResult:
        """`modes` with poles, σ and shapes from :func:`refine_poles` on the stored data; where that joint fit is
        rejected, from the band-by-band refinement (docs/algorithms.md §3.3) for the bands it accepts; ``refined``
        says which modes were refined."""
        if not self._data:
            return modes
        conj = self._lsfd_conjugate
        try:
            fit = refine_poles(self._data, modes.poles, conjugate=conj, noise_lags=noise_lags)
        except ValueError:  # too many modes for the data's lines together: band by band
            fit = None
        if fit is not None and fit.converged:
            lam, fstd, zstd, done = fit.poles, fit.freq_std, fit.damping_std, np.ones(len(modes), bool)
        else:
            bands = _refine_in_bands(self._data, modes.poles, conjugate=conj, noise_lags=noise_lags)
            done = np.asarray(bands.refined, bool)
            if not done.any():
                return replace(modes, refined=done)
            lam = np.asarray(bands.poles)
            fstd = np.where(done, bands.freq_std, modes.freq_std)
            zstd = np.where(done, bands.damping_std, modes.damping_std)
        shapes = self._lsfd_shapes(lam)
        return replace(
            modes,
            freq_hz=np.where(done, np.abs(lam) / (2 * np.pi), modes.freq_hz),
            damping=np.where(done, -lam.real / np.abs(lam), modes.damping),
            freq_std=fstd,
            damping_std=zstd,
            shapes=modes.shapes if shapes is None else shapes,
            refined=done,
        )

    def _result(self, sel) -> ModalResult:
        reps = [tuple(r) for r in sel.representative]
        ni = self._participation[0].shape[0] if self._participation else 0
        part = np.array([self._participation[k][:, i] for k, i in reps]).T if reps else np.zeros((ni, 0), complex)
        wn = 2 * np.pi * sel.freq_hz
        poles = -sel.damping * wn + 1j * wn * np.sqrt(np.clip(1 - sel.damping**2, 0, None))
        shapes = self._lsfd_shapes(poles) if reps else np.zeros((0, 0), complex)
        if shapes is None:
            shapes = np.array([self._vectors(k)[:, i] for k, i in reps]).T
        nan = np.full(sel.freq_hz.size, np.nan)
        return ModalResult(
            sel.freq_hz,
            sel.damping,
            sel.spread_freq_hz,
            sel.spread_damping,
            sel.cluster_size.astype(int),
            shapes,
            part,
            sel.freq_std,
            sel.damping_std,
            nan,
            nan.copy(),
        )

    def _vectors(self, k: int) -> np.ndarray:
        s = self._shapes[k]
        return s if s.shape[0] > 0 else self._participation[k]

    def _lsfd_shapes(self, poles):
        if not self._data:
            return None
        parts = []
        for f, h in self._data:
            if self._lsfd_conjugate == "independent" and f.size < 2 * len(poles) + 2:
                # Too few lines in this group (an order function that barely reaches the band) for its own LSFD:
                # its rows of the shapes are unknown, not zero.
                parts.append(np.full((h.shape[0], len(poles)), np.nan + 0j))
                continue
            try:
                fit = lsfd(f, h, poles, residuals=True, conjugate=self._lsfd_conjugate)
            except ValueError as exc:
                if not str(exc).startswith("freq_hz: the lines") or len(self._data) == 1:
                    raise
                # A group whose lines cannot tell the poles apart (a short stretch far from them): as above.
                parts.append(np.full((h.shape[0], len(poles)), np.nan + 0j))
                continue
            parts.append(fit.shapes if self._lsfd_conjugate == "real" else unit_max(fit.residues[:, 0, :]))
        return unit_max(np.vstack(parts))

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
        self,
        ax=None,
        *,
        tol_freq: float = 0.01,
        tol_damping: float = 0.05,
        tol_mac: float = 0.02,
        levels: int = 1,
        unit: str = "",
    ):
        """Classic stabilization diagram: model order vs pole frequency, one marker per stability label, over the
        CMIF (one grid) or the summed |data| (several grids) in the data's `unit`; the legend, outside the axes,
        says what each marker means with the tolerances used. Returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(10, 5), constrained_layout=True)
        labels = self.labels(tol_freq=tol_freq, tol_damping=tol_damping, tol_mac=tol_mac, levels=levels)
        f, d, v = f"{100 * tol_freq:g} %", f"{100 * tol_damping:g} %", f"{100 * tol_mac:g} %"
        style = {
            "o": ("o", "0.65", "new or unstable"),
            "f": ("x", "tab:orange", f"frequency stable (Δf ≤ {f})"),
            "d": ("d", "tab:blue", f"frequency and damping (Δζ ≤ {d})"),
            "v": ("^", "tab:purple", f"frequency and shape (1 − MAC ≤ {v})"),
            "s": ("s", "tab:green", "stable in all three"),
        }
        ind = self.indicator()
        if ind is not None:
            ax2 = ax.twinx()
            ax2.semilogy(ind[0], ind[1], color="k", lw=0.8, alpha=0.6)
            what = "CMIF" if len(self._data) == 1 else "Σ |data|"
            ax2.set_ylabel(f"{what} [{unit}]" if unit else f"{what} [data unit]")
            ax.set_zorder(ax2.get_zorder() + 1)
            ax.patch.set_visible(False)
        for letter, (mk, col, name) in style.items():
            empty = [np.empty(0)]
            xs = np.concatenate(
                [np.abs(p[lab == letter]) / (2 * np.pi) for p, lab in zip(self._poles, labels)] or empty
            )
            ys = np.concatenate([np.full(np.sum(lab == letter), n) for n, lab in zip(self.orders, labels)] or empty)
            ax.plot(xs, ys, mk, ms=4, mfc="none" if letter != "s" else col, color=col, ls="none", label=name)
        ax.set_xlabel("pole frequency |λ|/2π [Hz]")
        ax.set_ylabel("model order n [–]")
        ax.legend(
            loc="upper left",
            bbox_to_anchor=(1.08, 1.0),
            fontsize=8,
            title=f"against order n − 1{'' if levels == 1 else f' … n − {levels}'}",
            title_fontsize=8,
        )
        return ax


def core_diagram(recipe):
    """The core diagram of a recipe (estimator, groups, keywords, truncation order) of :func:`diagram_of`."""
    estimator, groups, kwargs, top = recipe
    if estimator == "plscf":
        raw = _core.plscf([_core.FrfGroup(*g) for g in groups], **kwargs)
    else:
        raw = _core.lsce(*groups[0], **kwargs)
    return raw if top is None else raw.truncated(top)


def _unpickled(orders, dt, method, poles, shapes, participation, data, conjugate, recipe) -> Stabilization:
    return Stabilization(orders, dt, method, poles, shapes, participation, data, conjugate, None, recipe)


def diagram_of(recipe, method: str, data=(), conjugate: str = "real") -> Stabilization:
    """The :class:`Stabilization` of the core diagram that `recipe` (see :func:`core_diagram`) computes; the recipe
    stays with it, which makes it picklable."""
    raw = core_diagram(recipe)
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
        raw,
        recipe,
    )
