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


#: Open findings of the suite (benchmarks/RESULTS.md, "Property-based suite"), by "entry-mode": each is a defect
#: still to fix in the library (or in its strategy), marked so that it shows in every test run; remove a line when
#: its defect is fixed (the xfail is not strict, so a fixed one passes quietly until then).
OPEN: dict[str, str] = {}


def cases(families: dict[str, tuple[Entry, ...]]) -> list:
    """pytest params (entry, mode) for every mode an entry has a strategy of; the OPEN ones marked xfail."""
    return [
        pytest.param(
            e,
            m,
            id=f"{e.name}-{m}",
            marks=[pytest.mark.xfail(reason=OPEN[f"{e.name}-{m}"], strict=False)] if f"{e.name}-{m}" in OPEN else [],
        )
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
