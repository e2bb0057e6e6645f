"""What every reader and writer of :mod:`gearoma.io` shares: optional imports, existing inputs, atomic outputs and
the checks of a multichannel record."""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from ..recording import Recording


def require(module: str, func: str):
    try:
        return __import__(module)
    except ImportError:
        raise ImportError(f"{func} needs the optional package {module!r}: pip install 'gearoma[io]'") from None


def as_path(path) -> Path:
    """`path` as a Path, or a TypeError naming it."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path: expected a file name (str or os.PathLike), got {type(path).__name__}")
    return Path(path)


def existing(path) -> Path:
    p = as_path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such file")
    return p


def recording_arg(recording) -> Recording:
    """`recording` if it is a Recording, else a TypeError naming it (what every writer of recordings takes)."""
    if not isinstance(recording, Recording):
        raise TypeError(f"recording: expected a gearoma.Recording, got {type(recording).__name__}")
    return recording


def storable_names(
    recording: Recording, fmt: str, *, name_bytes: int | None = None, unit_bytes: int | None = None, forbidden: str = ""
) -> None:
    """A ValueError naming the first channel name or unit that a `fmt` file cannot store as it is: control
    characters, surrounding blanks (readers strip them), characters in `forbidden`, more UTF-8 bytes than its
    field holds."""
    for what, labels, limit in (("names", recording.names, name_bytes), ("units", recording.units, unit_bytes)):
        for label in labels:
            if (
                any(not c.isprintable() for c in label)
                or label != label.strip()
                or any(c in forbidden for c in label)
                or (limit is not None and len(label.encode()) > limit)
            ):
                rules = ["printable", "without leading or trailing blanks"]
                rules += [f"without {' or '.join(forbidden)}"] if forbidden else []
                rules += [f"at most {limit} bytes"] if limit else []
                raise ValueError(
                    f"{what}: {label!r} cannot be stored in a {fmt} file (labels must be {', '.join(rules)})"
                )


@contextmanager
def atomic(path) -> Iterator[Path]:
    """Yield a temporary path beside `path`; rename it onto `path` only if the block succeeds."""
    target = as_path(path)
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


def same_rate_and_length(path: Path, names, rates, lengths) -> None:
    for name, fs, n in zip(names, rates, lengths):
        if not math.isclose(fs, rates[0], rel_tol=1e-9):
            raise ValueError(
                f"{path}: channels have different sample rates: {names[0]!r} {rates[0]:g} Hz, {name!r} {fs:g} Hz"
            )
        if n != lengths[0]:
            raise ValueError(
                f"{path}: channels have different lengths: {names[0]!r} {lengths[0]} samples, {name!r} {n} samples"
            )


def pick_tacho(path: Path, names, tacho: str | None, marked: str | None) -> str | None:
    if tacho is None:
        return marked
    if tacho not in names:
        raise ValueError(f"tacho: no channel named {tacho!r} in {path}; channels: {list(names)}")
    return tacho


def channels_recording(
    path: Path,
    names: list[str],
    units: list[str],
    rates: list[float],
    data: list[np.ndarray],
    sensitivity: list[float],
    *,
    tacho: str | None,
    marked: str | None,
    start_time: float,
    metadata: dict[str, Any],
) -> Recording:
    """The channels read from `path` as one :class:`Recording`, after checking that they share their rate and
    length; the tacho is the user's choice (`tacho`) or the channel the file marks (`marked`)."""
    same_rate_and_length(path, names, rates, [y.size for y in data])
    return Recording(
        np.vstack(data),
        rates[0],
        tuple(names),
        tuple(units),
        np.array(sensitivity),
        tacho_channel=pick_tacho(path, names, tacho, marked),
        start_time=start_time,
        metadata=metadata,
    )
