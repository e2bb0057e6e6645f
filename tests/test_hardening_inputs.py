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


# --- found by the strategy-table entries of issues 13-16's names (make fuzz) ------------------------------------


@pytest.mark.parametrize(
    "kwargs,exc,name",
    [
        ({"data": [[1.0, 2.0], [3.0]]}, TypeError, "data"),  # ragged: was NumPy's message
        ({"fs": "1.0"}, TypeError, "fs"),  # was accepted as 1.0 Hz
        ({"names": None}, TypeError, "names"),  # was "'NoneType' object is not iterable"
        ({"names": "ab"}, TypeError, "names"),  # was read as the names 'a', 'b'
        ({"units": 3}, TypeError, "units"),
        ({"sensitivity": "ab"}, TypeError, "sensitivity"),  # was "could not convert string to float"
        ({"tacho_channel": 3}, TypeError, "tacho_channel"),
        ({"metadata": "ab"}, TypeError, "metadata"),  # was dict()'s message
        ({"metadata": 3}, TypeError, "metadata"),
        ({"start_time": "0"}, TypeError, "start_time"),
    ],
)
def test_recording_refuses_bad_fields_by_name(kwargs, exc, name):
    args = dict(data=np.zeros((2, 10)), fs=100.0, names=("a", "b"), units=("V", "V"))
    args.update(kwargs)
    with pytest.raises(exc, match=rf"^{name}:"):
        gearoma.Recording(**args)


@pytest.mark.parametrize(
    "kwargs,exc,name",
    [
        ({"outputs": 3}, TypeError, "outputs"),  # was "object of type 'int' has no len()"
        ({"references": None}, TypeError, "references"),
        ({"outputs": ("a", "b", "c")}, ValueError, "outputs"),  # was "outputs/references:"
        ({"references": ("r0", "r1")}, ValueError, "references"),
        ({"unit": None}, TypeError, "unit"),  # was accepted
        ({"metadata": [1, 2]}, TypeError, "metadata"),
    ],
)
def test_frequency_response_refuses_bad_fields_by_name(kwargs, exc, name):
    args = dict(freq_hz=np.arange(1.0, 6.0), frf=np.ones((2, 1, 5), complex), outputs=("o0", "o1"), references=("r0",))
    args.update(kwargs)
    with pytest.raises(exc, match=rf"^{name}:"):
        gearoma.FrequencyResponse(**args)


def test_a_damping_law_checks_its_coefficients_and_the_ratio_it_gives():
    with pytest.raises(ValueError, match=r"^zeta0: must be finite"):
        gearoma.DampingLaw(float("nan"), 0.0)
    with pytest.raises(TypeError, match=r"^zeta1:"):
        gearoma.DampingLaw(0.02, "1e-5")
    law = gearoma.DampingLaw(0.01, -1e-4)  # negative beyond 100 N·m
    assert law(50.0) == pytest.approx(0.005)
    with pytest.raises(ValueError, match=r"^load: the law zeta0 \+ zeta1·load gives -0.07 at 800 N·m"):
        law(800.0)
    with pytest.raises(ValueError, match=r"^load:"):
        gearoma.Bench.paper(800.0, damping="modal", zeta=law)


def test_task_error_pickles_with_its_failures_and_results():
    import pickle

    failures = [gearoma.TaskFailure(1, "bench 1 (load 400 N·m)", gearoma.NumericalError("diverged"))]
    err = gearoma.TaskError("simulate_many", failures, [1.0, None])
    back = pickle.loads(pickle.dumps(err))  # was TypeError: __init__() missing 2 required positional arguments
    assert str(back) == str(err) and back.results == [1.0, None]
    assert back.failures[0].input == failures[0].input and type(back.failures[0].error) is gearoma.NumericalError


def test_calibration_methods_and_readers_name_their_arguments(tmp_path):
    cal = gearoma.Calibration.load("table5")
    with pytest.raises(ValueError, match=r"^threshold: must be finite and > 0"):
        cal.poorly_determined(float("nan"))  # NaN returned every direction
    with pytest.raises(ValueError, match=r"^source: not valid JSON"):
        gearoma.Calibration.from_json("{")  # was a bare JSONDecodeError
    with pytest.raises(ValueError, match=r"^source: a damaged gearoma calibration \(KeyError"):
        gearoma.Calibration.from_json('{"format": "gearoma.calibration/1"}')  # was KeyError
    with pytest.raises(TypeError, match=r"^source:"):
        gearoma.Calibration.from_json(3)


def test_analysis_batch_and_analyze_many_name_their_arguments(tmp_path):
    rec = gearoma.Recording(np.zeros((1, 10)), 100.0, ["a"], ["V"])
    with pytest.raises(TypeError, match=r"^out_dir: expected a directory path"):
        gearoma.analyze_many([rec], out_dir=3, progress=False)  # was Path()'s message
    batch = gearoma.analyze_many([rec], progress=False)  # no tacho: fails alone, reported
    with pytest.raises(ValueError, match=r"^i: must be <= 0"):
        batch.modes(1)  # was IndexError
    with pytest.raises(TypeError, match=r"^i: expected an integer"):
        batch.modes("0")
    (tmp_path / "manifest.json").write_bytes(b"\x00\xff")
    with pytest.raises(ValueError, match=r"^out_dir: .* is not valid JSON"):
        gearoma.AnalysisBatch.load(tmp_path)  # was UnicodeDecodeError


def test_detect_orders_default_band_and_a_map_too_small_to_search(reproducer):
    x, fs, a, _ = reproducer
    found = gearoma.detect_orders(x, fs, a, revs_per_block=2.0)  # the default max_order fits the map's own limit
    assert len(found) and found.values.max() <= 0.4 * fs * 60 / a.top_rpm
    with pytest.raises(ValueError, match=r"^max_order: 3 orders at 1 revs_per_block give a map of 4 lines"):
        gearoma.detect_orders(x, fs, a, max_order=3.0, revs_per_block=1.0)  # was "values: shape ..."


def test_modes_below_a_bound_refuse_a_bound_that_selects_nothing():
    m = gearoma.Stage.lin_parker_1999().modes()
    for bad in (-1.0, 0.0, float("nan")):
        with pytest.raises(ValueError, match=r"^max_hz: must be > 0 Hz"):
            m.multiplets(max_hz=bad)  # was an empty list
    assert len(m.multiplets(max_hz=float("inf"))) == len(m.multiplets())
