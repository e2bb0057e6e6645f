"""Shared set-up of the test suite.

- The synthetic cases with analytic truth live in ``synthetic_runup.py`` (run-ups: speed, angle, tacho pulses,
  order envelopes) and ``synthetic_frf.py`` (modal models, FRFs, order functions of a rotating force); tests build
  custom cases from them, and the benchmarks import them too. The default run-up, which several modules analyse, is
  built once per session here (``synthetic_run``, ``synthetic_angle``), and so are simulated run-ups of the paper
  bench (``bench_runup`` 0 → 1000 rpm, ``bench_runup_from_100`` 100 → 1000 rpm) for the tacholess and
  order-detection tests.
- ``slow`` marks the long closed-loop and study tests (``-m "not slow"`` skips them); with ``GEAROMA_FAST`` set
  they run a reduced size (``study_loads``: two loads instead of four) with unchanged tolerances.
- Every test starts and ends without open matplotlib figures (warnings are errors, and matplotlib warns past 20).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))  # the helpers import by name under any --import-mode

import synthetic_runup

import gearoma

FAST = bool(os.environ.get("GEAROMA_FAST"))


@pytest.fixture(scope="session")
def study_loads() -> tuple[float, ...]:
    """Loads of the slow study tests, N·m: the seed's four, or 200 and 800 with GEAROMA_FAST."""
    return (200.0, 800.0) if FAST else gearoma.study.seed.LOADS


@pytest.fixture(scope="session")
def synthetic_run() -> synthetic_runup.SyntheticRunUp:
    """The default synthetic run-up of ``synthetic_runup.make_runup()`` (treat as read-only)."""
    return synthetic_runup.make_runup()


@pytest.fixture(scope="session")
def synthetic_angle(synthetic_run) -> gearoma.ShaftAngle:
    """The shaft angle from the default run-up's tacho."""
    return gearoma.ShaftAngle.from_tacho(synthetic_run.tacho, synthetic_run.fs)


@pytest.fixture(scope="session")
def bench_runup() -> gearoma.RunUp:
    """A 10 s, 0 → 1000 rpm run-up of the paper bench at 400 N·m seen by the two ring sensors, with 5 mm/s² rms
    sensor noise (treat as read-only)."""
    return gearoma.simulate_runup(
        400.0, duration=10.0, outputs=["T.ring.tangential", "R.ring.tangential"], noise=0.005, seed=3, progress=False
    )


@pytest.fixture(scope="session")
def bench_runup_from_100() -> gearoma.RunUp:
    """As ``bench_runup``, 100 → 1000 rpm (another noise seed)."""
    return gearoma.simulate_runup(
        400.0,
        rpm=(100.0, 1000.0),
        duration=10.0,
        outputs=["T.ring.tangential", "R.ring.tangential"],
        noise=0.005,
        seed=5,
        progress=False,
    )


@pytest.fixture(autouse=True)
def _no_open_figures():
    yield
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")
