"""`analyze` over a grid of valid recordings (issue 12, "Must show"): sampling rates 2–50 kHz, top speeds 300–6000
rpm, 1 and 60 pulses per revolution. Where the tacho has at least 4 samples per pulse period at the top speed the
analysis runs and finds the resonance the order sweeps through; below, the error says why. A recording with no
mode in its band gives an empty result and a warning.

Each recording is a 3× run-up over 30 revolutions (tests/synthetic_runup.py): order 3 through a single resonance
at 70 % of its top frequency (ζ = 3 %), order 1, white noise, and a 5 V tacho of 50 % duty whose edges take about
a sample (a sharper edge cannot be timed to a fraction of a sample).
"""

from __future__ import annotations

import itertools
import warnings

import numpy as np
import pytest
from synthetic_runup import Component, make_runup

import gearoma

FS = (2_000.0, 5_000.0, 20_000.0, 50_000.0)
TOP_RPM = (300.0, 1_200.0, 6_000.0)
PPR = (1, 60)
REVS = 30


def _recording(fs: float, top: float, ppr: int, *, resonant: bool = True) -> tuple[gearoma.Recording, float]:
    fn = 0.7 * 3 * top / 60
    order3 = Component(3.0, 1.0, resonance=(fn, 0.03) if resonant else None)
    run = make_runup(
        fs=fs,
        duration=REVS * 60 / (2 / 3 * top),  # the mean speed is 2/3 of the top
        rpm=(top / 3, top),
        fluctuation=(0.0, 0.0),
        ppr=ppr,
        theta0=-0.4 / ppr,
        components=(order3, Component(1.0, 0.3)),
        resonance=None,
        noise=0.01,
        duty=0.5,
        tacho_rise=0.7 / fs,
    )
    rec = gearoma.Recording(np.vstack([run.x, run.tacho]), fs, ("acc", "tacho"), ("m/s^2", "V"), tacho_channel="tacho")
    return rec, fn


def _samples_per_pulse(fs: float, top: float, ppr: int) -> float:
    return fs / (ppr * top / 60)


GRID = list(itertools.product(FS, TOP_RPM, PPR))
VALID = [g for g in GRID if _samples_per_pulse(*g) >= 4]
UNDERSAMPLED = [g for g in GRID if _samples_per_pulse(*g) < 4]


def test_the_grid_has_cells_on_both_sides_of_the_tacho_limit():
    assert len(VALID) >= 15 and len(UNDERSAMPLED) >= 3


@pytest.mark.parametrize("fs,top,ppr", VALID)
def test_analyze_finds_the_swept_resonance_on_every_valid_recording(fs, top, ppr):
    rec, fn = _recording(fs, top, ppr)
    result = gearoma.analyze(rec, ppr=ppr, orders=(3.0,))
    assert result.settings.max_order <= 0.4 * fs * 60 / result.angle.top_rpm
    # The model's top speed: at 1 ppr the speed at the last pulse, up to a revolution (≈ 2 % of this ramp) before
    # the record's end; at 60 ppr and 4–7 samples per pulse each interval is timed to a few percent of itself.
    assert result.angle.top_rpm == pytest.approx(top, rel=0.035)
    freq = result.modes.freq_hz
    assert freq.size >= 1, result.summary()
    assert np.min(np.abs(freq / fn - 1)) < 0.03, (freq, fn)


@pytest.mark.parametrize("fs,top,ppr", UNDERSAMPLED)
def test_an_undersampled_tacho_is_refused_saying_why(fs, top, ppr):
    rec, _ = _recording(fs, top, ppr)
    with pytest.raises(ValueError, match=r"^tacho: (its pulses come [0-9.]+ samples apart|.*pulse)"):
        gearoma.analyze(rec, ppr=ppr, orders=(3.0,))


def test_the_default_max_order_of_the_reproducer_is_inside_the_usable_band(reproducer):
    """The issue's case: 5 kHz, 600 → 1800 rpm; the default max_order used to land a few ppm above the band."""
    x, fs, _, run = reproducer
    rec = gearoma.Recording(np.vstack([x, run.tacho]), fs, ("acc", "tacho"), ("m/s^2", "V"), tacho_channel="tacho")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # no resonance in this run: the result may be empty
        result = gearoma.analyze(rec)
    assert result.settings.max_order == pytest.approx(0.4 * fs * 60 / result.angle.top_rpm, rel=1e-12)


def test_no_stable_mode_gives_an_empty_result_and_a_warning():
    """Noise only: the order function of order 3 holds no resonance, so no pole stabilizes."""
    run = make_runup(
        fs=5_000.0,
        duration=2.5,
        rpm=(400.0, 1_200.0),
        fluctuation=(0.0, 0.0),
        components=(Component(1.0, 0.0),),
        resonance=None,
        noise=1.0,
    )
    rec = gearoma.Recording(np.vstack([run.x, run.tacho]), run.fs, ("acc", "tacho"), ("g", "V"), tacho_channel="tacho")
    with pytest.warns(UserWarning, match="^no stable mode in [0-9.]+–[0-9.]+ Hz"):
        result = gearoma.analyze(rec, orders=(3.0,))
    assert result.modes.freq_hz.size == 0
    assert "no stable mode" in result.summary()
