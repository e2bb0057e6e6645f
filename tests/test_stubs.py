"""The hand-written stubs of the extension module match what it exports (names, signatures)."""

import subprocess
import sys

import pytest


def test_core_stub_matches_the_extension():
    pytest.importorskip("mypy")
    proc = subprocess.run([sys.executable, "-m", "mypy.stubtest", "gearoma._core"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_package_is_typed():
    from importlib.resources import files

    assert files("gearoma").joinpath("py.typed").is_file()
    assert files("gearoma").joinpath("_core.pyi").is_file()
