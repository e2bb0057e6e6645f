""":func:`calibrate`: fit log factors of parameter groups so that the bench's modes match identified ones
(docs/calibration.md). The eigen-solves, the analytic Jacobian and the trust-region iteration run in the Rust core
(``_core.Calibrator``), all loads of an evaluation in parallel; this module checks the inputs, runs the starts and
builds the :class:`~gearoma.Calibration`."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from tqdm import tqdm

from .. import _core
from .._validate import choice, flag, integer, optional, positive
from ..model import Bench
from ..sensitivity import parameter_groups
from . import inputs
from .result import Calibration, Direction, LoadFit

__all__ = ["calibrate"]

#: σ that weighs the frequency rows against a prior when `sigma` is not given (ln units).
_DEFAULT_WEIGHT = 0.01
#: Unbounded groups draw random starts within this factor of the start.
_START_SPREAD = 10.0


def _starts(n_starts: int, seed: int, theta0: list[float], lo: list[float], hi: list[float]) -> list[list[float]]:
    """Start 0 is `theta0`; the others are drawn (seeded) uniformly in ln factor inside the bounds, or within
    ×/÷ 10 of the start for an unbounded group, so that the same `seed` gives the same starts anywhere."""
    rng = np.random.default_rng(seed)
    starts = [list(theta0)]
    spread = math.log(_START_SPREAD)
    for _ in range(n_starts - 1):
        s = []
        for t, a, b in zip(theta0, lo, hi):
            low, high = max(a, t - spread), min(b, t + spread)
            margin = 1e-6 * (high - low)
            s.append(float(rng.uniform(low + margin, high - margin)))
        starts.append(s)
    return starts


def _shapes(t: inputs.LoadTarget, bench: Bench):
    if t.shapes is None:
        return None
    dofs = [bench.dof_index(d) for d in t.dofs]
    return dofs, [list(c.real) for c in t.shapes.T], [list(c.imag) for c in t.shapes.T]


def _damping_law(targets: list[inputs.LoadTarget]) -> tuple[float, float] | None:
    """ζ = ζ0 + ζ1·T by least squares over every observed damping ratio (None if no damping was given)."""
    loads, zeta = [], []
    for t in targets:
        if t.damping is not None:
            ok = ~np.isnan(t.damping)
            loads += [t.load] * int(ok.sum())
            zeta += list(t.damping[ok])
    if not zeta:
        return None
    if len(set(loads)) < 2:
        return float(np.mean(zeta)), 0.0
    slope, intercept = np.polyfit(loads, zeta, 1)
    return float(intercept), float(slope)


@dataclass(frozen=True)
class _Fit:
    """What the result takes from the best start's run, as NumPy: a cluster task returns it for its start."""

    start: int
    cost: float
    theta: np.ndarray
    status: str
    evaluations: int
    uncertainty: tuple[np.ndarray, np.ndarray, np.ndarray, float, bool]  # covariance, singular values, directions, σ
    after: list[tuple[np.ndarray, np.ndarray]]  # per load: paired model frequencies, unused ones in the band, Hz
    before: list[np.ndarray] | None  # per load: paired at the nominal factors (None: cannot be paired)


def _fit(start: int, run: _core.Calibrator, sigma: float | None) -> _Fit:
    u = run.uncertainty(sigma)
    try:
        before: list[np.ndarray] | None = [l.paired_hz for l in run.loads(np.zeros(len(run.theta)))]
    except ValueError:  # the nominal model cannot be paired (too few modes above the band)
        before = None
    return _Fit(
        start,
        run.cost,
        np.asarray(run.theta),
        run.status,
        run.evaluations,
        (u.covariance, u.singular_values, u.directions, float(u.sigma), bool(u.estimated)),
        [(l.paired_hz, l.unused_hz) for l in run.loads()],
        before,
    )


def _iterate(run: _core.Calibrator, bar, start: int, max_evaluations: int) -> None:
    """Advance `run` to convergence or its budget, 5 evaluations at a time (the bar counts them)."""
    done = run.evaluations
    while run.advance(5):
        bar.update(run.evaluations - done)
        done = run.evaluations
        bar.set_postfix(start=start, cost=f"{run.cost:.4g}")
    bar.update(max_evaluations - done)


def _start_task(spec) -> _Fit | ValueError:
    """One start of :func:`calibrate` on a worker: the fit, or the ValueError that refused its start."""
    benches, rest, common, theta, start, sigma = spec
    try:
        run = _core.Calibrator([b._core for b in benches], *rest, start=theta, **common)
    except ValueError as exc:
        return exc
    with tqdm(total=common["max_evaluations"], disable=True) as bar:
        _iterate(run, bar, start, common["max_evaluations"])
    return _fit(start, run, sigma)


def calibrate(
    targets,
    parameters,
    *,
    bench=Bench.paper,
    pairing: str = "order",
    band=None,
    bounds=None,
    prior=None,
    method: str = "trf",
    n_starts: int = 1,
    seed: int = 0,
    start=None,
    family: str = "all",
    sigma: float | None = None,
    max_evaluations: int = 200,
    progress: bool = True,
    client=None,
    **bench_options,
) -> Calibration:
    """Calibrate the bench: one log factor per group of parameters, fitted to identified natural frequencies.

    Least squares on ln f with the analytic Jacobian (docs/model.md §9.4) and trust-region steps, jointly over all
    loads (shared factors; the load enters through the physics the bench builds: Table 4, Hertzian bearings).

    Parameters
    ----------
    targets : dict or Study
        ``{load N·m: frequencies Hz}`` (NaN for a mode not observed), or ``{load: {"freq_hz": ..., "damping": ...,
        "shapes": (n_dofs, n_targets) complex, "dofs": [DOF labels]}}``, or a :class:`~gearoma.Study` (its
        identified modes). Damping ratios, if given, are fitted as ζ0 + ζ1·load (``Calibration.damping_law``).
    parameters : dict
        ``{group: [parameter names of Bench.params()]}``; each group is scaled by one factor.
    bench : callable
        ``bench(load, **bench_options)`` builds the nominal bench at a load (default :meth:`Bench.paper`).
    pairing : {"order", "nearest", "mac"}
        ``"order"``: the k-th target with the k-th model multiplet above the band's low edge, a complete spectrum
        (unused multiplets inside the band are penalised out of it); ``"nearest"``: the Hungarian assignment on
        ln f; ``"mac"``: on the MAC with the target shapes (docs/calibration.md §2).
    band : (low, high) or dict, optional
        Hz, for every load or ``{load: (low, high)}``; default (0.9 × the lowest, 1.1 × the highest target).
    bounds : (low, high) or dict, optional
        Factor bounds for every group or ``{group: (low, high)}``; each must hold 1 strictly. Only with ``"trf"``.
    prior : float or dict, optional
        Gaussian prior on the ln factors (Tikhonov): σ for every group around 1, or ``{group: σ}`` or
        ``{group: (mean factor, σ)}``.
    method : {"trf", "lm"}
        Bounded trust-region reflective, or unbounded Levenberg–Marquardt (docs/calibration.md §3).
    n_starts : int
        Starts: the first at `start`, the others drawn with `seed` (uniform in ln factor within the bounds, or
        within ×/÷ 10 for unbounded groups); the best fit is kept. Deterministic for a given seed.
    seed : int
        Seed of the random starts.
    start : dict, optional
        ``{group: factor}`` of the first start (default 1 for every group).
    family : {"all", "in_plane", "out_of_plane"}
        Which model modes take part in the pairing.
    sigma : float, optional
        Relative uncertainty of the target frequencies (e.g. 0.005); estimated from the residuals if None.
    max_evaluations : int
        Evaluation budget per start.
    progress : bool
        A tqdm progress bar over the evaluations (over the starts with `client`).
    client : dask.distributed.Client, optional
        Run each start as one task on the cluster (the ``gearoma[dask]`` extra; the benches travel as their
        parameters); the calibration is the same bit for bit (docs/distributed.md). A start that fails other than
        by being refused raises :class:`gearoma.distributed.TaskError` after all finished, naming the start.
    **bench_options
        Passed to `bench`, e.g. ``bearings="hertz"`` or parameter overrides.

    Returns
    -------
    Calibration

    Raises
    ------
    ValueError
        Unknown parameter names (with close matches), empty targets, non-positive frequencies, bounds excluding 1,
        an impossible pairing (fewer model multiplets than targets above the band's low edge), and the like.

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
    >>> round(cal.factors["ring bearing"], 4)
    1.2
    >>> cal
    Calibration(ring bearing ×1.2; within 3 % per load N·m 200: 4/4)
    >>> [round(v) for v in cal.fits[0].before_hz], [round(v) for v in cal.fits[0].after_hz]  # Hz
    ([718, 811, 900, 933], [718, 851, 907, 965])
    """
    pairing = choice(pairing, "pairing")
    family = choice(family, "family")
    method = choice(method, "method", option="calibration_method")
    n_starts = integer(n_starts, "n_starts", minimum=1, maximum=10_000)
    seed = integer(seed, "seed", minimum=0)
    max_evaluations = integer(max_evaluations, "max_evaluations", minimum=1, maximum=100_000)
    sigma = optional(positive, sigma, "sigma")
    progress = flag(progress, "progress")
    if not callable(bench):
        raise TypeError(f"bench: expected a callable bench(load, **options), got {type(bench).__name__}")
    loads = inputs.targets_of(targets)
    benches = [bench(t.load, **bench_options) for t in loads]
    if not all(isinstance(b, Bench) for b in benches):
        raise TypeError("bench: must return a gearoma.Bench")
    if not isinstance(parameters, dict) or not parameters:
        raise TypeError("parameters: expected a non-empty dict {group: [parameter names]}")
    groups = parameter_groups(parameters, tuple(benches[0].params()))
    names = list(groups)
    lo, hi = inputs.bounds_of(bounds, names)
    if method == "lm" and bounds is not None:
        raise ValueError("bounds: method 'lm' is unbounded; use method='trf' for bounds")
    theta0 = inputs.start_of(start, names, lo, hi)
    bands = inputs.bands(band, loads)
    common: dict[str, Any] = dict(
        pairing=pairing,
        family=family,
        sigma=sigma or _DEFAULT_WEIGHT,
        prior=inputs.prior_of(prior, names),
        method=method,
        lower=lo,
        upper=hi,
        max_evaluations=max_evaluations,
        ftol=1e-10,
        xtol=1e-10,
        gtol=1e-10,
    )
    rest = (
        [list(t.freq_hz) for t in loads],
        bands,
        [_shapes(t, b) for t, b in zip(loads, benches)],
        list(groups.values()),
    )
    starts = _starts(n_starts, seed, theta0, lo, hi)
    if client is None:
        best, failures = _local_starts(benches, rest, common, starts, sigma, progress)
    else:
        best, failures = _cluster_starts(benches, rest, common, starts, sigma, progress, client)
    covariance, singular_values, weights, sigma_used, estimated = best.uncertainty
    theta = best.theta
    std_log = np.sqrt(np.diag(covariance))
    before = best.before or [np.full(t.freq_hz.size, np.nan) for t in loads]
    fits = tuple(
        LoadFit(
            load=t.load,
            target_hz=tuple(float(x) for x in t.freq_hz),
            before_hz=tuple(float(x) for x in b),
            after_hz=tuple(float(x) for x in paired),
            unused_hz=tuple(float(x) for x in unused),
            band=bd,
        )
        for t, b, (paired, unused), bd in zip(loads, before, best.after, bands)
    )
    directions = tuple(
        Direction(float(s), (1.0 / s) if s > 0 else math.inf, {g: float(w) for g, w in zip(names, weights[:, i])})
        for i, s in enumerate(singular_values)
    )
    options = {
        "bench": "Bench.paper" if bench is Bench.paper else getattr(bench, "__qualname__", repr(bench)),
        "bench_options": bench_options,
        "pairing": pairing,
        "family": family,
        "method": method,
        "bounds": None if bounds is None else {g: (math.exp(a), math.exp(b)) for g, a, b in zip(names, lo, hi)},
        "prior": prior,
        "n_starts": n_starts,
        "seed": seed,
        "best_start": best.start,
        "failed_starts": failures,
        "cost": best.cost,
        "status": best.status,
        "evaluations": best.evaluations,
        "provenance": "",
    }
    return Calibration(
        groups=groups,
        factors={g: float(math.exp(t)) for g, t in zip(names, theta)},
        std={g: float(math.exp(t) * s) for g, t, s in zip(names, theta, std_log)},
        std_log={g: float(s) for g, s in zip(names, std_log)},
        covariance=covariance,
        singular_values=singular_values,
        directions=directions,
        fits=fits,
        sigma=sigma_used,
        sigma_estimated=estimated,
        options=options,
        damping_law=_damping_law(loads),
    )


def _local_starts(benches, rest, common, starts, sigma, progress) -> tuple[_Fit, list[str]]:
    """Every start here, one after the other (each evaluation's loads in parallel): the best fit (least cost, then
    first start) and the messages of the refused starts. A refused first start raises."""
    runs, failures = [], []
    n_eval = common["max_evaluations"]
    with tqdm(total=len(starts) * n_eval, desc="calibrate", disable=not progress, leave=False) as bar:
        for i, start_theta in enumerate(starts):
            try:
                run = _core.Calibrator([b._core for b in benches], *rest, start=start_theta, **common)
            except ValueError as exc:
                if i == 0:
                    raise
                failures.append(str(exc))
                bar.update(n_eval)
                continue
            _iterate(run, bar, i, n_eval)
            runs.append((run.cost, i, run))
    _, best_start, best = min(runs, key=lambda r: (r[0], r[1]))
    return _fit(best_start, best, sigma), failures


def _cluster_starts(benches, rest, common, starts, sigma, progress, client) -> tuple[_Fit, list[str]]:
    """Every start as one task on the Dask cluster (the benches travel as their parameters): as
    :func:`_local_starts`, bit for bit; a task that fails otherwise raises TaskError after all finished."""
    from .. import distributed

    distributed.check_client(client)
    specs = [(benches, rest, common, theta, i, sigma) for i, theta in enumerate(starts)]
    labels = [f"start {i}" for i in range(len(starts))]
    done, failed = distributed.map_tasks(_start_task, specs, labels, client=client, desc="calibrate", progress=progress)
    results = distributed.results_or_raise("calibrate", done, failed)
    if isinstance(results[0], ValueError):
        raise results[0]
    fits = [r for r in results if isinstance(r, _Fit)]
    best = min(fits, key=lambda f: (f.cost, f.start))
    return best, [str(r) for r in results if isinstance(r, ValueError)]
