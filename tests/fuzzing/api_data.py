"""Strategy-table entries of recordings and the analysis chain: Recording, FrequencyResponse, spectrogram,
Spectrogram, AnalysisSettings, analyze, Analysis, paper_study, Study, analyze_many, AnalysisBatch, TaskError,
TaskFailure."""

from __future__ import annotations

import functools
import pickle
import tempfile
import warnings
from pathlib import Path

import numpy as np
from hypothesis import strategies as st

import gearoma
from gearoma import _core

from .cases import Run, modal, runs
from .core import Array, Bad, Call, Entry, Flag, Int, Option, Pair, Real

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
    with warnings.catch_warnings():  # a record without a stable mode warns and gives an empty result: a valid view
        warnings.simplefilter("ignore")
        analysis = analyze(**args)
    return {"analysis": analysis, "what": draw(st.sampled_from(["summary", "shape_rows", "settings"]))}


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

# --- analyze_many, AnalysisBatch ---------------------------------------------------------------------------------

_BATCH_DIR = Path(tempfile.mkdtemp(prefix="gearoma-fuzz-batch-"))


@st.composite
def analyze_many_args(draw):
    """One or two recordings (each a valid analyze input), maybe a missing file among them (a failure that must be
    reported, not raised), maybe written under out_dir."""
    r = draw(runs(sources=("rpm",), monotonic=True))
    items: list = [recording_of(r)]
    if draw(st.booleans()):
        items.append(str(_BATCH_DIR / "missing.npz"))
    args = {"recordings_or_paths": items, "settings": gearoma.AnalysisSettings(**draw(settings_args(r))), "ppr": r.ppr}
    args["progress"] = False
    if draw(st.booleans()):
        args["out_dir"] = str(_BATCH_DIR / f"out{draw(st.integers(0, 3))}")
    return args


def analyze_many(recordings_or_paths, settings=None, **kw):
    """analyze_many: one entry per input; a missing file fails alone; each analysis equals analyze on its own
    recording; with out_dir, AnalysisBatch.load reads back the same entries and modes."""
    batch = gearoma.analyze_many(recordings_or_paths, settings, **kw)
    assert len(batch) == len(recordings_or_paths) == len(batch.entries)
    failed = {f.index: f.error for f in batch.failures}
    for i, x in enumerate(recordings_or_paths):
        if isinstance(x, str):  # the missing file fails alone
            assert isinstance(failed.get(i), FileNotFoundError) and batch.entries[i]["status"] == "failed"
            continue
        try:  # each recording as analyze gives it: the same modes, or the same refusal reported as its failure
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                alone = gearoma.analyze(x, settings, ppr=kw.get("ppr", 1))
        except ValueError as exc:
            assert i in failed and str(failed[i]) == str(exc), (failed.get(i), exc)
            continue
        assert i not in failed and np.array_equal(batch.modes(i).freq_hz, alone.modes.freq_hz)
    if kw.get("out_dir") is not None:
        back = gearoma.AnalysisBatch.load(kw["out_dir"])
        assert back.entries == tuple(batch.entries) and back.analyses is None
    return batch.entries


ANALYZE_MANY = (
    Entry(
        "analyze_many",
        analyze_many,
        analyze_many_args(),
        {
            "recordings_or_paths": Bad(("rec.npz", None, 3, [], [3], [None], np.zeros((2, 100)))),
            "settings": Bad(({}, 3, "cot")),
            "fs": Real(0.0, optional=True),
            "tacho": Bad((3, b"tacho", ["tacho"])),
            "out_dir": Bad((3, 1.5, ["a"])),
            "progress": Flag(),
            "client": Bad((3, "localhost:8786", object())),
            "ppr": Int(1),
        },
        positional=("recordings_or_paths", "settings"),
        cost=12.0,
    ),
)


@functools.cache
def _written_batch() -> gearoma.AnalysisBatch:
    r = _fixed_run()
    out = _BATCH_DIR / "fixed"
    return gearoma.analyze_many([recording_of(r), str(_BATCH_DIR / "missing.npz")], out_dir=out, progress=False)


def _fixed_run() -> Run:
    """A 3 s run-up 600 → 1800 rpm at 4 kHz with orders 3 and 7.5 in two channels, its angle from the rpm."""
    rng = np.random.default_rng(12)
    fs, duration, rpm0, rpm1 = 4000.0, 3.0, 600.0, 1800.0
    t = np.arange(int(duration * fs)) / fs
    theta = (rpm0 * t + (rpm1 - rpm0) * t**2 / (2 * duration)) / 60.0
    x = 0.05 * rng.standard_normal((2, t.size))
    for o, a in ((3.0, 1.0), (7.5, 0.5)):
        x += a * np.cos(2 * np.pi * o * theta)
    tacho = np.where(theta % 1.0 < 0.5, 5.0, 0.0)
    proto = Run(fs, duration, rpm0, rpm1, 1, "rpm", t, theta, tacho, x, (3.0, 7.5), None)  # type: ignore[arg-type]
    angle = gearoma.ShaftAngle.from_rpm(t[::8], proto.rpm(t)[::8])
    return Run(fs, duration, rpm0, rpm1, 1, "rpm", t, theta, tacho, x, (3.0, 7.5), angle)


def analysis_batch(what, i=0, out_dir=None):
    """A method of a batch of one analysed recording and one missing file, written under a directory: modes(i) of
    the good input, a ValueError naming i for the failed one; load(out_dir) reads the same entries back."""
    batch = _written_batch()
    if what == "load":
        back = gearoma.AnalysisBatch.load(batch.out_dir if out_dir is None else out_dir)
        assert back.entries == batch.entries and len(back.failures) == 1
        return back.entries
    if what == "modes":
        return batch.modes(i)
    assert repr(batch) and batch.manifest is not None and batch.manifest.is_file()
    return len(batch)


def _bad_manifest() -> str:
    d = _BATCH_DIR / "bad_manifest"
    d.mkdir(exist_ok=True)
    (d / "manifest.json").write_text('{"format": "something else"}')
    return str(d)


def _junk_manifest() -> str:
    d = _BATCH_DIR / "junk_manifest"
    d.mkdir(exist_ok=True)
    (d / "manifest.json").write_bytes(b"\x00\xff not json")
    return str(d)


ANALYSIS_BATCH = (
    Entry(
        "AnalysisBatch",
        analysis_batch,
        st.sampled_from([{"what": "modes", "i": 0}, {"what": "modes", "i": -2}, {"what": "load"}, {"what": "len"}]),
        {"i": Bad((1, 2, -3, "a", 1.5, None, 2**63)), "out_dir": Bad((3, None, "junk", "bad"))},
        present_only=True,
        nan_ok=("*.sweep_rate", "*.min_duration_s", "*.freq_std", "*.damping_std", "*.excitation"),
        extra_invalid=(
            st.sampled_from([_bad_manifest, _junk_manifest]).map(
                lambda f: Call(analysis_batch, ("load",), {"out_dir": f()}, ("out_dir",), "AnalysisBatch.load")
            ),
        ),
    ),
)


# --- TaskError, TaskFailure -------------------------------------------------------------------------------------


@st.composite
def task_failure_args(draw):
    n = draw(st.integers(1, 5))
    failed = sorted(draw(st.sets(st.integers(0, n - 1), min_size=1, max_size=n)))
    errors = [ValueError, TypeError, gearoma.NumericalError, FileNotFoundError, RuntimeError]
    failures = [
        gearoma.TaskFailure(i, f"input {i}", draw(st.sampled_from(errors))(draw(st.text(max_size=20)))) for i in failed
    ]
    results = [None if i in failed else float(i) for i in range(n)]
    return {"what": draw(st.sampled_from(["simulate_many", "calibrate", "paper_study"])), "failures": failures,
            "results": results}  # fmt: skip


def task_error(what, failures, results):
    """TaskError after some tasks failed: its message names the workflow, the count and every failed input; it
    keeps the failures and the results; it pickles (a workflow run inside a task of another returns it whole)."""
    err = gearoma.TaskError(what, failures, results)
    text = str(err)
    assert text.startswith(f"{what}: {len(failures)} of {len(results)} tasks failed")
    assert all(str(f) in text for f in failures) and err.failures == tuple(failures) and err.results == results
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is gearoma.TaskError and str(back) == text and len(back.failures) == len(failures)
    return err.results


TASK_ERROR = (Entry("TaskError", task_error, task_failure_args()),)


def task_failure(failures, **_):
    """TaskFailure reads '<input>: <ExceptionType>: <message>' and keeps the exception of its own type."""
    for f in failures:
        assert str(f) == f"{f.input}: {type(f.error).__name__}: {f.error}" and isinstance(f.error, BaseException)
        back = pickle.loads(pickle.dumps(f))
        assert back.index == f.index and type(back.error) is type(f.error)
    return [f.index for f in failures]


TASK_FAILURE = (Entry("TaskFailure", task_failure, task_failure_args()),)

ENTRIES = {
    "analyze_many": ANALYZE_MANY,
    "AnalysisBatch": ANALYSIS_BATCH,
    "TaskError": TASK_ERROR,
    "TaskFailure": TASK_FAILURE,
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
