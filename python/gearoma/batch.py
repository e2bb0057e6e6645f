""":func:`analyze_many`: the analysis chain of :func:`gearoma.analyze` over many recordings or files, here or on a
Dask cluster, in memory or written per file under ``out_dir`` with a JSON manifest (docs/distributed.md)."""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from ._validate import flag, integer, optional, positive
from .analysis import Analysis, AnalysisSettings, analyze, settings_of
from .distributed import TaskFailure, check_client, map_tasks
from .modal import ModalResult
from .recording import Recording

__all__ = ["AnalysisBatch", "analyze_many"]

_FORMAT = "gearoma.analysis_batch/1"
_MANIFEST = "manifest.json"


@dataclass(frozen=True, eq=False)
class AnalysisBatch:
    """The result of :func:`analyze_many`.

    Attributes
    ----------
    inputs : tuple of str
        Each input as it reads: the file path, or ``"recording i"``.
    analyses : tuple of Analysis or None, or None
        In memory (without ``out_dir``): each input's :class:`~gearoma.Analysis`, None where it failed. With
        ``out_dir``: None (the results are on disk, :meth:`modes` reads them).
    failures : tuple of TaskFailure
        The inputs whose analysis raised, each with its index, input and exception.
    entries : tuple of dict
        The manifest's entry per input: ``index``, ``input``, ``status`` ("ok" or "failed"), ``output`` (file name
        under ``out_dir`` or None), ``freq_hz`` (Hz) and ``damping`` (ratios) of the identified modes, ``error``.
    out_dir : Path or None
        Where the per-input results and ``manifest.json`` are.

    Examples
    --------
    Two recordings of a run-up from 600 to 3000 rpm in 8 s: an accelerometer whose order 10 drives a 300 Hz mode with
    5 % damping (the steady response of a single-mode accelerance) and a one-pulse-per-revolution tacho; the second
    has no tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs  # 8 s
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev: 600 → 3000 rpm
    >>> r = 10 * (10 + 5 * t) / 300.0  # order 10's frequency over the mode's
    >>> h = r**2 / (1 - r**2 + 0.1j * r)  # the mode's accelerance, 5 % damping
    >>> x = np.real(h * np.exp(20j * np.pi * theta))  # its response to order 10, m/s²
    >>> tacho = 5 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)  # V, 1 pulse/rev
    >>> data, names, units = np.vstack([x, tacho]), ["acc", "tacho"], ["m/s^2", "V"]
    >>> rec = gearoma.Recording(data, fs, names, units, tacho_channel="tacho")
    >>> no_tacho = gearoma.Recording(x, fs, ["acc"], ["m/s^2"])
    >>> batch = gearoma.analyze_many([rec, no_tacho], orders=[10.0], max_model_order=16, progress=False)
    >>> batch
    AnalysisBatch(2 inputs, 1 failed)
    >>> [e["status"] for e in batch.entries], batch.modes(0).freq_hz.round(0).tolist()
    (['ok', 'failed'], [300.0])

    Written under a folder, the batch reads back from its manifest:

    >>> on_disk = gearoma.analyze_many([rec], orders=[10.0], max_model_order=16, out_dir="batch", progress=False)
    >>> on_disk.manifest.name, gearoma.AnalysisBatch.load("batch").modes(0).freq_hz.round(0).tolist()
    ('manifest.json', [300.0])
    """

    inputs: tuple[str, ...]
    analyses: tuple[Analysis | None, ...] | None
    failures: tuple[TaskFailure, ...]
    entries: tuple[dict, ...]
    out_dir: Path | None = None

    def __len__(self) -> int:
        return len(self.inputs)

    @property
    def manifest(self) -> Path | None:
        """Path of ``manifest.json`` (None without ``out_dir``)."""
        return None if self.out_dir is None else self.out_dir / _MANIFEST

    def modes(self, i: int) -> ModalResult:
        """The modes identified in input `i` (from memory, or read from its file under ``out_dir``); ValueError
        naming the input if its analysis failed."""
        entry = self.entries[integer(i, "i", minimum=-len(self), maximum=len(self) - 1)]
        if entry["status"] != "ok":
            raise ValueError(f"i: the analysis of {entry['input']} failed: {entry['error']}")
        if self.analyses is not None:
            analysis = self.analyses[i]
            assert analysis is not None
            return analysis.modes
        assert self.out_dir is not None
        with np.load(self.out_dir / entry["output"]) as z:
            return ModalResult(**{f.name: z[f.name] for f in fields(ModalResult) if f.name in z.files})

    @classmethod
    def load(cls, out_dir) -> AnalysisBatch:
        """The batch written under `out_dir` (its manifest), without the analyses in memory."""
        if not isinstance(out_dir, (str, os.PathLike)):
            raise TypeError(f"out_dir: expected a directory path, got {type(out_dir).__name__}")
        out = Path(out_dir)
        with open(out / _MANIFEST) as fh:
            try:
                doc = json.load(fh)
            except (UnicodeDecodeError, json.JSONDecodeError) as exc:
                raise ValueError(f"out_dir: {out / _MANIFEST} is not valid JSON ({exc})") from None
        if not isinstance(doc, dict) or doc.get("format") != _FORMAT or not isinstance(doc.get("entries"), list):
            raise ValueError(f"out_dir: {out / _MANIFEST} is not a gearoma analysis batch manifest")
        entries = tuple(doc["entries"])
        failures = tuple(
            TaskFailure(e["index"], e["input"], RuntimeError(e["error"])) for e in entries if e["status"] != "ok"
        )
        return cls(tuple(e["input"] for e in entries), None, failures, entries, out)

    def plot(self, ax=None):
        """Frequencies of the identified modes (Hz) per input, coloured by damping ratio (%); failed inputs
        marked at the bottom; returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
        ok = [e for e in self.entries if e["status"] == "ok"]
        x = [e["index"] for e in ok for _ in e["freq_hz"]]
        f = [v for e in ok for v in e["freq_hz"]]
        z = [100 * v for e in ok for v in e["damping"]]
        points = ax.scatter(x, f, c=z, s=14, cmap="viridis")
        if z:
            ax.figure.colorbar(points, ax=ax, label="damping [%]")
        if self.failures:
            ax.plot([fl.index for fl in self.failures], np.zeros(len(self.failures)), "rx", label="failed")
            ax.legend(loc="upper right", fontsize="small")
        ax.set_xlabel("input")
        ax.set_ylabel("frequency [Hz]")
        ax.set_title(f"{len(ok)} of {len(self)} inputs analysed", fontsize=9)
        return ax

    def __repr__(self) -> str:
        where = f", written under {self.out_dir}" if self.out_dir is not None else ""
        return f"AnalysisBatch({len(self)} inputs, {len(self.failures)} failed{where})"


def _entry(index: int, label: str, analysis: Analysis | None, output: str | None, error: str | None) -> dict:
    modes = None if analysis is None else analysis.modes
    return {
        "index": index,
        "input": label,
        "status": "ok" if error is None else "failed",
        "output": output,
        "freq_hz": [] if modes is None else [float(v) for v in modes.freq_hz],
        "damping": [] if modes is None else [float(v) for v in modes.damping],
        "error": error,
    }


def _write(out_dir: Path, name: str, analysis: Analysis) -> None:
    """The modes and the analysed orders of one input as ``name`` (.npz) under `out_dir`, atomically."""
    from .io._files import atomic

    orders = np.array([p.order for p in analysis.orders])
    with atomic(out_dir / name) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, orders=orders, **{f.name: getattr(analysis.modes, f.name) for f in fields(ModalResult)})


def _analyze_task(spec) -> Analysis | dict:
    """One input of :func:`analyze_many`: read (on the worker, from its path) and analyse it; with ``out_dir``
    write its modes there and return only the manifest entry, so nothing big stays in memory."""
    index, label, source, settings, read_options, out_dir = spec
    if isinstance(source, Recording):
        recording = source
    else:
        from .io import read_recording

        recording = read_recording(source, **read_options)
    analysis = analyze(recording, settings)
    if out_dir is None:
        return analysis
    name = f"{index:05d}_{'recording' if isinstance(source, Recording) else Path(source).stem}.npz"
    _write(Path(out_dir), name, analysis)
    return _entry(index, label, analysis, name, None)


def analyze_many(
    recordings_or_paths: Sequence,
    settings: AnalysisSettings | None = None,
    *,
    fs: float | None = None,
    tacho: str | None = None,
    client=None,
    out_dir=None,
    progress: bool = True,
    **options,
) -> AnalysisBatch:
    """:func:`gearoma.analyze` on many recordings or files, here or on a Dask cluster; each input is one task.

    Parameters
    ----------
    recordings_or_paths : sequence of Recording, str or Path
        Recordings, or files that :func:`gearoma.io.read_recording` reads (UFF 58, TDMS, CSV, NPZ). A path is read
        where its task runs (on a cluster: by the worker, so it must be visible there); a recording travels whole.
    settings : AnalysisSettings, optional
        The settings of every analysis; `options` override its fields as in :func:`gearoma.analyze`.
    fs : float, optional
        Sampling rate, Hz, of CSV files without a time column.
    tacho : str, optional
        Name of the tacho channel in the files (default: the file's own mark).
    client : dask.distributed.Client, optional
        Run on the cluster (the ``gearoma[dask]`` extra); the analyses are the same bit for bit as here.
    out_dir : str or Path, optional
        Write each input's modes and analysed orders as ``<index>_<stem>.npz`` and ``manifest.json`` there, and keep
        no analysis in memory (a worker holds one input at a time per thread); without it the analyses come back.
    progress : bool
        A progress bar over the inputs.

    Returns
    -------
    AnalysisBatch
        Every input's result or failure: a failed input (unreadable file, no tacho, no order to analyse...) does not
        stop the others; ``failures`` names it with its exception, and the manifest records it.

    Examples
    --------
    A recording of a run-up from 600 to 3000 rpm in 8 s, written to a file: an accelerometer whose order 10 drives a
    300 Hz mode with 5 % damping (the steady response of a single-mode accelerance) and a one-pulse-per-revolution
    tacho; and the same signal without its tacho:

    >>> import numpy as np
    >>> import gearoma
    >>> fs = 4000.0
    >>> t = np.arange(32000) / fs  # 8 s
    >>> theta = 10 * t + 2.5 * t**2  # shaft angle, rev: 600 → 3000 rpm
    >>> r = 10 * (10 + 5 * t) / 300.0  # order 10's frequency over the mode's
    >>> h = r**2 / (1 - r**2 + 0.1j * r)  # the mode's accelerance, 5 % damping
    >>> x = np.real(h * np.exp(20j * np.pi * theta))  # its response to order 10, m/s²
    >>> tacho = 5 * np.clip(0.5 + 4 * np.sin(2 * np.pi * theta), 0, 1)  # V, 1 pulse/rev
    >>> data, names, units = np.vstack([x, tacho]), ["acc", "tacho"], ["m/s^2", "V"]
    >>> rec = gearoma.Recording(data, fs, names, units, tacho_channel="tacho")
    >>> no_tacho = gearoma.Recording(x, fs, ["acc"], ["m/s^2"])
    >>> path = gearoma.io.write_npz(rec, "run.npz")
    >>> batch = gearoma.analyze_many([path, no_tacho], orders=[10.0], max_model_order=16, progress=False)
    >>> batch.inputs, batch.modes(0).freq_hz.round(0).tolist()
    (('run.npz', 'recording 1'), [300.0])
    >>> print(batch.failures[0])  # doctest: +ELLIPSIS
    recording 1: ValueError: recording: has neither a tacho nor a speed channel; ...
    """
    if isinstance(recordings_or_paths, (str, bytes, os.PathLike)) or not isinstance(recordings_or_paths, Sequence):
        kind = type(recordings_or_paths).__name__
        raise TypeError(f"recordings_or_paths: expected a sequence of recordings or paths, got {kind}")
    if not recordings_or_paths:
        raise ValueError("recordings_or_paths: give at least one recording or path")
    sources: list[Any] = []
    labels: list[str] = []
    for i, item in enumerate(recordings_or_paths):
        if isinstance(item, Recording):
            sources.append(item)
            labels.append(f"recording {i}")
        elif isinstance(item, (str, os.PathLike)):
            sources.append(str(item))
            labels.append(str(item))
        else:
            raise TypeError(f"recordings_or_paths: item {i} is a {type(item).__name__}, not a Recording or a path")
    s = settings_of(settings, options)
    read_options = {"fs": optional(positive, fs, "fs"), "tacho": tacho}
    if tacho is not None and not isinstance(tacho, str):
        raise TypeError(f"tacho: expected a channel name, got {type(tacho).__name__}")
    progress = flag(progress, "progress")
    if out_dir is not None and not isinstance(out_dir, (str, os.PathLike)):
        raise TypeError(f"out_dir: expected a directory path, got {type(out_dir).__name__}")
    out = None if out_dir is None else Path(out_dir)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    specs = [
        (i, label, src, s, read_options, None if out is None else str(out))
        for i, (label, src) in enumerate(zip(labels, sources))
    ]
    if client is None:
        results, failures = _here(specs, labels, progress)
    else:
        check_client(client)
        results, failures = map_tasks(_analyze_task, specs, labels, client=client, desc="analyses", progress=progress)
    failed = {f.index: f for f in failures}
    entries = []
    for i, label in enumerate(labels):
        if i in failed:
            entries.append(_entry(i, label, None, None, f"{type(failed[i].error).__name__}: {failed[i].error}"))
        elif out is None:
            entries.append(_entry(i, label, results[i], None, None))
        else:
            entries.append(results[i])
    batch = AnalysisBatch(
        tuple(labels), None if out is not None else tuple(results), tuple(failures), tuple(entries), out
    )
    if out is not None:
        from .io._files import atomic

        doc = {"format": _FORMAT, "settings": asdict(s), "entries": entries}
        with atomic(out / _MANIFEST) as tmp, open(tmp, "w") as fh:
            json.dump(doc, fh, indent=1, default=str)
    return batch


def _here(specs: list, labels: list[str], progress: bool) -> tuple[list, list[TaskFailure]]:
    """The tasks in this process, one after the other (each analysis uses gearoma's thread pool)."""
    results: list = [None] * len(specs)
    failures = []
    for i, spec in enumerate(tqdm(specs, desc="analyses", disable=not progress, leave=False)):
        try:
            results[i] = _analyze_task(spec)
        except Exception as exc:  # a failed input is reported, the others go on
            failures.append(TaskFailure(i, labels[i], exc))
    return results, failures
