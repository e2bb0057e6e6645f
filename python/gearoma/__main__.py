"""Command line: ``python -m gearoma <command>``; ``python -m gearoma --help`` lists the commands."""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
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


def _read(path: Path, fs: float | None, tacho: str | None):
    from . import io

    return io.read_recording(path, fs=fs, tacho=tacho)


def _speed_channel(rec, name: str, unit: str | None):
    """`rec` with channel `name` marked as its speed trace (its unit relabelled to `unit` if given)."""
    if name not in rec.names:
        raise ValueError(f"--rpm-channel: no channel named {name!r}; channels: {list(rec.names)}")
    i = rec.index(name)
    if unit is not None:
        units = list(rec.units)
        units[i] = unit
        rec = replace(rec, units=tuple(units))
    if rec.tacho_channel == name:
        rec = replace(rec, tacho_channel=None)
    return replace(rec, speed_channel=name)


def _analyze(args: argparse.Namespace) -> int:
    from .analysis import analyze

    if args.tacholess is not None and args.rpm_range is None:
        raise ValueError("--rpm-range: a tacholess analysis needs the speed range LOW HIGH, rpm")
    if args.rpm_range is not None and args.tacholess is None:
        raise ValueError("--rpm-range: only used with --tacholess ORDER")
    if args.rpm_unit is not None and args.rpm_channel is None:
        raise ValueError("--rpm-unit: only used with --rpm-channel NAME")
    rec = _read(Path(args.file), args.fs, args.tacho)
    angle: dict = {}
    if args.rpm_channel is not None:
        rec = _speed_channel(rec, args.rpm_channel, args.rpm_unit)
        angle["speed_channel"] = args.rpm_channel
    elif args.tacholess is not None:
        angle.update(tacholess=args.tacholess, rpm_range=tuple(args.rpm_range), sidebands=tuple(args.sideband or ()))
    result = analyze(
        rec,
        channels=args.channel,
        orders=args.order or None,
        ppr=args.ppr,
        band=tuple(args.band) if args.band else None,
        max_model_order=args.max_model_order,
        **angle,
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
    source = an.add_mutually_exclusive_group()
    source.add_argument("--tacho", help="name of the tachometer channel (default: the one the file marks)")
    source.add_argument("--rpm-channel", metavar="NAME", help="take the shaft speed from this channel (rpm or Hz)")
    source.add_argument(
        "--tacholess", type=float, metavar="ORDER", help="no tacho: track this order's ridge (needs --rpm-range)"
    )
    an.add_argument(
        "--rpm-range", type=float, nargs=2, metavar=("LOW", "HIGH"), help="speed range of the --tacholess ridge, rpm"
    )
    an.add_argument(
        "--sideband", type=float, action="append", help="sideband spacing of the --tacholess family, orders (repeat)"
    )
    an.add_argument("--rpm-unit", choices=("rpm", "Hz"), help="unit of --rpm-channel (default: the file's)")
    an.add_argument("--channel", action="append", help="response channel to analyse (repeat; default: all others)")
    an.add_argument(
        "--order", type=float, action="append", help="order to analyse (repeat; default: the strongest detected)"
    )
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
