"""The seed paper's study end to end: run-ups at several loads → analysis → comparison with the model.

``paper_study()`` is what ``python -m gearoma paper`` and ``make demo`` run. Per load it simulates the 0 → 1000 rpm
run-up of the bench (all loads in parallel), turns it into a recording (``run.to_recording()``) and analyses that
with :func:`gearoma.analyze`, the chain a measurement goes through, given the orders the model predicts
(:meth:`StudyConfig.analysis_for`): shaft angle from the simulated tacho, spectrogram and rpm–order map, the orders
that carry the response, their order functions, OBMA with automatic selection. It then compares the identified modes
with the model's own (eigen-analysis at mean stiffness, Rayleigh damping).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from .._validate import flag, real_scalar
from ..analysis import AnalysedOrder, Analysis, FrameOrderFunction, analyze
from ..model import Bench, Modes
from ..sim import RunUp, _simulate, simulate_many
from . import seed, tables
from .config import StudyConfig
from .matching import ModeMatch, match_modes

__all__ = ["LoadStudy", "Study", "paper_study"]


@dataclass(frozen=True, eq=False)
class LoadStudy:
    """Everything computed at one load: the bench, its model modes, the simulated run-up, its analysis and the
    comparison of the identified modes with the model's (the analysis' results are also properties here).

    Examples
    --------
    A short study (one load, a 3 s run-up at 20 kHz instead of the seed's 10 s at 40 kHz, to keep the example fast):

    >>> import gearoma
    >>> short = dict(duration=3.0, fs=20_000.0, map_revs=8.0, progress=False)
    >>> study = gearoma.paper_study([200.0], **short)
    >>> result = study.results[0]
    >>> result.load, result.bench.n_dof, result.runup.duration  # N·m, DOF, s
    (200.0, 72, 3.0)
    >>> [p.label for p in result.orders][:3]  # what the chain analysed
    ['38.321 (3×GMF−c)', '38.519 (3×GMF)', '51.358 (4×GMF)']
    >>> [round(f) for f in result.identified.freq_hz]  # Hz
    [229, 718, 810, 893, 928]
    >>> [(round(m.model_freq_hz), m.status) for m in result.required]
    [(718, 'identified'), (811, 'identified'), (900, 'identified'), (933, 'identified')]
    """

    load: float
    bench: Bench
    modes: Modes  # the model's modes at mean stiffness
    runup: RunUp
    analysis: Analysis
    matches: tuple[ModeMatch, ...]

    @property
    def angle(self):
        """The shaft angle from the simulated tacho (:class:`~gearoma.ShaftAngle`)."""
        return self.analysis.angle

    @property
    def spectrogram(self):
        """:class:`~gearoma.Spectrogram` of the sensors; unpacks as (f Hz, t s, S (n_sensors, n_f, n_t) (m/s²)²)."""
        return self.analysis.spectrogram

    @property
    def order_map(self):
        """The rpm–order map of the sensors (:class:`~gearoma.OrderMap`; orders, rev/min, m/s² peak)."""
        return self.analysis.order_map

    @property
    def orders(self) -> tuple[AnalysedOrder, ...]:
        """The analysed orders (cycles per input-shaft revolution), with their source and level (dB)."""
        return self.analysis.orders

    @property
    def order_functions(self):
        """One :class:`~gearoma.OrderFunction` per analysed order, every sensor (m/s² peak, complex)."""
        return self.analysis.order_functions

    @property
    def obma_inputs(self) -> tuple[FrameOrderFunction, ...]:
        """What OBMA fitted: one :class:`~gearoma.analysis.FrameOrderFunction` per order that entered the fit."""
        return self.analysis.obma_inputs

    @property
    def stabilization(self):
        """The OBMA stabilization diagram (:class:`~gearoma.Stabilization`; poles in rad/s)."""
        return self.analysis.stabilization

    @property
    def identified(self):
        """The identified modes (:class:`~gearoma.ModalResult`)."""
        return self.analysis.modes

    @property
    def required(self) -> tuple[ModeMatch, ...]:
        """Modes the closed loop must identify (see :func:`paper_study`)."""
        return tuple(m for m in self.matches if m.required)

    @property
    def rpm_from_tacho(self) -> tuple[np.ndarray, np.ndarray]:
        """(t s, rpm) on the tacho's span, from the spline angle model."""
        t0, t1 = self.angle.span
        t = np.linspace(t0, t1, 500)
        return t, self.angle.rpm(t)


@dataclass(frozen=True, eq=False)
class Study:
    """The result of :func:`paper_study`: per-load results, the settings and wall times (``timings``, s).

    Examples
    --------
    A short study (one load, a 3 s run-up at 20 kHz instead of the seed's 10 s at 40 kHz, to keep the example fast):

    >>> import gearoma
    >>> short = dict(duration=3.0, fs=20_000.0, map_revs=8.0, progress=False)
    >>> study = gearoma.paper_study([200.0], **short)
    >>> study
    Study(loads [200.0] N·m, 4/4 required modes identified)
    >>> study.loads, study.config.duration
    ((200.0,), 3.0)
    >>> print(study.table().splitlines()[0])  # the seed's Table 5 layout, one row per model multiplet
    mode                    class  200 N·m model Hz  ident. Hz  error %  damping %  model damping %
    >>> print(study.table().splitlines()[6])  # doctest: +ELLIPSIS
       5         translational ×2             811.5      810.0    -0.19 ...
    """

    config: StudyConfig
    results: tuple[LoadStudy, ...]
    timings: dict = field(default_factory=dict)

    STATUS_HEADER = tables.STATUS_HEADER
    CSV_HEADER = tables.CSV_HEADER

    @property
    def loads(self) -> tuple[float, ...]:
        """The loads of the results, N·m."""
        return tuple(r.load for r in self.results)

    def table_header(self) -> list[str]:
        return tables.table_header(self)

    def table_rows(self) -> list[list[str]]:
        """Rows of :meth:`table` (see :func:`gearoma.study.tables.table_rows`)."""
        return tables.table_rows(self)

    def table(self) -> str:
        """The seed's Table 5 layout for our data, as printable text (see :func:`gearoma.study.tables.table`)."""
        return tables.table(self)

    def status_rows(self) -> list[list[str]]:
        """Per load and model mode (columns :attr:`STATUS_HEADER`): whether the closed loop requires it and why
        not, the crossing orders, the predicted share, level and sweep rate, overlapping neighbours, the result."""
        return tables.status_rows(self)

    def paper_table(self) -> str:
        """The seed's published Table 5 beside our model (see :func:`gearoma.study.tables.paper_table`)."""
        return tables.paper_table(self)

    def to_csv(self, path) -> Path:
        """Write one row per load and model mode (columns :attr:`CSV_HEADER`; frequencies Hz, damping and errors
        as ratios, NaN where a mode is not identified) to `path`; returns the path."""
        return tables.write_csv(self, path)

    def plot(self, axes=None):
        """Frequency, frequency error and damping of the identified modes vs load, with the model's values and the
        seed's Table 5 mean damping (the seed's Fig. 14); returns the three axes."""
        from .report import plot_load_trends

        return plot_load_trends(self, axes)

    def tracks(self, *, tol_freq: float = 0.15):
        """The identified modes followed across the loads, paired by MAC and frequency (Hungarian): one
        :class:`~gearoma.study.tracks.Track` per mode with frequency [Hz] and damping vs load and their noise σ
        (see :func:`gearoma.study.tracks.tracks`)."""
        from .tracks import tracks

        return tracks(self, tol_freq=tol_freq)

    def closed_loop(self):
        """Every model mode in the band at every load, whether the closed loop requires it (crossed by an analysed
        order, seen by a sensor, swept slowly enough) or why not, and the identified mode paired with it: one
        :class:`~gearoma.study.ClosedLoopRow` per (load, mode) with frequencies in Hz, damping and errors as ratios
        and noise σ (see :func:`gearoma.study.closed_loop.closed_loop`).

        Examples
        --------
        >>> import gearoma
        >>> study = gearoma.paper_study([400.0], progress=False)  # doctest: +SKIP
        >>> [(round(r.model_freq_hz), r.required) for r in study.closed_loop()]  # doctest: +SKIP
        """
        from .closed_loop import closed_loop

        return closed_loop(self)

    def closed_loop_summary(self) -> dict:
        """Per load (N·m): (required modes identified within ``freq_tol`` and ``damping_tol``, required modes)."""
        from .closed_loop import closed_loop_summary

        return closed_loop_summary(self)

    def plot_tracks(self, axes=None):
        """The seed's Fig. 14 from :meth:`tracks`: tracked frequency, its change with load and damping, ±2σ, with
        the seed's Table 5 (Num and Exp) overlaid; returns the three axes."""
        from .tracks import plot_tracks

        return plot_tracks(self, axes)

    def report(self, out_dir) -> Path:
        """Write ``report.md`` and ``report.html`` with the figures (PNG) and tables, and the table as
        ``modes.csv`` (:meth:`to_csv`), into `out_dir`; returns the Markdown path."""
        from .report import write_report

        return write_report(self, out_dir)

    def summary(self) -> str:
        """A few lines per load: the required modes and their result, the other identified modes."""
        cfg = self.config
        lines = [
            repr(self),
            f"(tolerances {100 * cfg.freq_tol:g} % in frequency, {100 * cfg.damping_tol:g} % in damping; "
            f"wall time {self.timings.get('total_s', math.nan):.1f} s)",
        ]
        for r in self.results:
            lines.append(f"{r.load:g} N·m: analysed orders {', '.join(p.label for p in r.orders)}")
            for m in r.matches:
                if not (m.required or m.identified):
                    continue
                res = (
                    (
                        f"{m.identified_freq_hz:8.1f} Hz ({100 * m.freq_error:+.2f} %), "
                        f"ζ {100 * m.identified_damping:5.2f} % "
                        f"({100 * m.damping_error:+.1f} % re {100 * m.model_damping:.2f} %)"
                    )
                    if m.identified
                    else "not found"
                )
                lines.append(f"   model {m.model_freq_hz:7.1f} Hz {m.kind:>16s}: {res}  [{m.status}]")
        return "\n".join(lines)

    def __repr__(self) -> str:
        cfg = self.config
        req = sum(len(r.required) for r in self.results)
        ok = sum(
            1
            for r in self.results
            for m in r.required
            if m.identified and abs(m.freq_error) <= cfg.freq_tol and abs(m.damping_error) <= cfg.damping_tol
        )
        return f"Study(loads {list(self.loads)} N·m, {ok}/{req} required modes identified)"


def paper_study(
    loads: Sequence[float] = seed.LOADS,
    *,
    duration: float = 10.0,
    fs: float = 40_000.0,
    orders: Sequence[float] | None = None,
    progress: bool = True,
    client=None,
    **options,
) -> Study:
    """The seed's workflow at each load: simulate, analyse the run-up as a recording, compare with the model.

    Parameters
    ----------
    loads : sequence of float
        Arm torques on the reaction ring, N·m (the seed's 200, 400, 600, 800 by default).
    duration : float
        Length of the linear 0 → 1000 rpm run-up, s.
    fs : float
        Integration rate of the Newmark run-up, Hz (outputs are decimated to ``fs_out`` = 10 kHz).
    orders : sequence of float, optional
        Orders to analyse in addition to those found in the order map (e.g. the seed's 64.4).
    progress : bool
        Progress bars (simulation and per-load analysis).
    client : dask.distributed.Client, optional
        Run each load (simulation, analysis, comparison) as one task on the cluster (the ``gearoma[dask]`` extra);
        the study is the same bit for bit (docs/distributed.md). Failed loads raise
        :class:`gearoma.distributed.TaskError` after all finished, naming each load. ``timings`` then has
        ``tasks_s`` and ``total_s`` only.
    **options
        Any field of :class:`StudyConfig`, e.g. ``sensors`` (default the test and reaction rings' tangential
        accelerometers; :data:`~gearoma.study.FOUR_RING_SENSORS` adds a radial one on each ring), ``noise``
        (sensor noise, m/s²), ``tacho_rise_time`` (s, the simulated tacho's edges; default two output samples: the
        angle's edge timing then limits what a long run-up identifies, docs/science.md §6), ``bench_overrides``
        (model parameters), ``calibration`` (``"table5"``, a path or a :class:`~gearoma.Calibration`: the bench of
        :meth:`Bench.paper` with its factors; with ``"table5"`` the Table 5 comparison counts the calibration's mode
        family), ``analysis`` (an
        :class:`~gearoma.AnalysisSettings`, default :data:`~gearoma.study.config.STUDY_ANALYSIS`), or any field of
        the analysis settings, e.g. ``tacho_ppr`` (its ``ppr``), ``method``/``revs_per_block``/``overlap`` (order
        functions: COT on 1-revolution blocks, 75 % overlap), ``frame`` ("carrier": OBMA on the frequency of the
        excitation l·f_m, where the model's modes live; "fixed": on the housing-frame frequency), ``band``
        (50–1100 Hz), ``max_model_order`` (``"auto"``: chosen from the data, up to 128).

    Orders: the mesh harmonics l·gmf (l ≤ ``max_harmonic``) and their carrier sidebands l·gmf ± c are candidates
    (:func:`~gearoma.study.mesh_candidates`); one is analysed when its order cut in a ``map_revs``-revolution
    order map peaks within ``order_level_db`` (30 dB) of the strongest candidate and within ``family_level_db``
    (10 dB) of its family's strongest member.

    Which model modes the closed loop must identify (``ModeMatch.required`` and ``ClosedLoopRow.required``, one
    rule: :func:`gearoma.study.closed_loop.requirements`, docs/science.md §6), decided from the model alone with
    its first-order prediction of the order functions (:class:`gearoma.study.OrderResponseModel`):

    - **crossed**: an analysed order's excitation frequency l·f_m sweeps through the mode's half-power band
      f ± ζf in that order function's speed range (inside the analysis band);
    - **seen**: for a crossing order and a sensor, the mode's own resonance response is within
      ``visibility_level_db`` (40 dB) of the strongest such response of the load (a neighbour's overlap does not
      excuse a mode);
    - **swept slowly**: η = (df/dt)/(2ζf)² ≤ ``max_sweep_rate`` (0.1) for the slowest order that sees it.

    Identified modes are paired with model modes one to one within ``match_tol`` (3 %); the closed-loop
    tolerances are ``freq_tol`` (1 %) and ``damping_tol`` (10 %) against the model's Rayleigh damping.

    Returns
    -------
    Study

    Examples
    --------
    A short study (one load, a 3 s run-up at 20 kHz instead of the seed's 10 s at 40 kHz, to keep the example fast):

    >>> import gearoma
    >>> short = dict(duration=3.0, fs=20_000.0, map_revs=8.0, progress=False)
    >>> study = gearoma.paper_study([200.0], **short)
    >>> study
    Study(loads [200.0] N·m, 4/4 required modes identified)
    >>> identified = study.results[0].identified
    >>> [round(f) for f in identified.freq_hz], [round(100 * float(z), 1) for z in identified.damping]  # Hz, %
    ([229, 718, 810, 893, 928], [11.2, 4.7, 5.0, 5.5, 5.2])
    """
    if orders is not None:
        options["orders"] = orders
    if isinstance(loads, (str, bytes)) or not isinstance(loads, (Sequence, np.ndarray)):
        raise TypeError(f"loads: expected a sequence of loads in N·m, got {type(loads).__name__}")
    progress = flag(progress, "progress")
    if options.get("calibration") is not None and "table5_family" not in options:
        from ..calibration import Calibration

        options["table5_family"] = Calibration.load(options["calibration"]).options.get("family", "all")
    cfg = StudyConfig(
        loads=tuple(real_scalar(v, "loads") for v in loads),
        duration=real_scalar(duration, "duration"),
        fs=real_scalar(fs, "fs"),
        **options,
    )
    timings = {}
    t0 = time.perf_counter()
    benches = [Bench.paper(load, calibration=cfg.calibration, **cfg.bench_overrides) for load in cfg.loads]
    if client is not None:
        from .. import distributed

        distributed.check_client(client)
        children = np.random.SeedSequence(cfg.seed).spawn(len(benches))
        specs = [(bench, child, cfg) for bench, child in zip(benches, children)]
        labels = [f"load {load:g} N·m" for load in cfg.loads]
        done, failures = distributed.map_tasks(
            _load_task, specs, labels, client=client, desc="paper study", progress=progress
        )
        results = distributed.results_or_raise("paper_study", done, failures)
        timings["tasks_s"] = timings["total_s"] = time.perf_counter() - t0
        return Study(cfg, tuple(results), timings)
    runs = simulate_many(benches, seed=cfg.seed, progress=progress, **_simulation(cfg))
    timings["simulation_s"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    results = []
    with tqdm(total=len(benches), desc="analysis", disable=not progress, leave=False) as bar:
        for bench, run in zip(benches, runs):
            results.append(_load_study(bench, run, cfg))
            bar.update(1)
    timings["analysis_s"] = time.perf_counter() - t1
    timings["total_s"] = time.perf_counter() - t0
    return Study(cfg, tuple(results), timings)


def _simulation(cfg: StudyConfig) -> dict:
    """The options of :func:`~gearoma.simulate_many` for the study's run-ups (seed and progress apart)."""
    return dict(
        rpm=cfg.rpm,
        duration=cfg.duration,
        fs=cfg.fs,
        fs_out=cfg.fs_out,
        outputs=list(cfg.sensors),
        tacho_ppr=cfg.tacho_ppr,
        noise=cfg.noise if cfg.noise > 0 else None,
        tacho_rise_time=cfg.tacho_rise_time,
    )


def _load_task(spec) -> LoadStudy:
    """One load of :func:`paper_study` on a worker: its run-up (noise from child i of the study's seed, as in the
    local batch), the analysis and the comparison."""
    bench, child, cfg = spec
    run = _simulate([bench], [child], cfg.seed, False, **_simulation(cfg))[0]
    return _load_study(bench, run, cfg)


def _load_study(bench: Bench, run: RunUp, cfg: StudyConfig) -> LoadStudy:
    """One load: the run-up analysed as a recording with the model's candidate orders, then matched with the model."""
    analysis = analyze(run.to_recording(), cfg.analysis_for(bench))
    modes = bench.modes()
    matches = match_modes(bench, modes, run, analysis, cfg)
    return LoadStudy(float(run.metadata["load"]), bench, modes, run, analysis, matches)
