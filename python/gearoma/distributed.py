"""Many independent gearoma tasks on a Dask cluster: run-up sweeps, paper studies, calibration starts and batch
analyses (docs/distributed.md).

:func:`~gearoma.simulate_many`, :func:`~gearoma.paper_study`, :func:`~gearoma.calibrate` and
:func:`~gearoma.analyze_many` take ``client=``, a ``dask.distributed.Client``; with ``None`` they run in this process
on gearoma's thread pool. On a cluster each task carries a small picklable spec (a :class:`~gearoma.Bench` pickles as
its named parameters, a recording as its file path, the run options as given) and returns NumPy results. A task
runs gearoma's core on one thread (``set_num_threads(1)``): the workers' threads are the parallelism. The core's
results do not depend on the thread count and run i always draws its noise from child i of the seed, so a cluster
gives the same results as a local run, bit for bit.

Failures: every task runs to the end whatever the others do. :func:`~gearoma.analyze_many` returns the failures with
its results (``AnalysisBatch.failures``); the other workflows raise :class:`TaskError` after all tasks finished,
listing each failed task's input and carrying the results of the others. Dask is imported only when a client is
given (the ``gearoma[dask]`` extra).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Callable

from tqdm import tqdm

from . import _core

__all__ = ["TaskError", "TaskFailure", "check_client", "map_tasks", "results_or_raise"]


@dataclass(frozen=True)
class TaskFailure:
    """A task that raised.

    Attributes
    ----------
    index : int
        Position of the task's input in the workflow's inputs.
    input : str
        The input as it reads: a file path, ``"bench 2 (load 400 N·m)"``, ``"start 3"``.
    error : BaseException
        The exception the task raised (its own type, re-raised from the worker).

    Examples
    --------
    :func:`gearoma.analyze_many` reports an input it could not analyse as a failure and goes on with the others:

    >>> import numpy as np
    >>> import gearoma
    >>> no_tacho = gearoma.Recording(np.zeros((1, 4000)), 1000.0, ["acc"], ["m/s^2"])
    >>> failure = gearoma.analyze_many([no_tacho], progress=False).failures[0]
    >>> failure.index, failure.input, type(failure.error).__name__
    (0, 'recording 0', 'ValueError')
    """

    index: int
    input: str
    error: BaseException

    def __str__(self) -> str:
        return f"{self.input}: {type(self.error).__name__}: {self.error}"


class TaskError(Exception):
    """Some tasks of a distributed workflow failed; raised after every task finished.

    Attributes
    ----------
    failures : tuple of TaskFailure
        The failed tasks, in input order, each naming its input.
    results : list
        Every task's result in input order, None where it failed.

    Examples
    --------
    What a caller of a distributed workflow (``simulate_many``, ``calibrate`` or ``paper_study`` with a ``client``)
    catches when a task failed: the failures name their inputs, the other results are kept:

    >>> from gearoma import TaskError, TaskFailure
    >>> failure = TaskFailure(1, "bench 1 (load 900 N·m)", ValueError("load: 900 is above 800 N·m"))
    >>> err = TaskError("simulate_many", [failure], ["run 0", None])
    >>> print(err)
    simulate_many: 1 of 2 tasks failed:
      bench 1 (load 900 N·m): ValueError: load: 900 is above 800 N·m
    >>> err.results[0], err.failures[0].index
    ('run 0', 1)
    """

    def __init__(self, what: str, failures: Sequence[TaskFailure], results: list):
        self.failures = tuple(failures)
        self.results = results
        lines = "\n".join(f"  {f}" for f in self.failures)
        super().__init__(f"{what}: {len(self.failures)} of {len(results)} tasks failed:\n{lines}")


def check_client(client) -> None:
    """TypeError unless `client` is a ``dask.distributed.Client``; ImportError if dask is not installed."""
    try:
        from distributed import Client
    except ImportError as exc:  # pragma: no cover - the test extra installs dask
        raise ImportError("client: running on a cluster needs dask: pip install 'gearoma[dask]'") from exc
    if not isinstance(client, Client):
        raise TypeError(f"client: expected a dask.distributed.Client, got {type(client).__name__}")


def _worker_threads() -> int:
    """The number of threads of the Dask worker this runs on (1 outside a worker)."""
    try:
        from distributed import get_worker

        return max(1, int(get_worker().state.nthreads))
    except (ImportError, ValueError, AttributeError):
        return 1


def _run_task(func: Callable[[Any], Any], spec: Any) -> Any:
    """On the worker: the core on a pool of as many threads as the worker has (the worker's threads are the
    parallelism: with one, each task runs the core on one thread; with several, their tasks share the pool), then
    the task. The pool is started by a worker's first task and kept, not restarted per task."""
    n = _worker_threads()
    if _core.get_num_threads() != n:
        _core.set_num_threads(n)
    return func(spec)


def map_tasks(
    func: Callable[[Any], Any],
    specs: Sequence[Any],
    labels: Sequence[str],
    *,
    client,
    desc: str,
    progress: bool,
) -> tuple[list, list[TaskFailure]]:
    """``func(spec)`` for every spec on the client's cluster: (results in input order, None where a task failed;
    the failures in input order). `func` must be a module-level function (workers import it by name); every task
    runs to the end, and each finished task's data is released from the cluster as soon as it is gathered."""
    from distributed import as_completed

    check_client(client)
    futures = client.map(_run_task, [func] * len(specs), list(specs), pure=False)
    where = {f.key: i for i, f in enumerate(futures)}
    results: list = [None] * len(specs)
    failures: list[TaskFailure] = []
    with tqdm(total=len(specs), desc=desc, disable=not progress, leave=False) as bar:
        for fut in as_completed(futures):
            i = where[fut.key]
            if fut.status == "error":
                failures.append(TaskFailure(i, labels[i], fut.exception()))
            else:
                results[i] = fut.result()
            fut.release()
            bar.update(1)
    return results, sorted(failures, key=lambda f: f.index)


def results_or_raise(what: str, results: list, failures: list[TaskFailure]) -> list:
    """`results` if no task failed, else :class:`TaskError` (after all tasks finished)."""
    if failures:
        raise TaskError(what, failures, results)
    return results
