"""The `tetherviz` command line: simulate, trim, size, optimize, reproduce, record, export, serve, studies.

Every command takes a PRESET (a path or a name under presets/) and reports bad input as a
one-line error naming the field and the allowed range, with exit status 2; the files it will
write are checked before any work; Ctrl-C stops it with status 130 (see `_common`).
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import importlib
import os
import signal
import sys
import threading

from .._version import __version__
from ..core.errors import NotFinishedError, TetherVizError
from ..design.optimize import OptimizationInterrupted
from ._common import (
    EXIT_BAD_INPUT,
    EXIT_INTERRUPTED,
    EXIT_NOT_CAPTURED,
    EXIT_NOT_FINISHED,
    EXIT_OK,
    CommandInterrupted,
    check_outputs,
    prepare_fast_start,
)

# One module per command family, each with `register(subparsers)`.
COMMAND_MODULES = ("simulate", "optimize", "record", "export", "serve", "study", "robust", "beyond", "info")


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
        if argv is None:  # the program itself (`tetherviz ...`, `python -m tetherviz.cli`), not a caller in Python
            _exit_now(args.command, code)
        return code
    except (KeyboardInterrupt, OptimizationInterrupted) as exc:  # Ctrl-C: every command stops, saying what it kept
        if isinstance(exc, CommandInterrupted):
            kept = exc.kept
        elif isinstance(exc, OptimizationInterrupted):
            kept = f"{exc}; nothing written"
        else:  # a command that wrote its file says so on args.kept, for a Ctrl-C from then until the exit
            kept = getattr(args, "kept", "stopped; nothing written")
        with _further_interrupts_ignored():
            print(f"tetherviz {args.command}: interrupted: {kept}", file=sys.stderr, flush=True)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_INTERRUPTED
    except NotFinishedError as exc:  # the input was fine; the work could not be finished
        print(f"tetherviz {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_NOT_FINISHED
    except TetherVizError as exc:
        print(f"tetherviz {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        what = f"{exc.filename}: {exc.strerror}" if exc.filename and exc.strerror else str(exc)
        print(f"tetherviz {args.command}: error: {what}", file=sys.stderr)
        return EXIT_BAD_INPUT


def _exit_now(command: str, code: int) -> None:
    """End the process here, once the command is done: Python's own teardown (0.2 s after a recording)
    resets Ctrl-C to die without a word, so a Ctrl-C there would end it silently. Kept out when a thread
    still works (Python would wait for it)."""
    if any(t.is_alive() and not t.daemon for t in threading.enumerate() if t is not threading.main_thread()):
        return

    def interrupted(signum, frame):
        sys.stderr.flush()
        finished = "the command had finished, and what it wrote is complete"
        os.write(2, f"tetherviz {command}: interrupted: while exiting; {finished}\n".encode())  # print is not reentrant
        os._exit(EXIT_INTERRUPTED)

    signal.signal(signal.SIGINT, interrupted)
    atexit._run_exitfuncs()  # what Python runs at exit (rerun's shutdown, logging's flush), while Ctrl-C is ours
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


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
