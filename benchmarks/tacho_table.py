"""The tacho table (issue 12): how `ShaftAngle.from_tacho` reads damaged pulse trains, and what its report says.

The run of the hardening reproducers (tests/synthetic_runup.py): 2 s at 5 kHz, 600 → 1800 rpm with a 2 rpm
fluctuation, a 1/rev tacho of 5 V pulses (25 % duty, 40 µs tanh edges). Each case damages the tacho one way; the
errors are against the analytic truth over the middle 90 % of the angle model's span: the speed (largest relative
error) and the shaft angle (largest error, degrees; the phase of order o is off by o times that).

    python benchmarks/tacho_table.py [--seeds 5]
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path

import numpy as np

import gearoma

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from synthetic_runup import make_runup

FS, DURATION, RPM, VOLTS = 5000.0, 2.0, (600.0, 1800.0), 5.0
N_PULSES = 40  # 600 → 1800 rpm over 2 s: 40 revolutions


def _dropped(fraction: float, rng) -> tuple[int, ...]:
    k = round(fraction * N_PULSES)
    return tuple(sorted(rng.choice(np.arange(1, N_PULSES - 1), size=k, replace=False).tolist()))


CASES = {
    "clean": lambda rng: ({}, lambda x, t: x),
    "5 % dropped": lambda rng: ({"drop": _dropped(0.05, rng)}, lambda x, t: x),
    "20 % dropped": lambda rng: ({"drop": _dropped(0.20, rng)}, lambda x, t: x),
    "5 glitches": lambda rng: ({"glitches": tuple(rng.uniform(0.05, DURATION - 0.05, 5))}, lambda x, t: x),
    "noise 0.2 V": lambda rng: ({"tacho_noise": 0.2 / VOLTS}, lambda x, t: x),
    "noise 0.5 V": lambda rng: ({"tacho_noise": 0.5 / VOLTS}, lambda x, t: x),
    "noise 1.0 V": lambda rng: ({"tacho_noise": 1.0 / VOLTS}, lambda x, t: x),
    "drift 0 → 10 V": lambda rng: ({}, lambda x, t: x + 10.0 * t / DURATION),
    "offset +3 V": lambda rng: ({}, lambda x, t: x + 3.0),
    "inverted": lambda rng: ({}, lambda x, t: VOLTS - x),
}


def one(case: str, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    kw, damage = CASES[case](rng)
    run = make_runup(fs=FS, duration=DURATION, rpm=RPM, resonance=None, seed=seed, **kw)
    tacho = damage(run.tacho, run.t)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            a = gearoma.ShaftAngle.from_tacho(tacho, FS)
        except ValueError as exc:
            return {"error": str(exc)}
    t0, t1 = a.span
    t = np.linspace(t0 + 0.05 * (t1 - t0), t1 - 0.05 * (t1 - t0), 4000)
    speed = np.max(np.abs(a.rpm(t) / run.rpm(t) - 1.0))
    angle = np.max(np.abs(a.angle(t) - run.theta(t))) * 360.0
    return {"speed": speed, "angle": angle, "report": a.report, "warned": bool(caught)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5, help="runs per case (random drops, glitches, noise)")
    args = ap.parse_args(argv)
    print(f"load average {os.getloadavg()[0]:.2f}; gearoma {gearoma.__version__}; {args.seeds} seeds per case\n")
    print(
        "| case | worst speed error | worst angle error (°) | edges | dropped | inserted "
        "| timing dev. max / rms (% of a period) | duty | baseline drift (V) | warning |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for case in CASES:
        rows = [one(case, s) for s in range(args.seeds)]
        errors = [r["error"] for r in rows if "error" in r]
        ok = [r for r in rows if "error" not in r]
        if not ok:
            print(f"| {case} | error: {errors[0]} | | | | | | | | |")
            continue
        reps = [r["report"] for r in ok]

        def rng_of(vals, fmt):
            lo, hi = min(vals), max(vals)
            return fmt.format(lo) if fmt.format(lo) == fmt.format(hi) else f"{fmt.format(lo)}–{fmt.format(hi)}"

        cells = [
            case,
            f"{100 * max(r['speed'] for r in ok):.3g} %",
            f"{max(r['angle'] for r in ok):.3g}",
            rng_of([p.n_edges for p in reps], "{}"),
            rng_of([p.n_dropped for p in reps], "{}"),
            rng_of([len(p.inserted_indices) for p in reps], "{}"),
            f"{100 * max(p.max_period_deviation for p in reps):.2g} / "
            f"{100 * max(p.rms_period_deviation for p in reps):.2g}",
            rng_of([p.duty for p in reps], "{:.2f}"),
            rng_of([p.baseline_drift for p in reps], "{:.2g}"),
            f"{sum(r['warned'] for r in ok)} of {len(ok)}" + (f"; {len(errors)} errors" if errors else ""),
        ]
        print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
