"""The reported σ of OBMA modes against a Monte Carlo scatter on one simulated run-up (issue 14): the paper bench at
400 N·m, 60 s 0 → 1000 rpm (η ≤ 0.1 at the modes that orders 4·GMF + c and 5·GMF − c cross), the two ring
sensors; per draw independent white sensor noise at a fraction of each accelerometer's rms, the recording
re-tracked and analysed (``analyze``: COT, OBMA with the refinement). The σ of each draw comes with the noise
correlation limited to the blocks' overlap (``noise_lags=3``, what ``analyze`` passes) and, from the same order
functions, estimated up to 16 lags (``noise_lags=None``, before); and the pLSCF estimate without the refinement
(``refine=False``, what the closed loop falls back to), its σ against its own scatter. Then the band-by-band
fallback of the refinement (docs/algorithms.md §3.3) on a run-up where the joint fit is rejected: the soft-support
bench at 400 N·m, 90 s, 3 % sensor noise, the study's chain.
``python benchmarks/run.py --only uncertainty``.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import replace

import numpy as np
from bench_closed_loop import soft_overrides
from harness import load_average

import gearoma

NAME = "Uncertainty: reported σ of f and ζ against the Monte Carlo scatter, one simulated run-up (OBMA, refined)"
LOAD, DURATION = 400.0, 60.0
CHANNELS = ["T.ring.tangential", "R.ring.tangential"]
#: (noise as a fraction of each accelerometer's rms, draws): ±30 % is the bar with 100 draws.
LEVELS = ((0.1, 100), (0.03, 40), (0.01, 40))


def draws(rec, orders, ref_hz, noise: float, n: int):
    """Per draw and mode found in every draw: (f, ζ, σ_f, σ_ζ with noise_lags=3, σ_f, σ_ζ with 16 lags, and the
    pLSCF estimate without the refinement: f, ζ, σ_f, σ_ζ with noise_lags=3)."""
    accel = [i for i, name in enumerate(rec.names) if name != "tacho"]
    out = []
    for i in range(n):
        rng = np.random.default_rng(900 + i)
        data = np.array(rec.data, dtype=float, copy=True)
        for k in accel:
            data[k] += noise * np.sqrt(np.mean(data[k] ** 2)) * rng.standard_normal(data.shape[1])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            a = gearoma.analyze(replace(rec, data=data), orders=orders)
            stab, old = gearoma.obma(
                list(a.obma_inputs),
                max_order=a.stabilization.orders.max().item(),
                band=a.settings.band,
                compensate=False,
                tol_mac=0.1,
                freqs=a.modes.freq_hz,
            )
            # The pLSCF estimate from the same diagram, without the refinement.
            diagram = stab.select(a.modes.freq_hz, tol_mac=0.1, refine=False, noise_lags=3)
        out.append((a.modes, old, diagram))
    found = [f0 for f0 in ref_hz if all(np.min(np.abs(m.freq_hz / f0 - 1)) < 0.01 for m, _, _ in out)]
    rows = []
    for m, old, d in out:
        j = [int(np.argmin(np.abs(m.freq_hz - f0))) for f0 in found]
        k = [int(np.argmin(np.abs(old.freq_hz - m.freq_hz[i]))) for i in j]
        q = [int(np.argmin(np.abs(d.freq_hz - m.freq_hz[i]))) for i in j]
        rows.append(
            np.column_stack(
                [
                    *(m.freq_hz[j], m.damping[j], m.freq_std[j], m.damping_std[j]),
                    *(old.freq_std[k], old.damping_std[k]),
                    *(d.freq_hz[q], d.damping[q], d.freq_std[q], d.damping_std[q]),
                ]
            )
        )
    return np.array(found), np.array(rows)


def run(h):
    sim = gearoma.simulate_runup(LOAD, duration=DURATION, outputs=CHANNELS, noise=0.0, seed=3, progress=False)
    bench = gearoma.Bench.paper(LOAD)
    gmf, c = bench.gear_mesh_order(), bench.orders()["carrier"]
    orders = [4 * gmf + c, 5 * gmf - c]
    rec = sim.to_recording()
    ref = gearoma.analyze(rec, orders=orders).modes
    h.note(f"1-minute load average at the start: {load_average()}")
    table = [
        "| noise | draws | mode | σ_f/scatter (noise_lags=3) | σ_ζ/scatter (noise_lags=3) | σ_f/scatter (16 lags) "
        "| σ_ζ/scatter (16 lags) | scatter of f | scatter of ζ | pLSCF σ_f/scatter | pLSCF σ_ζ/scatter |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for noise, n in LEVELS[:1] if h.quick else LEVELS:
        t0 = time.perf_counter()
        found, est = draws(rec, orders, ref.freq_hz, noise, 20 if h.quick else n)
        per_draw = (time.perf_counter() - t0) / est.shape[0]
        h.rows.append(
            _row(
                f"{noise:.0%} sensor noise, {est.shape[0]} draws",
                "analyze + obma (16 lags) + pLSCF selection, per draw",
                per_draw,
            )
        )
        scatter = est[:, :, :2].std(axis=0, ddof=1)
        rms = np.sqrt((est[:, :, 2:6] ** 2).mean(axis=0))
        # The pLSCF estimate (refine=False): its own scatter against its own σ.
        p_scatter = est[:, :, 6:8].std(axis=0, ddof=1)
        p_rms = np.sqrt((est[:, :, 8:10] ** 2).mean(axis=0))
        for i, f0 in enumerate(found):
            r = rms[i] / np.tile(scatter[i], 2)
            rp = p_rms[i] / p_scatter[i]
            table.append(
                f"| {noise:.0%} | {est.shape[0]} | {f0:.1f} Hz | {r[0]:.2f} | {r[1]:.2f} | {r[2]:.2f} | {r[3]:.2f} "
                f"| {scatter[i, 0]:.3f} Hz | {100 * scatter[i, 1]:.4f} % | {rp[0]:.2f} | {rp[1]:.2f} |"
            )
    h.note("\n\n" + "\n".join(table) + "\n")
    h.note(
        "σ/scatter: the rms of the reported σ over the draws over the standard deviation of the estimates; a correct σ "
        "gives 1 (±30 % at 100 draws, the bar of issue 14). Below 10 % noise the run-up's deterministic misfit (the "
        "same in every draw) dominates the residual that σ is estimated from, and σ is conservative "
        "(docs/algorithms.md §3.6)."
    )
    band_fallback(h)


def band_fallback(h):
    """σ/scatter of the modes refined in every draw on the soft-bench run-up (the joint fit is rejected there)."""
    study = gearoma.paper_study([400.0], duration=90.0, bench_overrides=soft_overrides(), progress=False)
    res = study.results[0]
    settings = study.config.analysis_for(res.bench)
    ref = res.analysis.modes
    n = 20 if h.quick else 100
    t0 = time.perf_counter()
    runs = []
    for i in range(n):
        rng = np.random.default_rng(900 + i)
        chans = {
            k: v + 0.03 * np.sqrt(np.mean(v**2)) * rng.standard_normal(v.size) for k, v in res.runup.channels.items()
        }
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            runs.append(gearoma.analyze(replace(res.runup, channels=chans).to_recording(), settings).modes)
    per_draw = (time.perf_counter() - t0) / n
    h.rows.append(
        _row(f"soft bench 400 N·m, 3% sensor noise, {n} draws", "analyze (band fallback), per draw", per_draw)
    )
    table = [
        "| mode | draws refined | σ_f/scatter | σ_ζ/scatter | scatter of f | scatter of ζ |",
        "|---|---|---|---|---|---|",
    ]
    for f0 in ref.freq_hz:
        js = [int(np.argmin(np.abs(r.freq_hz / f0 - 1))) for r in runs]
        if not all(abs(r.freq_hz[j] / f0 - 1) < 0.01 and r.refined[j] for r, j in zip(runs, js)):
            continue
        est = np.array([[r.freq_hz[j], r.damping[j]] for r, j in zip(runs, js)])
        sig = np.array([[r.freq_std[j], r.damping_std[j]] for r, j in zip(runs, js)])
        scatter = est.std(axis=0, ddof=1)
        ratio = np.sqrt((sig**2).mean(axis=0)) / scatter
        table.append(
            f"| {f0:.1f} Hz | {n}/{n} | {ratio[0]:.2f} | {ratio[1]:.2f} | {scatter[0]:.3f} Hz "
            f"| {100 * scatter[1]:.4f} % |"
        )
    h.note(
        "band-by-band fallback (soft bench, 400 N·m, 90 s, two tangential sensors, 3 % noise; on this run-up the joint "
        f"refinement is rejected, docs/science.md §6): {int(ref.refined.sum())} of {len(ref)} modes of the noise-free "
        "run-up refined; the modes found within 1 % and refined in every draw:\n\n" + "\n".join(table) + "\n"
    )


def _row(case, impl, seconds):
    from harness import Row

    return Row(case, impl, float(seconds), 1)
