"""Frequency sensitivities of the bench to named parameters, from the modal energies (docs/model.md §9.4)."""

from __future__ import annotations

import difflib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from . import _core
from ._validate import optional, positive

__all__ = ["Sensitivity", "parameter_groups"]


def parameter_groups(parameters, known: Sequence[str], name: str = "parameters") -> dict[str, list[str]]:
    """`parameters` (names, or ``{group: [names]}``, or ``{group: name}``) as ``{group: [names]}``, every name
    checked against `known` (an unknown one is a ValueError listing the close matches)."""
    if isinstance(parameters, str):
        parameters = [parameters]
    if isinstance(parameters, Mapping):
        groups = {}
        for g, members in parameters.items():
            if not isinstance(g, str):
                raise TypeError(f"{name}: group names must be strings, got {g!r}")
            members = [members] if isinstance(members, str) else members
            if not isinstance(members, Sequence) or not members:
                raise ValueError(f"{name}: group {g!r} needs a non-empty list of parameter names")
            groups[g] = list(members)
    elif isinstance(parameters, Sequence) and parameters:
        groups = {p: [p] for p in parameters}
    else:
        raise TypeError(f"{name}: expected parameter names or a dict {{group: [names]}}, got {parameters!r}")
    for g, members in groups.items():
        for p in members:
            if not isinstance(p, str):
                raise TypeError(f"{name}: parameter names must be strings, got {p!r} in group {g!r}")
            if p not in known:
                close = difflib.get_close_matches(p, known, n=4, cutoff=0.6)
                hint = f"; did you mean {', '.join(map(repr, close))}?" if close else "; Bench.params() lists the names"
                raise ValueError(f"{name}: unknown parameter {p!r} in group {g!r}{hint}")
    return groups


@dataclass(frozen=True, repr=False)
class Sensitivity:
    """∂ln f/∂ln p per multiplet (rows) and parameter or group (columns).

    Attributes
    ----------
    freq_hz : ndarray, shape (n_multiplets,)
        Multiplet frequencies, Hz (ascending; a translational pair is one row).
    multiplicity : ndarray of int, shape (n_multiplets,)
    names : tuple of str
        The parameters or groups (columns).
    values : ndarray, shape (n_multiplets, n_groups)
        ∂ln f/∂ln s (dimensionless: a 1 % larger parameter moves the frequency by ``values`` %). For a multiplet, the
        mean over its members (the basis-independent part).
    per_mode : ndarray, shape (n_modes, n_groups)
        The same for every mode of :meth:`Bench.modes` (``mode_freq_hz``).

    Examples
    --------
    The paper bench at 200 N·m below 1 kHz: the drive-line torsion mode (80 Hz) rises with the shafts' torsional
    stiffness, and the test ring's axial mode (300 Hz), a mass on a spring, falls as the square root of its mass:

    >>> import gearoma
    >>> bench = gearoma.Bench.paper(200.0)
    >>> groups = {"shafts": ["sun_shaft.k_torsion", "carrier_shaft.k_torsion"], "ring mass": ["T.ring.mass"]}
    >>> s = bench.sensitivity(groups, max_hz=1000.0)
    >>> s
    Sensitivity(7 multiplets × 2 parameters)
    >>> s.freq_hz[[0, 2]].round(2).tolist(), round(float(s.values[0, 0]), 3), round(float(s.values[2, 1]), 3)
    ([80.12, 300.24], 0.344, -0.5)
    """

    freq_hz: np.ndarray
    multiplicity: np.ndarray
    names: tuple
    values: np.ndarray
    mode_freq_hz: np.ndarray
    per_mode: np.ndarray

    def __repr__(self) -> str:
        return f"Sensitivity({self.values.shape[0]} multiplets × {len(self.names)} parameters)"

    def table(self, *, digits: int = 3) -> str:
        """Plain text: one row per multiplet, one column per parameter."""
        head = ["f [Hz]", "mult", *self.names]
        rows = [
            [f"{f:.2f}", str(m), *(f"{v:+.{digits}f}" for v in row)]
            for f, m, row in zip(self.freq_hz, self.multiplicity, self.values)
        ]
        widths = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head))]
        fmt = lambda r: "  ".join(c.rjust(w) for c, w in zip(r, widths))  # noqa: E731
        return "\n".join([fmt(head), "-" * len(fmt(head)), *map(fmt, rows)])

    def plot(self, ax=None):
        """Heat map of the sensitivities (multiplets × parameters), diverging around 0; returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(
                figsize=(2.0 + 0.7 * len(self.names), 1.6 + 0.28 * len(self.freq_hz)), constrained_layout=True
            )
        lim = max(float(np.abs(self.values).max(initial=0.0)), 1e-12)
        im = ax.imshow(self.values, cmap="RdBu_r", vmin=-lim, vmax=lim, aspect="auto")
        ax.set_xticks(range(len(self.names)), self.names, rotation=45, ha="right", fontsize=8)
        ax.set_yticks(range(len(self.freq_hz)), [f"{f:.0f}" for f in self.freq_hz], fontsize=7)
        ax.set_ylabel("multiplet [Hz]")
        ax.figure.colorbar(im, ax=ax, label="∂ln f / ∂ln p")
        ax.set_title("frequency sensitivities", fontsize=9)
        return ax


def sensitivity(bench, parameters, *, max_hz: float | None = None) -> Sensitivity:
    """See :meth:`gearoma.Bench.sensitivity`."""
    groups = parameter_groups(parameters, tuple(bench.params()))
    max_hz = optional(positive, max_hz, "max_hz")
    freq, index, values = _core.bench_sensitivity(bench._core, list(groups.values()), 1.0, 1e-7)
    multiplet = np.asarray(index)
    n = int(multiplet.max(initial=-1)) + 1
    members = [np.flatnonzero(multiplet == j) for j in range(n)]
    f = np.array([np.exp(np.log(freq[m]).mean()) for m in members])
    keep = np.ones(n, bool) if max_hz is None else f <= max_hz
    return Sensitivity(
        freq_hz=f[keep],
        multiplicity=np.array([m.size for m in members])[keep],
        names=tuple(groups),
        values=np.array([values[m].mean(axis=0) for m in members]).reshape(n, len(groups))[keep],
        mode_freq_hz=freq,
        per_mode=values,
    )
