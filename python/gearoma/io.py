"""Reading and writing recordings and results: UFF 58/55/164 (pyuff), TDMS (npTDMS), CSV and NPZ.

UFF and TDMS need the optional extra ``pip install gearoma[io]``. Readers return a complete object or raise;
writers write to a temporary file beside the target and rename it, so a failure never leaves a partial file.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from .recording import FrequencyResponse, Recording

__all__ = [
    "read_csv",
    "read_npz",
    "read_tdms",
    "read_uff",
    "write_csv",
    "write_modes_uff",
    "write_npz",
    "write_tdms",
    "write_uff",
]

# UFF 58 ordinate specific data types (universal file format, record 8) for the units we write.
_UFF_DATA_TYPE = {
    "m/s^2": 12,
    "g": 12,
    "mm/s^2": 12,
    "m/s": 11,
    "mm/s": 11,
    "m": 8,
    "mm": 8,
    "um": 8,
    "N": 13,
    "Pa": 15,
}
_UFF_TIME_RESPONSE, _UFF_FRF = 1, 4
# Markers our writer puts in the free ID lines so that our reader recovers what dataset 58 has no field for.
_FS_RE = re.compile(r"fs=([0-9.eE+-]+)")
_SENS_RE = re.compile(r"sensitivity=([0-9.eE+-]+|nan)")


def _require(module: str, func: str):
    try:
        return __import__(module)
    except ImportError:
        raise ImportError(f"{func} needs the optional package {module!r}: pip install 'gearoma[io]'") from None


def _existing(path) -> Path:
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such file")
    return p


@contextmanager
def _atomic(path) -> Iterator[Path]:
    """Yield a temporary path beside `path`; rename it onto `path` only if the block succeeds."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def _same_rate_and_length(path: Path, names, rates, lengths) -> None:
    for name, fs, n in zip(names, rates, lengths):
        if not math.isclose(fs, rates[0], rel_tol=1e-9):
            raise ValueError(
                f"{path}: channels have different sample rates: {names[0]!r} {rates[0]:g} Hz, {name!r} {fs:g} Hz"
            )
        if n != lengths[0]:
            raise ValueError(
                f"{path}: channels have different lengths: {names[0]!r} {lengths[0]} samples, {name!r} {n} samples"
            )


def _pick_tacho(path: Path, names, tacho: str | None, marked: str | None) -> str | None:
    if tacho is None:
        return marked
    if tacho not in names:
        raise ValueError(f"tacho: no channel named {tacho!r} in {path}; channels: {list(names)}")
    return tacho


# --- UFF ------------------------------------------------------------------------------------------------------------
def _uff_sets(path: Path) -> list[dict]:
    pyuff = _require("pyuff", "read_uff")
    try:
        uff = pyuff.UFF(str(path))
        types = list(uff.get_set_types())
        sets = uff.read_sets() if types else []
    except Exception as exc:  # pyuff raises bare Exceptions on malformed files
        raise ValueError(f"{path}: not a readable universal file ({exc})") from None
    sets = [sets] if isinstance(sets, dict) else list(sets)
    return [s for s in sets if s.get("type") == 58]


def read_uff(path, *, tacho: str | None = None) -> Recording | FrequencyResponse:
    """Read the dataset-58 functions of a universal file.

    Time responses (function type 1) give a :class:`Recording`; FRFs (function type 4) give a
    :class:`FrequencyResponse` (usable by :func:`gearoma.plscf`). A file mixing both is an error.

    Parameters
    ----------
    path : str or Path
        The ``.uff``/``.unv`` file (ASCII or binary 58b).
    tacho : str, optional
        Name of the tachometer channel; by default the channel marked as tacho by :func:`write_uff`, if any.

    Channel names come from ID line 1 (else ``"<entity>:<node>:<dir>"``); units from the ordinate unit label;
    fs [Hz] from the abscissa increment (or, for files written by gearoma, from the exact value stored in ID line 3).
    """
    _require("pyuff", "read_uff")
    p = _existing(path)
    sets = _uff_sets(p)
    if not sets:
        raise ValueError(f"{p}: contains no dataset 58 (function at a node)")
    kinds = {int(s.get("func_type", 0)) for s in sets}
    if kinds == {_UFF_FRF}:
        return _frf_from_uff(p, sets)
    if kinds != {_UFF_TIME_RESPONSE}:
        raise ValueError(
            f"{p}: dataset 58 function types {sorted(kinds)}; expected only time responses (1) or only FRFs (4)"
        )
    names, units, rates, lengths, sens, data = [], [], [], [], [], []
    marked = None
    for s in sets:
        name = str(s.get("id1", "")).strip()
        if not name or name == "NONE":
            name = f"{str(s.get('rsp_ent_name', '')).strip()}:{s.get('rsp_node')}:{s.get('rsp_dir')}"
        inc = float(s["abscissa_inc"])
        if inc <= 0:  # written as uneven: the abscissa values are in the file
            dx = np.diff(np.asarray(s["x"], dtype=float))
            if dx.size == 0 or np.ptp(dx) > 1e-6 * np.mean(dx):
                raise ValueError(f"{p}: time response {name!r} is not uniformly sampled")
            inc = float(np.mean(dx))
        fs = 1.0 / inc
        m = _FS_RE.search(str(s.get("id3", "")))
        if m and math.isclose(float(m.group(1)), fs, rel_tol=1e-5):
            fs = float(m.group(1))  # exact value; the abscissa increment is printed with 6 digits
        m = _SENS_RE.search(str(s.get("id4", "")))
        sens.append(float(m.group(1)) if m else math.nan)
        if str(s.get("id5", "")).strip() == "tacho":
            marked = name
        names.append(name)
        units.append(str(s.get("ordinate_axis_units_lab", "")).strip())
        rates.append(fs)
        y = np.asarray(s["data"])
        if np.iscomplexobj(y):
            raise ValueError(f"{p}: time response {name!r} holds complex data")
        lengths.append(y.size)
        data.append(y.astype(float))
    _same_rate_and_length(p, names, rates, lengths)
    t0 = float(sets[0].get("abscissa_min", 0.0))
    return Recording(
        np.vstack(data),
        rates[0],
        tuple(names),
        tuple(units),
        np.array(sens),
        tacho_channel=_pick_tacho(p, names, tacho, marked),
        start_time=t0,
        metadata={"source": str(p)},
    )


def _frf_from_uff(p: Path, sets: list[dict]) -> FrequencyResponse:
    outs, refs = [], []
    cells: dict[tuple[str, str], np.ndarray] = {}
    freq = None
    for s in sets:
        ours = str(s.get("id2", "")).strip() == "gearoma FRF"
        out = str(s["id3"]).strip() if ours else f"{s.get('rsp_node')}:{s.get('rsp_dir')}"
        ref = str(s["id4"]).strip() if ours else f"{s.get('ref_node')}:{s.get('ref_dir')}"
        f = np.asarray(s["x"], dtype=float)
        if freq is None:
            freq = f
        elif f.shape != freq.shape or not np.allclose(f, freq, rtol=1e-9, atol=0):
            raise ValueError(f"{p}: FRF {out}/{ref} is on a different frequency grid")
        if out not in outs:
            outs.append(out)
        if ref not in refs:
            refs.append(ref)
        cells[(out, ref)] = np.asarray(s["data"], dtype=complex)
    missing = [(o, r) for o in outs for r in refs if (o, r) not in cells]
    if missing:
        raise ValueError(f"{p}: FRF matrix incomplete, missing output/reference pairs {missing[:5]}")
    frf = np.stack([np.stack([cells[(o, r)] for r in refs]) for o in outs])
    unit = str(sets[0].get("ordinate_axis_units_lab", "")).strip()
    return FrequencyResponse(freq, frf, tuple(outs), tuple(refs), unit, metadata={"source": str(p)})


def _uff58_set(
    *,
    func_type: int,
    index: int,
    name: str,
    ids: tuple[str, str, str, str],
    rsp: tuple[int, int],
    ref: tuple[int, int],
    x: np.ndarray,
    data: np.ndarray,
    abscissa: tuple[int, str, str],
    unit: str,
    even: bool,
) -> dict:
    """One dataset-58 dict in double precision with every field pyuff's writer requires.

    `abscissa` is (specific data type, axis label, unit label): (17, "Time", "s") or (18, "Frequency", "Hz")."""
    none = {
        f"{axis}_{k}": v
        for axis in ("orddenom", "z_axis")
        for k, v in (("spec_data_type", 0), ("len_unit_exp", 0), ("force_unit_exp", 0), ("temp_unit_exp", 0))
    }
    none.update(
        orddenom_axis_lab="NONE", orddenom_axis_units_lab="NONE", z_axis_axis_lab="NONE", z_axis_axis_units_lab="NONE"
    )
    return {
        "type": 58,
        "binary": 1,
        "func_type": func_type,
        "func_id": index + 1,
        "ver_num": 0,
        "load_case_id": 0,
        "id1": name[:80],
        "id2": ids[0],
        "id3": ids[1],
        "id4": ids[2],
        "id5": ids[3],
        "rsp_ent_name": name[:10],
        "rsp_node": rsp[0],
        "rsp_dir": rsp[1],
        "ref_ent_name": "NONE",
        "ref_node": ref[0],
        "ref_dir": ref[1],
        "ord_data_type": 6 if np.iscomplexobj(data) else 4,
        "num_pts": x.size,
        "abscissa_spacing": int(even),
        "abscissa_min": float(x[0]),
        "abscissa_inc": float(x[1] - x[0]) if x.size > 1 else 0.0,
        "z_axis_value": 0.0,
        "x": x,
        "data": data,
        "abscissa_spec_data_type": abscissa[0],
        "abscissa_len_unit_exp": 0,
        "abscissa_force_unit_exp": 0,
        "abscissa_temp_unit_exp": 0,
        "abscissa_axis_lab": abscissa[1],
        "abscissa_axis_units_lab": abscissa[2],
        "ordinate_spec_data_type": _UFF_DATA_TYPE.get(unit.split("/N")[0], 1),
        "ordinate_len_unit_exp": 0,
        "ordinate_force_unit_exp": 0,
        "ordinate_temp_unit_exp": 0,
        "ordinate_axis_lab": name[:20],
        "ordinate_axis_units_lab": unit or "NONE",
        **none,
    }


def _uff58_time_set(rec: Recording, i: int) -> dict:
    unit = rec.units[i]
    ids = (
        "gearoma recording",
        f"fs={rec.fs!r}",
        f"sensitivity={float(rec.sensitivity[i])!r} V/{unit}",
        "tacho" if rec.names[i] == rec.tacho_channel else "",
    )
    return _uff58_set(
        func_type=_UFF_TIME_RESPONSE,
        index=i,
        name=rec.names[i],
        ids=ids,
        rsp=(i + 1, 0),
        ref=(0, 0),
        x=rec.start_time + np.arange(rec.n_samples) / rec.fs,
        data=rec.data[i],
        abscissa=(17, "Time", "s"),
        unit=unit,
        even=True,
    )


def _uff58_frf_sets(fr: FrequencyResponse) -> list[dict]:
    sets = []
    for o, out in enumerate(fr.outputs):
        for r, ref in enumerate(fr.references):
            sets.append(
                _uff58_set(
                    func_type=_UFF_FRF,
                    index=len(sets),
                    name=f"{out}/{ref}",
                    ids=("gearoma FRF", out, ref, ""),
                    rsp=(o + 1, 0),
                    ref=(r + 1, 0),
                    x=fr.freq_hz,
                    data=fr.frf[o, r],
                    abscissa=(18, "Frequency", "Hz"),
                    unit=fr.unit,
                    even=bool(np.allclose(np.diff(fr.freq_hz), fr.freq_hz[1] - fr.freq_hz[0], rtol=1e-9)),
                )
            )
    return sets


def write_uff(obj: Recording | FrequencyResponse, path) -> Path:
    """Write a :class:`Recording` (one time-response dataset 58 per channel) or a :class:`FrequencyResponse`
    (one FRF dataset 58 per output/reference pair) in binary double precision to `path`; returns the path.

    For recordings, names go in ID line 1, the exact fs [Hz] in ID line 3, the sensitivity [V/unit] in ID line 4 and
    the tacho marker in ID line 5, so :func:`read_uff` restores them; other readers see standard 58 records. For FRFs,
    output and reference names go in ID lines 3 and 4.
    """
    pyuff = _require("pyuff", "write_uff")
    if isinstance(obj, FrequencyResponse):
        sets = _uff58_frf_sets(obj)
    elif isinstance(obj, Recording):
        sets = [_uff58_time_set(obj, i) for i in range(obj.n_channels)]
    else:
        raise TypeError(f"obj: expected a Recording or a FrequencyResponse, got {type(obj).__name__}")
    with _atomic(path) as tmp:
        # Append to the (empty) temporary file: pyuff's "overwrite" mode truncates the header of a binary 58 set.
        pyuff.UFF(str(tmp)).write_sets(sets, mode="add")
    return Path(path)


def write_modes_uff(modal_result, path, *, nodes=None, directions=None) -> Path:
    """Write identified modes as UFF: dataset 164 (SI units) and one complex-mode dataset 55 per mode.

    Parameters
    ----------
    modal_result : ModalResult
        Needs ``freq_hz`` (n_modes,) [Hz], ``damping`` (n_modes,) [ratio] and ``shapes`` (n_dof, n_modes) complex
        (or None: a unit shape is written).
    nodes : sequence of int, optional
        Node number of each shape row (default 1, 2, ...).
    directions : sequence of int, optional
        Component of each row at its node, 1 = x, 2 = y, 3 = z (default 1).

    The pole λ = −ζω + jω√(1−ζ²) [rad/s] goes in the eigenvalue field (6 significant digits, the format's limit);
    the exact frequency and damping also go in ID line 4. Returns the path.
    """
    pyuff = _require("pyuff", "write_modes_uff")
    f = np.atleast_1d(np.asarray(modal_result.freq_hz, dtype=float))
    z = np.atleast_1d(np.asarray(modal_result.damping, dtype=float))
    if f.shape != z.shape:
        raise ValueError(f"modal_result: {f.size} frequencies but {z.size} damping ratios")
    shapes = getattr(modal_result, "shapes", None)
    shapes = np.ones((1, f.size), complex) if shapes is None else np.asarray(shapes, dtype=complex).reshape(-1, f.size)
    n_dof = shapes.shape[0]
    nodes = np.arange(1, n_dof + 1) if nodes is None else np.asarray(nodes, dtype=int)
    dirs = np.ones(n_dof, int) if directions is None else np.asarray(directions, dtype=int)
    if nodes.shape != (n_dof,) or dirs.shape != (n_dof,) or np.any((dirs < 1) | (dirs > 3)):
        raise ValueError(f"nodes/directions: expected {n_dof} node numbers and directions in 1..3")
    uniq = np.unique(nodes)
    sets: list[dict] = [
        {
            "type": 164,
            "units_code": 1,
            "units_description": "SI",
            "temp_mode": 2,
            "length": 1.0,
            "force": 1.0,
            "temp": 1.0,
            "temp_offset": 273.15,
        }
    ]
    for k in range(f.size):
        w = 2 * np.pi * f[k]
        lam = complex(-z[k] * w, w * np.sqrt(max(0.0, 1 - z[k] ** 2)))
        r = np.zeros((3, uniq.size), complex)
        for row in range(n_dof):
            r[dirs[row] - 1, np.searchsorted(uniq, nodes[row])] = shapes[row, k]
        sets.append(
            {
                "type": 55,
                "id1": f"gearoma mode {k + 1}",
                "id2": "complex mode",
                "id3": "",
                "id4": f"f={float(f[k])!r} Hz zeta={float(z[k])!r}",
                "id5": "",
                "model_type": 1,
                "analysis_type": 3,
                "data_ch": 2,
                "spec_data_type": 12,
                "data_type": 5,
                "n_data_per_node": 3,
                "load_case": 1,
                "mode_n": k + 1,
                "eig": lam,
                "modal_a": 0j,
                "modal_b": 0j,
                "node_nums": uniq,
                "r1": r[0],
                "r2": r[1],
                "r3": r[2],
            }
        )
    with _atomic(path) as tmp:
        pyuff.UFF(str(tmp)).write_sets(sets, mode="add")
    return Path(path)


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
    """
    nptdms = _require("nptdms", "read_tdms")
    p = _existing(path)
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
    names, units, rates, lengths, sens, data = [], [], [], [], [], []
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
        lengths.append(y.size)
        data.append(y)
    _same_rate_and_length(p, names, rates, lengths)
    t0 = float(chans[0].properties.get("wf_start_offset", 0.0))
    return Recording(
        np.vstack(data),
        rates[0],
        tuple(names),
        tuple(units),
        np.array(sens),
        tacho_channel=_pick_tacho(p, names, tacho, marked),
        start_time=t0,
        metadata={"source": str(p), "group": group},
    )


def write_tdms(recording: Recording, path, group: str = "gearoma") -> Path:
    """Write `recording` as one TDMS group of waveform channels (float64); returns the path."""
    nptdms = _require("nptdms", "write_tdms")
    with _atomic(path) as tmp:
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
    """
    p = _existing(path)
    with open(p, newline="") as fh:
        rows = list(csv.reader(fh, delimiter=delimiter))
    if len(rows) < 2:
        raise ValueError(f"{p}: needs a header row and at least one data row")
    header = [_HEADER_RE.match(h).groups() for h in rows[0]]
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
        fs = fs if fs is not None else fs_file
        t0 = float(t[0])
        names, units, values = names[1:], units[1:], values[:, 1:]
    else:
        if fs is None:
            raise ValueError(f"fs: {p} has no time column; pass fs= (Hz)")
        t0 = 0.0
    return Recording(
        values.T.copy(),
        fs,
        tuple(names),
        tuple(units),
        tacho_channel=_pick_tacho(p, names, tacho, None),
        start_time=t0,
        metadata={"source": str(p)},
    )


def write_csv(recording: Recording, path) -> Path:
    """Write `recording` as CSV: a ``time [s]`` column, then one ``name [unit]`` column per channel."""
    with _atomic(path) as tmp:
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["time [s]"] + [f"{n} [{u}]" for n, u in zip(recording.names, recording.units)])
            for row in np.column_stack([recording.t, recording.data.T]):
                w.writerow([repr(float(v)) for v in row])
    return Path(path)


# --- NPZ ------------------------------------------------------------------------------------------------------------
def write_npz(recording: Recording, path) -> Path:
    """Write `recording` losslessly as a NumPy ``.npz`` (metadata as JSON); returns the path."""
    with _atomic(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(
                fh,
                data=recording.data,
                fs=recording.fs,
                names=np.array(recording.names),
                units=np.array(recording.units),
                sensitivity=recording.sensitivity,
                tacho_channel=np.array(recording.tacho_channel or ""),
                start_time=recording.start_time,
                metadata=np.array(json.dumps(recording.metadata, default=str)),
            )
    return Path(path)


def read_npz(path) -> Recording:
    """Read a recording written by :func:`write_npz` (or any ``.npz`` with ``data`` (n_channels, n) and ``fs``;
    ``names``, ``units``, ``sensitivity``, ``tacho_channel``, ``start_time``, ``metadata`` are optional)."""
    p = _existing(path)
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
        meta = json.loads(str(z["metadata"])) if "metadata" in z.files else {}
        meta.setdefault("source", str(p))
        return Recording(
            data,
            float(z["fs"]),
            names,
            units,
            z["sensitivity"] if "sensitivity" in z.files else None,
            tacho_channel=tacho or None,
            start_time=float(z["start_time"]) if "start_time" in z.files else 0.0,
            metadata=meta,
        )
