"""Order-based modal analysis on synthetic order functions of a rotating force (seed eq. 4–6) over a run-up."""

from dataclasses import dataclass

import numpy as np
import pytest
from synthetic_frf import model, runup_order_function

import gearoma

M = model()


def crossed(ofs):
    """Modes whose natural frequency some order sweeps through (inside its frequency range)."""
    lo = min(of.freq_hz.min() for of in ofs)
    hi = max(of.freq_hz.max() for of in ofs)
    return (M.freq_hz > lo) & (M.freq_hz < hi)


@pytest.mark.parametrize("compensate", [True, False])
def test_every_crossed_mode_within_0p1_percent_and_5_percent(compensate):
    ofs = [runup_order_function(M, o) for o in (6.0, 10.0)]  # 300–6000 rpm: 30–600 Hz and 50–1000 Hz
    st, r = gearoma.obma(ofs, max_order=80, compensate=compensate)
    want = crossed(ofs)
    assert len(r) == want.sum(), np.round(r.freq_hz, 2)
    assert np.abs(r.freq_hz / M.freq_hz[want] - 1).max() < 1e-3
    assert np.abs(r.damping / M.damping[want] - 1).max() < 0.05
    assert np.all(st.poles(80).real < 0)
    # Shapes (channels of the first order function) match the model's up to a complex factor.
    shapes = r.shapes[: M.shapes.shape[0]]
    assert np.diag(gearoma.mac(shapes, M.shapes[:, want])).min() > 0.99


def test_complex_participation_needs_independent_residues():
    of = runup_order_function(M, 10.0)
    f = of.freq_hz
    data = of.values / (2j * np.pi * f) ** 2
    indep = gearoma.lsfd(f, data, M.poles, conjugate="independent")
    real = gearoma.lsfd(f, data, M.poles, conjugate="real")
    e_indep = np.abs(indep.synthesize(f)[:, 0] - data).max()
    e_real = np.abs(real.synthesize(f)[:, 0] - data).max()
    assert e_indep < 1e-3 * np.abs(data).max() < e_real


def test_the_modes_do_not_depend_on_the_phase_of_each_order_function():
    """An order function's phase moves with the angle's zero (e^{-j2πo} per revolution): OBMA fits each order
    function in a phase reference taken from its data, so the poles and the selected modes stay put, to the rounding
    the order-60 normal equations amplify, and the shapes keep the phases between orders (docs/algorithms.md §3.3).
    Fitted as tracked, the same turn moved the frequencies by up to 0.5 %."""
    ofs = [runup_order_function(M, o, noise=0.01, seed=i) for i, o in enumerate((6.0, 10.0))]
    turns = (2.1, -0.7)
    turned = [type(of)(of.order, of.freq_hz, of.values * np.exp(1j * phi), of.rpm) for of, phi in zip(ofs, turns)]
    st, r = gearoma.obma(ofs, max_order=60)
    st2, r2 = gearoma.obma(turned, max_order=60)
    assert len(r) >= 7
    np.testing.assert_allclose(st2.poles(60), st.poles(60), rtol=1e-6)
    np.testing.assert_allclose(r2.freq_hz, r.freq_hz, rtol=1e-6)
    np.testing.assert_allclose(r2.damping, r.damping, rtol=1e-3)
    # The diagram's shapes: each order function's rows turned by its own phase (up to one sign per mode, which the
    # fit does not fix); the LSFD shapes are scaled per order function, so they do not change.
    expect = st.shapes(60) * np.exp(1j * np.repeat(turns, ofs[0].values.shape[0]))[:, None]
    sign = np.sign(np.real(np.sum(np.conj(expect) * st2.shapes(60), axis=0)))
    np.testing.assert_allclose(st2.shapes(60), expect * sign, atol=1e-3)
    np.testing.assert_allclose(r2.shapes, r.shapes, atol=1e-4)


def test_run_down_order_is_sorted_and_duplicates_are_rejected():
    of = runup_order_function(M, 10.0)
    down = type(of)(of.order, of.freq_hz[::-1].copy(), of.values[:, ::-1].copy(), of.rpm[::-1].copy())
    a = gearoma.obma([of], max_order=60)[1]
    b = gearoma.obma([down], max_order=60)[1]
    np.testing.assert_allclose(a.freq_hz, b.freq_hz, rtol=1e-12)
    f = of.freq_hz.copy()
    f[5] = f[4]
    dup = type(of)(of.order, f, of.values, of.rpm)
    with pytest.raises(ValueError, match=r"order_functions\[0\]\.freq_hz: duplicate"):
        gearoma.obma([dup], max_order=20)


def test_masks_drop_the_rpm_ends_and_the_masked_bands():
    of = runup_order_function(M, 10.0)  # 300–6000 rpm → 50–1000 Hz
    st, r = gearoma.obma([of], max_order=80, mask_hz=[(400.0, 420.0)], mask_ends=0.1)
    f, _ = st.indicator()
    assert f.min() >= 10.0 * (300.0 + 0.1 * 5700.0) / 60 - 1e-9
    assert f.max() <= 10.0 * (6000.0 - 0.1 * 5700.0) / 60 + 1e-9
    assert not np.any((f >= 400.0) & (f <= 420.0))
    # Modes away from the masks are still found.
    assert np.any(np.abs(r.freq_hz / 372.0 - 1) < 1e-3)
    with pytest.raises(ValueError, match="mask_ends"):
        gearoma.obma([of], max_order=10, mask_ends=0.6)


def test_noisy_order_functions():
    # 1 % relative noise on two orders: every mode still found; the close pair's damping is the weakest
    # estimate (one rotating reference), so the tolerances are looser than on clean data.
    ofs = [runup_order_function(M, o, noise=0.01, seed=i) for i, o in enumerate((6.0, 10.0))]
    _, r = gearoma.obma(ofs, max_order=100)
    assert len(r) == M.freq_hz.size, np.round(r.freq_hz, 2)
    assert np.abs(r.freq_hz / M.freq_hz - 1).max() < 2e-3
    assert np.abs(r.damping / M.damping - 1).max() < 0.15


@dataclass(frozen=True)
class TimedOrderFunction:
    """An order function with the times of its lines (what obma reads for the sweep rate)."""

    order: float
    freq_hz: np.ndarray
    values: np.ndarray
    rpm: np.ndarray
    time: np.ndarray


def test_sweep_rate_of_each_mode_and_the_warning_when_the_ramp_is_too_fast():
    of = runup_order_function(M, 10.0)  # linear 300 → 6000 rpm: df/dt = 10·5700/60/T Hz/s
    duration = 20.0
    timed = TimedOrderFunction(of.order, of.freq_hz, of.values, of.rpm, np.linspace(0.0, duration, of.rpm.size))
    with pytest.warns(gearoma.SweepRateWarning, match="needs a"):
        _, r = gearoma.obma([timed], max_order=60)
    rate = 10.0 * 5700.0 / 60.0 / duration
    np.testing.assert_allclose(r.sweep_rate, rate / (2 * r.damping * r.freq_hz) ** 2, rtol=1e-9)
    assert r.sweep_rate.max() > 0.1  # 58 Hz at ζ 1.2 %: η ≈ 24
    # The same profile stretched to the reported length gives η = 0.1 for each mode.
    np.testing.assert_allclose(r.min_duration_s, duration * r.sweep_rate / 0.1, rtol=1e-12)
    # Without times there is no sweep rate (NaN) and no warning.
    _, plain = gearoma.obma([of], max_order=60)
    assert np.all(np.isnan(plain.sweep_rate))


def test_model_order_chosen_from_the_data_finds_every_crossed_mode():
    ofs = [runup_order_function(M, o) for o in (6.0, 10.0)]
    st, r = gearoma.obma(ofs)  # max_order="auto"
    want = crossed(ofs)
    assert len(r) == want.sum(), np.round(r.freq_hz, 2)
    assert np.abs(r.freq_hz / M.freq_hz[want] - 1).max() < 1e-3
    assert int(st.orders.max()) in (8, 12, 16, 24, 32, 48, 64, 96, 128) or int(st.orders.max()) > 96
