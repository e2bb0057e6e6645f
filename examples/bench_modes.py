"""Print the bench's modes below 1.2 kHz at each paper load (docs/model.md §9.1): frequency, symmetry class,
multiplicity and the dominant strain-energy (element groups) and kinetic-energy (bodies) shares.

    python examples/bench_modes.py [--max-hz 1200] [--loads 200 400 600 800]
"""

import argparse

import gearoma


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-hz", type=float, default=1200.0, help="highest frequency listed, Hz")
    parser.add_argument("--loads", type=float, nargs="+", default=[200.0, 400.0, 600.0, 800.0], help="arm torques, N·m")
    args = parser.parse_args()
    for load in args.loads:
        bench = gearoma.Bench.paper(load)
        modes = bench.modes()
        rigid = ", ".join(f"{f:.4f}" for f in modes.rigid_freq_hz)
        print(f"\n== T_L = {load:g} N·m  (rigid drive-line mode {rigid} Hz)")
        print(modes.table(max_hz=args.max_hz))


if __name__ == "__main__":
    main()
