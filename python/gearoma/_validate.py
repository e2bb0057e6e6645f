"""Argument checks shared by the Python wrappers: types and shapes here, numerical checks in the Rust core."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import _core


def numeric_array(x, name: str, *, ndim: tuple[int, ...] = (1,), complex_ok: bool = False) -> np.ndarray:
    """`x` as a C-contiguous float64 (complex128 with `complex_ok`) array of one of the allowed dimensions, or a
    TypeError/ValueError naming it."""
    kind = "numeric" if complex_ok else "real numeric"
    if isinstance(x, (str, bytes)):
        raise TypeError(f"{name}: expected a {kind} array, got {type(x).__name__}")
    try:
        arr = np.asarray(x)
    except Exception as exc:  # ragged lists and the like
        raise TypeError(f"{name}: cannot be read as a numeric array ({exc})") from None
    if not complex_ok and np.iscomplexobj(arr):
        raise TypeError(f"{name}: must be real, got a complex array")
    if arr.dtype.kind not in ("biufc" if complex_ok else "biuf"):
        raise TypeError(f"{name}: expected a {kind} array, got dtype {arr.dtype}")
    if arr.ndim not in ndim:
        allowed = " or ".join(f"{d}-D" for d in ndim)
        raise ValueError(f"{name}: expected a {allowed} array, got shape {arr.shape}")
    return np.ascontiguousarray(arr, dtype=np.complex128 if complex_ok else np.float64)


def real_array(x, name: str, *, ndim: tuple[int, ...] = (1,)) -> np.ndarray:
    """`x` as a C-contiguous float64 array of one of the allowed dimensions, or a TypeError/ValueError naming it."""
    return numeric_array(x, name, ndim=ndim)


def real_scalar(x, name: str) -> float:
    """`x` as a Python float, or a TypeError naming it."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name}: expected a real number, got {type(x).__name__}")
    return float(x)


def choice(x, name: str, allowed: Sequence[str] | None = None, *, option: str | None = None) -> str:
    """`x` as one of the names `allowed`, or a TypeError/ValueError naming `name`.

    A core option leaves `allowed` out: its names are the core's list ``_core.OPTIONS[option]`` (`option` defaults to
    `name`), the one declaration of them, and the message is the core's. `allowed` is for options of the Python
    layer alone."""
    if allowed is None:
        allowed = _core.OPTIONS[name if option is None else option]
    if not isinstance(x, str):
        raise TypeError(f"{name}: expected a string, got {type(x).__name__}")
    if x not in allowed:
        raise ValueError(f"{name}: unknown value {x!r}; expected one of {', '.join(map(repr, allowed))}")
    return x
