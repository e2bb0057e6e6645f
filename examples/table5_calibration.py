"""Fit the bench to the seed's Table 5 and write the preset ``Bench.paper(load, calibration="table5")``.

``python examples/table5_calibration.py [--out python/gearoma/data/table5.json] [--n-starts 60] [--seed 3]``

The fit (docs/calibration.md §6): the 13 numerical frequencies of Table 5 at 200, 400, 600 and 800 N·m, one set of
factors for all four loads, complete-spectrum pairing (``pairing="order"``) of the in-plane modes (the modes the
seed's tangential ring accelerometers see), Hertzian bearings for the load trend (docs/model.md §3.6), 11 groups of
in-plane parameters (axial and tilt stiffnesses act on out-of-plane modes only, which in-plane data cannot
determine) bounded to ×0.1…×10 of Tables 1–4 after two stated corrections of the base:

- the rotational stiffnesses of Table 1 read in N·mm/rad (×1e-3; docs/model.md §9.2 and SCIENCE notes (a) in
  docs/science.md), which k_r·L²/2 of rolling bearings also suggests;
- half of each shaft's mass and polar inertia lumped into the bodies it joins (sun shaft 5.4 kg and 1.1e-3 kg·m²
  over the two suns, carrier tube 13.8 kg and 0.024 kg·m² over the two carriers; docs/model.md §3.2);
- the planet bearings start as roller bearings (Hertz exponent 0.1), the exponent itself a group within
  0.03…0.33.

It prints the one-to-one comparison with Table 5 and the factors, and writes the calibration as JSON.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import gearoma
from gearoma.study import seed
from gearoma.study.table5 import compare_table5

LOADS = seed.LOADS
ROOT = Path(__file__).resolve().parents[1]


def _both(fields, bodies):
    return [f"{s}.{b}.{f}" for s in "RT" for b in bodies for f in fields]


GROUPS = {
    "sun_support": _both(("k_x", "k_y"), ("sun",)),
    "carrier_support": _both(("k_x", "k_y"), ("carrier",)),
    "reaction_ring_support": ["R.ring.k_x", "R.ring.k_y"],
    "test_ring_support": ["T.ring.k_x", "T.ring.k_y"],
    "planet_bearings": _both(("k_x", "k_y"), ("planet",)),
    "shaft_torsion": ["sun_shaft.k_torsion", "carrier_shaft.k_torsion"],
    "shaft_bending": ["sun_shaft.k_flex", "carrier_shaft.k_flex", "sun_shaft.k_axial", "carrier_shaft.k_axial"],
    "mesh": ["R.k_mesh_sun", "R.k_mesh_ring", "T.k_mesh_sun", "T.k_mesh_ring"],
    "central_mass": _both(("mass", "inertia", "inertia_diametral"), ("sun", "carrier")),
    "planet_mass": _both(("mass", "inertia", "inertia_diametral"), ("planet",)),
    "planet_exponent": ["R.planet.hertz_exponent", "T.planet.hertz_exponent"],
}
BOUNDS = {g: (0.1, 10.0) for g in GROUPS} | {"planet_exponent": (0.3, 10 / 3)}


def base_options() -> dict:
    """The corrected base: Hertz bearings, rotational stiffnesses in N·mm/rad, lumped shaft masses, roller planets."""
    p = gearoma.Bench.paper(200.0).params()
    opts: dict = {"bearings": "hertz"}
    for s in "RT":
        for body in ("carrier", "ring", "sun", "planet"):
            for f in ("k_rot_x", "k_rot_y", "k_rot_z"):
                opts[f"{s}.{body}.{f}"] = p[f"{s}.{body}.{f}"] * 1e-3
        opts[f"{s}.sun.mass"] = p[f"{s}.sun.mass"] + 2.7
        opts[f"{s}.sun.inertia"] = p[f"{s}.sun.inertia"] + 5.4e-4
        opts[f"{s}.carrier.mass"] = p[f"{s}.carrier.mass"] + 6.9
        opts[f"{s}.carrier.inertia"] = p[f"{s}.carrier.inertia"] + 0.012
        opts[f"{s}.planet.hertz_exponent"] = 0.1
    return opts


def fit(n_starts: int, seed_: int, progress: bool = True) -> gearoma.Calibration:
    targets = {load: seed.table5(load)[:, 0][~np.isnan(seed.table5(load)[:, 0])] for load in LOADS}
    return gearoma.calibrate(
        targets,
        GROUPS,
        pairing="order",
        family="in_plane",
        bounds=BOUNDS,
        n_starts=n_starts,
        seed=seed_,
        progress=progress,
        **base_options(),
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "python" / "gearoma" / "data" / "table5.json"))
    parser.add_argument("--n-starts", type=int, default=60)
    parser.add_argument("--seed", type=int, default=3)
    args = parser.parse_args()
    t0 = time.perf_counter()
    cal = fit(args.n_starts, args.seed)
    elapsed = time.perf_counter() - t0
    cal.options["provenance"] = (
        f"examples/table5_calibration.py --n-starts {args.n_starts} --seed {args.seed}: Table 5 Num at "
        f"{', '.join(f'{v:g}' for v in LOADS)} N·m, pairing 'order', family 'in_plane', bounds ×0.1…×10 after the "
        "N·mm/rad reading of Table 1's rotational stiffnesses and lumped shaft masses (docs/calibration.md §6)"
    )
    cal.to_json(args.out)
    comparison = compare_table5(cal.bench, LOADS, family="in_plane")
    print(comparison.text())
    print()
    print("\n".join(f"{g:24s} ×{v:.4g} ± {cal.std[g]:.2g}" for g, v in cal.factors.items()))
    print(f"\ncost {cal.options['cost']:.3f}, best start {cal.options['best_start']}, {elapsed:.0f} s")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
