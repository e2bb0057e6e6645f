"""Bad input to the order-tracking functions: each a clear error naming the argument."""

import numpy as np
import pytest
from synthetic_runup import Component, make_runup

import gearoma

FS = 4096.0


@pytest.fixture(scope="module")
def case():
    run = make_runup(fs=FS, duration=3.0, rpm=(600.0, 1200.0), components=(Component(3.0, 1.0),), resonance=None)
    return run, gearoma.ShaftAngle.from_tacho(run.tacho, FS)


def pulse_train(n_pulses, n=4096):
    x = np.zeros(n)
    for k in range(n_pulses):
        x[200 + 900 * k : 260 + 900 * k] = 1.0
    return x


TACHO_BAD = [
    (lambda: gearoma.ShaftAngle.from_tacho(pulse_train(2), FS), ValueError, "tacho: has only 2 pulse"),
    (
        lambda: gearoma.ShaftAngle.from_tacho(pulse_train(4), FS, levels=(2.0, 3.0)),
        ValueError,
        "tacho: no pulse crosses",
    ),
    (lambda: gearoma.ShaftAngle.from_tacho(np.ones(4096), FS), ValueError, "tacho: is flat"),
    (lambda: gearoma.ShaftAngle.from_tacho(pulse_train(4), FS, ppr=0), ValueError, "ppr:"),
    (lambda: gearoma.ShaftAngle.from_tacho(pulse_train(4), FS, ppr=-2), ValueError, "ppr:"),
    (lambda: gearoma.ShaftAngle.from_tacho(pulse_train(4), FS, ppr=1.5), TypeError, "ppr:"),
    (
        lambda: gearoma.ShaftAngle.from_tacho(np.where(np.arange(4096) == 7, np.nan, pulse_train(4)), FS),
        ValueError,
        "tacho: .*index 7",
    ),
    (lambda: gearoma.ShaftAngle.from_tacho(pulse_train(4), 0.0), ValueError, "fs:"),
    (lambda: gearoma.ShaftAngle.from_tacho(pulse_train(4), FS, levels=(0.7, 0.3)), ValueError, "levels:"),
    (lambda: gearoma.ShaftAngle.from_tacho(pulse_train(4), FS, edge="up"), ValueError, "edge:"),
    (lambda: gearoma.ShaftAngle.from_tacho(pulse_train(4), FS, smoothing=-1.0), ValueError, "smoothing:"),
    (lambda: gearoma.ShaftAngle.from_tacho(pulse_train(4), FS, delay=np.inf), ValueError, "delay:"),
    (lambda: gearoma.ShaftAngle.from_rpm([0.0, 1.0, 2.0], [100.0, np.nan, 100.0]), ValueError, "rpm:"),
    (lambda: gearoma.ShaftAngle.from_rpm([0.0, 1.0, 2.0], [100.0, -5.0, 100.0]), ValueError, "rpm: must be > 0"),
    (
        lambda: gearoma.ShaftAngle.from_rpm([0.0, 2.0, 1.0], [100.0, 100.0, 100.0]),
        ValueError,
        "t: must be strictly increasing",
    ),
    (lambda: gearoma.ShaftAngle.from_rpm([0.0, 1.0], [100.0, 100.0]), ValueError, "t:"),
    (lambda: gearoma.ShaftAngle.from_pulse_times([0.0, 1.0], 1), ValueError, "times:"),
    (lambda: gearoma.ShaftAngle.from_pulse_times([0.0, 1.0, np.nan], 1), ValueError, "times:"),
    (lambda: gearoma.ShaftAngle.from_pulse_times([0.0, 1.0, 2.0], 0), ValueError, "ppr:"),
]


@pytest.mark.parametrize("call,exc,match", TACHO_BAD)
def test_bad_tacho_and_speed_input(call, exc, match):
    with pytest.raises(exc, match=rf"^{match}"):
        call()


def test_the_angle_model_is_never_extrapolated(case):
    _, angle = case
    t0, t1 = angle.span
    with pytest.raises(ValueError, match=r"^t: .* outside the angle model's span"):
        angle.angle(t1 + 0.01)
    with pytest.raises(ValueError, match=r"^t:"):
        angle.rpm([t0 - 1e-3, t1])
    with pytest.raises(ValueError, match=r"^theta:"):
        angle.time_at(angle.revolutions[1] + 0.5)


BAD_ANALYSIS = [
    (dict(x=np.zeros(100)), ValueError, "x: has 100 samples but the record that made `angle`"),
    (dict(x=np.zeros((2, 100))), ValueError, "x: has 100 samples but the record that made `angle`"),
    (dict(nan_at=1234), ValueError, "x: .*index 1234"),
    (dict(fs=2 * FS), ValueError, "fs:"),
    (dict(order=60.0, samples_per_rev=128), ValueError, "order: order 60 is above the order-domain limit"),
    (dict(order=30.0, samples_per_rev=64), ValueError, "order: order 30 is above the order-domain limit"),
    (dict(order=120.0, samples_per_rev=2048), ValueError, "order: order 120 reaches"),  # above 0.4 fs at top speed
    (dict(order=-3.0), ValueError, "order:"),
    (dict(order=np.nan), ValueError, "order:"),
    (dict(revs_per_block=200.0), ValueError, "revs_per_block: a block of 200 rev is longer than"),
    (dict(revs_per_block=0.0), ValueError, "revs_per_block:"),
    (dict(overlap=1.0), ValueError, "overlap:"),
    (dict(samples_per_rev=2), ValueError, "samples_per_rev:"),
    (dict(max_order=50.0, samples_per_rev=64), ValueError, "max_order: 50 is above the alias-free limit"),
    (dict(max_order=100.0), ValueError, "max_order: order 100 reaches"),  # above 0.4 fs at top speed
    (dict(method="fft"), ValueError, "method:"),
    (dict(amplitude="power"), ValueError, "amplitude: 'power' has no phase"),
    (dict(amplitude="dB"), ValueError, "amplitude:"),
    (dict(method="vold_kalman"), ValueError, "bandwidth_hz: the Vold-Kalman filter needs a bandwidth"),
    (dict(method="vold_kalman", bandwidth_hz=1.0, bandwidth_orders=0.5), ValueError, "bandwidth_hz: give either"),
    (dict(method="vold_kalman", bandwidth_hz=-1.0), ValueError, "bandwidth_hz:"),
    (dict(compensate=[4.0]), ValueError, "compensate: joint estimation needs"),
    (dict(reference="nope"), ValueError, "reference: unknown channel"),
    (dict(reference=5), ValueError, "reference: channel 5 does not exist"),
    (dict(channels=["a", "b"]), ValueError, "channels:"),
    (dict(angle="tacho"), TypeError, "angle:"),
]


@pytest.mark.parametrize("bad,exc,match", BAD_ANALYSIS)
def test_bad_order_function_input(case, bad, exc, match):
    run, angle = case
    kw = dict(x=run.x.copy(), fs=FS, angle=angle, order=3.0)
    nan_at = bad.pop("nan_at", None)
    kw.update(bad)
    if nan_at is not None:
        kw["x"][nan_at] = np.nan
    x, fs, a, order = kw.pop("x"), kw.pop("fs"), kw.pop("angle"), kw.pop("order")
    with pytest.raises(exc, match=rf"^{match}"):
        gearoma.order_function(x, fs, a, order, **kw)


def test_bad_map_resample_and_vold_kalman_input(case):
    run, angle = case
    with pytest.raises(ValueError, match=r"^max_order:"):
        gearoma.order_map(run.x, FS, angle, max_order=0.0)
    with pytest.raises(ValueError, match=r"^revs_per_block:"):
        gearoma.order_map(run.x, FS, angle, max_order=10.0, revs_per_block=500.0)
    with pytest.raises(ValueError, match=r"^amplitude:"):
        gearoma.order_map(run.x, FS, angle, max_order=10.0, amplitude="db")
    with pytest.raises(ValueError, match=r"^x: has 10 samples"):
        gearoma.resample_to_angle(np.zeros(10), FS, angle, samples_per_rev=64)
    with pytest.raises(ValueError, match=r"^max_order:"):
        gearoma.resample_to_angle(run.x, FS, angle, samples_per_rev=64, max_order=40.0)
    with pytest.raises(ValueError, match=r"^speed_floor:"):
        gearoma.resample_to_angle(run.x, FS, angle, samples_per_rev=64, speed_floor=0.0)
    with pytest.raises(ValueError, match=r"^orders: order 150 reaches"):
        gearoma.vold_kalman(run.x, FS, angle, [150.0], bandwidth_hz=2.0)
    with pytest.raises(ValueError, match=r"^bandwidth_orders:"):
        gearoma.vold_kalman(run.x, FS, angle, [3.0], bandwidth_orders=0.0)
    with pytest.raises(ValueError, match=r"^decimation:"):
        gearoma.vold_kalman(run.x, FS, angle, [3.0], bandwidth_hz=2.0, decimation=1000)
    x = run.x.copy()
    x[-1] = np.inf
    with pytest.raises(ValueError, match=r"^x:"):
        gearoma.vold_kalman(x, FS, angle, [3.0], bandwidth_hz=2.0)
