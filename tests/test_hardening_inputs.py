"""Bad input named as the user spelled it, and no silent garbage (issue 12, "Defects found").

Each case is a reproducer of the issue: the exception type and a message that starts with the argument's name.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from synthetic_frf import frf_case, model, runup_order_function

import gearoma


@pytest.fixture(scope="module")
def frf():
    f, h, _ = frf_case(n_lines=401, f_max=700.0, n_out=4)
    return f[1:], h[..., 1:]


@pytest.fixture(scope="module")
def order_functions():
    return [runup_order_function(model(), o, n=300) for o in (6.0, 10.0)]


def _system(**kw):
    m = np.eye(3)
    args = dict(
        mass=m,
        damping=(1.0, 1e-5),
        stiffness=1e5 * m,
        mesh_vectors=np.ones((3, 1)),
        load=np.zeros(3),
        k_mean=[1e5],
        contact_ratio=[1.6],
        offset=[0.0],
        mesh_order=10.0,
        duration=0.01,
        progress=False,
    )
    args.update(kw)
    return gearoma.simulate_system(**args)


BIG = 2**63  # one past the largest 64-bit signed integer

NAMED = [
    # Messages that named the wrong argument.
    (
        lambda c: gearoma.order_function(c.x, c.fs, c.a, 3.0, method="tvdft", compensate=[0]),
        ValueError,
        "compensate: must be finite and > 0, got 0",
    ),
    (lambda c: gearoma.order_function(c.x, c.fs, c.a, np.inf), ValueError, "order: must be finite and > 0"),
    (lambda c: gearoma.obma(None, max_order=10), TypeError, "order_functions: expected an"),
    (lambda c: gearoma.obma(c.ofs, max_order=10, mask_hz=[(np.nan, 1.0)]), ValueError, "mask_hz: must be finite"),
    (
        lambda c: gearoma.obma(c.ofs, max_order=10, mask_hz=[(300.0, 200.0)]),
        ValueError,
        r"mask_hz: expected \(low, high\) with low < high",
    ),
    (lambda c: gearoma.obma(c.ofs, max_order=10, mask_hz=[(1.0,)]), TypeError, "mask_hz: expected a pair"),
    (lambda c: gearoma.obma(c.ofs, max_order=10, mask_hz=(100.0, 200.0)), TypeError, "mask_hz:"),
    (
        lambda c: gearoma.simulate_runup(-5.0, duration=0.01, progress=False),
        ValueError,
        r"bench: -5.0 is no bench load \(load: must be",
    ),
    (
        lambda c: gearoma.simulate_many([200.0, -5.0], duration=0.01, progress=False),
        ValueError,
        r"benches_or_loads\[1\]: -5.0 is no bench load",
    ),
    (lambda c: gearoma.lsce(c.f, c.h, max_order=4, skip=10**6), ValueError, "skip: 1000000 leaves none"),
    (lambda c: gearoma.lsce(c.f, c.h, max_order=4, n_samples=5), ValueError, "n_samples: order 4 needs"),
    (lambda c: gearoma.lsce(c.f, c.h, max_order=500), ValueError, "max_order:"),
    # Integers past 64 bits: a ValueError naming the argument, never a bare OverflowError.
    (lambda c: gearoma.ShaftAngle.from_tacho(np.zeros(10), 1.0, ppr=BIG), ValueError, "ppr: .*64-bit"),
    (lambda c: gearoma.Stage(n_planets=BIG), ValueError, "n_planets: .*64-bit"),
    (lambda c: gearoma.plscf(c.f, c.h, max_order=5, min_order=BIG), ValueError, "min_order: .*64-bit"),
    (lambda c: gearoma.lsce(c.f, c.h, max_order=5, skip=BIG), ValueError, "skip: .*64-bit"),
    (
        lambda c: gearoma.vold_kalman(c.x, c.fs, c.a, [3.0], bandwidth_hz=5.0, decimation=BIG),
        ValueError,
        "decimation: .*64-bit",
    ),
    (lambda c: gearoma.resample_to_angle(c.x, c.fs, c.a, samples_per_rev=BIG), ValueError, "samples_per_rev: .*64-bit"),
    (lambda c: gearoma.set_num_threads(BIG), ValueError, "n: must be <= 1024"),
    # What used to panic in the core (capacity overflow, a shape assertion) is a ValueError naming the argument.
    (lambda c: gearoma.plscf(c.f, c.h, max_order=BIG - 1), ValueError, "max_order: .* unknowns"),
    (lambda c: gearoma.obma(c.ofs, max_order=2**62), ValueError, "max_order: .* unknowns"),
    (lambda c: _system(stiffness=np.eye(2)), ValueError, r"stiffness: expected shape \(3, 3\)"),
    (lambda c: _system(mesh_vectors=np.ones((2, 1))), ValueError, "mesh_vectors: expected 3 rows"),
    # Silent garbage.
    (lambda c: gearoma.lsfd(c.f, c.h, np.repeat(model().poles[:2], 2)), ValueError, "poles: poles 0 and 1 coincide"),
    (
        lambda c: gearoma.mac(np.array([1.0, np.nan]), np.array([1.0, 2.0])),
        ValueError,
        r"a: contains a non-finite value at index \(1,\)",
    ),
    (lambda c: gearoma.mac(np.ones(2), np.array([np.inf, 2.0])), ValueError, "b: contains"),
    (
        lambda c: gearoma.FrequencyResponse([1.0, np.nan, 3.0], np.ones((1, 1, 3)), ("o",), ("r",)),
        ValueError,
        "freq_hz: contains a non-finite value",
    ),
    (
        lambda c: gearoma.FrequencyResponse(["1", "2", "3"], np.ones((1, 1, 3)), ("o",), ("r",)),
        TypeError,
        "freq_hz: expected a real numeric array",
    ),
    (
        lambda c: gearoma.FrequencyResponse([1.0, 2.0], np.full((1, 1, 2), np.inf), ("o",), ("r",)),
        ValueError,
        "frf: contains a non-finite value",
    ),
    (
        lambda c: gearoma.FrequencyResponse([1.0, 2.0], [[["a", "b"]]], ("o",), ("r",)),
        TypeError,
        "frf: expected a numeric array",
    ),
    # Options a method does not use are still checked.
    (
        lambda c: gearoma.order_function(c.x, c.fs, c.a, 3.0, method="tvdft", bandwidth_hz=-1.0),
        ValueError,
        "bandwidth_hz: must be finite and > 0",
    ),
    (
        lambda c: gearoma.order_function(c.x, c.fs, c.a, 3.0, bandwidth_orders=np.nan),
        ValueError,
        "bandwidth_orders: must be finite and > 0",
    ),
    (lambda c: gearoma.order_function(c.x, c.fs, c.a, 3.0, decimation=0), ValueError, "decimation: must be"),
    (lambda c: gearoma.obma(c.ofs, max_order=10, compensate=1), TypeError, "compensate: expected a bool"),
    (lambda c: gearoma.lsfd(c.f, c.h, model().poles[:2], residuals="no"), TypeError, "residuals:"),
    # Options are lower case everywhere.
    (lambda c: gearoma.spectrogram(c.x, c.fs, window="HAMMING"), ValueError, "window: unknown value 'HAMMING'"),
    # A delay in mesh cycles has the domain [0, 1).
    (lambda c: gearoma.Bench.paper(200, gamma_rs=-5), ValueError, r"gamma_rs: must be in \[0, 1\)"),
    (lambda c: gearoma.Bench.paper(200, gamma_rs=1.0), ValueError, r"gamma_rs: must be in \[0, 1\)"),
]


@pytest.fixture(scope="module")
def case(reproducer, frf, order_functions):
    x, fs, a, _ = reproducer
    return SimpleNamespace(x=x, fs=fs, a=a, f=frf[0], h=frf[1], ofs=order_functions)


@pytest.mark.parametrize("call,exc,match", NAMED)
def test_bad_input_is_refused_naming_the_argument(case, call, exc, match):
    with pytest.raises(exc, match=rf"^{match}"):
        call(case)


def test_the_refused_inputs_have_working_neighbours(reproducer, frf, order_functions):
    """The same calls with valid values work, so each refusal above is about the value, not the call."""
    x, fs, a, _ = reproducer
    f, _ = frf
    of = gearoma.order_function(x, fs, a, 3.0, method="tvdft", compensate=[7.3])
    assert np.abs(of.values).mean() == pytest.approx(1.0, rel=0.02)  # order 3 has unit amplitude
    _, r = gearoma.obma(order_functions, max_order=60, mask_hz=[(200.0, 210.0)])
    assert np.abs(r.freq_hz / model().freq_hz - 1).max() < 1e-3
    assert gearoma.mac(np.array([1.0, 2.0]), np.array([2.0, 4.0])) == pytest.approx(1.0)
    assert gearoma.spectrogram(x, fs, window="hamming")[2].shape[0] == 1251
    m = model(4)
    fit = gearoma.lsfd(f, m.frf(f, kind="receptance"), m.poles, residuals=False)
    want = np.moveaxis(m.residues(), 0, -1)  # (n_out, n_ref, n_modes)
    assert np.abs(fit.residues - want).max() < 1e-8 * np.abs(want).max()
    assert gearoma.Bench.paper(200, gamma_rs=0.25).params()["gamma_rs"] == 0.25
