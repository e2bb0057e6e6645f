"""The argument checks the wrappers share (gearoma._validate), and what a user sees of them at the public API."""

import numpy as np
import pytest

import gearoma
from gearoma import _validate as v


def test_integer_accepts_python_and_numpy_integers_only_and_checks_the_range():
    assert v.integer(np.int64(7), "n") == 7 and type(v.integer(np.uint8(7), "n")) is int
    assert v.integer(2**63 - 1, "n") == 2**63 - 1 and v.integer(-(2**63), "n") == -(2**63)
    for bad in (True, np.bool_(False), 3.0, "3", None):
        with pytest.raises(TypeError, match="^n: expected an integer"):
            v.integer(bad, "n")
    with pytest.raises(ValueError, match="^n: must be >= 1, got 0"):
        v.integer(0, "n", minimum=1)
    with pytest.raises(ValueError, match="^n: must be <= 4, got 5"):
        v.integer(5, "n", maximum=4)
    for huge in (2**63, -(2**63) - 1, 10**30):
        with pytest.raises(ValueError, match="^n: .* does not fit a 64-bit integer"):
            v.integer(huge, "n")


def test_flag_positive_pair_and_optional():
    assert v.flag(np.bool_(True), "f") is True
    for bad in (1, 0, "yes", None):
        with pytest.raises(TypeError, match="^f: expected a bool"):
            v.flag(bad, "f")
    assert v.positive(np.float32(2.5), "x") == 2.5 and v.positive(0, "x", allow_zero=True) == 0.0
    for bad in (0.0, -1.0, np.inf, np.nan):
        with pytest.raises(ValueError, match="^x: must be finite and > 0"):
            v.positive(bad, "x")
    with pytest.raises(TypeError, match="^x: expected a real number"):
        v.positive("1", "x")
    assert v.pair([1, 2.5], "band", increasing=True) == (1.0, 2.5)
    with pytest.raises(ValueError, match="^band: expected \\(low, high\\) with low < high"):
        v.pair((3.0, 1.0), "band", increasing=True)
    for bad in ("ab", 5.0, (1.0, 2.0, 3.0)):
        with pytest.raises(TypeError, match="^band: expected a pair of numbers"):
            v.pair(bad, "band")
    with pytest.raises(ValueError, match="^band: must be finite"):
        v.pair((0.0, np.inf), "band")
    assert v.optional(v.positive, None, "x") is None and v.optional(v.integer, 3, "k", minimum=1) == 3


@pytest.fixture(scope="module")
def frf():
    f = np.linspace(1.0, 100.0, 200)
    return f, (1.0 / (50.0**2 - f**2 + 2j * 0.02 * 50.0 * f))[None, None, :]


@pytest.mark.parametrize(
    "call,name",
    [
        (lambda frf: gearoma.set_memory_limit(2**64), "bytes"),
        (lambda frf: gearoma.Stage.lin_parker_1999(2**63), "n_planets"),
        (lambda frf: gearoma.ShaftAngle.from_pulse_times(np.arange(5.0), ppr=2**63), "ppr"),
        (lambda frf: gearoma.plscf(*frf, max_order=2**63), "max_order"),
        (lambda frf: gearoma.Bench.paper(200.0).modes().table(shares=2**64), "shares"),
        (lambda frf: gearoma.simulate_runup(200.0, duration=0.1, tacho_ppr=2**63, progress=False), "tacho_ppr"),
    ],
)
def test_integers_past_64_bits_are_a_value_error_naming_the_argument_not_an_overflow(frf, call, name):
    with pytest.raises(ValueError, match=rf"^{name}: .*64-bit"):
        call(frf)
