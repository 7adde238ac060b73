"""The `tetherviz` command line: simulate, trim, size, optimize, reproduce, record, export, serve, studies.

Every command takes a PRESET (a path or a name under presets/) and reports bad input as a
one-line error naming the field and the allowed range, with exit status 2; the files it will
write are checked before any work; Ctrl-C stops it with status 130 (see `_common`).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import signal
import sys
import threading

from .._version import __version__
from ..core.errors import TetherVizError
from ..design.optimize import OptimizationInterrupted
from ._common import (
    EXIT_BAD_INPUT,
    EXIT_INTERRUPTED,
    EXIT_NOT_CAPTURED,
    EXIT_OK,
    CommandInterrupted,
    check_outputs,
    prepare_fast_start,
)

# One module per command family, each with `register(subparsers)`.
COMMAND_MODULES = ("simulate", "optimize", "record", "export", "serve", "study", "info")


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
        check_outputs(args)  # before any work: a result is never computed only to be lost
        code = args.func(args) or 0
        flew = code in (EXIT_OK, EXIT_NOT_CAPTURED)  # the command flew what it was asked to
        if flew and getattr(args, "prepares_fast_start", True):  # serve does not: it stops at once on Ctrl-C
            prepare_fast_start(args.command, on_workers=getattr(args, "simulates_on_workers", False))
        return code
    except (KeyboardInterrupt, OptimizationInterrupted) as exc:  # Ctrl-C: every command stops, saying what it kept
        if isinstance(exc, CommandInterrupted):
            kept = exc.kept
        elif isinstance(exc, OptimizationInterrupted):
            kept = f"{exc}; nothing written"
        else:
            kept = "stopped; nothing written"
        with _further_interrupts_ignored():
            print(f"tetherviz {args.command}: interrupted: {kept}", file=sys.stderr, flush=True)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_INTERRUPTED
    except TetherVizError as exc:
        print(f"tetherviz {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        what = f"{exc.filename}: {exc.strerror}" if exc.filename and exc.strerror else str(exc)
        print(f"tetherviz {args.command}: error: {what}", file=sys.stderr)
        return EXIT_BAD_INPUT


@contextlib.contextmanager
def _further_interrupts_ignored():
    """A second Ctrl-C while the first is being reported must not end in a traceback."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
