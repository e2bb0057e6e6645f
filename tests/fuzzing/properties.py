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
OPEN = {
    "lsfd-invalid": "a pole with Re > 0 (1+5j, an unstable one) is accepted: lsfd fits residues to any pole it is "
    "given and its docs do not require stable poles; whether to refuse them is a design decision left open",
    "lsfd-edge": "frequencies near 1e-298 Hz (the valid grid × 1e-300) give non-finite residues and bounds instead "
    "of a refusal; not traced further (a subnormal frequency axis in the core's least squares)",
    "plscf-edge": "under pytest's -W error hypothesis refuses to print the falsifying example (HypothesisWarning: "
    "a 31 kB repr); make fuzz (no -W error) finds 0 unnamed/other in plscf, so the finding behind it is unknown",
    "analyze-edge": "a record whose order functions give fewer equations than max_model_order needs is refused "
    "(now by the name max_model_order) where a strategy 'edge' call changed nothing: analyze does not lower the "
    "model order to what the data support",
}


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
