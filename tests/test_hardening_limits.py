"""Resource limits and thread determinism (issue 12, docs/api.md "Limits" and "Threads").

Every input-driven size is checked against the memory limit before anything is allocated (a ValueError naming the
argument and the size it would need, never an abort of the interpreter); the thread pool is bounded; and every
result is the same, bit for bit, on 1, 2 or 3 threads.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from synthetic_frf import add_noise, frf_case, model, runup_order_function

import gearoma

GIB = 2.0**30


def _needs(exc: pytest.ExceptionInfo, name: str) -> float:
    """The size in GiB the error says the array would need; the message must start with `name`."""
    msg = str(exc.value)
    m = re.match(rf"^{name}: needs an array of ([0-9.e+]+) values \(([0-9.]+) GiB\), above the memory limit", msg)
    assert m, msg
    return float(m.group(2))


@pytest.mark.parametrize(
    "call",
    [
        lambda x, fs, a: gearoma.resample_to_angle(x, fs, a, samples_per_rev=2**31),
        lambda x, fs, a: gearoma.order_map(x, fs, a, max_order=10.0, samples_per_rev=2**31),
        lambda x, fs, a: gearoma.order_function(x, fs, a, 3.0, samples_per_rev=2**31),
    ],
)
def test_samples_per_rev_past_the_memory_limit_says_how_much_it_needs(reproducer, call):
    x, fs, a, _ = reproducer
    with pytest.raises(ValueError) as exc:
        call(x, fs, a)
    lo, hi = a.revolutions
    want = (math.floor((hi - lo) * 2**31) + 1) * 8 / GIB  # one float64 per output sample
    assert _needs(exc, "samples_per_rev") == pytest.approx(want, abs=0.1)


@pytest.mark.parametrize(
    "call,name",
    [
        (lambda x, fs, a: gearoma.order_map(x, fs, a, max_order=1e15), "max_order"),
        (lambda x, fs, a: gearoma.order_function(x, fs, a, 3.0, method="tvdft", compensate=[1e9]), "compensate"),
        (lambda x, fs, a: gearoma.order_function(x, fs, a, 3.0, max_order=1e300), "max_order"),
    ],
)
def test_orders_beyond_the_usable_band_are_refused_before_any_grid_is_planned(reproducer, call, name):
    x, fs, a, _ = reproducer
    with pytest.raises(ValueError, match=rf"^{name}: order .* reaches .* Hz at the top speed, above the usable band"):
        call(x, fs, a)


def _tiny_system():
    m = np.eye(2)
    return dict(
        mass=m,
        damping=0.01 * m,
        stiffness=1e4 * m,
        mesh_vectors=np.array([[1.0], [-1.0]]),
        load=np.zeros(2),
        k_mean=[1e4],
        contact_ratio=[1.6],
        offset=[0.0],
        mesh_order=10.0,
        fs=20_000.0,
        progress=False,
    )


@pytest.mark.parametrize(
    "call,name,gib",
    [
        (lambda: gearoma.simulate_runup(200.0, duration=1e6, progress=False), "duration", 1e10 * 8 / GIB),
        (lambda: gearoma.simulate_system(**_tiny_system(), duration=1e300), "duration", None),
        # A callable speed is sampled in Python at the output rate: the same check, before numpy allocates.
        (lambda: gearoma.simulate_runup(200.0, speed=lambda t: 0 * t + 600, duration=1e7), "duration", None),
        (lambda: gearoma.simulate_system(**_tiny_system(), duration=0.1, tacho_ppr=2**40), "tacho_ppr", None),
    ],
)
def test_simulation_lengths_past_the_memory_limit_name_their_argument(call, name, gib):
    with pytest.raises(ValueError, match=rf"^{name}: needs an array of") as exc:
        call()
    if gib is not None:
        assert _needs(exc, name) == pytest.approx(gib, abs=0.1)


def test_the_memory_limit_is_settable_and_restorable(reproducer):
    x, fs, a, _ = reproducer
    default = gearoma.get_memory_limit()
    assert default == 16 * 2**30
    spr = 2**16  # about 2.6 M output samples: 21 MB, above a 16 MiB limit
    try:
        gearoma.set_memory_limit(16 * 2**20)
        assert gearoma.get_memory_limit() == 16 * 2**20
        with pytest.raises(ValueError, match=r"^samples_per_rev: needs an array .* limit of 16.0 MiB per array"):
            gearoma.resample_to_angle(x, fs, a, samples_per_rev=spr)
    finally:
        gearoma.set_memory_limit(default)
    theta, y = gearoma.resample_to_angle(x, fs, a, samples_per_rev=spr)
    assert y.shape == theta.shape and theta.size > 2_500_000
    with pytest.raises(ValueError, match=r"^bytes: must be >= 1048576"):
        gearoma.set_memory_limit(1000)
    with pytest.raises(TypeError, match=r"^bytes:"):
        gearoma.set_memory_limit(1.5e9)
    assert gearoma.get_memory_limit() == default


def test_the_thread_pool_is_bounded_and_a_refused_size_leaves_the_pool_working(reproducer):
    x, fs, a, _ = reproducer
    before = gearoma.get_num_threads()
    for n in (100_000, gearoma._core.MAX_THREADS + 1):
        with pytest.raises(ValueError, match=r"^n: must be <= 1024"):
            gearoma.set_num_threads(n)
        with pytest.raises(ValueError, match=r"^n: must be in 0..=1024 threads"):
            gearoma._core.set_num_threads(n)
    assert gearoma.get_num_threads() == before
    m = gearoma.order_map(x, fs, a, max_order=10.0)
    assert np.isfinite(m.values).all()


def _results() -> dict[str, np.ndarray]:
    """Every parallel kernel on small inputs: the diagram's poles (pLSCF, LSCE, OBMA), order functions by the three
    methods, an order map, a resampling, a spectrogram, a simulation."""
    mdl = model()
    f, h, _ = frf_case(n_lines=801, f_max=700.0, n_out=4)
    f, h = f[1:], add_noise(h[..., 1:], 0.02)
    out: dict[str, np.ndarray] = {}
    st = gearoma.plscf(f, h, max_order=30)
    out["plscf"] = np.concatenate([st.poles(n) for n in st.orders])
    st = gearoma.lsce(f, h, max_order=20)
    out["lsce"] = np.concatenate([st.poles(n) for n in st.orders])
    ofs = [runup_order_function(mdl, o) for o in (6.0, 10.0)]
    st2, modes = gearoma.obma(ofs, max_order=40)
    out["obma"] = np.concatenate([st2.poles(n) for n in st2.orders] + [modes.freq_hz])
    return out


def _signal_results(x, fs, a) -> dict[str, np.ndarray]:
    out = {}
    for method, kw in (("cot", {}), ("tvdft", {"compensate": [7.3]}), ("vold_kalman", {"bandwidth_hz": 5.0})):
        out[method] = gearoma.order_function(x, fs, a, 3.0, method=method, **kw).values
    out["map"] = gearoma.order_map(x, fs, a, max_order=20.0).values
    out["resample"] = gearoma.resample_to_angle(x, fs, a, samples_per_rev=64)[1]
    out["spectrogram"] = gearoma.spectrogram(np.vstack([x, x[::-1]]), fs, resolution=10.0)[2]
    run = gearoma.simulate_runup(200.0, rpm=(0, 300), duration=0.05, progress=False)
    out["simulation"] = np.vstack(list(run.channels.values()))
    return out


def test_every_result_is_the_same_bit_for_bit_on_one_two_or_three_threads(reproducer):
    x, fs, a, _ = reproducer
    runs = []
    try:
        for n in (1, 2, 3):
            gearoma.set_num_threads(n)
            runs.append({**_results(), **_signal_results(x, fs, a)})
    finally:
        gearoma.set_num_threads(0)
    for name, ref in runs[0].items():
        for other in runs[1:]:
            assert other[name].shape == ref.shape, name
            assert np.array_equal(other[name], ref, equal_nan=True), name


def test_a_spectrogram_frame_past_the_memory_limit_names_its_argument():
    """fs = 1e12 Hz at the default 1 Hz lines asks for a 1e12-sample frame: refused before the window is built
    (it aborted the interpreter in `make fuzz`)."""
    x = np.zeros(64)
    with pytest.raises(ValueError, match=r"^resolution: needs an array of"):
        gearoma.spectrogram(x, 1e12, resolution=1.0)


def test_a_tacho_rise_time_longer_than_the_run_is_refused_before_the_edges_are_counted():
    """A 1e9 s ramp made the simulated tacho count edges over 1e9 s (an abort in `make fuzz`)."""
    with pytest.raises(ValueError, match=r"^tacho_rise_time: .* not shorter than the run"):
        gearoma.simulate_runup(200.0, duration=0.2, fs=20_000.0, tacho_rise_time=1e9, progress=False)


def test_a_run_whose_records_together_pass_the_memory_limit_is_refused_before_it_starts():
    """fs = 1e9 Hz over 0.06 s in `make fuzz` (array limit 512 MiB): each record (6e7 samples, 458 MiB) fitted the
    limit, the five of them (one output, time, speed, angle, tacho: 2.2 GiB, the array RunUp.to_recording stacks)
    did not, and the run ground on for minutes towards an abort. The block is checked first, naming duration and
    fs."""
    n = math.floor(0.06 * 1e9 * (1 + 1e-12)) + 1
    limit = gearoma.get_memory_limit()
    try:
        gearoma.set_memory_limit(512 * 2**20)
        for call in (gearoma.simulate_many, gearoma.simulate_runup):
            loads = [200.0, 400.0] if call is gearoma.simulate_many else 200.0
            with pytest.raises(ValueError) as exc:
                call(loads, rpm=(0.0, 300.0), duration=0.06, fs=1e9, fs_out=1e9, outputs=["T.ring.tangential"],
                     progress=False)  # fmt: skip
            assert _needs(exc, "duration") == pytest.approx(5 * n * 8 / GIB, abs=0.1)
            assert "5 records of" in str(exc.value) and "fs = 1000000000" in str(exc.value)
    finally:
        gearoma.set_memory_limit(limit)


def test_a_run_shorter_than_three_output_samples_blames_its_duration_not_the_default_tacho_ramp():
    """duration = 1e-300 s was refused as 'tacho_rise_time: ... not shorter than the run', an argument the user had
    not given (the default ramp is two output samples)."""
    for call in (
        lambda: gearoma.simulate_runup(200.0, rpm=300.0, duration=1e-300, fs=12_000.0, progress=False),
        lambda: gearoma.simulate_system(**_tiny_system(), duration=1e-300),
        lambda: gearoma.simulate_many([200.0], rpm=600.0, duration=1e-4, fs=12_000.0, progress=False),
    ):
        with pytest.raises(ValueError, match=r"^duration: .* output sample\(s\); a run needs at least 3"):
            call()


@pytest.mark.parametrize(
    "kwargs,name,why",
    [
        ({"bandwidth_orders": 1e-12}, "bandwidth_orders", "the envelope would be a constant"),
        ({"bandwidth_orders": 1e9}, "bandwidth_orders", "above 0.1·fs"),
        ({"bandwidth_orders": 1e9, "decimation": 4}, "bandwidth_orders", "above 0.1·fs"),
        ({"bandwidth_hz": 1e-9}, "bandwidth_hz", "the envelope would be a constant"),
        ({"bandwidth_hz": 600.0}, "bandwidth_hz", "above 0.1·fs"),
    ],
)
def test_a_vold_kalman_bandwidth_out_of_what_the_record_carries_is_refused_by_name(reproducer, kwargs, name, why):
    """An absurd bandwidth was blamed on decimation, or failed in the banded solver (NumericalError)."""
    x, fs, a, _ = reproducer
    with pytest.raises(ValueError, match=rf"^{name}: gives .*{re.escape(why)}"):
        gearoma.vold_kalman(x, fs, a, [3.0], **kwargs)
    with pytest.raises(ValueError, match=rf"^{name}: gives .*{re.escape(why)}"):
        gearoma.order_function(x, fs, a, 3.0, method="vold_kalman", **kwargs)
