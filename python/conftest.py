"""pytest configuration for the doctests of the package (`pytest --doctest-modules python/gearoma`, in `make test`).

Each doctest runs in a fresh temporary working folder, so the Examples may write files by plain relative names
("run.npz") as a user would, without leaving them in the source tree.
"""

import pytest


@pytest.fixture(autouse=True)
def _doctest_in_tmp_path(request, tmp_path, monkeypatch):
    if isinstance(request.node, pytest.DoctestItem):
        monkeypatch.chdir(tmp_path)
