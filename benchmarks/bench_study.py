"""The paper study (`make demo`): four loads, 10 s run-ups at 40 kHz, analysis and report, end to end."""

import subprocess
import sys
import tempfile
import time

import gearoma

NAME = "Paper study (make demo): 4 loads × 10 s run-ups at 40 kHz, order tracking, OBMA, report"


def run(h):
    out = tempfile.mkdtemp(prefix="gearoma_bench_study_")
    stages = {}

    def study_and_report():
        s = gearoma.paper_study(progress=False)
        t0 = time.perf_counter()
        s.report(out)
        stages.update(s.timings, report_s=time.perf_counter() - t0)
        return s

    def cli():
        subprocess.run(
            [sys.executable, "-m", "gearoma", "paper", "--out", out, "--no-progress"], check=True, capture_output=True
        )

    h.time("4 loads", "gearoma.paper_study + Study.report (in process)", study_and_report, repeat=3, min_time=0.0)
    h.time(
        "4 loads",
        "python -m gearoma paper (what make demo runs, interpreter start included)",
        cli,
        repeat=3,
        min_time=0.0,
    )
    h.note("stages of the last in-process run: " + ", ".join(f"{k} {v:.2f} s" for k, v in stages.items()))
    h.note(
        "goal: ≤ 20 s for the four default loads, excluding compilation (no reference implementation exists); "
        "a whole `make demo` from a fresh clone (venv, pip, release build, run) took 3 min 26 s on 2026-12-22 "
        "(AMD EPYC, load average 3.9 at its start; DEVELOPING.md)"
    )
