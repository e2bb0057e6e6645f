"""Property-based tests of every public name of gearoma (the strategy table of tests/fuzzing/): valid inputs give
finite results (or NaN where documented) that pass their structural checks; an input with one argument made wrong
raises ValueError/TypeError naming that argument; an input with one argument at an extreme does either, and never
aborts, panics or raises anything else. ``make fuzz`` runs the same strategies ten times longer."""

import pytest
from fuzzing.properties import cases, check
from fuzzing.table import TABLE

import gearoma


@pytest.mark.parametrize("name", sorted(gearoma.__all__))
def test_every_public_name_has_an_entry(name):
    """A new public name must come with its strategies: see tests/fuzzing/table.py for how to add an entry."""
    assert name in TABLE, f"gearoma.{name} has no entry in the strategy table (tests/fuzzing/table.py)"
    assert TABLE[name], f"gearoma.{name} has an empty entry"


def test_the_table_names_only_public_names():
    assert set(TABLE) <= set(gearoma.__all__), sorted(set(TABLE) - set(gearoma.__all__))


@pytest.mark.parametrize("entry,mode", cases(TABLE))
def test_public_name(entry, mode):
    check(entry, mode)
