"""Universal files (pyuff, the ``io`` extra): recordings and FRFs as dataset 58, identified modes as 55 and 164.

Dataset 58 is written here in binary double precision (58b) through our own file handle; pyuff reads it and writes
the mode sets.
"""

from __future__ import annotations

import math
import re
import sys
from pathlib import Path
from typing import BinaryIO

import numpy as np

from ..recording import FrequencyResponse, Recording
from ._files import atomic, channels_recording, existing, require, storable_names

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


# --- UFF ------------------------------------------------------------------------------------------------------------
def _uff_sets(path: Path) -> list[dict]:
    pyuff = require("pyuff", "read_uff")
    try:
        uff = pyuff.UFF(str(path))
        types = list(uff.get_set_types())
        sets = uff.read_sets() if types else []
    except Exception as exc:  # pyuff raises bare Exceptions on malformed files
        raise ValueError(f"{path}: not a readable universal file ({exc})") from None
    sets = [sets] if isinstance(sets, dict) else list(sets)
    raw = path.read_bytes()
    _check_complete(path, raw, [(int(a), int(b)) for a, b in getattr(uff, "_block_ind", [])])
    out = []
    for s, (start, _) in zip(sets, getattr(uff, "_block_ind", [])):
        if s.get("type") != 58:
            continue
        n, got = int(s.get("num_pts", -1)), np.asarray(s.get("data", [])).size
        if n != got:
            raise ValueError(f"{path}: dataset 58 at byte {start} declares {n} points but holds {got}")
        out.append(_latin1_labels(s, raw[start : start + 2000]))
    return out


def _check_complete(path: Path, raw: bytes, blocks: list[tuple[int, int]]) -> None:
    """Between and after the datasets pyuff found there may be only delimiter lines (``-1``): anything else is a
    dataset pyuff dropped without a word (a truncated last dataset, a damaged delimiter)."""
    ends = [-1] + [b for _, b in blocks]
    starts = [a for a, _ in blocks] + [len(raw)]
    for end, start in zip(ends, starts):
        gap = raw[end + 1 : start].split()
        if any(tok != b"-1" for tok in gap):
            raise ValueError(
                f"{path}: a truncated or unreadable dataset at byte {end + 1}: the file cannot be read fully"
            )


def _latin1_labels(s: dict, head: bytes) -> dict:
    """`s` with its text fields decoded as Latin-1 where pyuff's UTF-8 decoding replaced bytes (a header written
    by software that uses Latin-1, e.g. ``m/s\xb2``). Each invalid byte became one U+FFFD, so the Latin-1 text
    of the same header line holds the field at the same position."""
    lines = head.splitlines()[:14]
    if all(_is_utf8(line) for line in lines):
        return s
    pairs = [(line.decode("utf-8", errors="replace"), line.decode("latin-1")) for line in lines]
    for key, value in s.items():
        if isinstance(value, str) and "\ufffd" in value:
            for replaced, latin in pairs:
                i = replaced.find(value)
                if i >= 0 and len(replaced) == len(latin):
                    s[key] = latin[i : i + len(value)]
                    break
    return s


def _is_utf8(b: bytes) -> bool:
    try:
        b.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return True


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

    Examples
    --------
    One channel in mm written as dataset 58 and read back (needs the ``io`` extra):

    >>> import numpy as np
    >>> import gearoma
    >>> from gearoma import io
    >>> rec = gearoma.Recording(np.arange(8.0).reshape(1, 8), 8.0, ["x"], ["mm"])
    >>> back = io.read_uff(io.write_uff(rec, "x.uff"))
    >>> back
    Recording(1 channels × 8 samples at 8 Hz, 1.000 s: x [mm])
    >>> back.data[0].tolist()
    [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]
    """
    require("pyuff", "read_uff")
    p = existing(path)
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
    names, units, rates, sens, data = [], [], [], [], []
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
        data.append(y.astype(float))
    t0 = float(sets[0].get("abscissa_min", 0.0))
    return channels_recording(
        p, names, units, rates, data, sens, tacho=tacho, marked=marked, start_time=t0, metadata={"source": str(p)}
    )


def _frf_from_uff(p: Path, sets: list[dict]) -> FrequencyResponse:
    outs, refs = [], []
    cells: dict[tuple[str, str], np.ndarray] = {}
    freq = np.asarray(sets[0]["x"], dtype=float)
    for s in sets:
        ours = str(s.get("id2", "")).strip() == "gearoma FRF"
        out = str(s["id3"]).strip() if ours else f"{s.get('rsp_node')}:{s.get('rsp_dir')}"
        ref = str(s["id4"]).strip() if ours else f"{s.get('ref_node')}:{s.get('ref_dir')}"
        f = np.asarray(s["x"], dtype=float)
        if f.shape != freq.shape or not np.allclose(f, freq, rtol=1e-9, atol=0):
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
    inc: float | None = None,
) -> dict:
    """One dataset-58 dict in double precision with every field pyuff's writer requires.

    `abscissa` is (specific data type, axis label, unit label): (17, "Time", "s") or (18, "Frequency", "Hz");
    `inc` the abscissa increment of an even axis (default: the first step of `x`, 0 for a single point)."""
    none: dict[str, int | str] = {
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
        "abscissa_inc": inc if inc is not None else float(x[1] - x[0]) if x.size > 1 else 0.0,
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
        inc=1.0 / rec.fs,  # also for a single sample
    )


def _uff58_frf_sets(fr: FrequencyResponse) -> list[dict]:
    sets: list[dict] = []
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

    Examples
    --------
    An accelerometer with its sensitivity (V per m/s²) and a tacho: names, units, sensitivities, the exact rate and
    the tacho marker come back from the file.

    >>> import numpy as np
    >>> import gearoma
    >>> from gearoma import io
    >>> t = np.arange(4096) / 2048.0
    >>> data = np.vstack([np.sin(2 * np.pi * 50.0 * t), 5.0 * (np.sin(2 * np.pi * t) > 0)])
    >>> rec = gearoma.Recording(
    ...     data, 2048.0, ["T.ring", "tacho"], ["m/s^2", "V"], sensitivity=[0.01, 1.0], tacho_channel="tacho"
    ... )
    >>> back = io.read_uff(io.write_uff(rec, "run.uff"))
    >>> back
    Recording(2 channels × 4096 samples at 2048 Hz, 2.000 s: T.ring [m/s^2], tacho [V] (tacho))
    >>> back.sensitivity.tolist(), bool(np.array_equal(back.data, rec.data))
    ([0.01, 1.0], True)
    """
    if isinstance(obj, FrequencyResponse):
        sets = _uff58_frf_sets(obj)
    elif isinstance(obj, Recording):
        storable_names(obj, "UFF", name_bytes=80, unit_bytes=20)  # ID line 1 and the ordinate unit label
        sets = [_uff58_time_set(obj, i) for i in range(obj.n_channels)]
    else:
        raise TypeError(f"obj: expected a Recording or a FrequencyResponse, got {type(obj).__name__}")
    with atomic(path) as tmp, open(tmp, "wb") as fh:
        for ds in sets:
            _write_uff58(fh, ds)
    return Path(path)


def _write_uff58(fh: BinaryIO, ds: dict) -> None:
    """One binary dataset 58 (58b, double precision, this machine's byte order) from a :func:`_uff58_set` dict.

    The header records are those of pyuff's writer; the ordinates follow record 11 as raw float64 (x and y
    interleaved for an uneven abscissa, real and imaginary parts interleaved for complex data). pyuff writes 58b by
    reopening the file by name and leaves its last handle to the garbage collector, so we write it ourselves."""
    x, y = np.asarray(ds["x"], dtype=float), np.asarray(ds["data"])
    even = bool(ds["abscissa_spacing"])
    parts = [y.real, y.imag] if np.iscomplexobj(y) else [y]
    if not even:
        parts.insert(0, x)
    payload = np.column_stack(parts).astype("=f8").tobytes()  # C order: the parts interleaved per point
    byte_order = 1 if sys.byteorder == "little" else 2
    dx = ds["abscissa_inc"]
    axes = [
        f"{ds[f'{a}_spec_data_type']:10d}{ds[f'{a}_len_unit_exp']:5d}{ds[f'{a}_force_unit_exp']:5d}"
        f"{ds[f'{a}_temp_unit_exp']:5d} {ds[f'{a}_axis_lab']:<20s} {ds[f'{a}_axis_units_lab']:<20s}"
        for a in ("abscissa", "ordinate", "orddenom", "z_axis")
    ]
    lines = [
        f"{-1:6d}",
        f"{58:6d}b{byte_order:6d}{2:6d}{11:12d}{len(payload):12d}{0:6d}{0:6d}{0:12d}{0:12d}",
        *(f"{ds[f'id{k}']:<80s}" for k in range(1, 6)),
        f"{ds['func_type']:5d}{ds['func_id']:10d}{ds['ver_num']:5d}{ds['load_case_id']:10d} "
        f"{ds['rsp_ent_name']:>10s}{ds['rsp_node']:10d}{ds['rsp_dir']:4d} "
        f"{ds['ref_ent_name']:>10s}{ds['ref_node']:10d}{ds['ref_dir']:4d}",
        f"{ds['ord_data_type']:10d}{x.size:10d}{int(even):10d}"
        f"{even * x[0]:13.5e}{even * dx:13.5e}{ds['z_axis_value']:13.5e}",
        *axes,
    ]
    fh.write(("\n".join(lines) + "\n").encode("utf-8"))
    fh.write(payload)
    fh.write(f"{-1:6d}\n".encode())


def _integers(v, name: str) -> np.ndarray:
    a = np.asarray(v)
    if a.dtype.kind not in "iu" or a.ndim != 1:
        raise TypeError(f"{name}: expected a sequence of integers, got {v!r}")
    return a.astype(int)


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

    Examples
    --------
    One mode at 810 Hz with 5 % damping and a two-entry complex shape (needs the ``io`` extra): the file holds the
    units (dataset 164) and the mode (dataset 55), whose eigenvalue is the pole, |λ|/2π = 810 Hz.

    >>> import numpy as np
    >>> import pyuff
    >>> import gearoma
    >>> from gearoma import io
    >>> one = np.array
    >>> modes = gearoma.ModalResult(
    ...     freq_hz=one([810.0]), damping=one([0.05]), spread_freq_hz=one([0.7]), spread_damping=one([3e-4]),
    ...     cluster_size=one([27]), shapes=one([[1.0 + 0.0j], [0.5 - 0.1j]]), participation=one([[1.0 + 0.0j]]))
    >>> sets = pyuff.UFF(str(io.write_modes_uff(modes, "modes.uff"))).read_sets()
    >>> [int(s["type"]) for s in sets]
    [164, 55]
    >>> round(float(abs(sets[1]["eig"]) / (2 * np.pi)), 1), sets[1]["r1"].tolist()
    (810.0, [(1+0j), (0.5-0.1j)])
    """
    pyuff = require("pyuff", "write_modes_uff")
    if not all(hasattr(modal_result, a) for a in ("freq_hz", "damping")):
        raise TypeError(
            f"modal_result: expected a ModalResult (freq_hz, damping, shapes), got {type(modal_result).__name__}"
        )
    f = np.atleast_1d(np.asarray(modal_result.freq_hz, dtype=float))
    z = np.atleast_1d(np.asarray(modal_result.damping, dtype=float))
    if f.shape != z.shape:
        raise ValueError(f"modal_result: {f.size} frequencies but {z.size} damping ratios")
    shapes = getattr(modal_result, "shapes", None)
    shapes = np.ones((1, f.size), complex) if shapes is None else np.asarray(shapes, dtype=complex)
    if shapes.ndim != 2 or shapes.shape[1] != f.size:
        raise ValueError(f"modal_result: shapes of shape {shapes.shape} for {f.size} modes; expected (n_dof, {f.size})")
    n_dof = shapes.shape[0]
    nodes = np.arange(1, n_dof + 1) if nodes is None else _integers(nodes, "nodes")
    dirs = np.ones(n_dof, int) if directions is None else _integers(directions, "directions")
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
    with atomic(path) as tmp:
        pyuff.UFF(str(tmp)).write_sets(sets, mode="add")
    return Path(path)
