"""Recordings as channel tables: NI TDMS (npTDMS, the ``io`` extra), CSV with a time column and NumPy NPZ."""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from ..recording import Recording
from ._files import atomic, channels_recording, existing, pick_tacho, require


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
        f = nptdms.TdmsFile.read(str(p))
    except Exception as exc:
        raise ValueError(f"{p}: not a readable TDMS file ({exc})") from None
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
    with open(p, newline="") as fh:
        rows = list(csv.reader(fh, delimiter=delimiter))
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
        if dt.size == 0 or np.any(dt <= 0) or np.ptp(dt) > 1e-6 * np.mean(dt):
            raise ValueError(f"{p}: the time column is not uniformly increasing")
        fs_file = 1.0 / np.mean(dt)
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


def write_csv(recording: Recording, path) -> Path:
    """Write `recording` as CSV: a ``time [s]`` column, then one ``name [unit]`` column per channel."""
    with atomic(path) as tmp:
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["time [s]"] + [f"{n} [{u}]" for n, u in zip(recording.names, recording.units)])
            for row in np.column_stack([recording.t, recording.data.T]):
                w.writerow([repr(float(v)) for v in row])
    return Path(path)


# --- NPZ ------------------------------------------------------------------------------------------------------------
def write_npz(recording: Recording, path) -> Path:
    """Write `recording` losslessly as a NumPy ``.npz`` (metadata as JSON); returns the path."""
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
        z = np.load(p, allow_pickle=False)
    except Exception as exc:
        raise ValueError(f"{p}: not a readable .npz file ({exc})") from None
    with z:
        for key in ("data", "fs"):
            if key not in z.files:
                raise ValueError(f"{p}: has no {key!r} array (has {z.files})")
        data = np.atleast_2d(z["data"])
        n = data.shape[0]
        names = tuple(str(s) for s in z["names"]) if "names" in z.files else tuple(f"ch{i}" for i in range(n))
        units = tuple(str(s) for s in z["units"]) if "units" in z.files else ("",) * n
        tacho = str(z["tacho_channel"]) if "tacho_channel" in z.files else ""
        speed = str(z["speed_channel"]) if "speed_channel" in z.files else ""
        meta = json.loads(str(z["metadata"])) if "metadata" in z.files else {}
        meta.setdefault("source", str(p))
        return Recording(
            data,
            float(z["fs"]),
            names,
            units,
            z["sensitivity"] if "sensitivity" in z.files else np.full(n, np.nan),
            tacho_channel=tacho or None,
            speed_channel=speed or None,
            start_time=float(z["start_time"]) if "start_time" in z.files else 0.0,
            metadata=meta,
        )
