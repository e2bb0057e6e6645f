"""One reader for any recording file, chosen by its suffix (what ``python -m gearoma analyze FILE`` and
:func:`gearoma.analyze_many` read)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from ..recording import Recording
from .tabular import read_csv, read_npz, read_tdms
from .uff import read_uff

__all__ = ["read_recording"]


def read_recording(path, *, fs: float | None = None, tacho: str | None = "tacho") -> Recording:
    """Read a time recording from UFF 58 (``.uff``/``.unv``), TDMS, CSV or NPZ, by the file's suffix.

    Parameters
    ----------
    path : str or Path
        The file; its suffix picks the reader.
    fs : float, optional
        Sampling rate, Hz, of a CSV file without a time column.
    tacho : str, optional
        Name of the tachometer channel (NPZ: must be one of its channels; None keeps the file's own mark).

    Raises
    ------
    ValueError
        An unknown suffix, a file that cannot be read fully, a file of FRFs instead of time records, or no
        channel named `tacho` (the message starts with the path or the argument).

    Examples
    --------
    A recording written as CSV and as NPZ reads back the same way, whichever the format; the tacho is found by its
    name:

    >>> import numpy as np
    >>> import gearoma
    >>> from gearoma import io
    >>> fs = 1000.0
    >>> t = np.arange(2000) / fs
    >>> acc = 0.01 * np.sin(2 * np.pi * 5.0 * t)  # g
    >>> tacho = 5.0 * (np.sin(2 * np.pi * t) > 0)  # V
    >>> data = np.vstack([acc, tacho])
    >>> rec = gearoma.Recording(data, fs, ["ring", "tacho"], ["g", "V"], tacho_channel="tacho")
    >>> for path in (io.write_csv(rec, "run.csv"), io.write_npz(rec, "run.npz")):
    ...     back = io.read_recording(path)
    ...     print(path, back.tacho_channel, bool(np.allclose(back.data, rec.data)))
    run.csv tacho True
    run.npz tacho True
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in (".uff", ".unv"):
        rec = read_uff(p, tacho=tacho)
    elif suffix == ".tdms":
        rec = read_tdms(p, tacho=tacho)
    elif suffix == ".csv":
        rec = read_csv(p, fs=fs, tacho=tacho)
    elif suffix == ".npz":
        rec = read_npz(p)
        if tacho is not None:
            if tacho not in rec.names:
                raise ValueError(f"tacho: no channel named {tacho!r} in {p}; channels: {list(rec.names)}")
            rec = replace(rec, tacho_channel=tacho)
    else:
        raise ValueError(f"path: {p}: unknown format {suffix!r}; expected .uff/.unv, .tdms, .csv or .npz")
    if not isinstance(rec, Recording):
        raise ValueError(f"path: {p} holds FRFs, not time records; the analysis needs a run-up recording")
    return rec
