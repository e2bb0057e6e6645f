"""What the reports show: masked order phases, order maps in dB re their maximum, the stabilization legend, −∞ dB,
the honest headline and the one-to-one comparison with the seed's Table 5 (issue 14, "a report a reader trusts")."""

import math
from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np
import pytest
from synthetic_frf import frf_case

import gearoma
from gearoma import _figures
from gearoma.study import tables
from gearoma.study.matching import ModeMatch
from gearoma.study.table5 import compare_table5


def _resonance(f, f0=100.0, zeta=0.02):
    """Receptance of one mode with unit residue: amplitude 1/(2ζ) at f0, phase 0 → −180°."""
    r = f / f0
    return 1.0 / (1 - r**2 + 2j * zeta * r)


def test_masked_phase_is_nan_below_the_floor_and_exact_above_it():
    f = np.linspace(20.0, 400.0, 4001)
    v = _resonance(f)
    rng = np.random.default_rng(3)
    v_noisy = v + 1e-4 * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size))
    deg = _figures.masked_phase_deg(v_noisy, floor_db=30.0)
    amp = np.abs(v_noisy)
    below = amp < amp.max() * 10 ** (-30 / 20)
    assert below.any() and (~below).any()
    assert np.all(np.isnan(deg[below]))
    assert np.all(np.isfinite(deg[~below]))
    # Above the floor the phase is the mode's own (0 → −180° through the resonance), within the noise.
    truth = np.degrees(np.angle(v))
    assert np.max(np.abs(deg[~below] - truth[~below])) < 0.5


def test_masked_phase_unwraps_within_stretches_and_not_across_gaps():
    # Two stretches above the floor, a phase turning by 3 × 360° in each, a gap of zeros between them.
    n = 300
    phase = np.linspace(0.0, 6 * np.pi, n)
    v = np.concatenate([np.exp(1j * phase), np.zeros(50), np.exp(1j * (phase + 1.0))])
    deg = _figures.masked_phase_deg(v)
    first, gap, second = deg[:n], deg[n : n + 50], deg[n + 50 :]
    assert np.all(np.isnan(gap))
    np.testing.assert_allclose(first, np.degrees(phase), atol=1e-9)  # unwrapped within the stretch
    # The second stretch starts again in (−180°, 180°], not where the first one ended (1080°).
    assert -180.0 < second[0] <= 180.0
    np.testing.assert_allclose(second - second[0], np.degrees(phase), atol=1e-9)
    # Rows are masked each against their own maximum.
    two = _figures.masked_phase_deg(np.vstack([v, 1e-6 * v]))
    np.testing.assert_array_equal(np.isnan(two[0]), np.isnan(two[1]))


@pytest.mark.parametrize(
    "level,digits,text",
    [(-math.inf, 0, "−∞"), (math.inf, 0, "+∞"), (math.nan, 0, "–"), (-12.34, 1, "−12.3"), (3.0, 0, "3")],
)
def test_db_text_renders_zero_amplitude_as_minus_infinity(level, digits, text):
    assert _figures.db_text(level, digits) == text


def _match(f, *, required=False, reason="too weak (-45 dB)", level=-20.0, ident=math.nan, damping=math.nan):
    return ModeMatch(
        model_freq_hz=f,
        kind="translational",
        multiplicity=2,
        model_damping=0.05,
        crossed_by=("4·GMF+c",) if reason != "not crossed" else (),
        share=0.8 if required else 0.1,
        level_db=level,
        sweep_rate=0.01,
        overlapped_by=(),
        required=required,
        reason="" if required else reason,
        identified_freq_hz=ident,
        identified_damping=damping,
    )


def _fake_study(matches_per_load, n_identified):
    cfg = SimpleNamespace(freq_tol=0.01, damping_tol=0.10, match_tol=0.03)
    results = tuple(
        SimpleNamespace(
            load=load,
            matches=tuple(ms),
            required=tuple(m for m in ms if m.required),
            identified=SimpleNamespace(freq_hz=np.zeros(n)),
        )
        for load, ms, n in zip((200.0, 400.0), matches_per_load, n_identified)
    )
    return SimpleNamespace(config=cfg, results=results, loads=(200.0, 400.0))


def test_status_rows_show_minus_infinity_for_a_mode_no_output_sees():
    study = _fake_study([[_match(500.0, reason="not crossed", level=-math.inf)], [_match(510.0, level=-31.6)]], [0, 0])
    rows = tables.status_rows(study)
    col = tables.STATUS_HEADER.index("level dB")
    assert [r[col] for r in rows] == ["−∞", "−32"]


def test_headline_and_census_count_required_and_identified_modes():
    # Load 200: one required mode within the tolerances, one required but 2 % off, two not required (one of them
    # identified anyway), one extra identified mode paired with nothing. Load 400: one required, missed.
    a = [
        _match(640.0, required=True, ident=642.0, damping=0.052),
        _match(900.0, required=True, ident=918.0, damping=0.05),
        _match(300.0, reason="not crossed", level=-math.inf),
        _match(950.0, reason="not excited or not observed", ident=951.0, damping=0.06),
    ]
    b = [_match(645.0, required=True), _match(310.0, reason="too weak (-52 dB)")]
    study = _fake_study([a, b], [4, 0])
    text = tables.headline(study)
    assert text.startswith("1 of 3 required modes identified within 1 % in frequency and 10 % in damping")
    assert "The band holds 6 model multiplets over the loads (4/2 per load); 3 of them are required" in text
    # Reasons are counted without their figures: "too weak (-52 dB)" is one "too weak".
    assert "the other 3 are not: 1 not crossed, 1 not excited or not observed, 1 too weak." in text
    assert "Of those, 1 are identified anyway" in text and "1 identified modes are paired with no model" in text
    header, rows = tables.census(study)
    assert len(rows) == 2
    row = dict(zip(header, rows[0]))
    assert row["model multiplets in the band"] == "4" and row["required"] == "2"
    assert row["required, identified within tolerance"] == "1"
    assert row["not required, identified anyway"] == "1" and row["identified, no model multiplet near"] == "1"
    assert row["not crossed"] == "1" and row["not excited or not observed"] == "1" and row["too weak"] == "0"
    assert dict(zip(header, rows[1]))["too weak"] == "1"


class _FakeModes:
    """The three members of gearoma.Modes that the Table 5 comparison reads, one mode per multiplet."""

    def __init__(self, freq_hz):
        self._f = np.asarray(freq_hz, float)
        self.in_plane = np.ones(self._f.size, bool)

    def multiplets(self):
        return [[i] for i in range(self._f.size)]

    def multiplet_freq_hz(self):
        return self._f


@pytest.mark.parametrize("n_model", [5, 13, 30])
def test_table5_pairs_one_to_one_by_count_and_order(n_model):
    # Model multiplets from 50 Hz up; the seed's lowest Num mode is 66 Hz at 200 N·m, so pairing starts at the
    # first multiplet ≥ 0.9 × 66 = 59.4 Hz, whatever the distance of the others.
    f = np.r_[50.0, np.linspace(60.0, 900.0, n_model)]
    cmp = compare_table5(lambda load: SimpleNamespace(modes=lambda: _FakeModes(f)), (200.0,))
    paired = cmp.model_num[0][np.isfinite(cmp.model_num[0])]
    n_seed = cmp.num[0].size
    assert n_seed == 13
    assert paired.size == min(n_seed, n_model)  # as many pairs as the shorter list
    np.testing.assert_array_equal(paired, f[1 : 1 + paired.size])  # the k-th with the k-th, in order
    assert np.all(np.diff(paired) > 0) and np.unique(paired).size == paired.size  # none used twice
    assert np.all(np.isnan(cmp.model_num[0][paired.size :]))  # seed modes beyond the model's count stay unpaired
    # Num and Exp are counted separately (14 Exp modes).
    assert np.isfinite(cmp.model_exp[0]).sum() == min(14, n_model)


def test_order_map_in_db_re_its_maximum_zoomed_on_an_order_range():
    fs = 2000.0
    t = np.arange(0, 8.0, 1 / fs)
    rpm = 300.0 + 75.0 * t  # a run-up 300 → 900 rpm
    rev = 5.0 * t + 0.625 * t**2  # its angle, revolutions
    angle = gearoma.ShaftAngle.from_speed(rpm, fs)
    x = 3.0 * np.sin(2 * np.pi * 5 * rev) + 0.01 * np.sin(2 * np.pi * 12 * rev)  # orders 5 and 12
    om = gearoma.order_map(x, fs, angle, max_order=20)
    ax = om.plot(relative=True, dynamic_range_db=60.0, order_range=(3.0, 14.0))
    mesh = ax.collections[0]
    assert mesh.get_clim() == (-60.0, 0.0)
    assert np.nanmax(mesh.get_array()) == pytest.approx(0.0, abs=1e-12)
    assert ax.get_xlim() == (3.0, 14.0)
    assert "dB re the maximum" in ax.figure.axes[-1].get_ylabel()
    plt.close(ax.figure)
    ax = om.plot()  # absolute, as before: the 3 m/s² tone reads about 20·log10(3) dB
    assert ax.collections[0].get_clim()[1] == pytest.approx(20 * np.log10(3.0), abs=1.5)
    plt.close(ax.figure)
    with pytest.raises(ValueError, match="^order_range:"):
        om.plot(order_range=(14.0, 3.0))
    with pytest.raises(TypeError, match="^relative:"):
        om.plot(relative=1)


def test_stabilization_legend_beside_the_data_explains_every_symbol():
    f, h, _ = frf_case()
    st = gearoma.plscf(f, h, max_order=16, band=(30.0, 700.0))
    analysis = SimpleNamespace(stabilization=st)
    fig = _figures.stabilization(analysis, model_hz=[141.0, 205.0], unit="m/s^2")
    fig.canvas.draw()
    ax = fig.axes[0]
    legend = ax.get_legend()
    assert legend is not None
    box, frame = legend.get_window_extent(), ax.get_window_extent()
    assert box.x0 >= frame.x1  # off the data
    texts = [t.get_text() for t in legend.get_texts()]
    assert "model mode" in texts and any("stable in all three" in t for t in texts)
    assert any("right axis" in t for t in texts)  # the indicator curve is explained too
    assert "[Hz]" in ax.get_xlabel() and "[–]" in ax.get_ylabel()
    assert fig.axes[1].get_ylabel().endswith("[m]")  # what OBMA fits: acceleration / (jω)²
    plt.close(fig)


def test_table5_flags_pairs_that_hold_different_model_modes_at_two_loads():
    # At 200 N·m the low edge is 0.9 × 66 = 59.4 Hz, at 800 N·m 0.9 × 67 = 60.3 Hz: a multiplet at 60 Hz is paired
    # at 200 N·m and left below the edge at 800 N·m, so the k-th pairs of the two loads are different modes.
    f = np.r_[60.0, np.linspace(100.0, 900.0, 20)]
    cmp = compare_table5(lambda load: SimpleNamespace(modes=lambda: _FakeModes(f)), (200.0, 800.0))
    assert cmp.model_num[0][0] == 60.0 and cmp.model_num[1][0] == 100.0
    assert [b.tolist() for b in cmp.below] == [[], [60.0]]
    assert cmp.shifted()
    assert "these changes are not one mode's" in cmp.text()
    same = compare_table5(lambda load: SimpleNamespace(modes=lambda: _FakeModes(f[1:])), (200.0, 800.0))
    assert not same.shifted() and "not one mode's" not in same.text()


def test_order_map_keeps_a_line_narrower_than_a_pixel():
    # 1200 order lines on a 2.5-inch axes: a weak tone (−50 dB) one line wide must still show in the picture.
    fs = 8000.0
    t = np.arange(0, 16.0, 1 / fs)
    rpm = 600.0 + 37.5 * t
    rev = 10.0 * t + 0.3125 * t**2
    x = np.sin(2 * np.pi * 40 * rev) + 10 ** (-50 / 20) * np.sin(2 * np.pi * 113 * rev)
    om = gearoma.order_map(x, fs, gearoma.ShaftAngle.from_speed(rpm, fs), max_order=150, revs_per_block=8.0)
    fig, ax = plt.subplots(figsize=(2.5, 2))
    om.plot(ax, relative=True)
    db = np.asarray(ax.collections[0].get_array())
    assert db.ndim == 2 and db.shape[1] < om.orders.size  # columns pooled
    peaks = db.max(axis=0)
    assert peaks.max() == pytest.approx(0.0, abs=1e-9)
    assert np.any((peaks > -53.0) & (peaks < -47.0))  # the weak line survives, at its level
    plt.close(fig)
