"""The band-by-band fallback of the pole refinement (docs/algorithms.md §3.3) on a simulated run-up where the joint
fit is rejected: its reported σ against the scatter over noise draws (Monte Carlo, χ² bounds)."""

from dataclasses import replace

import numpy as np
import pytest
from conftest import FAST
from test_modal_refine import _check_scatter
from test_study_closed_loop import soft_overrides

import gearoma


@pytest.mark.slow
def test_band_refined_sigma_agrees_with_the_scatter_over_noisy_runups():
    """The band-by-band fallback on a run-up where the joint refinement is rejected (soft bench, 400 N·m, 90 s,
    the two tangential sensors: a pole of the selection leaves in the joint fit): noise-free simulation plus
    white sensor noise per draw (3 % of each signal's rms), analysed draw by draw. For every mode found within
    1 % and band-refined in every draw, the reported σ of f and ζ agrees with the scatter or is conservative: not
    below the χ² bound, not above 1.5 (measured over 100 draws, benchmarks/bench_uncertainty.py: 0.96–1.34 on the
    205–291 Hz modes; at 10 % noise only the 205 Hz mode stays band-refined in every draw)."""
    study = gearoma.paper_study([400.0], duration=90.0, bench_overrides=soft_overrides(), progress=False)
    res = study.results[0]
    settings = study.config.analysis_for(res.bench)
    ref = res.analysis.modes
    assert ref.refined.sum() >= 8, ref.refined
    n_draws = 20 if FAST else 100
    channels = res.runup.channels
    runs = []
    for i in range(n_draws):
        rng = np.random.default_rng(900 + i)
        chans = {k: v + 0.03 * np.sqrt(np.mean(v**2)) * rng.standard_normal(v.size) for k, v in channels.items()}
        runs.append(gearoma.analyze(replace(res.runup, channels=chans).to_recording(), settings).modes)

    def kept(f0):
        js = [int(np.argmin(np.abs(r.freq_hz / f0 - 1))) for r in runs]
        return all(abs(r.freq_hz[j] / f0 - 1) < 0.01 and r.refined[j] for r, j in zip(runs, js))

    found = [f0 for f0 in ref.freq_hz if kept(f0)]
    assert len(found) >= 3, ref.freq_hz
    # At 3 % noise the run-up's deterministic misfit (the same in every draw) is part of the residual σ is estimated
    # from, so σ may exceed the scatter (the joint refinement: 1.1–1.5 at 3 %, docs/algorithms.md §3.6); it must not
    # fall below it.
    _check_scatter(runs, np.array(found), all_refined=False, conservative=1.5)
