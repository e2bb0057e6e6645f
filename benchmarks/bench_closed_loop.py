"""The closed loop mode by mode (issue 14): the default bench and the soft-support variant, four loads each, run-ups
long enough for the sweep-rate criterion, every in-band model mode required or not and what was identified.

Each bench is simulated once with tangential and radial accelerometers on both rings; the study is analysed with
the two tangential ones (the default) and with all four. ``python benchmarks/run.py --only closed_loop``.
"""

from __future__ import annotations

import dataclasses
import os
import pickle
import time

import numpy as np
from harness import load_average

import gearoma
from gearoma.study import FOUR_RING_SENSORS, StudyConfig, seed
from gearoma.study.closed_loop import closed_loop, closed_loop_summary, closed_loop_table
from gearoma.study.paper import Study, _load_study, _simulation

NAME = "Closed loop mode by mode: default and soft-support bench, 4 loads, long run-ups (Study.closed_loop)"

TANGENTIAL = ("T.ring.tangential", "R.ring.tangential")
ALL_SENSORS = FOUR_RING_SENSORS

#: Run-up lengths, s: the slowest mode that an analysed order crosses and the sensors see needs about this long at
#: η ≤ 0.1 (the 80 Hz torsional mode at 200 N·m on the default bench; the 228 Hz pair at 200 N·m on the soft one).
VARIANTS = {"default": 300.0, "soft": 90.0}


def soft_overrides() -> dict:
    """k_x, k_y, k_z of every body's bearing ×0.1 (the soft-support variant)."""
    p = gearoma.Bench.paper(200.0).params()
    return {n: 0.1 * v for n, v in p.items() if n.endswith((".k_x", ".k_y", ".k_z"))}


def studies(variant: str, duration: float, loads=seed.LOADS) -> dict[str, Study]:
    """Simulate `variant` once (all four ring accelerometers) and analyse it with the tangential pair and with all."""
    overrides = soft_overrides() if variant == "soft" else {}
    cfg = StudyConfig(loads=tuple(loads), duration=duration, sensors=ALL_SENSORS, bench_overrides=overrides)
    t0 = time.perf_counter()
    benches = [gearoma.Bench.paper(load, **overrides) for load in cfg.loads]
    runs = gearoma.simulate_many(benches, seed=cfg.seed, progress=False, **_simulation(cfg))
    t_sim = time.perf_counter() - t0
    load_avg = load_average()  # the machine is shared: the load during the simulation, for the notes
    out = {}
    for label, channels in (("2 tangential", TANGENTIAL), ("4 (tangential + radial)", ALL_SENSORS)):
        c = dataclasses.replace(cfg, analysis=dataclasses.replace(cfg.analysis, channels=channels))
        t1 = time.perf_counter()
        results = tuple(_load_study(b, r, c) for b, r in zip(benches, runs))
        timings = {"simulation_s": t_sim, "analysis_s": time.perf_counter() - t1, "load_average": load_avg}
        out[label] = Study(c, results, timings)
    return out


def run(h):
    # GEAROMA_CLOSED_LOOP_CACHE=DIR keeps each bench's studies as DIR/<variant>.pkl (they take half an hour to
    # simulate on 2 cores), so the section can be re-rendered without re-running; without it everything runs.
    cache = os.environ.get("GEAROMA_CLOSED_LOOP_CACHE")
    all_studies = {}
    for variant, duration in VARIANTS.items():
        path = os.path.join(cache, f"{variant}.pkl") if cache else None
        if path and os.path.exists(path):
            with open(path, "rb") as fh:
                all_studies[variant] = pickle.load(fh)
            continue
        all_studies[variant] = studies(variant, duration, loads=(200.0, 800.0) if h.quick else seed.LOADS)
        if path:
            with open(path, "wb") as fh:
                pickle.dump(all_studies[variant], fh)
    for variant, by_sensors in all_studies.items():
        for sensors, s in by_sensors.items():
            case = f"{variant} bench, {len(s.loads)} loads × {s.config.duration:g} s, {sensors} sensors"
            h.rows.append(_row(case, "simulation (once per bench, all four sensors)", s.timings["simulation_s"]))
            h.rows.append(
                _row(case, "analysis of all loads (analyze: order map, order functions, OBMA)", s.timings["analysis_s"])
            )
            rows = closed_loop(s)
            summary = closed_loop_summary(s, rows)
            per_load = "; ".join(
                f"{load:g} N·m {ok}/{n} ({100 * ok / n:.0f} %)" if n else f"{load:g} N·m 0/0"
                for load, (ok, n) in summary.items()
            )
            ok_all = all(n and ok >= 0.9 * n for ok, n in summary.values())
            h.note(
                f"{case}: 1-minute load average after the simulation {s.timings.get('load_average', 'not recorded')}"
            )
            h.note(
                f"**{case}**: required modes identified within 1 % in f and 10 % in ζ: {per_load} — the ≥ 90 % "
                f"criterion at every load is {'met' if ok_all else 'NOT met'}"
            )
            h.note("\n\n" + closed_loop_table(s, rows) + "\n")
    h.note(f"run-up lengths {VARIANTS} s (0 → 1000 rpm, linear), fs 40 kHz → 10 kHz, no sensor noise, seed 0")


def _row(case, impl, seconds):
    from harness import Row

    return Row(case, impl, float(np.asarray(seconds)), 1)
