"""The orders the bench model says can carry the ring response: the gear-mesh harmonics and their carrier sidebands."""

from __future__ import annotations

from .._validate import integer, positive
from ..analysis import OrderCandidate
from ..model import Bench

__all__ = ["mesh_candidates"]


def mesh_candidates(
    bench: Bench, *, max_harmonic: int = 6, top_rpm: float = 1000.0, min_hz: float = 0.0
) -> tuple[OrderCandidate, ...]:
    """Candidate orders of `bench` for :func:`gearoma.analyze`: l·gmf (ring rotation, sideband 0) and l·gmf ± c (the
    carrier-frame ring translation seen by a housing sensor, sidebands ±1) for mesh harmonics l = 1 …
    `max_harmonic`, each excited at l·gmf in the carrier frame; only the harmonics whose excitation reaches `min_hz`
    Hz at `top_rpm` rev/min of the input shaft.

    Orders are cycles per input-shaft revolution: gmf is :meth:`Bench.gear_mesh_order`, c the carrier order."""
    max_harmonic = integer(max_harmonic, "max_harmonic", minimum=1)
    top_rpm = positive(top_rpm, "top_rpm")
    min_hz = positive(min_hz, "min_hz", allow_zero=True)
    gmf, fc = bench.gear_mesh_order(), bench.orders()["carrier"]
    out = []
    for l in range(1, max_harmonic + 1):
        if l * gmf * top_rpm / 60 < min_hz:
            continue
        out += [OrderCandidate(l * gmf + s * fc, l, s, l * gmf) for s in (-1, 0, 1)]
    return tuple(out)
