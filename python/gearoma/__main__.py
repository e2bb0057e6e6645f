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


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m gearoma`` and the ``gearoma`` script; returns the exit status."""
    from . import __version__

    parser = argparse.ArgumentParser(prog="python -m gearoma", description="gearoma: order-based modal analysis of planetary gearboxes")
    parser.add_argument("--version", action="version", version=f"gearoma {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="command")
    demo = sub.add_parser("demo", help="short spectrogram demo of a synthetic run-up; writes a PNG")
    demo.add_argument("--out", default="results/demo", help="output directory (default: results/demo)")
    demo.set_defaults(func=_demo)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
