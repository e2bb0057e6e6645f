"""Study.tracks: modes of consecutive loads paired by MAC and frequency (Hungarian), on synthetic identified modes
whose truth is known, and the Fig. 14 drawn from the tracks."""

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import pytest

from gearoma import ModalResult
from gearoma.study.tracks import plot_tracks, tracks

ROWS = [(SimpleNamespace(order=o), c) for o in (38.5, 51.6) for c in ("T", "R")]


def result(freq, shapes, damping=0.05):
    n = len(freq)
    nan = np.full(n, np.nan)
    f = np.asarray(freq, float)
    return ModalResult(
        f,
        np.full(n, damping),
        nan,
        nan,
        np.full(n, 10),
        np.asarray(shapes, complex).T,
        np.ones((1, n), complex),
        1e-3 * f,
        np.full(n, 1e-3),
        nan,
        nan,
    )


@dataclass
class FakeStudy:
    loads: tuple
    results: tuple


def study(per_load):
    res = tuple(SimpleNamespace(identified=r, analysis=SimpleNamespace(shape_rows=ROWS)) for r in per_load)
    return FakeStudy(tuple(200.0 * (i + 1) for i in range(len(per_load))), res)


A, B, C = np.eye(4)[0] + 0.1, np.eye(4)[1] + 0.1, np.eye(4)[2]


def test_modes_that_cross_in_frequency_are_tracked_by_their_shapes():
    # A rises 500 → 530 Hz, B falls 515 → 490 Hz: nearest frequency would swap them at the second load.
    s = study(
        [
            result([500.0, 515.0, 700.0], [A, B, C]),
            result([508.0, 512.0, 640.0], [B, A, C]),  # B is now the lower one
            result([490.0, 530.0], [B, A]),  # C not identified here
            result([488.0, 533.0, 560.0], [B, A, C]),
        ]
    )
    t = tracks(s)
    assert len(t) == 3
    np.testing.assert_allclose(t[0].freq_hz, [500.0, 512.0, 530.0, 533.0])
    np.testing.assert_allclose(t[1].freq_hz, [515.0, 508.0, 490.0, 488.0])
    # C moves 8–9 % a step (within the default 15 %), skips a load and is picked up again.
    np.testing.assert_allclose(t[2].freq_hz, [700.0, 640.0, np.nan, 560.0])
    np.testing.assert_allclose(t[0].freq_std, 1e-3 * t[0].freq_hz)
    assert t[0].mac[1] == pytest.approx(1.0) and np.isnan(t[0].mac[0])
    # A tighter frequency gate breaks C's track into pieces: 700 → 640 Hz is 8.6 %.
    assert len(tracks(s, tol_freq=0.05)) == 5
    with pytest.raises(ValueError, match="tol_freq"):
        tracks(s, tol_freq=0.0)


def test_fig14_from_the_tracks(tmp_path):
    s = study([result([500.0, 700.0], [A, C]), result([505.0, 690.0], [A, C])])
    axes = plot_tracks(s)
    assert len(axes) == 3
    # Two tracks drawn as error bars (plus the seed's 13 modes × 2 lines on (a)).
    assert len(axes[1].containers) == 2
    axes[0].figure.savefig(tmp_path / "fig14.png")
