"""Command line: ``python -m gearoma <command>``; ``python -m gearoma --help`` lists the commands."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _demo(args: argparse.Namespace) -> int:
    from .demo import spectrogram_demo

    png = spectrogram_demo(Path(args.out))
    print(f"gearoma demo: spectrogram written to {png}")
    return 0


def _paper(args: argparse.Namespace) -> int:
    from .study import paper_study

    study = paper_study(
        args.loads,
        duration=args.duration,
        fs=args.fs,
        orders=args.orders,
        progress=not args.no_progress,
        calibration=args.calibration,
    )
    md = study.report(Path(args.out))
    print(study.summary())
    print(f"\nreport: {md} (and {md.with_suffix('.html')}); figures in {md.parent / 'figures'}")
    return 0


def _read(path: Path, fs: float | None, tacho: str):
    from . import io

    suffix = path.suffix.lower()
    if suffix in (".uff", ".unv"):
        rec = io.read_uff(path, tacho=tacho)
    elif suffix == ".tdms":
        rec = io.read_tdms(path, tacho=tacho)
    elif suffix == ".csv":
        rec = io.read_csv(path, fs=fs, tacho=tacho)
    elif suffix == ".npz":
        rec = io.read_npz(path)
        if tacho not in rec.names:
            raise ValueError(f"tacho: no channel named {tacho!r} in {path}; channels: {list(rec.names)}")
        from dataclasses import replace

        rec = replace(rec, tacho_channel=tacho)
    else:
        raise ValueError(f"FILE: {path}: unknown format {suffix!r}; expected .uff/.unv, .tdms, .csv or .npz")
    from .recording import Recording

    if not isinstance(rec, Recording):
        raise ValueError(f"FILE: {path} holds FRFs, not time records; analyze needs a run-up recording")
    return rec


def _analyze(args: argparse.Namespace) -> int:
    from .analysis import analyze

    rec = _read(Path(args.file), args.fs, args.tacho)
    result = analyze(
        rec,
        channels=args.channel,
        orders=args.order or None,
        ppr=args.ppr,
        band=tuple(args.band) if args.band else None,
        max_model_order=args.max_model_order,
    )
    md = result.report(Path(args.out))
    print(result.summary())
    print(f"\nreport: {md} (and {md.with_suffix('.html')}); modes in {md.parent / 'modes.csv'}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m gearoma`` and the ``gearoma`` script; returns the exit status."""
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="python -m gearoma", description="gearoma: order-based modal analysis of planetary gearboxes"
    )
    parser.add_argument("--version", action="version", version=f"gearoma {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="command")
    demo = sub.add_parser("demo", help="short spectrogram demo of a synthetic run-up; writes a PNG")
    demo.add_argument("--out", default="results/demo", help="output directory (default: results/demo)")
    demo.set_defaults(func=_demo)
    paper = sub.add_parser(
        "paper",
        help="the seed paper's study: run-ups at several loads, order tracking, OBMA, "
        "comparison with the model; writes a report",
    )
    paper.add_argument("--out", default="results/paper", help="output directory (default: results/paper)")
    paper.add_argument(
        "--loads",
        type=float,
        nargs="+",
        default=[200.0, 400.0, 600.0, 800.0],
        help="loads, N·m (default: 200 400 600 800)",
    )
    paper.add_argument("--duration", type=float, default=10.0, help="run-up length 0 → 1000 rpm, s (default 10)")
    paper.add_argument("--fs", type=float, default=40_000.0, help="integration rate, Hz (default 40000)")
    paper.add_argument(
        "--orders",
        type=float,
        nargs="*",
        default=None,
        help="orders to analyse besides those found in the order map (e.g. 64.4)",
    )
    paper.add_argument(
        "--calibration",
        default=None,
        help="run on a calibrated bench: 'table5' (the package's fit to the seed's Table 5) or a calibration JSON",
    )
    paper.add_argument("--no-progress", action="store_true", help="no progress bars")
    paper.set_defaults(func=_paper)
    an = sub.add_parser(
        "analyze",
        help="the same chain on a recording (UFF 58, TDMS, CSV, NPZ): spectrogram, order "
        "map, order functions, OBMA; writes a report",
    )
    an.add_argument("file", metavar="FILE", help="recording: .uff/.unv (dataset 58), .tdms, .csv or .npz")
    an.add_argument("--tacho", required=True, help="name of the tachometer channel")
    an.add_argument("--channel", action="append", help="response channel to analyse (repeat; default: all others)")
    an.add_argument("--order", type=float, action="append", help="order to analyse (repeat; default: the strongest)")
    an.add_argument("--ppr", type=int, default=1, help="tacho pulses per revolution (default 1)")
    an.add_argument("--fs", type=float, default=None, help="sampling rate, Hz (CSV files without a time column)")
    an.add_argument("--band", type=float, nargs=2, metavar=("LOW", "HIGH"), help="OBMA band, Hz")
    an.add_argument("--max-model-order", type=int, default=32, help="highest pLSCF model order (default 32)")
    an.add_argument("--out", required=True, help="output directory")
    an.set_defaults(func=_analyze)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return args.func(args)
    except (ValueError, TypeError, OSError, ImportError) as exc:  # OSError: files (missing, unwritable --out)
        parser.exit(2, f"{parser.prog} {args.command}: error: {exc}\n")


if __name__ == "__main__":
    sys.exit(main())
