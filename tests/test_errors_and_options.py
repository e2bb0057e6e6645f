"""The error kinds at the boundary (a numerical failure is a NumericalError, still a ValueError; a bad argument a
plain ValueError) and the one declaration of the string options (the core's lists, the core's message)."""

import numpy as np
import pytest

import gearoma
from gearoma import _core
from gearoma._validate import choice


def test_numerical_error_is_exported_and_is_a_value_error():
    assert "NumericalError" in gearoma.__all__
    assert gearoma.NumericalError is _core.NumericalError
    assert issubclass(gearoma.NumericalError, ValueError)


def test_a_diverging_run_raises_numerical_error_caught_as_value_error():
    # One DOF with negative stiffness: q grows like e^{100 t} and passes 1e6 × q0 near t = 0.14 s.
    args = (np.eye(1), np.zeros((1, 1)), -1e4 * np.eye(1), np.zeros((1, 1)), np.zeros(1))
    waves = dict(k_mean=[1e6], contact_ratio=[1.5], offset=[0.0], mesh_order=1.0)
    with pytest.raises(ValueError, match="diverged") as info:
        gearoma.simulate_system(*args, **waves, rpm=(60.0, 60.0), duration=0.5, fs=4000.0, q0=[1e-3], progress=False)
    assert type(info.value) is gearoma.NumericalError
    assert "t = 0.14" in str(info.value)


def test_a_singular_system_raises_numerical_error():
    # Order 2 "compensated" by order 2 itself: the joint TVDFT's Gram matrix is singular.
    fs = 2000.0
    t = np.arange(20_000) / fs
    angle = gearoma.ShaftAngle.from_rpm(t, np.full(t.size, 600.0))
    x = np.cos(2 * np.pi * 20.0 * t)
    with pytest.raises(gearoma.NumericalError, match="singular"):
        gearoma.order_function(x, fs, angle, 2.0, method="tvdft", compensate=[2.0], max_order=20.0)
    # The same call with a separable order is fine: the failure is the system's, not the arguments'.
    f = gearoma.order_function(x, fs, angle, 2.0, method="tvdft", compensate=[3.0], max_order=20.0)
    assert np.allclose(np.abs(f.values[0, 5:-5]), 1.0, atol=1e-3)


def test_a_bad_argument_is_a_plain_value_error():
    with pytest.raises(ValueError, match="^solver:") as info:
        gearoma.simulate_runup(200.0, solver="lu", duration=0.01, progress=False)
    assert not isinstance(info.value, gearoma.NumericalError)


def test_options_are_the_cores_lists_read_only():
    assert _core.OPTIONS["solver"] == ("woodbury", "dense", "cached")
    assert gearoma.sim.SOLVERS == _core.OPTIONS["solver"]
    assert gearoma.order.METHODS == ("cot", "tvdft", "vold_kalman")
    with pytest.raises(TypeError):
        _core.OPTIONS["solver"] = ("lu",)  # type: ignore[index]


def test_python_and_rust_checks_of_an_option_say_the_same():
    # scaling is checked by the core's parser, reference by _validate.choice: one message for both.
    with pytest.raises(ValueError) as rust:
        gearoma.spectrogram(np.zeros(1000), 100.0, scaling="psd")
    with pytest.raises(ValueError) as python:
        choice("psd", "scaling")
    assert str(rust.value) == str(python.value) == "scaling: unknown value 'psd'; expected one of 'spectrum', 'density'"
    with pytest.raises(
        ValueError, match=r"^reference: unknown value 'ring'; expected one of 'input', 'sun', 'carrier'$"
    ):
        gearoma.Bench.paper().gear_mesh_order("ring")
    with pytest.raises(TypeError, match="^method: expected a string"):
        choice(3, "method")
    # An option of the Python layer alone gives its names; a keyword other than the option's names the list.
    assert choice("carrier", "frame", ("fixed", "carrier")) == "carrier"
    with pytest.raises(ValueError, match="^outputs: unknown value 'jerk'; expected one of 'displacement'"):
        choice("jerk", "outputs", option="quantity")
