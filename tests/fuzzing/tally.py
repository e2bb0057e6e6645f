"""Running an entry's strategies outside pytest: every outcome counted, the unexpected ones kept as reproducers.

``tally(entry, mode, examples, seed)`` draws `examples` calls of one mode with hypothesis (generation only: no
shrinking, nothing stored) and classifies each; the ``make fuzz`` driver calls it in a child process per family
(``tests/fuzzing/run.py``). `on_call` is told of each call before it runs and `on_outcome` after, so the driver
can name the input an abort or a hang happened on.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

from hypothesis import HealthCheck, Phase, given, seed, settings

from .core import EXPECTED, Call, Entry, Outcome, classify

#: Examples per (entry, mode) under pytest (``make test``); ``make fuzz`` runs ``scale`` = 10 times more.
BASE_EXAMPLES = 12


def budget(entry: Entry, scale: float = 1.0) -> int:
    """Examples of one mode of `entry`: BASE_EXAMPLES × scale / its cost, at least 1."""
    return max(1, round(BASE_EXAMPLES * scale / entry.cost))


@dataclass
class Tally:
    counts: Counter = field(default_factory=Counter)
    findings: list[str] = field(default_factory=list)  # "<mode> <kind>: <call> -> <detail>", a few per kind

    def add(self, mode: str, call: Call, kind: str, detail: str, keep: int = 3) -> None:
        self.counts[kind] += 1
        self.counts["inputs"] += 1
        if kind not in EXPECTED[mode] and sum(f.split(" ", 2)[1] == f"{kind}:" for f in self.findings) < keep:
            self.findings.append(f"{mode} {kind}: {call!r} -> {detail}")


def tally(
    entry: Entry,
    mode: str,
    examples: int,
    seed_value: int,
    out: Tally | None = None,
    on_call: Callable[[Call], None] | None = None,
    on_outcome: Callable[[Call, Outcome], None] | None = None,
) -> Tally:
    out = Tally() if out is None else out
    strategy = entry.strategy(mode)
    if strategy is None or examples <= 0:
        return out

    @seed(seed_value)
    @settings(
        max_examples=examples,
        database=None,
        deadline=None,
        phases=[Phase.generate],
        suppress_health_check=list(HealthCheck),
    )
    @given(strategy)
    def run(call: Call) -> None:
        if on_call is not None:
            on_call(call)
        o = classify(call, mode)
        out.add(mode, call, o.kind, o.detail)
        if on_outcome is not None:
            on_outcome(call, o)

    run()
    return out
