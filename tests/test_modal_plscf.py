"""pLSCF, LSCE, stabilization and selection against a synthetic modal model with known poles and shapes."""

import numpy as np
import pytest
from synthetic_frf import add_noise, frf_case

import gearoma

F, H, M = frf_case()  # 2001 lines 0–1000 Hz, 6 outputs × 2 references, accelerance, 9 modes
HN = add_noise(H, 0.02)


def rel(a, b):
    return np.abs(np.asarray(a) / np.asarray(b) - 1)


def check(result, freq, damping, f_tol, z_tol):
    assert len(result) == len(freq), f"found {np.round(result.freq_hz, 2)} Hz, truth {freq}"
    assert rel(result.freq_hz, freq).max() <= f_tol, rel(result.freq_hz, freq)
    assert rel(result.damping, damping).max() <= z_tol, rel(result.damping, damping)


@pytest.mark.parametrize("constraint", ["a0", "an"])
def test_clean_data_gives_every_mode_to_1e6(constraint):
    r = gearoma.plscf(F, H, max_order=60, constraint=constraint).select()
    check(r, M.freq_hz, M.damping, 1e-6, 1e-6)
    # Shapes from LSFD match the model's real shapes.
    assert np.diag(gearoma.mac(r.shapes, M.shapes)).min() > 0.9999


def test_poles_keep_the_stable_sign_and_match_the_truth_as_complex_numbers():
    st = gearoma.plscf(F, H, max_order=40)
    lam = st.poles(40)
    assert np.all(lam.real < 0) and np.all(lam.imag > 0)
    for p in M.poles:  # not mirrored: the complex pole itself, not −conj(λ)
        assert np.min(np.abs(lam - p)) < 1e-5 * abs(p)
    np.testing.assert_allclose(st.freq_hz(40), np.abs(lam) / (2 * np.pi))
    np.testing.assert_allclose(st.damping(40), -lam.real / np.abs(lam))


def test_two_percent_noise_order_60():
    st = gearoma.plscf(F, HN, max_order=60)
    r = st.select()
    # Nine modes, no spurious one, the 205/212 Hz pair separated.
    check(r, M.freq_hz, M.damping, 5e-4, 0.05)
    assert np.sum((r.freq_hz > 200) & (r.freq_hz < 220)) == 2
    assert np.all(r.cluster_size >= 0.3 * 60)
    assert np.all(r.spread_freq_hz < 0.01 * r.freq_hz)


def test_noisy_data_with_the_an_constraint_still_finds_the_modes():
    # α_n = I is known to give more spurious poles, but the selected modes stay accurate.
    r = gearoma.plscf(F, HN, max_order=60, constraint="an").select()
    check(r, M.freq_hz, M.damping, 5e-4, 0.05)


@pytest.mark.parametrize("noise", [0.0, 0.02])
def test_non_uniform_grid(noise):
    idx = np.sort(np.random.default_rng(1).choice(F.size, int(0.6 * F.size), replace=False))
    h = HN if noise else H
    r = gearoma.plscf(F[idx], h[..., idx], max_order=60).select()
    if noise:
        check(r, M.freq_hz, M.damping, 5e-4, 0.05)
    else:
        check(r, M.freq_hz, M.damping, 1e-6, 1e-6)


def test_band_clean():
    band = (100.0, 500.0)
    inside = (M.freq_hz > band[0]) & (M.freq_hz < band[1])
    r = gearoma.plscf(F, H, max_order=60, band=band).select()
    # The modes outside the band (96 and 575 Hz) are absorbed by spare poles: the 1e-6 holds inside.
    check(r, M.freq_hz[inside], M.damping[inside], 1e-6, 1e-6)
    assert np.all((r.freq_hz >= band[0]) & (r.freq_hz <= band[1]))


def test_band_noisy():
    band = (100.0, 500.0)
    inside = (M.freq_hz > band[0]) & (M.freq_hz < band[1])
    r = gearoma.plscf(F, HN, max_order=60, band=band).select()
    # 455 Hz (6 % damping) has its half-power band at the band's top: with z = e^{jωΔt} it read 0.15 % low on
    # every noise seed (the image of its conjugate pole just above the band); the bilinear map has no images.
    check(r, M.freq_hz[inside], M.damping[inside], 5e-4, 0.05)
    assert np.sum((r.freq_hz > 200) & (r.freq_hz < 220)) == 2


@pytest.mark.parametrize(
    "step",
    ["plain", "band", "weights", "both constraints", "lsce"],
)
def test_no_processing_step_biases_damping_by_2_percent_on_clean_data(step):
    if step == "plain":
        r = gearoma.plscf(F, H, max_order=60).select()
    elif step == "band":
        r = gearoma.plscf(F, H, max_order=60, band=(30.0, 800.0)).select()
    elif step == "weights":
        # 1/|H| per output (the usual noise-level weighting); the 0 Hz line, where accelerance is 0, gets 0.
        mag = np.abs(H).mean(axis=1)
        w = np.divide(1.0, mag, out=np.zeros_like(mag), where=mag > 0)
        r = gearoma.plscf(F, H, max_order=60, weights=w).select()
    elif step == "both constraints":
        r = gearoma.plscf(F, H, max_order=60, constraint="an").select()
    else:
        r = gearoma.lsce(F, H, max_order=60).select()
    check(r, M.freq_hz, M.damping, 1e-4, 0.02)


def test_lsce_agrees_with_plscf_on_clean_data():
    a = gearoma.lsce(F, H, max_order=60).select()
    b = gearoma.plscf(F, H, max_order=60).select()
    assert len(a) == len(b) == 9
    assert rel(a.freq_hz, b.freq_hz).max() < 1e-6
    assert rel(a.damping, b.damping).max() < 1e-5


def test_single_reference_two_dimensional_frf():
    h = H[:, 0, :]
    r = gearoma.plscf(F, h, max_order=60).select()
    check(r, M.freq_hz, M.damping, 1e-6, 1e-5)


def test_labels_letters_and_multilevel_stability():
    st = gearoma.plscf(F, HN, max_order=40)
    one = st.labels()
    three = st.labels(levels=3)
    assert all(set(lab) <= set("ofdvs") for lab in one)
    assert all(np.all(lab == "o") for lab in three[:3])
    # Stable against three previous orders implies stable against the previous one.
    for a, b in zip(one, three):
        assert np.all((b != "s") | (a == "s"))
    assert sum(np.sum(lab == "s") for lab in three) < sum(np.sum(lab == "s") for lab in one)


def test_manual_selection_picks_the_nearest_stable_poles():
    st = gearoma.plscf(F, H, max_order=60)
    r = st.select(freqs=[205.5, 290.2])
    np.testing.assert_allclose(r.freq_hz, [205.0, 290.0], rtol=1e-6)
    with pytest.raises(ValueError, match="freqs"):
        st.select(freqs=[5000.0])  # beyond the data: no pole in any order


def test_lsfd_reconstructs_the_frf_and_mac_is_a_normalised_inner_product():
    r = gearoma.plscf(F, H, max_order=60).select()
    fit = gearoma.lsfd(F, H, r.poles)
    err = np.abs(fit.synthesize(F[1:]) - H[..., 1:]).max() / np.abs(H).max()
    assert err < 1e-5
    a = np.random.default_rng(0).standard_normal((6, 3)) + 1j * np.random.default_rng(1).standard_normal((6, 3))
    m = gearoma.mac(a, a * (2 - 1j))
    np.testing.assert_allclose(np.diag(m), 1.0)
    assert np.all((m >= 0) & (m <= 1 + 1e-12))
    np.testing.assert_allclose(m, m.T, atol=1e-12)


def test_result_table_csv_and_plot(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    st = gearoma.plscf(F, H, max_order=30)
    r = st.select()
    assert r.table().count("\n") == len(r)
    r.to_csv(tmp_path / "modes.csv")
    rows = (tmp_path / "modes.csv").read_text().strip().splitlines()
    assert len(rows) == len(r) + 1 and float(rows[1].split(",")[1]) == pytest.approx(r.freq_hz[0])
    ax = st.plot()
    n_poles = sum(st.poles(n).size for n in st.orders)
    assert sum(len(line.get_xdata()) for line in ax.get_lines()) == n_poles
    _f, cmif = st.indicator()
    np.testing.assert_allclose(cmif, np.linalg.svd(np.moveaxis(H, -1, 0), compute_uv=False)[:, 0])
