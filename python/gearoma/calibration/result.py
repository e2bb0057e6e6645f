"""The result of :func:`gearoma.calibrate` (docs/calibration.md §4–5): factors and their uncertainty, the modes
before and after per load, the calibrated bench, a figure, and JSON."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["Calibration", "Direction", "LoadFit"]

_FORMAT = "gearoma.calibration/1"
_PRESETS = {"table5": "table5.json"}


@dataclass(frozen=True)
class LoadFit:
    """One load of a calibration: the targets (Hz, NaN not observed), the paired model frequencies before (factors
    1; NaN if the nominal model could not be paired) and after, the unused model multiplets in the band after (Hz),
    and the band.

    Examples
    --------
    The paper bench at 200 N·m with the test ring's bearing 20 % stiffer than nominal: its four translational
    multiplets between 700 and 1000 Hz are the targets, and one factor on the ring bearing's two radial stiffnesses
    is fitted to them (a 0.5 % frequency uncertainty assumed):

    >>> import numpy as np
    >>> import gearoma
    >>> bench = gearoma.Bench.paper(200.0)
    >>> group = {"ring bearing": ["T.ring.k_x", "T.ring.k_y"]}  # N/m
    >>> k = bench.params()
    >>> stiffer = bench.with_params({n: 1.2 * k[n] for n in group["ring bearing"]})
    >>> f = np.unique(stiffer.modes().freq_hz.round(6))
    >>> targets = {200.0: f[(f > 700) & (f < 1000)]}  # Hz
    >>> cal = gearoma.calibrate(targets, group, sigma=0.005, progress=False)
    >>> fit = cal.fits[0]
    >>> fit.load, fit.within(0.01)  # N·m, targets within 1 % after the fit
    (200.0, 4)
    >>> (100 * fit.error("before")).round(1).tolist()  # %, the nominal model
    [-0.0, -4.6, -0.8, -3.3]
    """

    load: float
    target_hz: tuple[float, ...]
    before_hz: tuple[float, ...]
    after_hz: tuple[float, ...]
    unused_hz: tuple[float, ...]
    band: tuple[float, float]

    def error(self, which: str = "after") -> np.ndarray:
        """(model − target)/target per target (NaN where unobserved), as a ratio."""
        model = np.array(self.after_hz if which == "after" else self.before_hz, dtype=float)
        t = np.array(self.target_hz, dtype=float)
        return model / t - 1.0

    def within(self, tol: float = 0.03) -> int:
        """Number of observed targets whose paired model frequency lies within `tol` (ratio)."""
        e = self.error()
        return int(np.sum(np.abs(e[~np.isnan(e)]) <= tol))


@dataclass(frozen=True)
class Direction:
    """A direction of the ln factors: its singular value s (1/ln units), the standard deviation 1/s of the
    combination Σ w_g ln s_g (ln units; inf if the data say nothing about it) and the weights w_g.

    Examples
    --------
    The paper bench at 200 N·m with the test ring's bearing 20 % stiffer than nominal: its four translational
    multiplets between 700 and 1000 Hz are the targets, and one factor on the ring bearing's two radial stiffnesses
    is fitted to them (a 0.5 % frequency uncertainty assumed):

    >>> import numpy as np
    >>> import gearoma
    >>> bench = gearoma.Bench.paper(200.0)
    >>> group = {"ring bearing": ["T.ring.k_x", "T.ring.k_y"]}  # N/m
    >>> k = bench.params()
    >>> stiffer = bench.with_params({n: 1.2 * k[n] for n in group["ring bearing"]})
    >>> f = np.unique(stiffer.modes().freq_hz.round(6))
    >>> targets = {200.0: f[(f > 700) & (f < 1000)]}  # Hz
    >>> cal = gearoma.calibrate(targets, group, sigma=0.005, progress=False)
    >>> best = cal.directions[0]
    >>> best.weights, bool(best.std == 1 / best.singular_value)
    ({'ring bearing': 1.0}, True)
    """

    singular_value: float
    std: float
    weights: dict


@dataclass(frozen=True, eq=False)
class Calibration:
    """Factors of the parameter groups fitted to identified modes, with their uncertainty.

    Attributes
    ----------
    groups : dict
        ``{group: [parameter names]}``; each group's parameters are scaled by one factor.
    factors : dict
        ``{group: factor}`` (dimensionless; 1 = the nominal bench).
    std : dict
        ``{group: standard deviation of the factor}`` (linearised: factor × σ of ln factor).
    std_log : dict
        ``{group: σ of ln factor}``.
    covariance : ndarray, shape (n_groups, n_groups)
        Posterior covariance of the ln factors (docs/calibration.md §4).
    singular_values : ndarray
        Of the information square root [J/σ; √P], descending (1/ln units).
    directions : tuple of Direction
        The corresponding directions, best determined first.
    fits : tuple of LoadFit
        Per load: targets, model before and after.
    sigma : float
        Relative frequency uncertainty used for the covariance; ``sigma_estimated`` tells if it came from the
        residuals.
    options : dict
        How it was made: pairing, family, method, bounds, prior, n_starts, seed, bench options, the cost, the
        stopping reason, evaluations, and a free-text ``provenance``.

    Examples
    --------
    The paper bench at 200 N·m with the test ring's bearing 20 % stiffer than nominal: its four translational
    multiplets between 700 and 1000 Hz are the targets, and one factor on the ring bearing's two radial stiffnesses
    is fitted to them (a 0.5 % frequency uncertainty assumed):

    >>> import numpy as np
    >>> import gearoma
    >>> bench = gearoma.Bench.paper(200.0)
    >>> group = {"ring bearing": ["T.ring.k_x", "T.ring.k_y"]}  # N/m
    >>> k = bench.params()
    >>> stiffer = bench.with_params({n: 1.2 * k[n] for n in group["ring bearing"]})
    >>> f = np.unique(stiffer.modes().freq_hz.round(6))
    >>> targets = {200.0: f[(f > 700) & (f < 1000)]}  # Hz
    >>> cal = gearoma.calibrate(targets, group, sigma=0.005, progress=False)
    >>> round(cal.factors["ring bearing"], 4), cal.loads
    (1.2, (200.0,))
    >>> calibrated = cal.bench(200.0)  # Bench.paper(200) with the factor applied
    >>> bool(np.allclose(calibrated.modes().freq_hz, stiffer.modes().freq_hz))
    True
    >>> gearoma.Calibration.from_json(cal.to_json()).factors == cal.factors  # a lossless round trip
    True
    """

    groups: dict
    factors: dict
    std: dict
    std_log: dict
    covariance: np.ndarray
    singular_values: np.ndarray
    directions: tuple
    fits: tuple
    sigma: float
    sigma_estimated: bool
    options: dict = field(default_factory=dict)
    damping_law: tuple | None = None

    # --- derived -------------------------------------------------------------------------------------------------
    @property
    def loads(self) -> tuple[float, ...]:
        """The loads of the fits, N·m."""
        return tuple(f.load for f in self.fits)

    @property
    def condition_number(self) -> float:
        """s_max / s_min of the information square root (inf if a direction is undetermined)."""
        s = self.singular_values
        return float(s[0] / s[-1]) if s.size and s[-1] > 0 else math.inf

    def poorly_determined(self, threshold: float = 0.1) -> tuple[Direction, ...]:
        """Directions whose combination of ln factors is known worse than ±`threshold` (1σ, ln units)."""
        return tuple(d for d in self.directions if not d.std <= threshold)

    def __repr__(self) -> str:
        f = ", ".join(f"{g} ×{v:.3g}" for g, v in self.factors.items())
        within = ", ".join(f"{fit.load:g}: {fit.within()}/{int(np.sum(~np.isnan(fit.target_hz)))}" for fit in self.fits)
        return f"Calibration({f}; within 3 % per load N·m {within})"

    # --- the calibrated model ------------------------------------------------------------------------------------
    def overrides(self, load: float, **paper_options) -> dict:
        """The scaled parameter values at `load` [N·m] (nominal values of ``bench(load)`` times the factors)."""
        base = self._base(load, **paper_options).params()
        return {p: base[p] * self.factors[g] for g, names in self.groups.items() for p in names}

    def _base(self, load: float, **paper_options):
        from ..model import Bench

        if self.options.get("bench", "Bench.paper") != "Bench.paper":
            raise ValueError(
                f"bench: this calibration was made on {self.options['bench']}; only Bench.paper "
                "calibrations can rebuild their bench"
            )
        return Bench.paper(load, **{**self.options.get("bench_options", {}), **paper_options})

    def bench(self, load: float, **paper_options):
        """The calibrated :class:`~gearoma.Bench` at `load` [N·m]: ``Bench.paper(load, **bench options)`` with the
        groups scaled (and the fitted damping law as modal damping, if damping was fitted)."""
        bench = self._base(load, **paper_options)
        bench = bench.with_params(self.overrides(load, **paper_options))
        if self.damping_law is not None:
            from ..model import DampingLaw

            bench = bench.with_damping(DampingLaw(*self.damping_law), load=load)
        return bench

    # --- presentation --------------------------------------------------------------------------------------------
    def table(self) -> str:
        """Per load and target: target, model before and after (Hz), and the errors (model − target)/target %."""
        head = ("load N·m", "mode", "target Hz", "before Hz", "after Hz", "before %", "after %")
        rows = []
        for fit in self.fits:
            eb, ea = fit.error("before"), fit.error("after")
            for k, t in enumerate(fit.target_hz):
                fmt = lambda v, spec: "–" if v is None or math.isnan(v) else format(v, spec)  # noqa: E731
                rows.append(
                    (
                        f"{fit.load:g}",
                        str(k + 1),
                        fmt(t, ".1f"),
                        fmt(fit.before_hz[k], ".1f"),
                        fmt(fit.after_hz[k], ".1f"),
                        fmt(100 * eb[k], "+.2f"),
                        fmt(100 * ea[k], "+.2f"),
                    )
                )
            unused = ", ".join(f"{u:.1f}" for u in fit.unused_hz) or "none"
            rows.append((f"{fit.load:g}", "", f"{fit.within()} within 3 %", "", "", "", f"unused: {unused}"))
        widths = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head))]
        fmt_row = lambda r: "  ".join(c.rjust(w) for c, w in zip(r, widths))  # noqa: E731
        lines = [fmt_row(head), "-" * len(fmt_row(head)), *map(fmt_row, rows), "", "factors:"]
        for g, v in self.factors.items():
            lines.append(f"  {g:24s} ×{v:.4g} ± {self.std[g]:.2g}")
        return "\n".join(lines)

    def changes(self) -> list[tuple[int, float, float]]:
        """(mode, model change %, target change %) from the lowest to the highest load, per mode observed at both."""
        first, last = self.fits[0], self.fits[-1]
        out = []
        for k in range(min(len(first.target_hz), len(last.target_hz))):
            t0, t1 = first.target_hz[k], last.target_hz[k]
            if math.isnan(t0) or math.isnan(t1):
                continue
            out.append((k + 1, 100 * (last.after_hz[k] / first.after_hz[k] - 1), 100 * (t1 / t0 - 1)))
        return out

    def plot(self, ax=None):
        """Frequency error of every paired mode against its target, before (hollow) and after (filled), one colour
        per load, with the ±3 % band; returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 3.5), constrained_layout=True)
        for i, fit in enumerate(self.fits):
            t = np.array(fit.target_hz, dtype=float)
            colour = f"C{i}"
            ax.scatter(t, 100 * fit.error("before"), facecolors="none", edgecolors=colour, s=25)
            ax.scatter(t, 100 * fit.error("after"), color=colour, s=25, label=f"{fit.load:g} N·m")
        ax.axhspan(-3, 3, color="0.9", zorder=0)
        ax.axhline(0, color="0.5", lw=0.8)
        ax.set_yscale("symlog", linthresh=3)
        ax.set(xlabel="target frequency [Hz]", ylabel="(model − target)/target [%]")
        ax.set_title("calibration: before (o hollow) and after (● filled); grey ±3 %", fontsize=9)
        ax.legend(fontsize=8)
        return ax

    # --- JSON ----------------------------------------------------------------------------------------------------
    def to_json(self, path=None) -> str:
        """The calibration as JSON (written to `path` if given); :meth:`from_json` reads it back."""
        nan = lambda v: None if isinstance(v, float) and math.isnan(v) else v  # noqa: E731
        inf = lambda v: "inf" if isinstance(v, float) and math.isinf(v) else nan(v)  # noqa: E731
        d = {
            "format": _FORMAT,
            "groups": self.groups,
            "factors": self.factors,
            "std": {g: inf(v) for g, v in self.std.items()},
            "std_log": {g: inf(v) for g, v in self.std_log.items()},
            "covariance": [[inf(float(v)) for v in row] for row in self.covariance],
            "singular_values": [float(v) for v in self.singular_values],
            "directions": [
                {"singular_value": d.singular_value, "std": inf(d.std), "weights": d.weights} for d in self.directions
            ],
            "fits": [
                {k: ([nan(float(x)) for x in v] if isinstance(v, tuple) else v) for k, v in asdict(f).items()}
                for f in self.fits
            ],
            "sigma": nan(self.sigma),
            "sigma_estimated": self.sigma_estimated,
            "damping_law": self.damping_law,
            "options": self.options,
        }
        text = json.dumps(d, indent=1)
        if path is not None:
            Path(path).write_text(text)
        return text

    @classmethod
    def from_json(cls, source) -> Calibration:
        """Read a calibration written by :meth:`to_json`: a JSON string or a path."""
        text = source
        if isinstance(source, Path) or (isinstance(source, str) and not source.lstrip().startswith("{")):
            text = Path(source).read_text()
        d = json.loads(text)
        if d.get("format") != _FORMAT:
            raise ValueError(f"source: not a gearoma calibration (format {d.get('format')!r}, expected {_FORMAT!r})")
        num = lambda v: math.nan if v is None else (math.inf if v == "inf" else float(v))  # noqa: E731
        tup = lambda v: tuple(num(x) for x in v)  # noqa: E731
        fits = tuple(
            LoadFit(
                load=float(f["load"]),
                target_hz=tup(f["target_hz"]),
                before_hz=tup(f["before_hz"]),
                after_hz=tup(f["after_hz"]),
                unused_hz=tup(f["unused_hz"]),
                band=tup(f["band"]),  # type: ignore[arg-type]
            )
            for f in d["fits"]
        )
        return cls(
            groups={g: list(v) for g, v in d["groups"].items()},
            factors={g: float(v) for g, v in d["factors"].items()},
            std={g: num(v) for g, v in d["std"].items()},
            std_log={g: num(v) for g, v in d["std_log"].items()},
            covariance=np.array([[num(v) for v in row] for row in d["covariance"]], dtype=float),
            singular_values=np.array(d["singular_values"], dtype=float),
            directions=tuple(
                Direction(x["singular_value"], num(x["std"]), dict(x["weights"])) for x in d["directions"]
            ),
            fits=fits,
            sigma=num(d["sigma"]),
            sigma_estimated=bool(d["sigma_estimated"]),
            options=dict(d["options"]),
            damping_law=None if d.get("damping_law") is None else tuple(d["damping_law"]),
        )

    @classmethod
    def load(cls, source) -> Calibration:
        """A calibration from a preset name (``"table5"``), a :class:`Calibration`, a path or a JSON string."""
        if isinstance(source, Calibration):
            return source
        if isinstance(source, str) and source in _PRESETS:
            from importlib.resources import files

            return cls.from_json(files("gearoma").joinpath("data", _PRESETS[source]).read_text())
        if isinstance(source, str) and not source.lstrip().startswith("{") and not Path(source).is_file():
            raise ValueError(f"calibration: {source!r} is neither a preset {list(_PRESETS)} nor a file")
        if isinstance(source, (str, Path)):
            return cls.from_json(source)
        raise TypeError(
            f"calibration: expected a preset name {list(_PRESETS)}, a Calibration or a path, "
            f"got {type(source).__name__}"
        )
