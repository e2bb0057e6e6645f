"""Strategy-table entries of gearoma.io: write→read round trips on random recordings, and the readers on broken
files (random bytes, truncated at a random cut, junk appended, bytes flipped, other text encodings), for UFF 58,
TDMS, CSV and NPZ, plus bad reader and writer arguments.

Every file lives in one temporary directory per process (``workdir()``); a call writes its bytes when it runs."""

from __future__ import annotations

import functools
import itertools
import shutil
import tempfile
from pathlib import Path

import numpy as np
from hypothesis import strategies as st

import gearoma
from gearoma import io

from .core import Bad, Call, Entry

FORMATS = {
    "uff": (io.write_uff, io.read_uff, ".uff"),
    "tdms": (io.write_tdms, io.read_tdms, ".tdms"),
    "csv": (io.write_csv, io.read_csv, ".csv"),
    "npz": (io.write_npz, io.read_npz, ".npz"),
}
UNITS = ("m/s^2", "g", "V", "N", "m/s", "mm", "Pa", "")
NAN_OK = ("*.sensitivity",)  # NaN: unknown (documented)
_counter = itertools.count()


@functools.cache
def workdir() -> Path:
    return Path(tempfile.mkdtemp(prefix="gearoma-fuzz-"))


def cleanup() -> None:
    if workdir.cache_info().currsize:
        shutil.rmtree(workdir(), ignore_errors=True)
        workdir.cache_clear()


def fresh(suffix: str) -> Path:
    return workdir() / f"f{next(_counter)}{suffix}"


names_plain = st.from_regex(r"[A-Za-z][A-Za-z0-9_.\-]{0,15}", fullmatch=True)


@st.composite
def recordings(draw, names=names_plain, units=None) -> gearoma.Recording:
    """A small random Recording: 1–4 channels of 1–300 samples, random rate, units, sensitivities, a tacho."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n_ch, n = draw(st.integers(1, 4)), draw(st.integers(1, 300))
    scale = draw(st.sampled_from([1e-6, 1.0, 1e6]))
    data = rng.standard_normal((n_ch, n)) * scale
    chans = tuple(draw(st.lists(names, min_size=n_ch, max_size=n_ch, unique=True)))
    sens = [draw(st.sampled_from([np.nan, 0.01, 0.1016, 10.0])) for _ in range(n_ch)]
    return gearoma.Recording(
        data,
        draw(st.floats(1.0, 1e6)),
        chans,
        tuple(draw(st.sampled_from(UNITS) if units is None else units) for _ in range(n_ch)),
        sens,
        tacho_channel=draw(st.none() | st.sampled_from(chans)),
        start_time=draw(st.sampled_from([0.0, 0.25, -3.5])),
    )


def same(a: gearoma.Recording, b: gearoma.Recording, fmt: str) -> None:
    assert b.names == a.names, f"names {a.names} -> {b.names}"
    assert b.units == a.units, f"units {a.units} -> {b.units}"
    assert b.tacho_channel == a.tacho_channel or fmt == "csv", f"tacho {a.tacho_channel} -> {b.tacho_channel}"
    assert abs(b.fs / a.fs - 1) < 1e-9, f"fs {a.fs} -> {b.fs}"
    assert abs(b.start_time - a.start_time) < 1e-9 * max(1.0, abs(a.start_time) + a.duration)
    assert b.data.shape == a.data.shape and np.array_equal(b.data, a.data), "data changed"
    if fmt != "csv":
        assert np.array_equal(b.sensitivity, a.sensitivity, equal_nan=True), "sensitivity changed"


def round_trip(fmt: str, recording: gearoma.Recording):
    write, read, suffix = FORMATS[fmt]
    path = write(recording, fresh(suffix))
    # One CSV sample carries no rate (pass fs), and CSV has no tacho marker (name it).
    kw = {"fs": recording.fs} if fmt == "csv" and recording.n_samples == 1 else {}
    back = read(path, **kw)
    if fmt == "csv" and recording.tacho_channel is not None:
        back = read(path, tacho=recording.tacho_channel, **kw)
    same(recording, back, fmt)
    return back


# --- broken files ---------------------------------------------------------------------------------------------


def file_bytes(fmt: str, rec: gearoma.Recording) -> bytes:
    write, _, suffix = FORMATS[fmt]
    return write(rec, fresh(suffix)).read_bytes()


def read_bytes(fmt: str, content: bytes, path: Path, like: gearoma.Recording | None = None, **kw):
    """Write `content` to `path` and read it back; with `like`, a file that reads must hold `like` unchanged (or,
    for a CSV cut at a line end, its first samples)."""
    path.write_bytes(content)
    out = FORMATS[fmt][1](path, **kw)
    if like is not None:
        assert out.names == like.names, f"channels {like.names} read as {out.names}"
        assert out.units == like.units, f"units {like.units} read as {out.units}"
        n = out.n_samples
        assert np.array_equal(out.data, like.data[:, :n]), "the data read differ from the data written"
        assert n == like.n_samples or fmt == "csv", f"{n} of {like.n_samples} samples read without an error"
    return out


def _csv_kw(fmt, rec):
    return {"tacho": rec.tacho_channel} if fmt == "csv" and rec.tacho_channel else {}


@st.composite
def broken(draw, fmt: str, how: str):
    rec = draw(recordings())
    good = file_bytes(fmt, rec)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    like = None
    if how == "random":
        content = rng.integers(0, 256, draw(st.integers(0, 4000)), dtype=np.uint8).tobytes()
    elif how == "spliced":  # the start of a good file, then random bytes (which may be a well-formed payload)
        content = good[: draw(st.integers(0, len(good)))] + rng.bytes(draw(st.integers(0, 4000)))
    elif how == "truncated":
        cut = draw(st.integers(1, max(1, len(good) - 1)))
        if fmt == "uff":  # a cut between two datasets leaves a well-formed file with fewer channels: cut inside one
            starts = [i for i in range(len(good)) if good.startswith(b"    -1\n    58", i)]
            if any(abs(cut - i) < 16 for i in starts[1:]):
                cut = max(1, cut - 32)
        content, like = good[:cut], rec
    elif how == "junk":
        junk = draw(st.sampled_from([b"\n", b"\x00" * 7, b"garbage\n", b"    -1\n", b"1,2,3\n", rng.bytes(64)]))
        content, like = good + junk, rec
    elif how == "flipped":
        b = bytearray(good)
        for i in rng.integers(0, len(b), draw(st.integers(1, 8))):
            b[i] ^= 1 << int(rng.integers(0, 8))
        content = bytes(b)
    elif fmt == "uff":  # a header from another writer: the unit label in Latin-1 (m/s², same width)
        content, like = good.replace(b"m/s^2", b"m/s\xb2 "), rec
    else:  # another text encoding, or the empty file
        enc = draw(st.sampled_from(["utf-16", "latin-1", "empty"]))
        text = good.decode("utf-8", "replace").replace("m/s^2", "m/s²")
        content = b"" if enc == "empty" else text.encode(enc, "replace")
    path = fresh(FORMATS[fmt][2])
    kw = _csv_kw(fmt, rec)
    if fmt == "csv" and rec.n_samples == 1:
        kw["fs"] = rec.fs
    names = (str(path), path.name)
    return Call(read_bytes, (fmt, content, path), {"like": like, **kw}, names, f"read_{fmt}[{how}]", nan_ok=NAN_OK)


# How each kind of damage must end: an error (invalid), or an error or the unchanged content (edge). A TDMS or NPZ
# file is binary with declared sizes: any cut or foreign encoding is detectable. A CSV cut at a line end is a valid
# shorter file, and random bytes after a good UFF header may be a well-formed payload.
_EDGE = {"junk": "edge", "flipped": "edge", "spliced": "edge"}
DAMAGE = {
    "uff": {"random": "invalid", "truncated": "invalid", "encoding": "edge", **_EDGE},
    "tdms": {"random": "invalid", "truncated": "invalid", "encoding": "invalid", **_EDGE},
    "csv": {"random": "edge", "truncated": "edge", "encoding": "edge", **_EDGE},
    "npz": {"random": "invalid", "truncated": "invalid", "encoding": "invalid", **_EDGE},
}


# --- bad reader and writer arguments --------------------------------------------------------------------------


@st.composite
def bad_reader_args(draw, fmt: str):
    rec = draw(recordings())
    write, read, suffix = FORMATS[fmt]
    path = write(rec, fresh(suffix))
    options = {
        "path": [(None, "path"), (3, "path"), (workdir(), "missing"), (path.with_name("missing" + suffix), "missing")],
        "tacho": [("nope", "tacho"), (3, "tacho")],
    }
    if fmt == "csv":
        options |= {"fs": [(-1.0, "fs"), (np.nan, "fs"), ("a", "fs"), (0.0, "fs")]}
        options |= {"delimiter": [("", "delimiter"), ("ab", "delimiter"), (3, "delimiter")]}
    if fmt == "tdms":
        options |= {"group": [("nope", "group"), (3, "group")]}
    arg = draw(st.sampled_from(sorted(options)))
    value, name = draw(st.sampled_from(options[arg]))
    names = (name,) if name != "missing" else (str(value), value.name)
    if arg == "path":
        call = Call(read, (value,), {}, names if name != "path" else ("path", str(value)), f"read_{fmt}")
    else:
        call = Call(read, (path,), {arg: value}, names, f"read_{fmt}")
    if name == "missing":  # a missing file is a FileNotFoundError that names it
        call = Call(call.fn, call.args, call.kwargs, call.names, call.label, allowed=(FileNotFoundError, ValueError))
    return call


@st.composite
def bad_writer_args(draw, fmt: str):
    write, _, suffix = FORMATS[fmt]
    rec = draw(recordings())
    if draw(st.booleans()):
        bad = draw(st.sampled_from([None, np.zeros((2, 10)), "rec", {"data": [1.0]}]))
        return Call(write, (bad, fresh(suffix)), {}, ("recording", "obj"), f"write_{fmt}")
    return Call(write, (rec, draw(st.sampled_from([None, 3, 2.5]))), {}, ("path",), f"write_{fmt}")


# A writer that cannot represent a name or unit refuses it, naming it (or the recording).
WRITER_NAMES = ("names", "units", "recording", "obj")


def entries(fmt: str) -> tuple[Entry, ...]:
    """The entries of one format: its round trip and the readers on broken files (as mode-specific families)."""
    kinds = DAMAGE[fmt]
    invalid = tuple(broken(fmt, how) for how, mode in kinds.items() if mode == "invalid")
    edge = tuple(broken(fmt, how) for how, mode in kinds.items() if mode == "edge")
    return (
        Entry(
            f"io.{fmt}",
            round_trip,
            st.fixed_dictionaries({"fmt": st.just(fmt), "recording": recordings()}),
            positional=("fmt", "recording"),
            extra_invalid=(*invalid, bad_reader_args(fmt), bad_writer_args(fmt)),
            extra_edge=(
                *edge,
                st.fixed_dictionaries(
                    {
                        "fmt": st.just(fmt),
                        "recording": recordings(names=st.text(min_size=1, max_size=90), units=st.text(max_size=30)),
                    }
                ).map(
                    lambda a: Call(round_trip, (a["fmt"], a["recording"]), {}, WRITER_NAMES, f"io.{fmt}", nan_ok=NAN_OK)
                ),
            ),
            nan_ok=NAN_OK,
        ),
    )


# --- FRFs and modes as UFF ------------------------------------------------------------------------------------


@st.composite
def frf_round_trip_args(draw):
    from .cases import modal

    m = draw(modal())
    return {
        "fr": gearoma.FrequencyResponse(
            m.freq_hz,
            m.frf,
            tuple(f"o{i}" for i in range(m.frf.shape[0])),
            tuple(f"r{i}" for i in range(m.frf.shape[1])),
            "m/s^2/N",
        )
    }


def frf_round_trip(fr):
    back = io.read_uff(io.write_uff(fr, fresh(".uff")))
    assert (
        isinstance(back, gearoma.FrequencyResponse) and back.outputs == fr.outputs and back.references == fr.references
    )
    assert np.array_equal(back.frf, fr.frf) and np.allclose(back.freq_hz, fr.freq_hz, rtol=1e-12, atol=0)
    return back


@st.composite
def modes_uff_args(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n_dof, n_modes = draw(st.integers(1, 6)), draw(st.integers(0, 4))
    res = gearoma.ModalResult(
        np.sort(rng.uniform(10, 1000, n_modes)),
        rng.uniform(0.001, 0.1, n_modes),
        np.zeros(n_modes),
        np.zeros(n_modes),
        np.full(n_modes, 5),
        rng.standard_normal((n_dof, n_modes)) + 1j * rng.standard_normal((n_dof, n_modes)),
        np.ones((1, n_modes), complex),
    )
    args = {"modal_result": res}
    if draw(st.booleans()):
        args["nodes"] = list(range(1, n_dof + 1))
        args["directions"] = [int(d) for d in rng.integers(1, 4, n_dof)]
    return args


def modes_uff(modal_result, **kw):
    path = io.write_modes_uff(modal_result, fresh(".uff"), **kw)
    assert path.is_file() and path.stat().st_size > 0
    return path


UFF_EXTRA = (
    Entry("io.uff.frf", frf_round_trip, frf_round_trip_args()),
    Entry(
        "io.uff.modes",
        modes_uff,
        modes_uff_args(),
        {
            "modal_result": Bad((None, "modes", np.zeros(3))),
            "nodes": Bad(([0], [1, 2, 3, 4, 5, 6, 7], "ab", [1.5])),
            "directions": Bad(([0], [4], [1] * 9, "x")),
        },
        positional=("modal_result",),
        aliases={"nodes": ("nodes/directions",), "directions": ("nodes/directions",)},
    ),
)

ENTRIES = {
    "io.uff": entries("uff") + UFF_EXTRA,
    "io.tdms": entries("tdms"),
    "io.csv": entries("csv"),
    "io.npz": entries("npz"),
}
