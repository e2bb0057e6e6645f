"""The property-based suite's findings (issue 12; benchmarks/RESULTS.md, "Property-based suite"), each closed with
a reproducer: the refusal names the argument the user got wrong, or the call now works."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from fuzzing.core import EDGE, INVALID, Call, classify
from hypothesis.vendor.pretty import pretty
from synthetic_frf import frf_case, model

import gearoma
from gearoma import _core


@pytest.fixture(scope="module")
def frf():
    f, h, _ = frf_case(n_lines=401, f_max=700.0, n_out=4)
    return f[1:], h[..., 1:]


# --- lsfd ------------------------------------------------------------------------------------------------------


def test_lsfd_refuses_an_unstable_pole_naming_poles(frf):
    """Re λ > 0 is a growing mode: a sign-convention slip, not a pole of a stable structure."""
    f, h = frf
    poles = model().poles.copy()
    gearoma.lsfd(f, h, poles)  # the true poles fit
    poles[1] = -poles[1].conjugate()  # the same mode with Re λ > 0
    with pytest.raises(ValueError, match=r"^poles: pole 1 = .* has Re λ > 0"):
        gearoma.lsfd(f, h, poles)
    poles[1] = 1j * poles[1].imag  # an undamped pole (Re λ = 0) is a limit case, still a mode
    assert np.isfinite(gearoma.lsfd(f, h, poles).residues).all()


@pytest.mark.parametrize("scale", [1e-300, 1e150])
@pytest.mark.parametrize("residuals", [True, False])
def test_lsfd_refuses_a_grid_that_does_not_resolve_the_poles(frf, scale, residuals):
    """Lines near 1e-298 Hz (1/(jω)² overflows; every pole's basis is the same constant) or near 1e152 Hz (every
    basis is −j/ω) cannot separate the modes: a ValueError naming freq_hz, not residues of ±1e17 or NaN."""
    f, h = frf
    with pytest.raises(ValueError, match=r"^freq_hz: "):
        gearoma.lsfd(f * scale, h, model().poles, residuals=residuals)


def test_lsfd_is_linear_in_the_data_down_to_tiny_scales(frf):
    """Column scaling keeps the fit exact over the grid's dynamic range: the data × 1e-300 give residues × 1e-300."""
    f, h = frf
    a = gearoma.lsfd(f, h, model().poles)
    b = gearoma.lsfd(f, h * 1e-300, model().poles)
    np.testing.assert_allclose(b.residues * 1e300, a.residues, rtol=1e-9, atol=1e-12 * np.abs(a.residues).max())


# --- plscf -----------------------------------------------------------------------------------------------------


def test_plscf_band_outside_a_scaled_grid_names_freq_hz_in_a_short_message(frf):
    """A grid scaled by 1e-300 with a band in Hz: the message names the grid it was checked against, in exponent
    form (it printed 300 digits and named only band)."""
    f, h = frf
    with pytest.raises(ValueError, match=r"^band: \(5, 100\) Hz is outside the data: freq_hz spans ") as e:
        gearoma.plscf(f * 1e-300, h, max_order=2, band=(5.0, 100.0))
    assert "e-" in str(e.value) and len(str(e.value)) < 200, str(e.value)


def test_a_call_prints_short_in_hypothesis_reports(frf):
    """Hypothesis prints a falsifying example with its own pretty printer: a Call keeps its one-line form (a
    dataclass printed field by field spelled every array out, 31 kB, which hypothesis refuses under -W error)."""
    f, h = frf
    call = Call(gearoma.plscf, (f, h), {"max_order": 4}, ("freq_hz",), "plscf")
    assert pretty(call) == repr(call) and len(pretty(call)) < 200


# --- analyze ---------------------------------------------------------------------------------------------------


def _short_recording(fs=1000.0, duration=1.871, rpm=(600.0, 1200.0), order=11.8):
    """A linear run-up of `duration` s with one order and a 1/rev tacho: a short record with few order lines."""
    t = np.arange(int(duration * fs)) / fs
    theta = (rpm[0] * t + (rpm[1] - rpm[0]) * t**2 / (2 * duration)) / 60.0
    f = order * np.gradient(theta, t)
    x = np.real(np.exp(2j * np.pi * order * theta) / (1 - (f / 150.0) ** 2 + 0.1j * f / 150.0))
    tacho = np.where(theta % 1.0 < 0.5, 5.0, 0.0)
    return gearoma.Recording(np.vstack([x, tacho]), fs, ("acc", "tacho"), ("m/s^2", "V"), tacho_channel="tacho")


def test_analyze_lowers_a_model_order_the_record_cannot_support():
    """The order functions of a short record give fewer equations than max_model_order needs: the chain fits the
    highest order they support, with a UserWarning and a note (it refused the record)."""
    rec = _short_recording()
    options = dict(orders=[11.8], revs_per_block=2.9, overlap=0.0, map_revs=7.0, max_model_order=32)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        a = gearoma.analyze(rec, **options)
    lowered = [str(w.message) for w in caught if str(w.message).startswith("max_model_order: lowered from 32 to ")]
    assert len(lowered) == 1, [str(w.message) for w in caught]
    top = int(lowered[0].split(" to ")[1].split(",")[0])
    assert 1 <= top < 32
    assert int(a.stabilization.orders.max()) == top
    assert any(n.startswith("max_model_order: lowered") for n in a.notes)
    # The order it lowered to is the highest the fit takes: one more is refused by obma.
    with pytest.raises(ValueError, match="^max_order: .* unknowns"):
        gearoma.obma(a.obma_inputs, max_order=top + 1, compensate=False)
    # An order the record supports is kept, without a warning.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        b = gearoma.analyze(rec, **{**options, "max_model_order": top})
    assert int(b.stabilization.orders.max()) == top
    assert not any("lowered" in str(w.message) for w in caught) and not any("lowered" in n for n in b.notes)


# --- one speed-span rule in the core ---------------------------------------------------------------------------


def test_the_ten_percent_speed_rule_is_one_core_check():
    """analyze and detect_orders refuse too small a speed change with the same rule and message (the core's)."""
    _core.check_speed_span(np.array([1000.0, 1100.0]), "recording")
    with pytest.raises(ValueError, match=r"^angle: the speed only spans 1000.0–1099.0 rpm over the recording: an"):
        _core.check_speed_span(np.array([1000.0, 1099.0, 1050.0]), "recording")
    with pytest.raises(ValueError, match=r"^angle: .* over the map"):
        _core.check_speed_span(np.array([0.0, 1000.0]), "map")
    fs, t = 2000.0, np.arange(8000) / 2000.0
    theta = (1000.0 * t + 5.0 * t**2 / 8.0) / 60.0  # 1000 → 1005 rpm over 4 s: 0.5 %
    tacho = np.where(theta % 1.0 < 0.5, 5.0, 0.0)
    rec = gearoma.Recording(
        np.vstack([np.sin(2 * np.pi * 5 * theta), tacho]), fs, ("acc", "tacho"), ("m/s^2", "V"), tacho_channel="tacho"
    )
    messages = []
    for call in (
        lambda: gearoma.analyze(rec, orders=[5.0]),
        lambda: gearoma.detect_orders(rec.channel("acc"), fs, gearoma.ShaftAngle.from_tacho(tacho, fs)),
    ):
        with pytest.raises(ValueError, match=r"^angle: the speed only spans") as e:
            call()
        messages.append(str(e.value).split(": an order", 1)[1])
    assert messages[0] == messages[1]


# --- named refusals --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("fs,resolution", [(1e7, 384.0), (1e9, 41.0), (1e9, 1e-6)])
def test_spectrogram_refusals_of_the_frame_length_name_fs(fs, resolution):
    """The frame is fs/resolution samples: an absurd fs was blamed on resolution alone."""
    x = np.random.default_rng(0).standard_normal((2, 1071))
    before = gearoma.get_memory_limit()
    gearoma.set_memory_limit(512 << 20)  # as make fuzz runs: 41 Hz/line then needs too large a frame
    try:
        with pytest.raises(ValueError, match=rf"^resolution: .*\bfs = {fs:.0f} Hz"):
            gearoma.spectrogram(x, fs, resolution=resolution)
    finally:
        gearoma.set_memory_limit(before)


@pytest.mark.parametrize("channels", [3, "ab", 2.0])
def test_detect_orders_and_the_order_map_refuse_channels_that_are_not_names(reproducer, channels):
    x, fs, a, _ = reproducer
    for call in (gearoma.detect_orders, gearoma.order_map):
        with pytest.raises(TypeError, match=r"^channels: expected a sequence of 1 channel names"):
            call(x, fs, a, max_order=20.0, channels=channels)


def test_a_numerical_error_of_an_edge_input_is_its_own_outcome():
    """A simulation that diverges (stiffness × 1e150 against a 1/12 kHz step) raises gearoma.NumericalError, a
    ValueError saying where it diverged; no argument alone is to blame, so make fuzz counts it as "numerical" for
    an edge input, and as "unnamed" for an invalid one (which must be refused by name before any computation)."""
    one = np.ones((1, 1))
    kw = dict(
        mass=1.27 * one, damping=1.68 * one, stiffness=1.68e154 * one, mesh_vectors=0.33 * one, load=[1.3],
        k_mean=[3.81e3], contact_ratio=[1.63], offset=[0.828], mesh_order=11.83, rpm=119.8, duration=0.064,
        fs=12000.0, solver="woodbury", q0=[3.65e-5], v0=[2.94e-5], progress=False,
    )  # fmt: skip
    with pytest.raises(gearoma.NumericalError, match="diverged"):
        gearoma.simulate_system(**kw)
    call = Call(gearoma.simulate_system, (), kw, ("stiffness",), "simulate_system")
    assert classify(call, EDGE).kind == "numerical"
    assert classify(call, INVALID).kind == "unnamed"


# --- mac -------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("scale", [1e150, 1e-160, 1.0])
def test_mac_does_not_depend_on_the_scale_of_the_shapes(scale):
    """MAC of shapes near 1e150 was NaN (|a|² overflowed), near 1e-160 0 (it underflowed)."""
    rng = np.random.default_rng(3)
    a = rng.standard_normal((6, 3)) + 1j * rng.standard_normal((6, 3))
    b = a + 0.1 * rng.standard_normal((6, 3))
    np.testing.assert_allclose(gearoma.mac(a * scale, b * scale), gearoma.mac(a, b), rtol=1e-12, atol=1e-15)
    assert gearoma.mac(a[:, 0] * scale) == pytest.approx(1.0, abs=1e-14)


@pytest.mark.parametrize("shape", [(0, 0), (0,), (3, 0)])
def test_mac_refuses_empty_shapes_naming_them(shape):
    with pytest.raises(ValueError, match=r"^a: is empty"):
        gearoma.mac(np.empty(shape))
    with pytest.raises(ValueError, match=r"^b: is empty"):
        gearoma.mac(np.ones((3, 1)), np.empty(shape))


def test_unit_max_keeps_a_column_of_unknown_entries_nan_without_a_warning():
    """Shapes of orders whose lines could not resolve the poles are NaN rows; scaling them (MAC, the diagram's
    shapes) gave an invalid-value RuntimeWarning (an error under this suite's filterwarnings)."""
    from gearoma.modal._arrays import unit_max

    out = unit_max(np.array([[np.nan + 0j, 1 + 1j], [np.nan, 2.0]]))
    assert np.all(np.isnan(out[:, 0]))
    np.testing.assert_allclose(out[:, 1], [(1 + 1j) / 2, 1.0])


def test_a_stage_whose_inertias_overflow_the_eigen_analysis_is_a_numerical_error():
    """A carrier inertia of 1e-300 kg·m² gave two non-finite natural frequencies (make fuzz, Stage)."""
    with pytest.raises(gearoma.NumericalError, match="non-finite modes"):
        gearoma.Stage.paper(**{"carrier.inertia_diametral": 1e-300}).modes()


def test_a_csv_cut_inside_its_last_number_is_refused(tmp_path):
    """A CSV cut inside its last number read the shortened number without an error (make fuzz, io.csv)."""
    from gearoma import io

    rec = gearoma.Recording(np.array([[0.5, 1.25, -2.0], [0.0, 5.0, 0.0]]), 100.0, ["acc", "tacho"], ["m/s^2", "V"])
    path = io.write_csv(rec, tmp_path / "run.csv")
    data = path.read_bytes()
    assert data.endswith(b"\n")
    cut = tmp_path / "cut.csv"
    cut.write_bytes(data[:-3])  # inside the last row's last number
    with pytest.raises(ValueError, match="cut.csv: ends inside its last row"):
        io.read_csv(cut)
    np.testing.assert_array_equal(io.read_csv(path).data, rec.data)


@pytest.mark.parametrize("method, name", [("angle", "t"), ("rpm", "t"), ("time_at", "theta")])
def test_shaft_angle_queries_refuse_a_ragged_list_by_name(method, name):
    """A ragged list ([[1, 2], [3]]) reached np.ndim first and raised numpy's unnamed ValueError (make test's
    hypothesis suite, ShaftAngle.query)."""
    angle = gearoma.ShaftAngle.from_pulse_times(np.arange(10) * 0.2 + 0.1, ppr=1)
    with pytest.raises(TypeError, match=f"^{name}: "):
        getattr(angle, method)([[1.0, 2.0], [3.0]])
    assert float(getattr(angle, method)(0.5)) == pytest.approx(float(getattr(angle, method)([0.5])[0]))
