"""Selection in the core against its NumPy reference (the former Python selection), the linear assignment against
SciPy, and the reported noise standard deviations against the scatter over noisy draws (Monte Carlo)."""

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment
from scipy.stats import chi2
from select_numpy import Reference
from synthetic_frf import add_noise, frf_case, model, runup_order_function

import gearoma
from gearoma import _core

F, H, M = frf_case()  # 2001 lines 0–1000 Hz, 6 outputs × 2 references, accelerance, 9 modes


def diagrams():
    """A noisy FRF diagram (one grid) and an OBMA diagram (order functions on their own ranges, noisy)."""
    yield "frf", gearoma.plscf(F, add_noise(H, 0.02), max_order=60)
    ofs = [runup_order_function(M, o, noise=0.01, seed=i) for i, o in enumerate((6.0, 10.0))]
    yield "obma", gearoma.obma(ofs, max_order=60, tol_mac=0.1)[0]


@pytest.mark.parametrize("case", ["frf", "obma"])
@pytest.mark.parametrize("levels", [1, 2])
def test_core_selection_makes_the_same_picks_as_the_numpy_reference(case, levels):
    st = dict(diagrams())[case]
    tol = dict(tol_freq=0.01, tol_damping=0.05, tol_mac=0.1 if case == "obma" else 0.02, levels=levels)
    ref = Reference(st)
    for got, want in zip(st.labels(**tol), ref.labels(**tol)):
        np.testing.assert_array_equal(got, want)
    r = st.select(**tol, uncertainty=False)
    f, z, sf, sz, n = ref.select(**tol)
    assert len(r) == f.size and len(r) > 0
    np.testing.assert_allclose(r.freq_hz, f, rtol=1e-12)
    np.testing.assert_allclose(r.damping, z, rtol=1e-12)
    np.testing.assert_allclose(r.spread_freq_hz, sf, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r.spread_damping, sz, rtol=1e-9, atol=1e-15)
    np.testing.assert_array_equal(r.cluster_size, n)


def test_automatic_selection_finds_the_truth_on_noisy_frfs():
    r = gearoma.plscf(F, add_noise(H, 0.02), max_order=60).select()
    assert len(r) == M.freq_hz.size
    assert np.abs(r.freq_hz / M.freq_hz - 1).max() < 1e-3
    assert np.abs(r.damping / M.damping - 1).max() < 0.05
    assert np.all(r.freq_std > 0) and np.all(r.damping_std > 0)


def test_linear_assignment_matches_scipy_and_forbids_inf_pairs():
    rng = np.random.default_rng(3)
    for shape in [(4, 4), (3, 6), (7, 2), (1, 5)]:
        c = rng.uniform(-2, 5, shape)
        cols = _core.linear_assignment(c)
        r, k = linear_sum_assignment(c)
        assert c[r, k].sum() == pytest.approx(c[np.arange(shape[0])[cols >= 0], cols[cols >= 0]].sum(), rel=1e-12)
        assert (cols >= 0).sum() == min(shape)
    # A forbidden pair is left unpaired rather than forced.
    c = np.array([[1.0, np.inf], [np.inf, np.inf]])
    np.testing.assert_array_equal(_core.linear_assignment(c), [0, -1])
    with pytest.raises(ValueError, match="cost"):
        _core.linear_assignment(np.array([[np.nan]]))


def _ratio_bounds(n_draws: int, p: float = 0.995):
    """Bounds of reported σ / sample σ that a correct σ meets with probability 2p − 1 (χ² with n − 1 dof)."""
    dof = n_draws - 1
    return np.sqrt(dof / chi2.ppf(p, dof)), np.sqrt(dof / chi2.ppf(1 - p, dof))


def _scatter(runs, truth_hz):
    """(sample σ, RMS reported σ) of frequency and damping per true mode over `runs` (ModalResults)."""
    est, rep = [], []
    for r in runs:
        j = [int(np.argmin(np.abs(r.freq_hz - f0))) for f0 in truth_hz]
        assert np.all(np.abs(r.freq_hz[j] / truth_hz - 1) < 0.01), r.freq_hz
        est.append(np.column_stack([r.freq_hz[j], r.damping[j]]))
        rep.append(np.column_stack([r.freq_std[j], r.damping_std[j]]))
    est, rep = np.array(est), np.array(rep)
    return est.std(axis=0, ddof=1), np.sqrt((rep**2).mean(axis=0))


@pytest.mark.parametrize("max_order", [40, 100])
def test_reported_sigma_agrees_with_the_scatter_over_noisy_frfs(max_order):
    """40 draws of white complex noise (5 % of the mean |H|) on 1001 lines: for every mode, the reported σ of f and ζ
    lies within the 99 % χ² bounds of the scatter of the automatic selection's estimates; also fitted up to order
    100, 2.5× what the 9 modes need (an order `max_order="auto"` may reach), where, before the noise came from the
    order of least output error and σ from the median over cluster members, the highest order's spurious poles
    beside the lines put σ at 2–2700× the scatter (docs/algorithms.md §3.6)."""
    f, h, m = frf_case(n_lines=1001)
    f, h = f[1:], h[..., 1:]
    n_draws, level = 40, 0.05 * np.abs(h).mean()
    runs = []
    for i in range(n_draws):
        rng = np.random.default_rng(100 + i)
        noisy = h + level * (rng.standard_normal(h.shape) + 1j * rng.standard_normal(h.shape)) / np.sqrt(2)
        runs.append(gearoma.plscf(f, noisy, max_order=max_order, min_order=20).select())
    sample, reported = _scatter(runs, m.freq_hz)
    lo, hi = _ratio_bounds(n_draws)
    ratio = reported / sample
    assert np.all((ratio > lo) & (ratio < hi)), np.round(ratio, 2)


def test_reported_sigma_bounds_the_scatter_over_noisy_order_functions():
    """OBMA without the refinement (pLSCF σ) on two orders of a run-up with white noise (2 % of the mean |O|) on each
    order function: the reported σ is conservative, never below the 99 % χ² bound of the scatter. It is 3–9× too
    large there (docs/algorithms.md §3.6): the real-coefficient numerator only approximates the independent λ and λ*
    residues, and that misfit counts as noise (the refined poles' σ, tests/test_modal_refine.py, has no such limit).
    The close pair (205/212 Hz), which one rotating reference does not separate, is left out."""
    m = model()
    truth = m.freq_hz[[0, 1, 2, 5, 6, 7]]
    clean = [runup_order_function(m, o, n=800) for o in (6.0, 10.0)]
    n_draws = 20
    runs = []
    for i in range(n_draws):
        rng = np.random.default_rng(500 + i)
        ofs = []
        for of in clean:
            s = 0.02 * np.abs(of.values).mean()
            e = rng.standard_normal(of.values.shape) + 1j * rng.standard_normal(of.values.shape)
            ofs.append(type(of)(of.order, of.freq_hz, of.values + s * e / np.sqrt(2), of.rpm))
        runs.append(gearoma.obma(ofs, max_order=60, min_order=30, refine=False)[1])
    sample, reported = _scatter(runs, truth)
    lo, _ = _ratio_bounds(n_draws)
    ratio = reported / sample
    assert np.all(ratio > lo), np.round(ratio, 2)
