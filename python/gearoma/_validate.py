"""Argument checks shared by the Python wrappers: types and shapes here, numerical checks in the Rust core."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Callable, TypeVar

import numpy as np

from . import _core

T = TypeVar("T")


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


def finite(x: np.ndarray, name: str) -> np.ndarray:
    """`x` if every entry is finite, else a ValueError naming it and the first bad index (never a NaN result)."""
    bad = np.argwhere(~np.isfinite(x))
    if bad.size:
        raise ValueError(f"{name}: contains a non-finite value at index {tuple(int(i) for i in bad[0])}")
    return x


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


# The core takes counts as i64 or usize: a Python int past i64 would raise OverflowError at the seam, without the
# argument's name. Every count is checked against this bound here first.
_INT_MAX = 2**63 - 1


def integer(x, name: str, *, minimum: int | None = None, maximum: int | None = None) -> int:
    """`x` as a Python int within [minimum, maximum] (and within a 64-bit signed integer), or a TypeError (not an
    integer; bools are refused) or ValueError naming it. NumPy integers are accepted."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, np.integer)):
        raise TypeError(f"{name}: expected an integer, got {type(x).__name__}")
    v = int(x)
    if minimum is not None and v < minimum:
        raise ValueError(f"{name}: must be >= {minimum}, got {v}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name}: must be <= {maximum}, got {v}")
    if not -_INT_MAX - 1 <= v <= _INT_MAX:
        raise ValueError(f"{name}: {v} does not fit a 64-bit integer")
    return v


def flag(x, name: str) -> bool:
    """`x` as a bool (Python or NumPy), or a TypeError naming it: 0/1 and other truthy values are refused."""
    if not isinstance(x, (bool, np.bool_)):
        raise TypeError(f"{name}: expected a bool, got {type(x).__name__}")
    return bool(x)


def positive(x, name: str, *, allow_zero: bool = False) -> float:
    """`x` as a finite float > 0 (>= 0 with `allow_zero`), or a TypeError/ValueError naming it."""
    v = real_scalar(x, name)
    if not (math.isfinite(v) and (v >= 0 if allow_zero else v > 0)):
        raise ValueError(f"{name}: must be finite and {'>=' if allow_zero else '>'} 0, got {v}")
    return v


def pair(x, name: str, *, increasing: bool = False) -> tuple[float, float]:
    """`x` as a pair of finite floats (low < high with `increasing`), or a TypeError/ValueError naming it."""
    if isinstance(x, (str, bytes)):
        raise TypeError(f"{name}: expected a pair of numbers, got {type(x).__name__}")
    try:
        a, b = x
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a pair of numbers, got {x!r}") from None
    lo, hi = real_scalar(a, name), real_scalar(b, name)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"{name}: must be finite, got {x!r}")
    if increasing and not lo < hi:
        raise ValueError(f"{name}: expected (low, high) with low < high, got {x!r}")
    return lo, hi


def optional(check: Callable[..., T], x, name: str, **options) -> T | None:
    """None if `x` is None, else ``check(x, name, **options)``."""
    return None if x is None else check(x, name, **options)


def strings(x, name: str, *, what: str = "names") -> tuple[str, ...]:
    """`x` (a sequence of str) as a tuple of str, or a TypeError naming it: a lone string, None or a number is
    refused rather than read as its characters or an empty list."""
    if isinstance(x, (str, bytes)) or not isinstance(x, (Sequence, np.ndarray)):
        raise TypeError(f"{name}: expected a sequence of {what} (str), got {type(x).__name__}")
    out = tuple(x)
    for i, s in enumerate(out):
        if not isinstance(s, str):
            raise TypeError(f"{name}: item {i} is a {type(s).__name__}, not a str")
    return out


def mapping(x, name: str) -> dict:
    """`x` (a mapping) as a dict, or a TypeError naming it."""
    if not isinstance(x, Mapping):
        raise TypeError(f"{name}: expected a dict, got {type(x).__name__}")
    return dict(x)
