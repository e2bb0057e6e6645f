"""The model against the seed's Table 5, one to one (docs/calibration.md §6): at each load the k-th numerical (and
experimental) mode of the seed with the k-th model multiplet at or above the band's low edge, counting how many lie
within 3 %, and each mode's change from the lowest to the highest load beside the seed's."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from . import seed

__all__ = ["Table5Comparison", "compare_table5"]

#: The band of the comparison: 0.9 × the seed's lowest, 1.1 × its highest frequency at the load.
_LOW, _HIGH = 0.9, 1.1


def _multiplets(bench, family: str) -> np.ndarray:
    m = bench.modes()
    keep = {
        "all": lambda g: True,
        "in_plane": lambda g: m.in_plane[g[0]],
        "out_of_plane": lambda g: not m.in_plane[g[0]],
    }
    return m.multiplet_freq_hz()[[keep[family](g) for g in m.multiplets()]]


def _first(f: np.ndarray, k: int) -> np.ndarray:
    """The first `k` entries of `f`, NaN-padded if it has fewer."""
    return np.concatenate([f[:k], np.full(max(0, k - f.size), math.nan)])


@dataclass(frozen=True)
class Table5Comparison:
    """Per load: the seed's Num (13) and Exp (14) frequencies and the model multiplets paired with them in order,
    and the model multiplets inside the band beyond the pairs (unused)."""

    loads: tuple[float, ...]
    num: tuple[np.ndarray, ...]
    exp: tuple[np.ndarray, ...]
    model_num: tuple[np.ndarray, ...]
    model_exp: tuple[np.ndarray, ...]
    unused: tuple[np.ndarray, ...]
    family: str
    below: tuple[np.ndarray, ...] = ()  # per load, the model multiplets under the low edge (not paired)

    def shifted(self, a: int = 0, b: int = -1) -> bool:
        """True when the k-th pairs at loads `a` and `b` (indices) hold different model multiplets, because a
        different number of them lies under the low edge (e.g. a mode falling with load below 0.9 × the lowest seed
        frequency): the change of 'the k-th model mode' between those loads is then not one mode's change."""
        return bool(self.below) and self.below[a].size != self.below[b].size

    def within(self, which: str = "num", tol: float = 0.03) -> list[int]:
        """Per load, how many of the seed's modes lie within `tol` of their paired model multiplet."""
        seeds, model = (self.num, self.model_num) if which == "num" else (self.exp, self.model_exp)
        return [int(np.sum(np.abs(m / s - 1) <= tol)) for s, m in zip(seeds, model)]

    def changes(self) -> list[tuple[int, float, float]]:
        """(Num mode, model change %, seed change %) from the lowest to the highest load."""
        a, b = 0, len(self.loads) - 1
        return [
            (
                k + 1,
                100 * (self.model_num[b][k] / self.model_num[a][k] - 1),
                100 * (self.num[b][k] / self.num[a][k] - 1),
            )
            for k in range(self.num[a].size)
        ]

    def text(self) -> str:
        """Per load and Num mode: seed Num, model, error; the counts within 3 % of Num and Exp; then the changes."""
        lines = [f"model multiplets ({self.family}) paired in order from 0.9 × the lowest seed frequency"]
        for i, load in enumerate(self.loads):
            lines.append(f"== {load:g} N·m")
            lines.append(" mode  seed Num Hz  model Hz   error %")
            for k, (s, m) in enumerate(zip(self.num[i], self.model_num[i])):
                lines.append(f" {k + 1:4d}  {s:11.0f}  {m:8.1f}  {100 * (m / s - 1):+8.2f}")
            unused = ", ".join(f"{u:.1f}" for u in self.unused[i]) or "none"
            below = ", ".join(f"{u:.1f}" for u in self.below[i]) if self.below else ""
            lines.append(
                f" within 3 %: {self.within('num')[i]}/{self.num[i].size} Num, {self.within('exp')[i]}/"
                f"{self.exp[i].size} Exp; unused model multiplets in the band: {unused}"
                + (f"; below the low edge (not paired): {below} Hz" if below else "")
            )
        if len(self.loads) > 1:
            lines.append(f"== change {self.loads[0]:g} → {self.loads[-1]:g} N·m (model vs seed Num, %)")
            if self.shifted():
                lines.append(
                    f" the k-th pair holds different model multiplets at {self.loads[0]:g} and {self.loads[-1]:g} "
                    f"N·m ({self.below[0].size} vs {self.below[-1].size} below the low edge): these changes are "
                    "not one mode's"
                )
            for k, model, theirs in self.changes():
                flag = "" if abs(model - theirs) <= 1.5 else "  (> 1.5 points)"
                lines.append(f" {k:4d}  {model:+6.2f}  {theirs:+6.2f}{flag}")
        return "\n".join(lines)


def compare_table5(bench_at: Callable, loads: Sequence[float] = seed.LOADS, *, family: str = "all") -> Table5Comparison:
    """Compare ``bench_at(load)`` with the seed's Table 5 at `loads` (each one of 200, 400, 600, 800 N·m)."""
    num, exp, model_num, model_exp, unused, below = [], [], [], [], [], []
    for load in loads:
        t = seed.table5(load)
        n, e = t[~np.isnan(t[:, 0]), 0], t[:, 1]
        f = _multiplets(bench_at(load), family)
        lo, hi = _LOW * min(n.min(), e.min()), _HIGH * max(n.max(), e.max())
        above = f[f >= lo]
        below.append(f[f < lo])
        num.append(n)
        exp.append(e)
        model_num.append(_first(above, n.size))
        model_exp.append(_first(above, e.size))
        unused.append(above[n.size :][above[n.size :] <= hi])
    return Table5Comparison(
        loads=tuple(float(v) for v in loads),
        num=tuple(num),
        exp=tuple(exp),
        model_num=tuple(model_num),
        model_exp=tuple(model_exp),
        unused=tuple(unused),
        family=family,
        below=tuple(below),
    )
