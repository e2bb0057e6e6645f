"""Run the benchmarks (``make bench``) and write ``RESULTS.md``.

``python benchmarks/run.py [--only NAME ...] [--quick] --out benchmarks/RESULTS.md``. With ``--only`` the other
sections of an existing RESULTS.md are kept as they were.
"""

from __future__ import annotations

import argparse
import datetime as dt
import importlib
import os
import platform
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from harness import Harness  # noqa: E402

MARK = "<!-- section: {} -->"


def machine() -> str:
    import numpy

    import gearoma

    cpu = "unknown CPU"
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    parts = [f"gearoma {gearoma.__version__}", f"Python {platform.python_version()}", f"NumPy {numpy.__version__}"]
    try:
        import scipy

        parts.append(f"SciPy {scipy.__version__}")
    except ImportError:
        pass
    return (
        f"{cpu}, {os.cpu_count()} cores; "
        + ", ".join(parts)
        + "; OPENBLAS_NUM_THREADS="
        + os.environ.get("OPENBLAS_NUM_THREADS", "unset")
    )


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default=str(HERE / "RESULTS.md"))
    parser.add_argument("--only", nargs="*", help="module names without bench_ (e.g. spectrogram)")
    parser.add_argument("--quick", action="store_true", help="fewer repeats (smoke run)")
    args = parser.parse_args()

    modules = sorted(p.stem for p in HERE.glob("bench_*.py"))
    if args.only:
        wanted = {f"bench_{n}" for n in args.only}
        unknown = wanted - set(modules)
        if unknown:
            parser.error(f"--only: unknown benchmark(s) {sorted(unknown)}; have {modules}")
        modules = [m for m in modules if m in wanted]

    out = Path(args.out)
    sections: dict[str, str] = {}
    if out.exists():
        text = out.read_text()
        for m in re.finditer(r"<!-- section: (\S+) -->\n(.*?)(?=<!-- section: |\Z)", text, re.S):
            sections[m.group(1)] = m.group(2)

    stamp = dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    for name in modules:
        mod = importlib.import_module(name)
        print(f"== {mod.NAME}", flush=True)
        h = Harness(quick=args.quick)
        mod.run(h)
        body = f"## {mod.NAME}\n\n_Measured {stamp} on {machine()}._\n\n{h.markdown()}\n\n"
        sections[name] = body
        print(h.markdown(), flush=True)

    header = (
        "# Benchmark results\n\n"
        "Written by `make bench` (`benchmarks/run.py`). Every table times gearoma and its references side by side\n"
        "in one process on the same inputs; the median is over repeated rounds, and the ratio is the reference's\n"
        "median over gearoma's. References run with one BLAS thread.\n\n"
    )
    body = "".join(f"{MARK.format(k)}\n{v}" for k, v in sorted(sections.items()))
    out.write_text(header + body)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
