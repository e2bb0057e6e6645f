"""The pytest side of the strategy table: one hypothesis property per (entry, mode)."""

from __future__ import annotations

from contextlib import contextmanager

import pytest
from hypothesis import HealthCheck, given, settings

import gearoma

from .core import EDGE, INVALID, VALID, Entry, assert_expected
from .tally import budget

MODES = (VALID, INVALID, EDGE)
#: The array limit the properties run under: an edge input may ask for any size below it, and gets it.
ARRAY_LIMIT = 1 << 30


@contextmanager
def memory_limit(n: int):
    before = gearoma.get_memory_limit()
    gearoma.set_memory_limit(n)
    try:
        yield
    finally:
        gearoma.set_memory_limit(before)


def cases(families: dict[str, tuple[Entry, ...]]) -> list:
    """pytest params (entry, mode) for every mode an entry has a strategy of."""
    return [
        pytest.param(e, m, id=f"{e.name}-{m}")
        for entries in families.values()
        for e in entries
        for m in MODES
        if e.strategy(m) is not None
    ]


def check(entry: Entry, mode: str) -> None:
    """Draw budget(entry) calls of `mode` (the profile of tests/conftest.py: derandomized, no database) and assert
    each ends as `mode` expects; hypothesis shrinks and prints the first that does not."""

    @settings(max_examples=budget(entry), suppress_health_check=list(HealthCheck))
    @given(entry.strategy(mode))
    def prop(call):
        assert_expected(call, mode)

    with memory_limit(ARRAY_LIMIT):
        prop()
