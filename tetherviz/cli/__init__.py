"""The `tetherviz` command line: simulate, trim, size, optimize, reproduce, record, serve, studies.

Every command takes a PRESET (a path or a name under presets/) and reports bad input as a
one-line error naming the field and the allowed range, with exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .._version import __version__
from ..core.errors import TetherVizError

# One module per command family, each with `register(subparsers)`.
COMMAND_MODULES = ("simulate", "optimize", "record", "serve", "study")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="tetherviz", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"tetherviz {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(f".{name}", __name__).register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        args.func(args)
    except TetherVizError as exc:
        print(f"tetherviz {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except (BrokenPipeError, KeyboardInterrupt):
        return 130
    except OSError as exc:
        print(f"tetherviz {args.command}: error: {exc}", file=sys.stderr)
        return 2
    return 0
