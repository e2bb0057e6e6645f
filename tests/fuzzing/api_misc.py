"""Strategy-table entries of the module-level names: set_num_threads, get_num_threads, set_memory_limit,
get_memory_limit, NumericalError, __version__."""

from __future__ import annotations

import re

import numpy as np
from hypothesis import strategies as st

import gearoma

from .core import Entry, Int, calls


def threads(n):
    """set_num_threads(n), then what get_num_threads says (the default pool is restored after)."""
    try:
        gearoma.set_num_threads(n)
        got = gearoma.get_num_threads()
        assert got == n or (n == 0 and got >= 1), f"set_num_threads({n}) then get_num_threads() = {got}"
        return got
    finally:
        gearoma.set_num_threads(0)


SET_NUM_THREADS = (
    Entry(
        "set_num_threads",
        threads,
        st.fixed_dictionaries({"n": st.integers(0, 4) | st.sampled_from([np.int32(2), np.uint8(1)])}),
        {"n": Int(0)},
        positional=("n",),
    ),
)


def num_threads(*args, **kw):
    n = gearoma.get_num_threads(*args, **kw)
    assert isinstance(n, int) and n >= 1
    return n


@st.composite
def extra_arguments(draw):
    """get_num_threads takes nothing: an argument is a TypeError (Python's, which names the function)."""
    bad = draw(st.sampled_from([((1,), {}), ((), {"n": 1})]))
    return num_threads, bad[0], bad[1], ("get_num_threads", "n", "argument")


GET_NUM_THREADS = (
    Entry(
        "get_num_threads",
        num_threads,
        st.just({}),
        extra_invalid=(calls(extra_arguments(), "get_num_threads"),),
    ),
)


def memory_limit(n):
    """set_memory_limit(n), then what get_memory_limit says (the limit in use before is restored after)."""
    before = gearoma.get_memory_limit()
    try:
        gearoma.set_memory_limit(n)
        got = gearoma.get_memory_limit()
        assert got == n, f"set_memory_limit({n}) then get_memory_limit() = {got}"
        return got
    finally:
        gearoma.set_memory_limit(before)


SET_MEMORY_LIMIT = (
    Entry(
        "set_memory_limit",
        memory_limit,
        st.fixed_dictionaries({"n": st.integers(2**20, 2**50)}),
        {"n": Int(2**20)},
        positional=("n",),
        aliases={"n": ("bytes",)},
    ),
)


def get_memory(*args, **kw):
    n = gearoma.get_memory_limit(*args, **kw)
    assert isinstance(n, int) and n >= 2**20
    return n


GET_MEMORY_LIMIT = (
    Entry(
        "get_memory_limit",
        get_memory,
        st.just({}),
        extra_invalid=(
            calls(
                extra_arguments().map(lambda c: (get_memory, *c[1:3], ("get_memory_limit", "n", "argument"))),
                "get_memory_limit",
            ),
        ),
    ),
)


def numerical_error(message):
    """NumericalError is a ValueError that keeps its message; raising and catching it as ValueError works."""
    try:
        raise gearoma.NumericalError(message)
    except ValueError as exc:
        assert type(exc) is gearoma.NumericalError and str(exc) == message
        return str(exc)


NUMERICAL_ERROR = (Entry("NumericalError", numerical_error, st.fixed_dictionaries({"message": st.text(max_size=40)})),)


def version():
    v = gearoma.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+([.-]?\w+)*", v), v
    return v


VERSION = (Entry("__version__", version, st.just({})),)

ENTRIES = {
    "set_num_threads": SET_NUM_THREADS,
    "get_num_threads": GET_NUM_THREADS,
    "set_memory_limit": SET_MEMORY_LIMIT,
    "get_memory_limit": GET_MEMORY_LIMIT,
    "NumericalError": NUMERICAL_ERROR,
    "__version__": VERSION,
}
