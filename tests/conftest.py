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
- Hypothesis runs the ``ci`` profile: derandomized and without a database, so CI sees the same examples each run.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
from hypothesis import settings

sys.path.insert(0, str(Path(__file__).parent))  # the helpers import by name under any --import-mode

import synthetic_runup

import gearoma

FAST = bool(os.environ.get("GEAROMA_FAST"))

# Hypothesis under pytest is reproducible: derandomized, no example database, no deadline (a first call compiles
# caches). ``make fuzz`` (tests/fuzzing/run.py) draws with random seeds instead.
settings.register_profile("ci", derandomize=True, database=None, deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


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


@pytest.fixture(scope="session")
def reproducer() -> tuple:
    """``(x, fs, angle, run)``: the hardening reproducers' case (issue 12), a 2 s, 5 kHz, 600 → 1800 rpm run-up with
    orders 3 and 7.3 and its shaft angle from the tacho."""
    run = synthetic_runup.make_runup(
        fs=5000.0,
        duration=2.0,
        rpm=(600.0, 1800.0),
        components=(synthetic_runup.Component(3.0, 1.0), synthetic_runup.Component(7.3, 0.1)),
        resonance=None,
    )
    return run.x, run.fs, gearoma.ShaftAngle.from_tacho(run.tacho, run.fs), run


@pytest.fixture(autouse=True)
def _no_open_figures():
    yield
    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")
