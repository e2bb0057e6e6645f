"""Property-based tests of gearoma.io: write→read round trips of random recordings are exact (UFF 58, TDMS, CSV,
NPZ; FRFs and modes as UFF); a broken file (random bytes, cut at a random point, junk appended, bytes flipped,
another text encoding) gives a ValueError naming the file, or (where the damage cannot be told) the content written,
unchanged; bad reader and writer arguments are a ValueError/TypeError naming them (FileNotFoundError for a missing
file)."""

import pytest
from fuzzing import files
from fuzzing.properties import cases, check


@pytest.fixture(scope="module", autouse=True)
def _files():
    yield
    files.cleanup()


@pytest.mark.parametrize("entry,mode", cases(files.ENTRIES))
def test_io(entry, mode):
    check(entry, mode)
