"""Planet position errors (docs/model.md §3.1): the seed's order 64.4 = 5·GMF + c appears with them, not without."""

import numpy as np
import pytest

import gearoma
from gearoma.study import OrderResponseModel


def _errors(delta: float) -> dict:
    return {"R.planet_position_error": delta, "T.planet_position_error": delta}


def _sideband_peaks(bench, sensor="T.ring.tangential"):
    """Predicted peak |acceleration| over 300–1100 Hz of mesh harmonic 5 at its sidebands +c and −c, m/s²."""
    pred = OrderResponseModel.of(bench)
    f = np.linspace(300.0, 1100.0, 801)
    return tuple(float(np.abs(pred.response(5, sensor, s, f)[0]).max()) for s in (1, -1))


def test_5gmf_plus_c_is_absent_from_the_symmetric_model_and_grows_with_the_position_error():
    plus, minus = _sideband_peaks(gearoma.Bench.paper(400.0))
    assert minus > 0.1  # 5·GMF − c carries the ring response (m/s²)
    # 5·GMF + c: only the floor of the prediction (its rectangular mesh waves sampled on 4096 points, not a
    # multiple of N = 3: the exact selection rule is checked in the Rust core), below −50 dB.
    assert plus < 10 ** (-50 / 20) * minus
    p1, m1 = _sideband_peaks(gearoma.Bench.paper(400.0, **_errors(1e-3)))
    p2, _ = _sideband_peaks(gearoma.Bench.paper(400.0, **_errors(2e-3)))
    assert p1 > 10 ** (-35 / 20) * m1  # 1 mrad (80 µm at the planet circle) lifts it above −35 dB
    assert p2 / p1 == pytest.approx(2.0, rel=0.1)  # to first order in the error
    assert m1 == pytest.approx(minus, rel=0.05)  # the allowed sideband barely changes


def test_planet_position_error_moves_planet_one_only_and_is_checked():
    b = gearoma.Bench.paper(200.0, **{"R.planet_position_error": 1e-3})
    assert b.params()["R.planet_position_error"] == 1e-3 and b.params()["T.planet_position_error"] == 0.0
    # Frequencies move little (a small asymmetry splits the translational pairs slightly, no more).
    f0, f1 = gearoma.Bench.paper(200.0).modes().freq_hz, b.modes().freq_hz
    assert np.max(np.abs(f1 / f0 - 1)) < 1e-2
    with pytest.raises(ValueError, match="planet_position_error"):
        gearoma.Bench.paper(200.0, **{"R.planet_position_error": 2.0})
    with pytest.raises(ValueError, match="planet_position_error"):
        gearoma.Bench.paper(200.0, **{"R.planet_position_error": float("nan")})


@pytest.mark.slow
def test_simulated_order_map_shows_5gmf_plus_c_only_with_a_position_error():
    from gearoma.analysis import _level

    def level(bench):
        run = gearoma.simulate_runup(bench, duration=4.0, rpm=(600.0, 1000.0), outputs=["T.ring.tangential"],
                                     progress=False)  # fmt: skip
        angle = gearoma.ShaftAngle.from_pulse_times(run.pulse_times, 1)
        om = gearoma.order_map(run.channels["T.ring.tangential"], run.fs, angle, max_order=70.0, revs_per_block=16)
        gmf, c = bench.gear_mesh_order(), bench.orders()["carrier"]
        return _level(om, 5 * gmf + c) / _level(om, 5 * gmf - c)

    sym, err = level(gearoma.Bench.paper(400.0)), level(gearoma.Bench.paper(400.0, **_errors(1e-3)))
    assert sym < 10 ** (-45 / 20)  # re 5·GMF − c
    assert err > 10 ** (-35 / 20) and err > 10 * sym
