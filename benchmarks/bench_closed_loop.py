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
VOLD_KALMAN = {"method": "vold_kalman", "bandwidth_orders": 0.1}
ALL_SENSORS = FOUR_RING_SENSORS

#: The cases: bench variant, run-up length [s], the simulated tacho's edge duration [s] (None: two output
#: samples, the study's default) and settings of the analysis that differ from the study's. The lengths are what
#: the slowest mode that an analysed order crosses and the sensors see needs at η ≤ 0.1 (the 80 Hz torsional mode
#: at 200 N·m on the default bench; the 228 Hz pair at 200 N·m on the soft one). A two-sample edge is timed by the
#: tacho's linear interpolation to 0.03 samples rms, an eight-sample one (0.8 ms at 10 kHz, a slow optical or
#: magnetic pickup) to 0.002, and either to about 1e-4 with the edge correction (docs/algorithms.md §1). The
#: Vold–Kalman cases analyse the same run-ups as the first two with the order functions of the carrier-sideband
#: families estimated jointly, the 8-revolution cases with COT blocks long enough to nearly resolve the carrier
#: sidebands (0.1975 orders apart; the study's blocks are one revolution) (docs/science.md §6).
CASES = {
    "default": ("default", 300.0, None, {}),
    "soft": ("soft", 90.0, None, {}),
    "soft, 8-sample tacho edges": ("soft", 90.0, 8e-4, {}),
    "default, 8-sample tacho edges": ("default", 300.0, 8e-4, {}),
    "soft, Vold-Kalman 0.1 orders": ("soft", 90.0, None, VOLD_KALMAN),
    "default, Vold-Kalman 0.1 orders": ("default", 300.0, None, VOLD_KALMAN),
    "soft, COT 8-revolution blocks": ("soft", 90.0, None, {"revs_per_block": 8.0}),
    "default, COT 8-revolution blocks": ("default", 300.0, None, {"revs_per_block": 8.0}),
}


def soft_overrides() -> dict:
    """k_x, k_y, k_z of every body's bearing ×0.1 (the soft-support variant)."""
    p = gearoma.Bench.paper(200.0).params()
    return {n: 0.1 * v for n, v in p.items() if n.endswith((".k_x", ".k_y", ".k_z"))}


def config(variant: str, duration: float, rise: float | None, loads=seed.LOADS) -> StudyConfig:
    overrides = soft_overrides() if variant == "soft" else {}
    return StudyConfig(
        loads=tuple(loads), duration=duration, sensors=ALL_SENSORS, bench_overrides=overrides, tacho_rise_time=rise
    )


def simulate(cfg: StudyConfig) -> dict:
    """The benches and run-ups of `cfg` (all four ring accelerometers), with the simulation's time and load."""
    t0 = time.perf_counter()
    benches = [gearoma.Bench.paper(load, **cfg.bench_overrides) for load in cfg.loads]
    runs = gearoma.simulate_many(benches, seed=cfg.seed, progress=False, **_simulation(cfg))
    return {"benches": benches, "runs": runs, "simulation_s": time.perf_counter() - t0, "load_average": load_average()}


def studies(cfg: StudyConfig, sim: dict, analysis: dict) -> dict[str, Study]:
    """The simulated run-ups analysed with the tangential pair and with all four sensors (and `analysis`)."""
    out = {}
    for label, channels in (("2 tangential", TANGENTIAL), ("4 (tangential + radial)", ALL_SENSORS)):
        c = dataclasses.replace(cfg, analysis=dataclasses.replace(cfg.analysis, channels=channels, **analysis))
        t1 = time.perf_counter()
        results = tuple(_load_study(b, r, c) for b, r in zip(sim["benches"], sim["runs"]))
        timings = {k: sim[k] for k in ("simulation_s", "load_average")}
        out[label] = Study(c, results, {**timings, "analysis_s": time.perf_counter() - t1})
    return out


def run(h):
    # GEAROMA_CLOSED_LOOP_CACHE=DIR keeps each case's simulated run-ups as DIR/<case>.pkl (they take up to half an
    # hour to simulate on 2 cores); the analysis always runs, so a change of the chain is measured on the same data.
    # GEAROMA_CLOSED_LOOP_CASES="soft;default" runs only the cases named (separated by ";"), all by default.
    cache = os.environ.get("GEAROMA_CLOSED_LOOP_CACHE")
    chosen = os.environ.get("GEAROMA_CLOSED_LOOP_CASES")
    names = [c.strip() for c in chosen.split(";")] if chosen else list(CASES)
    unknown = [c for c in names if c not in CASES]
    if unknown:
        raise ValueError(f"GEAROMA_CLOSED_LOOP_CASES: unknown case(s) {unknown}; the cases are {list(CASES)}")
    all_studies = {}
    for case in names:
        variant, duration, rise, analysis = CASES[case]
        cfg = config(variant, duration, rise, loads=(200.0, 800.0) if h.quick else seed.LOADS)
        # One cached simulation per bench, run-up and tacho (the name of the first case that simulates it).
        sim_case = next(n for n, c in CASES.items() if c[:3] == (variant, duration, rise))
        path = os.path.join(cache, sim_case.replace(", ", "-").replace(" ", "_") + ".pkl") if cache else None
        if path and os.path.exists(path):
            with open(path, "rb") as fh:
                sim = pickle.load(fh)
        else:
            sim = simulate(cfg)
            if path:
                with open(path, "wb") as fh:
                    pickle.dump(sim, fh)
        all_studies[case] = studies(cfg, sim, analysis)
        del sim
    for name, by_sensors in all_studies.items():
        for sensors, s in by_sensors.items():
            case = f"{name} bench, {len(s.loads)} loads × {s.config.duration:g} s, {sensors} sensors"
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
            # Whose poles and σ the identified modes carry: the refinement is accepted or rejected per load.
            refined = "; ".join(
                f"{load:g} N·m {sum(r.refined for r in rows if r.load == load)}/"
                f"{sum(r.identified for r in rows if r.load == load)}"
                for load in s.loads
            )
            h.note(
                f"{case}: 1-minute load average after the simulation {s.timings.get('load_average', 'not recorded')}"
            )
            h.note(
                f"**{case}**: required modes identified within 1 % in f and 10 % in ζ: {per_load} — the ≥ 90 % "
                f"criterion at every load is {'met' if ok_all else 'NOT met'}; paired modes with refined poles "
                f"(the others pLSCF's, docs/science.md §6): {refined}"
            )
            h.note("\n\n" + closed_loop_table(s, rows) + "\n")
    h.note(
        "cases (bench, run-up s, tacho edge s (None = two output samples), analysis settings besides the study's): "
        f"{CASES} (0 → 1000 rpm, linear), fs 40 kHz → 10 kHz, no sensor noise, seed 0"
    )


def _row(case, impl, seconds):
    from harness import Row

    return Row(case, impl, float(np.asarray(seconds)), 1)
