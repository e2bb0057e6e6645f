"""Strategy-table entries of recordings and the analysis chain: Recording, FrequencyResponse, spectrogram,
Spectrogram, AnalysisSettings, analyze, Analysis, paper_study, Study."""

from __future__ import annotations

import functools

import numpy as np
from hypothesis import strategies as st

import gearoma
from gearoma import _core

from .cases import Run, modal, runs
from .core import Array, Bad, Entry, Flag, Int, Option, Pair, Real

UNITS = ("m/s^2", "g", "V", "N", "m/s²", "mm/s", "")


# --- Recording, FrequencyResponse -------------------------------------------------------------------------------


def recording_of(r: Run) -> gearoma.Recording:
    n = r.x.shape[0]
    return gearoma.Recording(
        np.vstack([r.x, r.tacho]),
        r.fs,
        (*[f"acc{i}" for i in range(n)], "tacho"),
        ("m/s^2",) * n + ("V",),
        tacho_channel="tacho",
    )


@st.composite
def recording_args(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n_ch, n = draw(st.integers(1, 4)), draw(st.integers(1, 500))
    data = rng.standard_normal((n_ch, n)) * draw(st.sampled_from([1e-3, 1.0, 1e3]))
    names = tuple(draw(st.lists(st.text(min_size=1, max_size=8), min_size=n_ch, max_size=n_ch, unique=True)))
    args = {"data": data[0] if n_ch == 1 and draw(st.booleans()) else data, "fs": draw(st.floats(1.0, 1e6))}
    args["names"], args["units"] = names, tuple(draw(st.sampled_from(UNITS)) for _ in range(n_ch))
    if draw(st.booleans()):
        args["sensitivity"] = [draw(st.sampled_from([np.nan, 0.01, 0.1016, 10.0])) for _ in range(n_ch)]
    if draw(st.booleans()):
        args["tacho_channel"] = draw(st.sampled_from(names))
    if draw(st.booleans()):
        args["start_time"] = draw(st.floats(-1e3, 1e3))
    if draw(st.booleans()):
        args["metadata"] = {"load": 200.0, "source": "fuzz"}
    args["view"] = draw(st.sampled_from(["select", "to_si", "channel", "properties"]))
    return args


def recording(view="properties", **kw):
    """A Recording, then one of its views."""
    r = gearoma.Recording(**kw)
    if view == "select":
        return r.select(list(r.names[::-1]))
    if view == "channel":
        return r.channel(r.names[-1]), r.index(r.names[0])
    if view == "to_si":
        return r.to_si()
    return r.t, r.duration, r.n_channels, r.n_samples, r.response_channels, repr(r)


RECORDING = (
    Entry(
        "Recording",
        recording,
        recording_args(),
        {
            "data": Array(ndim=(1, 2)),
            "fs": Real(0.0),
            "names": Bad((("a",) * 9, ("a", "a", "a", "a"), "abcdefgh", None)),
            "units": Bad((("V",) * 9, None, 3)),
            "sensitivity": Bad(([-1.0] * 4, [0.0] * 4, [1.0] * 9, "ab", [[1.0]])),
            "tacho_channel": Bad(("nope", 3, "")),
            "start_time": Real(),
            "metadata": Bad((3, "ab", [1, 2])),
        },
        nan_ok=("result.sensitivity", "*.sensitivity"),  # NaN: unknown (documented)
    ),
)


@st.composite
def frf_args(draw):
    m = draw(modal())
    n_out, n_ref = m.frf.shape[:2]
    return {
        "freq_hz": m.freq_hz,
        "frf": m.frf,
        "outputs": tuple(f"o{i}" for i in range(n_out)),
        "references": tuple(f"r{i}" for i in range(n_ref)),
        "unit": draw(st.sampled_from(["", "m/s^2/N", "m/N"])),
    }


def frequency_response(**kw):
    fr = gearoma.FrequencyResponse(**kw)
    assert fr.frf.shape == (len(fr.outputs), len(fr.references), fr.freq_hz.size) and repr(fr)
    return fr


FREQUENCY_RESPONSE = (
    Entry(
        "FrequencyResponse",
        frequency_response,
        frf_args(),
        {
            "freq_hz": Array(),
            "frf": Array(ndim=(3,), complex_ok=True),
            "outputs": Bad((("a",) * 9, None, 3)),
            "references": Bad((("a",) * 9, None, 3)),
            "unit": Bad((3, None)),
        },
    ),
)


# --- spectrogram, Spectrogram -----------------------------------------------------------------------------------


@st.composite
def spectrogram_args(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n, fs = draw(st.integers(16, 5000)), draw(st.floats(10.0, 1e5))
    nperseg = draw(st.integers(2, n))
    shape = (n,) if draw(st.booleans()) else (draw(st.integers(1, 3)), n)
    args = {"x": rng.standard_normal(shape), "fs": fs, "resolution": fs / nperseg}
    if draw(st.booleans()):
        args["window"] = draw(st.sampled_from(_core.OPTIONS["window"]))
    if draw(st.booleans()):
        args["overlap"] = draw(st.floats(0.0, 1.0 - 1.0 / nperseg, exclude_max=True))
        if int(np.floor(args["overlap"] * nperseg + 0.5)) >= nperseg:
            args["overlap"] = 0.0
    if draw(st.booleans()):
        args["scaling"] = draw(st.sampled_from(_core.OPTIONS["scaling"]))
    if draw(st.booleans()):
        args["detrend"] = draw(st.sampled_from([*_core.OPTIONS["detrend"], None]))
    ndim = len(shape)

    def check(out):
        f, t, s = out
        assert s.shape[-2:] == (f.size, t.size) and s.ndim == ndim + 1 and np.all(s >= 0)

    args["_check"] = check
    return args


SPECTROGRAM_KINDS = {
    "x": Array(ndim=(1, 2)),
    "fs": Real(0.0),
    "resolution": Real(0.0),
    "window": Option(_core.OPTIONS["window"]),
    "overlap": Real(0.0, 1.0, lo_closed=True),
    "scaling": Option(_core.OPTIONS["scaling"]),
    "detrend": Option(_core.OPTIONS["detrend"], optional=True),
}

SPECTROGRAM_FUNCTION = (
    Entry("spectrogram", gearoma.spectrogram, spectrogram_args(), SPECTROGRAM_KINDS, positional=("x", "fs")),
)


@st.composite
def spectrogram_object_args(draw):
    args = {k: v for k, v in draw(spectrogram_args()).items() if k != "_check"}
    x = np.asarray(args["x"])
    n = 1 if x.ndim == 1 else x.shape[0]
    args["channels"] = tuple(f"c{i}" for i in range(n)) if draw(st.booleans()) else ()
    args["unit"] = draw(st.sampled_from(["", "m/s^2", "V"]))
    args["channel"] = draw(st.integers(0, n - 1))
    return args


def spectrogram_object(x, fs, channel=0, **kw):
    s = gearoma.Spectrogram.compute(x, fs, **kw)
    _, _, v = s
    assert len(s) == 3 and s[0] is s.freq_hz and v is s.values and repr(s)
    return s.channel(channel)


SPECTROGRAM = (
    Entry(
        "Spectrogram",
        spectrogram_object,
        spectrogram_object_args(),
        {**SPECTROGRAM_KINDS, "channel": Bad((-1, 99, "nope", 1.5, None, 2**63))},
        positional=("x", "fs"),
    ),
)


# --- AnalysisSettings, analyze, Analysis ------------------------------------------------------------------------

SETTINGS_KINDS = {
    "channels": Bad(("acc0", [], [3], [None])),
    "orders": Bad(([0.0], [-1.0], [np.nan], "ab", 3.0, [[1.0]])),
    "candidates": Bad(([1.0], ["a"], [None])),
    "ppr": Int(1),
    "n_orders": Int(1),
    "map_revs": Real(0.0),
    "max_order": Real(0.0, optional=True),
    "order_level_db": Real(0.0, lo_closed=True),
    "family_level_db": Real(0.0, lo_closed=True),
    "method": Option(_core.OPTIONS["method"]),
    "revs_per_block": Real(0.0),
    "overlap": Real(0.0, 1.0, lo_closed=True),
    "bandwidth_orders": Real(0.0),
    "channel_level_db": Real(0.0, lo_closed=True, optional=True),
    "frame": Option(("fixed", "carrier")),
    "band": Pair(lo=0.0, optional=True),
    "max_model_order": Int(2),
}


@st.composite
def settings_args(draw, r: Run | None = None):
    """Valid settings (for run `r`: block lengths that fit its revolutions and orders in its band)."""
    revs = 60.0 if r is None else r.revs
    out: dict = {}
    if draw(st.booleans()):
        out["map_revs"] = draw(st.floats(1.0, max(1.0, revs / 4)))
    else:
        out["map_revs"] = min(16.0, max(1.0, revs / 4))
    out["revs_per_block"] = draw(st.floats(0.5, max(0.5, min(4.0, revs / 8))))
    if draw(st.booleans()):
        out["overlap"] = draw(st.floats(0.0, 0.9))
    if draw(st.booleans()):
        out["method"] = draw(st.sampled_from(_core.OPTIONS["method"]))
    if draw(st.booleans()):
        out["n_orders"] = draw(st.integers(1, 4))
    if draw(st.booleans()):
        out["max_model_order"] = draw(st.integers(2, 16))
    else:
        out["max_model_order"] = 8
    if r is not None and draw(st.booleans()):
        out["orders"] = tuple(r.orders)
    if r is not None and draw(st.booleans()):
        out["max_order"] = draw(st.floats(max(10.0, max(r.orders)), r.order_limit))
    if draw(st.booleans()):
        out["channel_level_db"] = draw(st.none() | st.floats(0.0, 60.0))
    if draw(st.booleans()):
        out["bandwidth_orders"] = draw(st.floats(0.05, 1.0))
    return out


def analysis_settings(**kw):
    s = gearoma.AnalysisSettings(**kw)
    assert s == gearoma.AnalysisSettings(**{k: getattr(s, k) for k in kw})  # normalised values are fixed points
    return s


ANALYSIS_SETTINGS = (Entry("AnalysisSettings", analysis_settings, settings_args(), SETTINGS_KINDS),)


@st.composite
def analyze_args(draw):
    r = draw(runs(sources=("rpm",), monotonic=True))
    return {"recording": recording_of(r), **draw(settings_args(r)), "_ppr": r.ppr}


def analyze(recording, settings=None, _ppr=1, **options):
    a = gearoma.analyze(recording, settings, ppr=options.pop("ppr", _ppr), **options)
    assert a.summary() and (len(a.modes) == 0 or a.modes.shapes.shape[0] == len(a.shape_rows))
    return a


ANALYZE = (
    Entry(
        "analyze",
        analyze,
        analyze_args(),
        {**SETTINGS_KINDS, "recording": Bad((None, np.zeros((2, 100)), "rec.uff")), "settings": Bad(({}, 3, "cot"))},
        positional=("recording",),
        nan_ok=("*.sensitivity", "*.excitation"),
        cost=2.0,
    ),
)


@st.composite
def analysis_views(draw):
    args = draw(analyze_args())
    return {"analysis": analyze(**args), "what": draw(st.sampled_from(["summary", "shape_rows", "settings"]))}


def analysis_view(analysis, what):
    out = getattr(analysis, what)
    return out() if callable(out) else out


ANALYSIS = (Entry("Analysis", analysis_view, analysis_views(), nan_ok=("*.excitation",), cost=2.0),)


# --- paper_study, Study -----------------------------------------------------------------------------------------

# A study small enough for a test: one load, 4 s run-up to 1000 rpm at 20 kHz (about 33 revolutions).
SMALL_STUDY = {"loads": [200.0], "duration": 4.0, "fs": 20_000.0, "progress": False, "map_revs": 8.0}


@st.composite
def paper_study_args(draw):
    args = dict(SMALL_STUDY)
    if draw(st.booleans()):
        args["loads"] = [draw(st.floats(200.0, 800.0))]
    if draw(st.booleans()):
        args["noise"] = draw(st.floats(0.0, 0.05))
        args["seed"] = draw(st.integers(0, 1000))
    if draw(st.booleans()):
        args["max_model_order"] = draw(st.integers(8, 24))
    return args


def check_study(s: gearoma.Study) -> None:
    assert len(s.results) == len(s.config.loads) and s.table() and s.summary()


STUDY_KINDS = {
    "loads": Bad(([], None, "ab", [-200.0], [np.nan], [[200.0]], 200.0)),
    "duration": Real(0.0),
    "fs": Real(0.0),
    "progress": Flag(),
    "noise": Real(0.0, lo_closed=True),
    "seed": Bad((-1, 1.5, "a")),
    "max_model_order": Int(2),
    "rpm": Bad(((1000.0, 0.0), (0.0,), 5.0, "ab", (np.nan, 1000.0))),
    "sensors": Bad(([], "T.ring.tangential", ["nope"], [3])),
    "bench_overrides": Bad(({"nope": 1.0}, {"gamma_rs": np.nan}, 3, ["a"])),  # (a message may name the key)
    "max_harmonic": Int(1),
    "nope": Bad((1.0,)),
}

PAPER_STUDY = (
    Entry(
        "paper_study",
        gearoma.paper_study,
        paper_study_args(),
        STUDY_KINDS,
        aliases={"bench_overrides": ("nope", "gamma_rs")},
        check=check_study,
        nan_ok=("*",),  # matching tables hold NaN for unmatched modes (documented); check_study reads them
        cost=40.0,
    ),
)


@functools.cache
def small_study() -> gearoma.Study:
    return gearoma.paper_study(**SMALL_STUDY)


def study_view(what):
    out = getattr(small_study(), what)
    return out() if callable(out) else out


STUDY = (
    Entry(
        "Study",
        study_view,
        st.fixed_dictionaries(
            {"what": st.sampled_from(["table", "paper_table", "summary", "table_rows", "status_rows"])}
        ),
        cost=2.0,
    ),
)

ENTRIES = {
    "Recording": RECORDING,
    "FrequencyResponse": FREQUENCY_RESPONSE,
    "spectrogram": SPECTROGRAM_FUNCTION,
    "Spectrogram": SPECTROGRAM,
    "AnalysisSettings": ANALYSIS_SETTINGS,
    "analyze": ANALYZE,
    "Analysis": ANALYSIS,
    "paper_study": PAPER_STUDY,
    "Study": STUDY,
}
