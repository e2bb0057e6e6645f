"""Property-based tests of ``python -m gearoma``: a bad option, value or file exits with status 2 and one error line
naming it, never a traceback (in this process and, for a few, through a real interpreter); a valid recording in any
format is analysed and its report written."""

import pytest
from fuzzing import cli, files
from fuzzing.properties import cases, check


@pytest.fixture(scope="module", autouse=True)
def _files():
    yield
    files.cleanup()


@pytest.mark.parametrize("entry,mode", cases(cli.ENTRIES))
def test_cli(entry, mode):
    check(entry, mode)
