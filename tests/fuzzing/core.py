"""The machinery of the property-based suite: calls, argument kinds, outcomes.

A :class:`Call` is one input to gearoma: a function, its arguments, and for a bad input the argument names a
rejection must mention. :func:`classify` runs it and sorts the outcome into the columns of the fuzz table
(``OUTCOMES``); the pytest properties assert the outcome is the expected one, the ``make fuzz`` driver counts them.

An :class:`Entry` describes one public name: a strategy of valid arguments and, per argument, its :class:`Kind`
(what a wrong value of that argument looks like). From them it derives three strategies: valid calls (must give
finite results, or NaN where documented), invalid calls (one argument made wrong: must raise ValueError/TypeError
naming it) and edge calls (one argument at an extreme: either outcome, but a rejection names it and a result is
finite).
"""

from __future__ import annotations

import dataclasses
import fnmatch
import re
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from hypothesis import reject
from hypothesis import strategies as st

VALID, INVALID, EDGE = "valid", "invalid", "edge"

#: The columns of the fuzz table, in order: what one input can do.
OUTCOMES = (
    "ok",  # a valid or edge input gave a finite result
    "named",  # a bad or edge input raised ValueError/TypeError naming its argument
    # An edge input the core took, whose computation then failed as gearoma.NumericalError (a ValueError that says
    # where and why: a simulation whose response diverged at step k). No argument is to blame by itself there (the
    # step diverges from the ratio of stiffness to mass against the time step, or a parametric instability), so it
    # is not counted as unnamed; a bad input must still be refused by name before any computation.
    "numerical",
    "unnamed",  # ... without naming it
    "accepted",  # a bad input gave a result (silent garbage)
    "refused",  # a valid input raised ValueError/TypeError
    "nonfinite",  # a result holds NaN/Inf where none is documented, or failed its structural check
    "panic",  # RuntimeError "internal error" (a Rust panic) or a pyo3 PanicException
    "other",  # any other exception (OverflowError, BadZipFile, ...)
)
#: What each mode may end in without being a defect.
EXPECTED = {VALID: {"ok"}, INVALID: {"named"}, EDGE: {"ok", "named", "numerical"}}


@dataclass(frozen=True)
class Outcome:
    kind: str
    detail: str = ""


def short(v: Any) -> str:
    """A one-line description of an argument for reproducers: arrays by dtype, shape and range."""
    if isinstance(v, np.ndarray):
        if v.size and v.dtype.kind in "biufc":
            finite = v[np.isfinite(v)] if v.dtype.kind in "fc" else v
            rng = f" |max| {np.abs(finite).max():.3g}" if finite.size else ""
            bad = v.size - finite.size
            return f"array({v.dtype}, {v.shape}{rng}{f', {bad} non-finite' if bad else ''})"
        return f"array({v.dtype}, {v.shape})"
    if isinstance(v, (list, tuple)) and len(v) > 6:
        return f"{type(v).__name__}(len {len(v)}: {', '.join(short(e) for e in v[:3])}, ...)"
    if isinstance(v, (list, tuple)):
        inner = ", ".join(short(e) for e in v)
        return f"[{inner}]" if isinstance(v, list) else f"({inner}{',' if len(v) == 1 else ''})"
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{k!r}: {short(e)}" for k, e in list(v.items())[:6]) + "}"
    r = repr(v)
    return r if len(r) <= 80 else r[:77] + "..."


@dataclass(frozen=True, eq=False)
class Call:
    """One input: ``fn(*args, **kwargs)``.

    names
        Argument names (as the user spells them) a rejection must mention: the one argument that was made wrong
        (plus any it is checked against, e.g. ``x`` and ``angle`` for mismatched lengths).
    check
        A structural check of a valid result (raises AssertionError), besides finiteness.
    nan_ok
        Paths (fnmatch patterns such as ``"result.values"``) of results documented to hold NaN.
    allowed
        The exception types that count as a rejection.
    """

    fn: Callable[..., Any]
    args: tuple = ()
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    names: tuple[str, ...] = ()
    label: str = ""
    check: Callable[[Any], None] | None = None
    nan_ok: tuple[str, ...] = ()
    allowed: tuple[type[BaseException], ...] = (ValueError, TypeError)

    def __repr__(self) -> str:
        parts = [short(a) for a in self.args] + [f"{k}={short(v)}" for k, v in self.kwargs.items()]
        label = self.label or getattr(self.fn, "__qualname__", repr(self.fn))
        names = f"  [must name {' or '.join(self.names)}]" if self.names else ""
        return f"{label}({', '.join(parts)}){names}"

    def _repr_pretty_(self, printer, cycle: bool) -> None:
        # Hypothesis prints a falsifying example with its own pretty printer, which spells a dataclass out field by
        # field (every array in full: tens of kB, which it refuses under -W error); the short form instead.
        printer.text(repr(self))


def names_argument(message: str, names: tuple[str, ...]) -> bool:
    """Whether `message` names one of `names`: as a whole word (``max_order`` is not ``order``) anywhere in it."""
    return any(re.search(rf"(?<![\w]){re.escape(n)}(?![\w])", message) for n in names)


def is_panic(exc: BaseException) -> bool:
    return type(exc).__name__ == "PanicException" or (isinstance(exc, RuntimeError) and "internal error" in str(exc))


def nonfinite(obj: Any, nan_ok: tuple[str, ...] = (), path: str = "result", depth: int = 0) -> list[str]:
    """Paths of the numeric parts of `obj` (arrays, floats, fields of dataclasses and records, items of
    sequences and mappings) that hold NaN or Inf, except those matching `nan_ok`."""
    if depth > 5 or isinstance(obj, (str, bytes, bool, np.bool_, int, np.integer, type(None))):
        return []
    if any(fnmatch.fnmatchcase(path, p) for p in nan_ok):
        return []
    if isinstance(obj, (float, complex, np.floating, np.complexfloating)):
        return [] if np.isfinite(obj) else [f"{path} = {obj}"]
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "fc":
            bad = int(np.count_nonzero(~np.isfinite(obj)))
            return [f"{path}: {bad} of {obj.size} non-finite"] if bad else []
        if obj.dtype.kind == "O":
            return [p for i, e in enumerate(obj.flat) for p in nonfinite(e, nan_ok, f"{path}[{i}]", depth + 1)]
        return []
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        items = [(f.name, getattr(obj, f.name)) for f in dataclasses.fields(obj) if not f.name.startswith("_")]
        return [p for k, v in items for p in nonfinite(v, nan_ok, f"{path}.{k}", depth + 1)]
    if isinstance(obj, (list, tuple)):
        return [p for i, e in enumerate(obj[:50]) for p in nonfinite(e, nan_ok, f"{path}[{i}]", depth + 1)]
    if isinstance(obj, Mapping):
        return [p for k, v in obj.items() for p in nonfinite(v, nan_ok, f"{path}[{k!r}]", depth + 1)]
    # Extension records (#[pyclass(get_all)]) and classes with properties: their public data attributes.
    out = []
    for name in dir(type(obj)):
        attr = getattr(type(obj), name, None)
        if name.startswith("_") or not (isinstance(attr, property) or type(attr).__name__ == "getset_descriptor"):
            continue
        try:
            value = getattr(obj, name)
        except Exception as exc:  # a property that fails on a valid object is a defect too
            out.append(f"{path}.{name} raised {type(exc).__name__}: {exc}")
            continue
        out.extend(nonfinite(value, nan_ok, f"{path}.{name}", depth + 1))
    return out


def classify(call: Call, mode: str) -> Outcome:
    """Run `call` and name what happened (one of ``OUTCOMES``); warnings are recorded, not raised."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            result = call.fn(*call.args, **call.kwargs)
        except call.allowed as exc:
            msg = f"{type(exc).__name__}: {exc}"
            if mode == VALID:
                return Outcome("refused", msg)
            if names_argument(str(exc), call.names):
                return Outcome("named", msg)
            numerical = mode == EDGE and type(exc).__name__ == "NumericalError"
            return Outcome("numerical" if numerical else "unnamed", msg)
        except (KeyboardInterrupt, SystemExit):
            raise
        except BaseException as exc:
            return Outcome("panic" if is_panic(exc) else "other", f"{type(exc).__name__}: {exc}")
        if mode == INVALID:
            return Outcome("accepted", f"returned {short(result)}")
        bad = nonfinite(result, call.nan_ok)
        if bad:
            return Outcome("nonfinite", "; ".join(bad[:4]))
        if call.check is not None:
            try:
                call.check(result)
            except AssertionError as exc:
                return Outcome("nonfinite", f"check failed: {exc}")
            except Exception as exc:  # a method of a valid result failing is a defect of that method
                return Outcome("panic" if is_panic(exc) else "other", f"check raised {type(exc).__name__}: {exc}")
    return Outcome("ok")


def assert_expected(call: Call, mode: str) -> None:
    """The pytest form: the outcome of `call` must be one `mode` expects."""
    out = classify(call, mode)
    assert out.kind in EXPECTED[mode], f"{mode} input {call!r} -> {out.kind}: {out.detail}"


# --- argument kinds: what a wrong (and an extreme) value of an argument looks like ------------------------------

NOT_A_NUMBER = ("1.0", b"1", None, [1.0], 1j, True, {})
HUGE_INTS = (2**63, 2**64, -(2**63) - 1, 10**30)


class Kind:
    """The type of one argument. `bad(valid)` draws a wrong value (`valid` is the value of the valid call, or
    None); `edge(valid)` an extreme one that may or may not be accepted (None: no such values)."""

    optional = False

    def bad(self, valid: Any) -> st.SearchStrategy:
        raise NotImplementedError

    def edge(self, valid: Any) -> st.SearchStrategy | None:
        return None

    def _types(self, pool) -> tuple:
        return tuple(v for v in pool if not (v is None and self.optional))


@dataclass(frozen=True)
class Real(Kind):
    """A real scalar in (lo, hi) (or [lo, hi] with closed ends); finite unless `inf_ok`."""

    lo: float | None = None
    hi: float | None = None
    lo_closed: bool = False
    hi_closed: bool = False
    optional: bool = False  # type: ignore[misc]
    inf_ok: bool = False  # +inf means "no limit"
    edges: tuple[float, ...] = (1e-300, 1e-12, 1e9, 1e15, 1e300, -1e300, 0.0, -0.0)

    def bad(self, valid):
        pool = [*self._types(NOT_A_NUMBER), np.nan, -np.inf] + ([] if self.inf_ok else [np.inf])
        if self.lo is not None:
            pool += [self.lo - 1.0, self.lo - 1e-3 * (abs(self.lo) + 1), -1e300] + ([] if self.lo_closed else [self.lo])
        if self.hi is not None:
            pool += [self.hi + 1.0, self.hi * 1.001 + 1e-3, 1e300] + ([] if self.hi_closed else [self.hi])
        return st.sampled_from(pool)

    def edge(self, valid):
        lo = -1e300 if self.lo is None else self.lo
        hi = 1e300 if self.hi is None else self.hi
        pool = [v for v in self.edges if lo < v < hi]
        if valid is not None and not isinstance(valid, bool):
            pool += [np.float32(valid), np.float64(valid)] + ([int(valid)] if float(valid).is_integer() else [])
        return st.sampled_from(pool) if pool else None


@dataclass(frozen=True)
class Int(Kind):
    """An integer >= lo (and <= hi)."""

    lo: int | None = None
    hi: int | None = None
    optional: bool = False  # type: ignore[misc]

    def bad(self, valid):
        pool = [*self._types(NOT_A_NUMBER), *HUGE_INTS, 2.0, 2.5, np.float64(3.0), "3"]
        if self.lo is not None:
            pool += [self.lo - 1, -(2**62)]
        if self.hi is not None:
            pool += [self.hi + 1]
        return st.sampled_from(pool)

    def edge(self, valid):
        pool = [2**31, 2**40, 2**62, 10**9]
        if valid is not None:  # the valid value as a NumPy integer of each width that holds it
            pool += [t(valid) for t in (np.int64, np.int32, np.uint16) if np.iinfo(t).min <= valid <= np.iinfo(t).max]
        return st.sampled_from([v for v in pool if self.hi is None or v <= self.hi])


@dataclass(frozen=True)
class Option(Kind):
    """One of a few names (``allowed``)."""

    allowed: tuple[str, ...] = ()
    optional: bool = False  # type: ignore[misc]

    def bad(self, valid):
        v = valid if isinstance(valid, str) else self.allowed[0]
        variants = [v.upper(), v.title(), f" {v}", f"{v} ", "", "nope", v.encode()]
        pool = [s for s in variants if s not in self.allowed] + list(self._types((3, None, 1.0, [v])))
        return st.sampled_from(pool)


@dataclass(frozen=True)
class Flag(Kind):
    """A bool (Python or NumPy); 0/1 and other truthy values are wrong."""

    def bad(self, valid):
        return st.sampled_from([1, 0, "yes", "", None, 1.0, np.float64(0.0)])


@dataclass(frozen=True)
class Pair(Kind):
    """A (low, high) pair of finite numbers, low < high; `lo` bounds low."""

    lo: float | None = None
    optional: bool = False  # type: ignore[misc]

    def bad(self, valid):
        a, b = (1.0, 2.0) if valid is None else valid
        pool = [(a,), (a, b, b), "ab", 5.0, (np.nan, b), (a, np.inf), (b, a), ("1", b), (a, None)]
        if self.lo is not None:
            pool.append((self.lo - 1.0, b))
        return st.sampled_from(pool + list(self._types((None,))))


@dataclass(frozen=True)
class Array(Kind):
    """A numeric array of one of the dimensions `ndim` (`empty_ok`: an empty one is valid too)."""

    ndim: tuple[int, ...] = (1,)
    complex_ok: bool = False
    optional: bool = False  # type: ignore[misc]
    empty_ok: bool = False

    def bad(self, valid):
        v = np.asarray([1.0, 2.0, 3.0]) if valid is None else np.asarray(valid)

        def with_value(x):
            w = v.astype(complex if v.dtype.kind == "c" else float).copy()
            if w.size:
                w.flat[w.size // 2] = x
            return w

        pool = [
            "abc",
            b"abc",
            {"a": 1},
            np.array(["a", "b"]),
            np.array([object(), 1.0], dtype=object),
            [[1.0, 2.0], [3.0]],
            np.zeros((2,) * (max(self.ndim) + 1)),
            with_value(np.nan),
            with_value(np.inf),
            with_value(-np.inf),
        ]
        if not self.empty_ok:
            pool.append(np.empty((0,) * max(self.ndim)))
        if min(self.ndim) > 0:
            pool.append(np.float64(1.0))
        if min(self.ndim) > 1:
            pool.append(np.zeros(5))
        if not self.complex_ok:
            pool.append(v + 1j)
        return st.sampled_from(pool + list(self._types((None,))))

    def edge(self, valid):
        if valid is None:
            return None
        v = np.asarray(valid)
        strided = np.stack([v, v], axis=-1)[..., 0]  # same values, a non-contiguous view
        pool = [v.tolist(), strided, np.asfortranarray(v), v * 1e-300, v * 1e150]
        if v.dtype.kind == "f":
            pool.append(v.astype(np.float32))
        return st.sampled_from(pool)


@dataclass(frozen=True)
class Bad(Kind):
    """Explicit wrong values for an argument of its own type."""

    values: tuple = ()
    edges: tuple = ()

    def bad(self, valid):
        return st.sampled_from(self.values)

    def edge(self, valid):
        return st.sampled_from(self.edges) if self.edges else None


def _both(a, b):
    if a is None or b is None:
        return a or b

    def check(result):
        a(result)
        b(result)

    return check


def calls(strategy: st.SearchStrategy, label: str) -> st.SearchStrategy:
    """Calls from a strategy of ``(fn, args, kwargs, names)`` tuples (the invalid inputs that need context)."""
    return strategy.map(lambda c: Call(c[0], tuple(c[1]), c[2], tuple(c[3]), label))


# --- entries ----------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Entry:
    """One public name of gearoma in the strategy table.

    fn
        What a call runs (the public function, or a short chain through a class's constructor and methods).
    valid
        A strategy of valid argument dicts (keyword names; `positional` ones are passed by position).
    kinds
        The Kind of each argument that gets corrupted (a missing key: the argument is not corrupted).
    aliases
        Other names a rejection of an argument may use (e.g. the user-visible spelling of a nested field).
    extra_invalid, extra_edge
        Strategies of further invalid (edge) Calls that need context (mismatched lengths, a value past a computed
        limit, a named model parameter).
    present_only
        Corrupt only the arguments the valid draw passes (for a chain whose arguments depend on the method drawn).
    cost
        Relative cost of one example: its example count is divided by it.
    """

    name: str
    fn: Callable[..., Any] | None = None
    valid: st.SearchStrategy | None = None
    kinds: Mapping[str, Kind] = field(default_factory=dict)
    positional: tuple[str, ...] = ()
    aliases: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    extra_invalid: tuple[st.SearchStrategy, ...] = ()
    extra_edge: tuple[st.SearchStrategy, ...] = ()
    present_only: bool = False
    check: Callable[[Any], None] | None = None
    nan_ok: tuple[str, ...] = ()
    cost: float = 1.0
    label: str = ""

    def __repr__(self) -> str:
        return f"Entry({self.name!r})"

    def call(self, args: Mapping[str, Any], names: tuple[str, ...] = ()) -> Call:
        """The Call of `args`; a ``"_check"`` key holds a check of this draw's result (run after `check`)."""
        assert self.fn is not None
        extra = args.get("_check")
        pos = tuple(args[p] for p in self.positional if p in args)
        kw = {k: v for k, v in args.items() if k not in self.positional and k != "_check"}
        return Call(self.fn, pos, kw, names, self.label or self.name, _both(self.check, extra), self.nan_ok)

    def names_for(self, arg: str) -> tuple[str, ...]:
        return (arg, *self.aliases.get(arg, ()))

    def strategy(self, mode: str) -> st.SearchStrategy | None:
        """The strategy of Calls of `mode` (None if the entry has none)."""
        if mode == VALID:
            return None if self.valid is None else self.valid.map(self.call)
        how, extra = ("edge", self.extra_edge) if mode == EDGE else ("bad", self.extra_invalid)
        parts = [self._one_changed(how)] if self.kinds and self.valid is not None else []
        parts += list(extra)
        return st.one_of(*parts) if parts else None

    def _one_changed(self, how: str) -> st.SearchStrategy:
        kinds = self.kinds

        @st.composite
        def draw_call(draw):
            args = dict(draw(self.valid))
            names = sorted(k for k in kinds if k in args or not self.present_only)
            if not names:
                reject()  # this draw passes none of the arguments to corrupt
            arg = draw(st.sampled_from(names))
            s = getattr(kinds[arg], how)(args.get(arg))
            if s is None:  # no extreme value of this argument: the valid call itself
                return self.call(args, self.names_for(arg))
            args[arg] = draw(s)
            return self.call(args, self.names_for(arg))

        return draw_call()
