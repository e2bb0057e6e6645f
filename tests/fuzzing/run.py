"""``make fuzz``: every family of the strategy table in a child process, ten times the examples of ``make test``,
with random seeds; aborts (a child killed by a signal) and hangs (no progress for ``--hang`` s) are counted, and the
family goes on from the next input. Prints the totals table (family × outcome) and writes it, with the first
findings of each kind, to ``--out``.

    python tests/fuzzing/run.py [--scale 10] [--only NAME ...] [--seed S] [--hang 120] [--out results/fuzz.md]

Children run under an address-space limit (``--memory`` GiB) so that a runaway allocation aborts the child instead
of exhausting the machine, with gearoma's own array limit lower still (``--array-limit`` MiB, so that an input the
library sizes right is refused well before), single-threaded BLAS and the Agg backend.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import resource
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests/: `fuzzing` imports by name

from fuzzing.core import EXPECTED, OUTCOMES

MODES = ("valid", "invalid", "edge")
COLUMNS = ("inputs", *OUTCOMES, "abort", "hang")
KEEP = 3  # findings kept per family and kind


# --- the child: one family, every (entry, mode), one JSON line per input -------------------------------------


def child(family: str, scale: float, seed: int, skip: int, log: Path, array_limit: int) -> None:
    """Run `family`, skipping its first `skip` inputs' (entry, mode) budget (a restart after an abort or hang)."""
    import gearoma
    from fuzzing import files
    from fuzzing.table import FAMILIES
    from fuzzing.tally import budget, tally

    gearoma.set_memory_limit(array_limit)
    done = 0
    with open(log, "a", buffering=1) as fh:
        for entry in FAMILIES[family]:
            for mode in MODES:
                if entry.strategy(mode) is None:
                    continue
                n = budget(entry, scale)
                if done + n <= skip:
                    done += n
                    continue
                left = n - max(0, skip - done)
                done += n

                def begin(call, entry=entry, mode=mode):
                    fh.write(json.dumps({"entry": entry.name, "mode": mode, "call": repr(call)[:2000]}) + "\n")

                def end(call, outcome):
                    fh.write(json.dumps({"kind": outcome.kind, "detail": outcome.detail[:2000]}) + "\n")

                # Hypothesis stops early when a small space is exhausted: account the rest as done.
                tally(entry, mode, left, seed + done, on_call=begin, on_outcome=end)
                fh.write(json.dumps({"slot": done}) + "\n")
    files.cleanup()


# --- the parent ------------------------------------------------------------------------------------------------


def limits(gib: float):
    def set_limits():
        os.setsid()
        cap = int(gib * (1 << 30))
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    return set_limits


def read_log(log: Path):
    """(per-input records, budget slots finished, the input in progress or None)."""
    records, slot, pending = [], 0, None
    if not log.exists():
        return records, slot, pending
    for line in log.read_text().splitlines():
        try:
            rec = json.loads(line)
        except json.JSONDecodeError:
            continue  # a line cut by a kill
        if "call" in rec:
            pending = rec
        elif "kind" in rec and pending is not None:
            records.append({**pending, **rec})
            pending = None
        elif "slot" in rec:
            slot = rec["slot"]
    return records, slot, pending


def run_family(family: str, args, counts: Counter, findings: list[str]) -> float:
    """Run one family to the end across restarts; add its outcomes to `counts`; return the seconds it took."""
    t0 = time.perf_counter()
    log = Path(tempfile.mkdtemp(prefix="gearoma-fuzz-log-")) / f"{family}.jsonl"
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MPLBACKEND="Agg", RUST_BACKTRACE="0")
    skip, seen, restarts = 0, 0, 0
    kept: Counter = Counter()
    crashed: Counter = Counter()  # aborts and hangs per (entry, mode)

    def keep(kind, mode, call, detail):
        if kept[kind] < KEEP:
            kept[kind] += 1
            findings.append(f"{family} | {mode} {kind}: {call} -> {detail}")

    while True:
        seed = args.seed + 7919 * restarts
        cmd = [sys.executable, __file__, "--child", family, "--scale", str(args.scale), "--seed", str(seed)]
        cmd += ["--skip", str(skip), "--log", str(log), "--array-limit", str(args.array_limit)]
        err = open(log.with_suffix(".stderr"), "w")
        proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=err, preexec_fn=limits(args.memory))
        last, size = time.monotonic(), -1
        hung = False
        while proc.poll() is None:
            time.sleep(0.2)
            now_size = log.stat().st_size if log.exists() else 0
            if now_size != size:
                size, last = now_size, time.monotonic()
            elif time.monotonic() - last > args.hang:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                hung = True
        err.close()
        records, slot, pending = read_log(log)
        for rec in records[seen:]:
            counts[rec["kind"]] += 1
            counts["inputs"] += 1
            if rec["kind"] not in EXPECTED[rec["mode"]]:
                keep(rec["kind"], rec["mode"], rec["call"], rec["detail"])
        seen = len(records)
        if proc.returncode == 0 and not hung:
            break
        if pending is None and not hung:  # the child failed outside a call: a defect of the suite itself
            tail = log.with_suffix(".stderr").read_text()[-1500:]
            counts["harness"] += 1
            findings.append(f"{family} | harness error (status {proc.returncode}): {tail}")
            break
        kind = "hang" if hung else "abort"
        counts[kind] += 1
        counts["inputs"] += 1
        signame = (
            "" if hung else f" (signal {-proc.returncode})" if proc.returncode < 0 else f" (status {proc.returncode})"
        )
        keep(kind, pending["mode"], pending["call"], f"{kind}{signame}")
        # Go on from the next input: the slot it was in continues (with a new seed) after the inputs it has run.
        where = (pending["entry"], pending["mode"])
        crashed[where] += 1
        ran = sum(1 for r in records if (r["entry"], r["mode"]) == where)
        skip = slot + ran + crashed[where]
        restarts += 1
        if restarts > args.max_restarts:
            findings.append(f"{family} | gave up after {restarts} restarts")
            break
    return time.perf_counter() - t0


def table(rows: dict[str, Counter]) -> str:
    head = ["family", *COLUMNS, "named %"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    total: Counter = Counter()
    for name, c in rows.items():
        total.update(c)
        lines.append(_row(name, c))
    lines.append(_row("**total**", total))
    return "\n".join(lines)


def _row(name: str, c: Counter) -> str:
    rejected = c["named"] + c["unnamed"]
    share = f"{100 * c['named'] / rejected:.1f}" if rejected else "–"
    return "| " + " | ".join([name, *(str(c[k]) for k in COLUMNS), share]) + " |"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scale", type=float, default=10.0, help="examples × the make-test budget (default 10)")
    ap.add_argument("--only", nargs="*", help="families to run (default: all)")
    ap.add_argument("--seed", type=int, default=None, help="base seed (default: random)")
    ap.add_argument("--hang", type=float, default=120.0, help="seconds without progress that count as a hang")
    ap.add_argument("--memory", type=float, default=4.0, help="address-space limit of a child, GiB")
    ap.add_argument("--array-limit", type=float, default=512.0, help="gearoma.set_memory_limit of a child, MiB")
    ap.add_argument("--max-restarts", type=int, default=50)
    ap.add_argument("--out", default="results/fuzz.md", help="where the table and findings go")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--skip", type=int, default=0, help=argparse.SUPPRESS)
    ap.add_argument("--log", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        child(args.child, args.scale, args.seed, args.skip, Path(args.log), int(args.array_limit * (1 << 20)))
        return 0
    from fuzzing.table import FAMILIES

    args.seed = random.randrange(2**31) if args.seed is None else args.seed
    families = args.only or list(FAMILIES)
    unknown = sorted(set(families) - set(FAMILIES))
    if unknown:
        ap.error(f"--only: unknown families {unknown}; families: {', '.join(FAMILIES)}")
    rows: dict[str, Counter] = {}
    findings: list[str] = []
    t0 = time.perf_counter()
    for family in families:
        rows[family] = Counter()
        dt = run_family(family, args, rows[family], findings)
        print(f"{_row(family, rows[family])}  {dt:.0f} s", flush=True)
    wall = time.perf_counter() - t0
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    text = table(rows)
    summary = f"seed {args.seed}, scale {args.scale:g}, {wall:.0f} s wall, load average {load} at the end"
    report = f"{text}\n\n{summary}\n\n## Findings (first {KEEP} of each kind per family)\n\n" + (
        "\n".join(f"- {f}" for f in findings) or "none"
    )
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(report + "\n")
    print(f"\n{text}\n\n{summary}\nfindings: {len(findings)} (in {out})")
    total = Counter()
    for c in rows.values():
        total.update(c)
    bad = sum(
        total[k] for k in ("unnamed", "accepted", "refused", "nonfinite", "panic", "other", "abort", "hang", "harness")
    )
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
