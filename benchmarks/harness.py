"""Benchmark harness: time implementations side by side in one process, report medians and ratios.

Each ``bench_*.py`` module defines ``NAME`` (section title) and ``run(h: Harness) -> None``, calling
``h.time(...)`` for gearoma and for every reference on the same inputs and ``h.note(...)`` for accuracy
figures. ``run.py`` collects the sections into ``RESULTS.md``.
"""

from __future__ import annotations

import gc
import os
import statistics
import time
import tracemalloc
from dataclasses import dataclass, field
from typing import Callable


@dataclass
class Row:
    case: str
    impl: str
    median_s: float
    runs: int
    baseline: str | None = None
    peak_mb: float | None = None
    extra: str = ""


@dataclass
class Harness:
    """Collects the rows and notes of one benchmark section."""

    quick: bool = False
    rows: list[Row] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def time(
        self,
        case: str,
        impl: str,
        fn: Callable[[], object],
        *,
        repeat: int = 7,
        min_time: float = 0.2,
        baseline: str | None = None,
        extra: str = "",
    ) -> float:
        """Median wall time of `fn()` in s over `repeat` rounds (each round loops until `min_time`).

        `baseline` names the implementation of the same `case` that the ratio is taken against.
        """
        fn()  # warm-up: caches, plans, lazy imports
        if self.quick:
            repeat = min(repeat, 3)
        per_call = []
        for _ in range(repeat):
            gc.collect()
            n, t0 = 0, time.perf_counter()
            while True:
                fn()
                n += 1
                elapsed = time.perf_counter() - t0
                if elapsed >= min_time or n >= 1000:
                    break
            per_call.append(elapsed / n)
        med = statistics.median(per_call)
        self.rows.append(Row(case, impl, med, repeat, baseline, extra=extra))
        return med

    def peak_memory(self, case: str, impl: str, fn: Callable[[], object]) -> float:
        """Peak Python-visible allocation of one call in MB (tracemalloc; NumPy buffers included)."""
        gc.collect()
        tracemalloc.start()
        fn()
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        mb = peak / 2**20
        for r in self.rows:
            if r.case == case and r.impl == impl:
                r.peak_mb = mb
        return mb

    def note(self, text: str) -> None:
        """A line of free text under the table (accuracy figures, parameters)."""
        self.notes.append(text)

    def markdown(self) -> str:
        """The section's table: case, implementation, median, ratio to the baseline."""
        lines = ["| case | implementation | median | ratio | peak MB | notes |", "|---|---|---|---|---|---|"]
        for r in self.rows:
            ratio = ""
            if r.baseline is not None:
                base = next((b for b in self.rows if b.case == r.case and b.impl == r.baseline), None)
                if base is not None:
                    ratio = f"{base.median_s / r.median_s:.2f}× faster than {r.baseline}"
            mb = "" if r.peak_mb is None else f"{r.peak_mb:.1f}"
            lines.append(f"| {r.case} | {r.impl} | {fmt_time(r.median_s)} | {ratio} | {mb} | {r.extra} |")
        return "\n".join(lines + [""] + [f"- {n}" for n in self.notes])


def fmt_time(s: float) -> str:
    """Seconds in a readable unit."""
    if s >= 1.0:
        return f"{s:.3f} s"
    if s >= 1e-3:
        return f"{s * 1e3:.3f} ms"
    return f"{s * 1e6:.2f} µs"


def load_average() -> str:
    """The 1-minute load average (the machine is shared), for the notes."""
    try:
        return f"{os.getloadavg()[0]:.2f}"
    except OSError:
        return "unknown"
