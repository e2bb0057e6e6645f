"""Dask: 8 run-ups and 8 analyses on a LocalCluster (2 worker processes × 1 thread) against the local thread pool
(2 threads), the scheduler's overhead per task, and the memory of analyze_many over 50 files with out_dir.

``python benchmarks/run.py --only dask`` (or this file alone, which prints the table)."""

from __future__ import annotations

import os
import resource
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import gearoma
from gearoma import distributed, io

LOCAL, CLUSTER = "local pool, 2 threads", "LocalCluster, 2 workers × 1 thread"
NAME = "Dask: 8 run-ups and 8 analyses, LocalCluster (2 workers × 1 thread) vs the local pool (2 threads)"

RUN = dict(rpm=(0.0, 1000.0), duration=10.0, outputs=["T.ring.tangential", "R.ring.tangential"], progress=False)
LOADS = (200.0, 300.0, 400.0, 500.0, 600.0, 700.0, 800.0, 250.0)
ANALYSIS = dict(band=(100.0, 1100.0), progress=False)


def _noop(x):
    return x


def _warm(path: str | None = None) -> int:
    """On every worker (``client.run``), before the timing, as a long-lived cluster's workers are warm: gearoma
    imported, the pool a task uses started (``distributed._run_task``), one short run-up and, given a file, its
    analysis done (the readers imported, first-call tables built). Returns the process id."""
    if path is None:
        distributed._run_task(lambda b: gearoma.simulate_runup(b, **{**RUN, "duration": 0.5}), gearoma.Bench.paper(400))
    else:
        distributed._run_task(lambda p: gearoma.analyze(io.read_recording(p), band=ANALYSIS["band"]), path)
    return os.getpid()


def _peak_rss_mb() -> float:
    """Peak resident memory of this process since it started, MB (on a worker: the worker's)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _rss_mb() -> float:
    """Resident memory of this process now, MB."""
    import psutil

    return psutil.Process().memory_info().rss / 2**20


def _load() -> str:
    return ", ".join(f"{v:.2f}" for v in os.getloadavg())


def _side_by_side(h, case: str, local, cluster, repeat: int = 3) -> float:
    """Median wall times of `local` and `cluster`, rounds interleaved (the machine's load drifts); rows and the
    efficiency T_local/T_cluster into `h`; returns the cluster's median, s."""
    from harness import Row

    times: dict[str, list[float]] = {LOCAL: [], CLUSTER: []}
    for _ in range(repeat):
        for impl, fn in ((LOCAL, local), (CLUSTER, cluster)):
            t0 = time.perf_counter()
            fn()
            times[impl].append(time.perf_counter() - t0)
    med = {impl: statistics.median(v) for impl, v in times.items()}
    h.rows.append(Row(case, LOCAL, med[LOCAL], repeat))
    h.rows.append(Row(case, CLUSTER, med[CLUSTER], repeat, baseline=LOCAL))
    h.note(f"{case}: efficiency T_local/T_cluster = {med[LOCAL] / med[CLUSTER]:.2f} (goal ≥ 0.85)")
    return med[CLUSTER]


def run(h) -> None:
    import cloudpickle
    from distributed import Client, LocalCluster

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers need not find this file

    h.note(f"load average (1, 5, 15 min) at the start: {_load()}; the machine is shared with other jobs")
    tmp = Path(tempfile.mkdtemp(prefix="gearoma_bench_dask_"))
    with (
        LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) as cluster,
        Client(cluster) as client,
    ):
        benches = [gearoma.Bench.paper(load) for load in LOADS]
        gearoma.set_num_threads(2)
        try:
            # Warm-up: here and on every worker (client.run reaches each one, unlike two tasks, which the scheduler
            # may give to one worker), so that neither side's first-call costs fall in the timing.
            gearoma.simulate_many(benches[:2], **{**RUN, "duration": 0.5})
            client.run(_warm)
            t_cluster = _side_by_side(
                h,
                "8 run-ups (10 s at 40 kHz)",
                lambda: gearoma.simulate_many(benches, **RUN),
                lambda: gearoma.simulate_many(benches, client=client, **RUN),
            )
            runs = gearoma.simulate_many(benches[:4], **RUN)
            paths = [str(io.write_npz(r.to_recording(), tmp / f"load{i}.npz")) for i, r in enumerate(runs)]
            eight = paths * 2
            gearoma.analyze(io.read_recording(paths[0]), band=ANALYSIS["band"])  # the same first call here
            client.run(_warm, paths[0])
            a_cluster = _side_by_side(
                h,
                "8 analyses of NPZ files (10 s run-ups), results written under out_dir",
                lambda: gearoma.analyze_many(eight, out_dir=tmp / "local", **ANALYSIS),
                lambda: gearoma.analyze_many(eight, client=client, out_dir=tmp / "cluster", **ANALYSIS),
            )
            _side_by_side(
                h,
                "8 analyses of NPZ files (10 s run-ups), every Analysis returned in memory",
                lambda: gearoma.analyze_many(eight, **ANALYSIS),
                lambda: gearoma.analyze_many(eight, client=client, **ANALYSIS),
            )
        finally:
            gearoma.set_num_threads(0)

        n = 200
        t0 = time.perf_counter()
        distributed.map_tasks(_noop, list(range(n)), [str(i) for i in range(n)], client=client, desc="", progress=False)
        per_task = (time.perf_counter() - t0) / n
        h.note(
            f"scheduler overhead: {1e3 * per_task:.2f} ms per task ({n} empty tasks through map_tasks, 2 workers; "
            f"a run-up task took {t_cluster / len(benches) * 2:.2f} s of worker time here, an analysis "
            f"{a_cluster / 8 * 2:.3f} s)"
        )

        fifty = []
        for i in range(50):
            dst = tmp / f"file{i:02d}.npz"
            shutil.copy(paths[i % len(paths)], dst)
            fifty.append(str(dst))
        size_mb = os.path.getsize(fifty[0]) / 2**20
        client.restart()  # fresh workers: their peak RSS starts with this measurement
        gearoma.analyze_many(fifty[:2], client=client, **ANALYSIS)  # warm-up: imports, first analysis
        warm = client.run(_rss_mb)
        before = client.run(_peak_rss_mb)
        t0 = time.perf_counter()
        batch = gearoma.analyze_many(fifty, client=client, out_dir=tmp / "out", **ANALYSIS)
        elapsed = time.perf_counter() - t0
        after = client.run(_peak_rss_mb)
        grew = max(after[w] - before[w] for w in after)
        work = max(after[w] - warm[w] for w in after)
        h.note(
            f"analyze_many over 50 files of {size_mb:.1f} MB ({50 * size_mb:.0f} MB in all) with out_dir: "
            f"{elapsed:.1f} s, {len(batch.failures)} failed; a worker's peak RSS is {max(after.values()):.0f} MB, "
            f"{work:.0f} MB ({work / size_mb:.1f} files' worth) above its resident memory between tasks (modules "
            f"loaded) and {grew:.1f} MB above its peak after the first two analyses (no growth over the files); "
            f"the client kept {len(batch.entries)} manifest entries"
        )
    shutil.rmtree(tmp, ignore_errors=True)
    h.note(f"load average at the end: {_load()}")


if __name__ == "__main__":
    from harness import Harness

    harness = Harness()
    run(harness)
    print(harness.markdown())
