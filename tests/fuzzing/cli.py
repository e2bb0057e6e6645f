"""Strategy-table entries of the command line, ``python -m gearoma``: bad arguments and bad files exit with status 2
and a one-line message naming the culprit, never a traceback; a valid recording is analysed (status 0, a report).

Most calls run ``gearoma.__main__.main`` in this process (what ``python -m gearoma`` runs, with stdout and stderr
captured); ``cli.subprocess`` runs a few through a real interpreter, the way a user does."""

from __future__ import annotations

import contextlib
import io as _io
import subprocess
import sys

import numpy as np
from hypothesis import strategies as st

from gearoma import io
from gearoma.__main__ import main

from .cases import runs
from .core import Call, Entry
from .files import FORMATS, fresh, workdir

PROG = "python -m gearoma"


class CliError(ValueError):
    """The command failed the way it should: status 2 and one error line (the message is that line)."""


class CliDefect(RuntimeError):
    """The command failed in a way it must not: a traceback, another status, or more than an error line."""


def judge(code, out: str, err: str):
    """What the status and output of one command mean (see the module docstring)."""
    if "Traceback" in err or "Traceback" in out:
        raise CliDefect(
            f"status {code} with a traceback: {err.strip().splitlines()[-1] if err.strip() else out[-200:]}"
        )
    lines = [line for line in err.strip().splitlines() if line]
    if code == 0:
        return out
    if code != 2 or not lines or ": error: " not in lines[-1] or not lines[-1].startswith(PROG):
        raise CliDefect(f"status {code}, stderr {err.strip()[-300:]!r}")
    if any(": error: " in line for line in lines[:-1]) or not all(
        line.startswith(("usage:", " ")) for line in lines[:-1]
    ):
        raise CliDefect(f"more than one error line: {err.strip()[-300:]!r}")
    raise CliError(lines[-1])


def run_in_process(*argv: str):
    out, err = _io.StringIO(), _io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(argv))
        except SystemExit as exc:
            code = exc.code
    return judge(code, out.getvalue(), err.getvalue())


def run_subprocess(*argv: str):
    p = subprocess.run([sys.executable, "-m", "gearoma", *argv], capture_output=True, text=True, timeout=300)
    return judge(p.returncode, p.stdout, p.stderr)


# --- the inputs -----------------------------------------------------------------------------------------------


@st.composite
def recording_file(draw, fmt: str | None = None):
    """A run-up recording with a tacho, written in a random format: (path, channel names, the run). Long enough
    (over 25 revolutions) for the 16-revolution blocks of analyze's order map, which the command line keeps."""
    r = draw(runs(sources=("rpm",), monotonic=True, max_channels=2, durations=(3.0, 4.0), lowest=(600.0, 900.0)))
    fmt = fmt or draw(st.sampled_from(sorted(FORMATS)))
    from .api_data import recording_of

    rec = recording_of(r)
    write, _, suffix = FORMATS[fmt]
    return write(rec, fresh(suffix)), rec.response_channels, r


# (argv suffix, names a message must mention): one bad option or value on an otherwise valid command.
BAD_OPTIONS = [
    (["--ppr", "abc"], ("--ppr",)),
    (["--ppr", "0"], ("--ppr", "ppr")),
    (["--ppr", "-1"], ("--ppr", "ppr")),
    (["--ppr", str(2**64)], ("--ppr", "ppr")),
    (["--max-model-order", "1"], ("--max-model-order", "max_model_order")),
    (["--max-model-order", "x"], ("--max-model-order",)),
    (["--max-model-order", str(2**63)], ("--max-model-order", "max_model_order")),
    (["--band", "500", "100"], ("--band", "band")),
    (["--band", "nan", "100"], ("--band", "band")),
    (["--band", "-5", "100"], ("--band", "band")),
    (["--band", "x", "1"], ("--band",)),
    (["--fs", "-1"], ("--fs", "fs")),
    (["--fs", "nan"], ("--fs", "fs")),
    (["--fs", "abc"], ("--fs",)),
    (["--order", "nan"], ("--order", "orders", "order")),
    (["--order", "-3"], ("--order", "orders", "order")),
    (["--order", "1e300"], ("--order", "orders", "order")),
    (["--order", "abc"], ("--order",)),
    (["--channel", "nope"], ("--channel", "channel", "channels")),
    (["--nope"], ("--nope",)),
]


@st.composite
def bad_analyze(draw):
    path, chans, _ = draw(recording_file())
    argv = ["analyze", str(path), "--tacho", "tacho", "--out", str(fresh("_out"))]
    what = draw(st.sampled_from(["option", "tacho", "required", "file"]))
    if what == "option":
        extra, names = draw(st.sampled_from(BAD_OPTIONS))
        return argv + extra, names
    if what == "tacho":
        argv[3] = draw(st.sampled_from(["nope", chans[0] + "x", ""]))
        return argv, ("tacho", "--tacho")
    if what == "required":
        # An NPZ written by gearoma stores which channel is the tacho: there --tacho is optional.
        drop = draw(st.sampled_from(["--out"] if path.suffix == ".npz" else ["--tacho", "--out"]))
        i = argv.index(drop)
        return argv[:i] + argv[i + 2 :], (drop,)
    kind = draw(st.sampled_from(["missing", "suffix", "directory", "random", "frf"]))
    if kind == "missing":
        bad = fresh(path.suffix)
    elif kind == "suffix":
        bad = path.with_suffix(draw(st.sampled_from([".wav", ".txt", ""])))
        bad.write_bytes(path.read_bytes())
    elif kind == "directory":
        bad = workdir()
    elif kind == "random":
        bad = fresh(path.suffix)
        bad.write_bytes(np.random.default_rng(draw(st.integers(0, 2**32 - 1))).bytes(draw(st.integers(0, 3000))))
    else:
        from .cases import modal

        m = draw(modal())
        fr = io.read_uff(io.write_uff(_frf(m), fresh(".uff")))
        bad = io.write_uff(fr, fresh(".uff"))
    argv[1] = str(bad)
    return argv, (str(bad), "FILE")


def _frf(m):
    from gearoma import FrequencyResponse

    n_out, n_ref = m.frf.shape[:2]
    return FrequencyResponse(
        m.freq_hz, m.frf, tuple(f"o{i}" for i in range(n_out)), tuple(f"r{i}" for i in range(n_ref))
    )


@st.composite
def bad_command(draw):
    """A bad subcommand, or paper/demo with a value that fails before any work."""
    choice = draw(st.sampled_from(["command", "paper", "demo"]))
    if choice == "command":
        return [draw(st.sampled_from(["nope", "Analyze", "--nope"]))], ("command", "--nope", "invalid choice")
    if choice == "paper":
        extra, names = draw(
            st.sampled_from(
                [
                    (["--loads", "-5"], ("--loads", "loads")),
                    (["--loads", "nan"], ("--loads", "loads")),
                    (["--duration", "0"], ("--duration", "duration")),
                    (["--fs", "-1"], ("--fs", "fs")),
                    (["--duration", "abc"], ("--duration",)),
                ]
            )
        )
        return ["paper", "--no-progress", "--out", str(fresh("_out")), *extra], names
    target = fresh(".txt")
    target.write_text("a file, not a directory")
    return ["demo", "--out", str(target)], ("--out", str(target))


def cli_calls(strategy, run, label):
    return strategy.map(lambda c: Call(run, tuple(c[0]), {}, tuple(c[1]), label))


@st.composite
def valid_analyze(draw):
    path, chans, r = draw(recording_file())
    argv = ["analyze", str(path), "--tacho", "tacho", "--out", str(fresh("_out")), "--max-model-order", "8"]
    if draw(st.booleans()):
        argv += ["--channel", chans[0]]
    if draw(st.booleans()):
        argv += ["--order", f"{r.orders[0]!r}"]
    if path.suffix == ".csv" and draw(st.booleans()):
        argv += ["--fs", repr(r.fs)]
    return argv


def analyze_report(argv):
    out = run_in_process(*argv)
    assert "report:" in out, out[-300:]
    return out


CLI = (
    Entry(
        "cli",
        analyze_report,
        valid_analyze().map(lambda a: {"argv": a}),
        extra_invalid=(
            cli_calls(bad_analyze(), run_in_process, "cli"),
            cli_calls(bad_command(), run_in_process, "cli"),
        ),
        cost=10.0,
    ),
    Entry(
        "cli.subprocess",
        run_subprocess,
        None,
        extra_invalid=(cli_calls(bad_analyze(), run_subprocess, "python -m gearoma"),),
        cost=20.0,
    ),
)

ENTRIES = {"cli": CLI}
