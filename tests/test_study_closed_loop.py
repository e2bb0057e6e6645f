"""Study.closed_loop(): every model mode in the band, whether the closed loop requires it (crossed, seen, swept
slowly) and what was identified; the ≥ 90 % criterion on a soft-support bench (docs/science.md §6).

The full measurement (default and soft bench, four loads, 50–1100 Hz, long run-ups) is benchmarks/bench_closed_loop.py;
here the soft bench is analysed on 50–420 Hz (its four lowest translational pairs, the 261/291 Hz pair overlapping
within 1.2 half-power bandwidths) on a 30 s run-up, at 800 N·m (and 600 N·m without GEAROMA_FAST)."""

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest
from conftest import FAST

import gearoma
from gearoma.study import ClosedLoopRow, paper_study

slow = pytest.mark.slow

FIELDS = (
    "load",
    "model_freq_hz",
    "kind",
    "required",
    "reason",
    "identified_freq_hz",
    "identified_damping",
    "freq_error",
    "damping_error",
    "freq_std",
    "damping_std",
)


def soft_overrides() -> dict:
    p = gearoma.Bench.paper(200.0).params()
    return {n: 0.1 * v for n, v in p.items() if n.endswith((".k_x", ".k_y", ".k_z"))}


def soft_study(duration: float, loads) -> gearoma.study.Study:
    return paper_study(loads, duration=duration, band=(50.0, 420.0), bench_overrides=soft_overrides(), progress=False)


@pytest.fixture(scope="module")
def soft():
    return soft_study(30.0, (800.0,) if FAST else (600.0, 800.0))


@slow
def test_soft_bench_identifies_at_least_90_percent_of_the_required_modes_at_every_load(soft):
    cfg = soft.config
    rows = soft.closed_loop()
    for load in soft.loads:
        req = [r for r in rows if r.load == load and r.required]
        for r in rows:
            if r.load == load:
                print(
                    r.model_freq_hz, r.kind, r.reason or "required", r.identified_freq_hz, r.freq_error, r.damping_error
                )
        assert len(req) >= 4, f"{load} N·m: only {len(req)} required modes, not a meaningful closed loop"
        ok = [r for r in req if r.passed(cfg.freq_tol, cfg.damping_tol)]
        assert len(ok) >= 0.9 * len(req), (load, [(r.model_freq_hz, r.freq_error, r.damping_error) for r in req])
        for r in ok:  # the noise σ is there and small against the tolerances on noise-free data
            assert 0 < r.freq_std < cfg.freq_tol * r.model_freq_hz
            assert 0 < r.damping_std < cfg.damping_tol * r.model_damping
    assert soft.closed_loop_summary() == {
        load: (
            sum(r.passed(cfg.freq_tol, cfg.damping_tol) for r in rows if r.load == load and r.required),
            sum(r.required for r in rows if r.load == load),
        )
        for load in soft.loads
    }


@slow
def test_rows_cover_every_model_mode_in_the_band_with_a_reason(soft):
    rows = soft.closed_loop()
    assert all(isinstance(r, ClosedLoopRow) for r in rows)
    assert tuple(f.name for f in dataclasses.fields(ClosedLoopRow))[: len(FIELDS)] == FIELDS
    lo, hi = soft.config.analysis.band
    for res in soft.results:
        m = res.modes
        heads = sorted({float(m.freq_hz[m.multiplet == j][0]) for j in np.unique(m.multiplet)})
        mine = [r.model_freq_hz for r in rows if r.load == res.load]
        assert mine == [f for f in heads if lo <= f <= hi]
    for r in rows:
        assert r.required == (r.reason == "")
        if "out of plane" in r.kind:  # spur-gear mesh forces act in the plane: out-of-plane modes are not excited
            assert not r.required and r.reason == "not excited or not observed"
        if r.required:
            assert r.crossed_by and r.level_db >= -soft.config.visibility_level_db
            assert r.sweep_rate <= soft.config.max_sweep_rate
            assert r.min_duration_s <= soft.config.duration
        if not r.identified:
            assert math.isnan(r.freq_error) and math.isnan(r.freq_std) and not r.refined
        else:  # whose poles they are: the refined model's or the pLSCF diagram's, as the identified mode says
            ident = next(x for x in soft.results if x.load == r.load).analysis.modes
            j = int(np.argmin(np.abs(ident.freq_hz - r.identified_freq_hz)))
            assert r.refined == bool(ident.refined[j])


@slow
def test_a_short_run_up_sweeps_the_lowest_mode_too_fast_and_says_how_long_it_needs(soft):
    """η ∝ 1/duration on the same speed profile, so the run-up a mode needs is the same whatever the run-up was."""
    load = soft.loads[-1]
    short = soft_study(5.0, (load,))
    long_row = next(r for r in soft.closed_loop() if r.load == load and r.required)
    short_row = next(r for r in short.closed_loop() if r.model_freq_hz == long_row.model_freq_hz)
    assert long_row.min_duration_s > 5.0  # the lowest pair needs more than 5 s
    assert not short_row.required and short_row.reason.startswith("swept too fast")
    assert short_row.sweep_rate == pytest.approx(long_row.sweep_rate * 30.0 / 5.0, rel=0.05)
    assert short_row.min_duration_s == pytest.approx(long_row.min_duration_s, rel=0.05)


@slow
def test_a_mode_whose_half_power_band_leaves_the_data_is_not_required(soft):
    """Crossed means the resonance's half-power band f ± ζf is swept, both flanks: with the band's top moved to
    f + ζf/2 the lowest required mode is crossed but not required, with it at f + 3ζf/2 it is required again."""
    from gearoma.study.closed_loop import requirements

    res = next(r for r in soft.results if r.load == soft.loads[-1])
    req = next(q for q in requirements(res.bench, res.modes, res.runup, res.analysis, soft.config) if q.required)
    h = req.damping * req.freq_hz

    def with_top(top):
        settings = dataclasses.replace(res.analysis.settings, band=(50.0, top))
        a = SimpleNamespace(settings=settings, orders=res.analysis.orders, order_functions=res.analysis.order_functions)
        return next(q for q in requirements(res.bench, res.modes, res.runup, a, soft.config) if q.index == req.index)

    cut = with_top(req.freq_hz + 0.5 * h)
    assert not cut.required and cut.reason.startswith("half-power band not swept")
    assert cut.crossed_by == req.crossed_by and math.isnan(cut.sweep_rate)
    assert f"{req.freq_hz + h:.0f} Hz; data" in cut.reason
    assert with_top(req.freq_hz + 1.5 * h).required


@slow
def test_mode_matches_and_closed_loop_rows_are_one_rule(soft):
    """LoadStudy.matches (ModeMatch) and Study.closed_loop() (ClosedLoopRow) say the same per load and mode: required
    or not and why, and the same identified mode; the census and the headline count what the summary counts."""
    from gearoma.study import tables

    rows = soft.closed_loop()
    flat = [(r.load, m) for r in soft.results for m in r.matches]
    assert len(flat) == len(rows)
    for (load, m), row in zip(flat, rows):
        assert (load, m.model_freq_hz, m.kind, m.required, m.reason) == (
            row.load,
            row.model_freq_hz,
            row.kind,
            row.required,
            row.reason,
        )
        assert m.identified == row.identified
        if m.identified:
            assert m.identified_freq_hz == row.identified_freq_hz and m.damping_error == row.damping_error
    summary = soft.closed_loop_summary()
    header, census = tables.census(soft)
    for load, cells in zip(soft.loads, census):
        by = dict(zip(header, cells))
        ok, n = summary[load]
        assert (int(by["required, identified within tolerance"]), int(by["required"])) == (ok, n)
    ok_all, n_all = (sum(v[i] for v in summary.values()) for i in (0, 1))
    assert tables.headline(soft).startswith(f"{ok_all} of {n_all} required modes identified")
    assert repr(soft).endswith(f"{ok_all}/{n_all} required modes identified)")


def test_the_shares_of_the_earlier_rule_are_deprecated_and_unused():
    from gearoma.study import StudyConfig

    with pytest.warns(DeprecationWarning, match="visibility_share is deprecated and unused"):
        cfg = StudyConfig(visibility_share=0.9)
    assert cfg.visibility_share == 0.9
    with pytest.warns(DeprecationWarning, match="overlap_share"):
        StudyConfig(overlap_share=0.1)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dataclasses.replace(StudyConfig(), duration=5.0)  # the defaults, carried by replace, do not warn


def test_an_identified_mode_is_not_paired_with_a_mode_the_data_cannot_contain():
    """The soft bench at 200 N·m: a 761.9 Hz axial mode (out of plane: not excited by spur-gear mesh forces)
    0.05 % below the required 762.3 Hz translational pair. The identified 762.0 Hz mode is the pair's, though the
    axial mode is nearer; a mode no analysed order crosses takes none either."""
    from gearoma.study.closed_loop import Requirement, pair_modes

    def req(f, reason):
        return Requirement(0, f, 0.047, "x", 1, (), 0.1, -30.0, 0.002, 2.0, reason)

    reqs = (req(761.9, "not excited or not observed"), req(762.3, ""), req(770.0, "not crossed"), req(640.0, ""))
    ident = SimpleNamespace(freq_hz=np.array([762.0, 769.9]))
    assert pair_modes(reqs, ident, 0.03) == {1: 0}
    # Among the modes the data can contain the nearest still wins: here the 640 Hz one is 18 % away.
    assert pair_modes(reqs[1:2] + reqs[3:], ident, 0.03) == {0: 0}
