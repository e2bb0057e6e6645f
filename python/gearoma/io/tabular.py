"""Recordings as channel tables: NI TDMS (npTDMS, the ``io`` extra), CSV with a time column and NumPy NPZ."""

from __future__ import annotations

import csv
import json
import logging
import math
import re
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from .._validate import optional, positive
from ..recording import Recording
from ._files import atomic, channels_recording, existing, pick_tacho, recording_arg, require, storable_names


# --- TDMS -----------------------------------------------------------------------------------------------------------
def read_tdms(path, group: str | None = None, *, tacho: str | None = None) -> Recording:
    """Read one group of an NI TDMS file as a :class:`Recording`.

    Parameters
    ----------
    path : str or Path
    group : str, optional
        Group name; may be omitted when the file has a single group.
    tacho : str, optional
        Name of the tachometer channel (default: the channel whose ``gearoma_tacho`` property is true, if any).

    fs [Hz] is 1/``wf_increment``; units from ``unit_string``; sensitivities from ``gearoma_sensitivity`` if present.

    Examples
    --------
    A one-channel recording in g written and read back (needs the ``io`` extra): the unit and the rate survive, and
    ``to_si()`` converts to m/s²:

    >>> import numpy as np
    >>> import gearoma
    >>> from gearoma import io
    >>> rec = gearoma.Recording(np.full((1, 500), 0.5), 500.0, ["ring"], ["g"])
    >>> back = io.read_tdms(io.write_tdms(rec, "ring.tdms"))
    >>> back.units, back.fs, round(float(back.to_si().data[0, 0]), 4)
    (('g',), 500.0, 4.9033)
    """
    nptdms = require("nptdms", "read_tdms")
    p = existing(path)
    try:
        with _logged("nptdms") as warnings:
            f = nptdms.TdmsFile.read(str(p))
    except Exception as exc:
        raise ValueError(f"{p}: not a readable TDMS file ({exc})") from None
    if warnings:  # npTDMS reads what it can of a truncated segment and says so: the file cannot be read fully
        raise ValueError(f"{p}: not a readable TDMS file ({'; '.join(warnings)})")
    groups = [g.name for g in f.groups()]
    if group is None:
        if len(groups) != 1:
            raise ValueError(f"group: {p} has {len(groups)} groups {groups}; name one")
        group = groups[0]
    if group not in groups:
        raise ValueError(f"group: no group {group!r} in {p}; groups: {groups}")
    chans = f[group].channels()
    if not chans:
        raise ValueError(f"{p}: group {group!r} has no channels")
    names, units, rates, sens, data = [], [], [], [], []
    marked = None
    for c in chans:
        props = c.properties
        if "wf_increment" not in props:
            raise ValueError(f"{p}: channel {c.name!r} has no wf_increment (not a waveform channel)")
        names.append(c.name)
        units.append(str(props.get("unit_string", "")))
        rates.append(1.0 / float(props["wf_increment"]))
        sens.append(float(props.get("gearoma_sensitivity", math.nan)))
        if bool(props.get("gearoma_tacho", False)):
            marked = c.name
        y = np.asarray(c[:], dtype=float)
        if "wf_samples" in props and int(props["wf_samples"]) != y.size:
            raise ValueError(f"{p}: channel {c.name!r} holds {y.size} of its {int(props['wf_samples'])} samples")
        data.append(y)
    t0 = float(chans[0].properties.get("wf_start_offset", 0.0))
    return channels_recording(
        p,
        names,
        units,
        rates,
        data,
        sens,
        tacho=tacho,
        marked=marked,
        start_time=t0,
        metadata={"source": str(p), "group": group},
    )


@contextmanager
def _logged(package: str) -> Iterator[list[str]]:
    """The warnings the loggers of `package` emit inside the block, collected instead of printed (npTDMS gives each
    module's logger its own console handler)."""

    class Collect(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            messages.append(record.getMessage())

    messages: list[str] = []
    loggers = [
        lg
        for name, lg in logging.Logger.manager.loggerDict.items()
        if isinstance(lg, logging.Logger) and (name == package or name.startswith(package + "."))
    ]
    saved = [(lg, lg.handlers[:], lg.propagate) for lg in loggers]
    for lg in loggers:
        lg.handlers, lg.propagate = [Collect(logging.WARNING)], False
    try:
        yield messages
    finally:
        for lg, handlers, propagate in saved:
            lg.handlers, lg.propagate = handlers, propagate


def write_tdms(recording: Recording, path, group: str = "gearoma") -> Path:
    """Write `recording` as one TDMS group of waveform channels (float64); returns the path.

    Examples
    --------
    A two-channel recording written and read back (needs the ``io`` extra): names, units, rate, tacho and samples
    survive.

    >>> import numpy as np
    >>> import gearoma
    >>> from gearoma import io
    >>> fs = 1000.0
    >>> t = np.arange(2000) / fs
    >>> data = np.vstack([np.sin(2 * np.pi * 5.0 * t), 5.0 * (np.sin(2 * np.pi * t) > 0)])
    >>> rec = gearoma.Recording(data, fs, ["acc", "tacho"], ["m/s^2", "V"], tacho_channel="tacho")
    >>> back = io.read_tdms(io.write_tdms(rec, "run.tdms"))
    >>> back
    Recording(2 channels × 2000 samples at 1000 Hz, 2.000 s: acc [m/s^2], tacho [V] (tacho))
    >>> bool(np.array_equal(back.data, rec.data))
    True
    """
    nptdms = require("nptdms", "write_tdms")
    recording = recording_arg(recording)
    storable_names(recording, "TDMS")
    with atomic(path) as tmp:
        with nptdms.TdmsWriter(str(tmp)) as w:
            objs = []
            for i, name in enumerate(recording.names):
                props: dict[str, Any] = {
                    "wf_increment": 1.0 / recording.fs,
                    "wf_start_offset": recording.start_time,
                    "wf_samples": recording.n_samples,
                    "unit_string": recording.units[i],
                    "gearoma_sensitivity": float(recording.sensitivity[i]),
                    "gearoma_tacho": name == recording.tacho_channel,
                }
                objs.append(nptdms.ChannelObject(group, name, recording.data[i], properties=props))
            w.write_segment(objs)
    return Path(path)


# --- CSV ------------------------------------------------------------------------------------------------------------
_HEADER_RE = re.compile(r"^\s*(.*?)\s*(?:\[(.*)\])?\s*$")
_TIME_NAMES = {"t", "time", "time_s"}


def read_csv(path, *, fs: float | None = None, tacho: str | None = None, delimiter: str = ",") -> Recording:
    """Read a CSV file whose header names the channels, optionally with units: ``ring_acc [m/s^2]``.

    A first column named ``t``/``time`` (s) is used for the sample rate when `fs` is not given (it must be uniform)
    and is not a channel. Every other cell must be numeric.

    Parameters
    ----------
    path : str or Path
    fs : float, optional
        Sampling rate, Hz; required when there is no time column.
    tacho : str, optional
        Name of the tachometer column.
    delimiter : str
        Field separator.

    Examples
    --------
    A time column, an accelerometer and a tacho, as a DAQ exports them; the rate comes from the time column:

    >>> from pathlib import Path
    >>> from gearoma import io
    >>> text = "time [s],acc [m/s^2],tacho [V]\\n0.000,0.1,0\\n0.001,0.2,5\\n0.002,0.3,5\\n0.003,0.2,0\\n"
    >>> _ = Path("run.csv").write_text(text)
    >>> rec = io.read_csv("run.csv", tacho="tacho")
    >>> rec
    Recording(2 channels × 4 samples at 1000 Hz, 0.004 s: acc [m/s^2], tacho [V] (tacho))
    >>> rec.data[1].tolist()
    [0.0, 5.0, 5.0, 0.0]
    """
    p = existing(path)
    fs = optional(positive, fs, "fs")
    if tacho is not None and not isinstance(tacho, str):
        raise TypeError(f"tacho: expected a column name (str), got {type(tacho).__name__}")
    text = _text(p)
    if text and not text.endswith(("\n", "\r")):
        # A cut file ends inside its last row; that row's last number may even parse, shortened (a writer,
        # gearoma's included, ends every row with a line break).
        raise ValueError(
            f"{p}: ends inside its last row (no line break after it): the file may be truncated; if it is complete, "
            "add a line break at its end"
        )
    rows = list(csv.reader(text.splitlines(), delimiter=delimiter))
    if len(rows) < 2:
        raise ValueError(f"{p}: needs a header row and at least one data row")
    header = []
    for h in rows[0]:
        m = _HEADER_RE.match(h)
        if m is None:
            raise ValueError(f"{p}: header cell {h!r} is not 'name' or 'name [unit]'")
        header.append(m.groups())
    names = [n for n, _ in header]
    units = [u or "" for _, u in header]
    values = np.empty((len(rows) - 1, len(names)))
    for r, row in enumerate(rows[1:], start=2):
        if len(row) != len(names):
            raise ValueError(f"{p}: line {r} has {len(row)} fields, the header has {len(names)}")
        for c, cell in enumerate(row):
            try:
                values[r - 2, c] = float(cell)
            except ValueError:
                raise ValueError(f"{p}: column {names[c]!r} is not numeric (line {r}: {cell!r})") from None
    time_col = names[0].strip().lower() in _TIME_NAMES
    if time_col:
        t = values[:, 0]
        dt = np.diff(t)
        if np.any(dt <= 0) or (dt.size and np.ptp(dt) > 1e-6 * np.mean(dt)):
            raise ValueError(f"{p}: the time column is not uniformly increasing")
        if dt.size == 0:
            if fs is None:
                raise ValueError(f"fs: {p} holds a single sample, whose time column gives no rate; pass fs= (Hz)")
            rate = float(fs)
        else:
            fs_file = float(1.0 / np.mean(dt))
            if fs is not None and not math.isclose(fs, fs_file, rel_tol=1e-6):
                raise ValueError(f"fs: {fs} Hz given but the time column of {p} says {fs_file:.6g} Hz")
            rate = float(fs if fs is not None else fs_file)
        t0 = float(t[0])
        names, units, values = names[1:], units[1:], values[:, 1:]
    else:
        if fs is None:
            raise ValueError(f"fs: {p} has no time column; pass fs= (Hz)")
        rate, t0 = float(fs), 0.0
    return Recording(
        values.T.copy(),
        rate,
        tuple(names),
        tuple(units),
        tacho_channel=pick_tacho(p, names, tacho, None),
        start_time=t0,
        metadata={"source": str(p)},
    )


def _text(p: Path) -> str:
    """The text of `p`: UTF-8 (with or without a byte-order mark), else Latin-1 (what spreadsheet exports on
    Windows often are, e.g. ``m/s\xb2``). A NUL byte means the file is not text at all."""
    raw = p.read_bytes()
    if b"\x00" in raw:
        raise ValueError(f"{p}: not a text file (it holds NUL bytes; UTF-16 or binary data)")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


def write_csv(recording: Recording, path) -> Path:
    """Write `recording` as CSV: a ``time [s]`` column, then one ``name [unit]`` column per channel.

    Examples
    --------
    An accelerometer in g and a tacho in V, two seconds at 1 kHz: the header carries the names and units, and the
    file reads back with its rate from the time column:

    >>> import numpy as np
    >>> import gearoma
    >>> from gearoma import io
    >>> fs = 1000.0
    >>> t = np.arange(2000) / fs
    >>> acc = 0.01 * np.sin(2 * np.pi * 5.0 * t)  # g
    >>> tacho = 5.0 * (np.sin(2 * np.pi * t) > 0)  # V
    >>> data = np.vstack([acc, tacho])
    >>> rec = gearoma.Recording(data, fs, ["ring", "tacho"], ["g", "V"], tacho_channel="tacho")
    >>> path = io.write_csv(rec, "run.csv")
    >>> path.read_text().splitlines()[:2]
    ['time [s],ring [g],tacho [V]', '0.0,0.0,0.0']
    >>> io.read_csv(path, tacho="tacho")
    Recording(2 channels × 2000 samples at 1000 Hz, 2.000 s: ring [g], tacho [V] (tacho))
    """
    recording = recording_arg(recording)
    storable_names(recording, "CSV", forbidden="[]")
    with atomic(path) as tmp:
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["time [s]"] + [f"{n} [{u}]" for n, u in zip(recording.names, recording.units)])
            for row in np.column_stack([recording.t, recording.data.T]):
                w.writerow([repr(float(v)) for v in row])
    return Path(path)


# --- NPZ ------------------------------------------------------------------------------------------------------------
def write_npz(recording: Recording, path) -> Path:
    """Write `recording` losslessly as a NumPy ``.npz`` (metadata as JSON); returns the path.

    Examples
    --------
    The samples, rate, units, tacho mark and metadata survive bit for bit:

    >>> import numpy as np
    >>> import gearoma
    >>> from gearoma import io
    >>> fs = 1000.0
    >>> t = np.arange(2000) / fs
    >>> acc = 0.01 * np.sin(2 * np.pi * 5.0 * t)  # g
    >>> tacho = 5.0 * (np.sin(2 * np.pi * t) > 0)  # V
    >>> data = np.vstack([acc, tacho])
    >>> rec = gearoma.Recording(data, fs, ["ring", "tacho"], ["g", "V"], tacho_channel="tacho")
    >>> names, units = ["ring", "tacho"], ["g", "V"]
    >>> rec = gearoma.Recording(data, fs, names, units, tacho_channel="tacho", metadata={"load": 200})
    >>> back = io.read_npz(io.write_npz(rec, "run.npz"))
    >>> bool(np.array_equal(back.data, rec.data)), back.fs, back.tacho_channel, back.metadata["load"]
    (True, 1000.0, 'tacho', 200)
    """
    recording = recording_arg(recording)
    storable_names(recording, "NPZ")
    with atomic(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(
                fh,
                data=recording.data,
                fs=recording.fs,
                names=np.array(recording.names),
                units=np.array(recording.units),
                sensitivity=recording.sensitivity,
                tacho_channel=np.array(recording.tacho_channel or ""),
                speed_channel=np.array(recording.speed_channel or ""),
                start_time=recording.start_time,
                metadata=np.array(json.dumps(recording.metadata, default=str)),
            )
    return Path(path)


def read_npz(path) -> Recording:
    """Read a recording written by :func:`write_npz` (or any ``.npz`` with ``data`` (n_channels, n) and ``fs``;
    ``names``, ``units``, ``sensitivity``, ``tacho_channel``, ``speed_channel``, ``start_time``, ``metadata`` are
    optional).

    Examples
    --------
    Any ``.npz`` with ``data`` and ``fs`` reads; channels without names are called ``ch0``, ``ch1``, …:

    >>> import numpy as np
    >>> from gearoma import io
    >>> np.savez("run.npz", data=np.zeros((2, 100)), fs=1000.0)
    >>> rec = io.read_npz("run.npz")
    >>> rec.names, rec.fs, rec.data.shape
    (('ch0', 'ch1'), 1000.0, (2, 100))
    """
    p = existing(path)
    try:
        with open(p, "rb") as fh, np.load(fh, allow_pickle=False) as z:  # our handle: closed if np.load fails
            return _npz_recording(p, z)
    except (ValueError, TypeError) as exc:  # what the file holds is wrong, not how the function was called
        msg = str(exc)
        raise ValueError(msg if msg.startswith(f"{p}:") else f"{p}: {msg}") from None
    except Exception as exc:  # zipfile.BadZipFile, a bad CRC, zlib.error, EOFError, an unpickling refusal, ...
        raise ValueError(f"{p}: not a readable .npz file ({type(exc).__name__}: {exc})") from None


def _npz_recording(p: Path, z) -> Recording:
    for key in ("data", "fs"):
        if key not in z.files:
            raise ValueError(f"{p}: has no {key!r} array (has {z.files})")
    data = np.atleast_2d(z["data"])
    fs = z["fs"]
    if fs.shape != () or fs.dtype.kind not in "iuf":
        raise ValueError(f"{p}: 'fs' must be a real number (Hz), got a {fs.dtype} array of shape {fs.shape}")
    n = data.shape[0]
    names = tuple(str(s) for s in z["names"]) if "names" in z.files else tuple(f"ch{i}" for i in range(n))
    units = tuple(str(s) for s in z["units"]) if "units" in z.files else ("",) * n
    tacho = str(z["tacho_channel"]) if "tacho_channel" in z.files else ""
    speed = str(z["speed_channel"]) if "speed_channel" in z.files else ""
    meta = json.loads(str(z["metadata"])) if "metadata" in z.files else {}
    if not isinstance(meta, dict):
        raise ValueError(f"{p}: 'metadata' must hold a JSON object, got {type(meta).__name__}")
    meta.setdefault("source", str(p))
    start = z["start_time"] if "start_time" in z.files else np.float64(0.0)
    if start.shape != () or start.dtype.kind not in "iuf":
        raise ValueError(
            f"{p}: 'start_time' must be a real number (s), got a {start.dtype} array of shape {start.shape}"
        )
    return Recording(
        data,
        float(fs),
        names,
        units,
        z["sensitivity"] if "sensitivity" in z.files else np.full(n, np.nan),
        tacho_channel=tacho or None,
        speed_channel=speed or None,
        start_time=float(start),
        metadata=meta,
    )
