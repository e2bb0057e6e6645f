"""The nonlinear least-squares refinement of selected poles (docs/algorithms.md §3.3, §3.6) against synthetic truth:
overlapping, heavily damped modes in order functions of a rotating force (independent λ and λ* residues), and its
reported σ against the scatter over noise draws (Monte Carlo, χ² bounds)."""

import os
from dataclasses import replace

import numpy as np
import pytest
from scipy.stats import chi2
from synthetic_frf import ModalModel, SyntheticOrderFunction, frf_case

import gearoma

FAST = bool(os.environ.get("GEAROMA_FAST"))
FN = np.array([810.0, 895.0, 933.0])
ZETA = np.array([0.09, 0.10, 0.095])


def dense_model() -> ModalModel:
    """Three modes 40–85 Hz apart at ζ 9–10 % (half-power bands overlapping 2–4×) seen by four outputs."""
    shapes = np.array([[1.0, 0.8, -0.7], [0.6, -1.0, 0.9], [-0.4, 0.5, 1.0], [0.9, 0.3, 0.4]])
    return ModalModel(FN, ZETA, shapes, (0, 1))


def order_functions(m: ModalModel, noise: float = 0.0, seed: int = 0):
    """Orders 10 and 14 of linear run-ups through the band (1200 speeds each), with complex white noise of
    `noise` × the mean |O| of each order function."""
    rng = np.random.default_rng(seed)
    out = []
    for o, rpm in ((10.0, (3000.0, 7200.0)), (14.0, (2400.0, 5000.0))):
        r = np.linspace(*rpm, 1200)
        f = o * r / 60
        v = m.rotating_force_response(f, x_dof=0, y_dof=1)
        if noise:
            e = rng.standard_normal(v.shape) + 1j * rng.standard_normal(v.shape)
            v = v + noise * np.abs(v).mean() * e / np.sqrt(2)
        out.append(SyntheticOrderFunction(o, f, v, r))
    return out


def _errors(modes):
    j = [int(np.argmin(np.abs(modes.freq_hz - f0))) for f0 in FN]
    return np.abs(modes.freq_hz[j] / FN - 1), np.abs(modes.damping[j] / ZETA - 1)


@pytest.mark.parametrize("noise", [0.0, 1e-3])
def test_refinement_removes_the_plscf_bias_on_overlapping_heavily_damped_modes(noise):
    """pLSCF at model order 24 is off on these modes (its real numerators only approximate independent λ and λ*
    residues); the refinement on the LSFD model recovers f within 0.1 % and ζ within 2 %, and far closer than
    pLSCF when noise-free."""
    ofs = order_functions(dense_model(), noise, seed=1)
    # With noise the automatic selection of these modes is fragile (it merges two of them at some orders):
    # picked at the true frequencies instead.
    kw = dict(band=(600, 1150), max_order=24) if noise == 0 else dict(band=(600, 1150), max_order=32, freqs=FN)
    _, old = gearoma.obma(ofs[:1], refine=False, **kw)
    _, new = gearoma.obma(ofs[:1], **kw)
    assert len(old) == len(new) == 3 and np.all(new.refined) and not np.any(old.refined)
    ef_old, ez_old = _errors(old)
    ef, ez = _errors(new)
    assert np.all(ef < 1e-3) and np.all(ez < 0.02), (ef, ez)
    if noise == 0:
        assert ef_old.max() > 1e-4 and ez_old.max() > 5e-4, (ef_old, ez_old)  # measurably biased
        assert ef.max() < 1e-6 and ez.max() < 1e-5
        assert ef.max() < 1e-2 * ef_old.max() and ez.max() < 1e-2 * ez_old.max()


def test_refinement_keeps_the_start_when_the_selection_missed_a_mode():
    """At model order 12 pLSCF finds one of the three modes: a one-mode model would pull it towards its neighbours,
    so the refinement keeps the pLSCF pole and says so."""
    ofs = order_functions(dense_model())
    _, old = gearoma.obma(ofs[:1], band=(600, 1150), max_order=12, refine=False)
    _, new = gearoma.obma(ofs[:1], band=(600, 1150), max_order=12)
    assert len(new) == len(old) and not np.any(new.refined)
    np.testing.assert_array_equal(new.freq_hz, old.freq_hz)


def _ratio_bounds(n_draws: int, p: float = 0.995):
    """Bounds of reported σ / sample σ that a correct σ meets with probability 2p − 1 (χ² with n − 1 dof)."""
    dof = n_draws - 1
    return np.sqrt(dof / chi2.ppf(p, dof)), np.sqrt(dof / chi2.ppf(1 - p, dof))


def _check_scatter(runs, truth_hz, all_refined=True, conservative=None):
    """Reported σ against the scatter of the estimates over `runs`, mode by mode. `conservative`: the largest
    σ/scatter accepted where σ is known to be an upper bound (a run-up at low noise, docs/algorithms.md §3.6)."""
    est, rep = [], []
    for r in runs:
        assert np.all(r.refined) or not all_refined
        j = [int(np.argmin(np.abs(r.freq_hz - f0))) for f0 in truth_hz]
        assert np.all(r.refined[j])
        est.append(np.column_stack([r.freq_hz[j], r.damping[j]]))
        rep.append(np.column_stack([r.freq_std[j], r.damping_std[j]]))
    est, rep = np.array(est), np.array(rep)
    ratio = np.sqrt((rep**2).mean(axis=0)) / est.std(axis=0, ddof=1)
    lo, hi = _ratio_bounds(len(runs))
    # ±30 % with 100 draws or more (the χ² bounds are tighter than that there), the χ² bounds with fewer.
    lo, hi = (0.7, 1.3) if len(runs) >= 100 else (lo, hi)
    hi = hi if conservative is None else max(hi, conservative)
    assert np.all((ratio > lo) & (ratio < hi)), np.round(ratio, 3)


def test_reported_sigma_agrees_with_the_scatter_over_noisy_order_functions():
    """OBMA with the refinement on the two order functions of the dense model with white noise (0.1 % of the mean
    |O|), modes picked at the true frequencies: for every mode the reported σ of f and ζ agrees with the scatter
    over the draws."""
    m = dense_model()
    n_draws = 30 if FAST else 100
    runs = [
        gearoma.obma(order_functions(m, 1e-3, seed=10 + i), band=(600, 1150), max_order=32, freqs=FN)[1]
        for i in range(n_draws)
    ]
    _check_scatter(runs, FN)


def test_reported_sigma_agrees_with_the_scatter_over_noisy_frfs():
    """`select(refine=True)` on accelerances of the nine-mode structure (1 % noise of the mean |H| on 1000 lines):
    the refined σ agrees with the scatter for every mode."""
    f, h, m = frf_case(n_lines=1001)
    f, h = f[1:], h[..., 1:]
    n_draws = 30 if FAST else 100
    level = 0.01 * np.abs(h).mean()
    runs = []
    for i in range(n_draws):
        rng = np.random.default_rng(300 + i)
        noisy = h + level * (rng.standard_normal(h.shape) + 1j * rng.standard_normal(h.shape)) / np.sqrt(2)
        runs.append(gearoma.plscf(f, noisy, max_order=40, min_order=20).select(refine=True))
    _check_scatter(runs, m.freq_hz)


def test_refine_poles_refuses_bad_input_naming_the_argument():
    f = np.linspace(50.0, 200.0, 301)
    h = np.ones((2, f.size), complex)
    lam = np.array([-10 + 600j])
    with pytest.raises(TypeError, match="data"):
        gearoma.refine_poles("x", lam)
    with pytest.raises(ValueError, match="frf"):
        gearoma.refine_poles([(f, h[:, :-1])], lam)
    with pytest.raises(ValueError, match="poles"):
        gearoma.refine_poles([(f, h)], np.array([-10 - 600j]))
    with pytest.raises(ValueError, match="max_iter"):
        gearoma.refine_poles([(f, h)], lam, max_iter=0)
    with pytest.raises(ValueError, match="conjugate"):
        gearoma.refine_poles([(f, h)], lam, conjugate="both")
    with pytest.raises(TypeError, match="refine"):
        gearoma.plscf(f, h, max_order=4).select(refine=1)
    with pytest.raises(ValueError, match="^noise_lags"):
        gearoma.refine_poles([(f, h)], lam, noise_lags=-1)
    with pytest.raises(TypeError, match="^noise_lags"):
        gearoma.plscf(f, h, max_order=4).select(noise_lags=2.5)


@pytest.fixture(scope="module")
def clean_runup():
    """A 60 s, 0 → 1000 rpm run-up of the paper bench at 400 N·m at the two ring sensors, noise-free: long enough
    for the sweep-rate criterion (η ≤ 0.1) at the 645, 810 and 900 Hz modes that orders 4·GMF + c and 5·GMF − c
    cross."""
    return gearoma.simulate_runup(
        400.0, duration=60.0, outputs=["T.ring.tangential", "R.ring.tangential"], noise=0.0, seed=3, progress=False
    )


@pytest.mark.slow
def test_reported_sigma_agrees_with_the_scatter_over_noisy_runups(clean_runup):
    """One simulated run-up, noise-free, plus independent white sensor noise per draw (10 % of each accelerometer
    signal's rms): re-tracked and analysed (orders 4·GMF + c and 5·GMF − c, OBMA with the refinement) draw by
    draw. For every mode found in every draw, the reported σ of f and ζ agrees with the scatter: within ±30 % with
    100 draws (measured 0.87–1.02), the χ² bounds with GEAROMA_FAST's 30. That needs the noise correlation limited
    to the lags at which the COT blocks overlap (`noise_lags`, which analyze passes): estimated up to 16 lags, the
    run-up's deterministic misfit (the same in every draw) counted as correlated noise and σ/scatter was
    1.15–1.41. With less noise that misfit dominates the residual and σ is conservative (1.1–1.5 at 3 %, 2.3–3.6
    at 1 %; docs/algorithms.md §3.6)."""
    bench = gearoma.Bench.paper(400.0)
    gmf, c = bench.gear_mesh_order(), bench.orders()["carrier"]
    rec = clean_runup.to_recording()
    accel = [i for i, n in enumerate(rec.names) if n != "tacho"]
    orders = [4 * gmf + c, 5 * gmf - c]
    ref = gearoma.analyze(rec, orders=orders).modes
    n_draws = 30 if FAST else 100
    runs = []
    for i in range(n_draws):
        rng = np.random.default_rng(900 + i)
        data = np.array(rec.data, dtype=float, copy=True)
        for k in accel:
            data[k] += 0.1 * np.sqrt(np.mean(data[k] ** 2)) * rng.standard_normal(data.shape[1])
        noisy = replace(rec, data=data)
        runs.append(gearoma.analyze(noisy, orders=orders).modes)
    # The modes of the noise-free analysis that every draw finds again (within 1 %).
    found = [f0 for f0 in ref.freq_hz if all(np.min(np.abs(r.freq_hz / f0 - 1)) < 0.01 for r in runs)]
    assert len(found) == 3, ref.freq_hz
    _check_scatter(runs, np.array(found))
