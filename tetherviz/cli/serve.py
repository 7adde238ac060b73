"""`tetherviz serve`: the browser explorer on the command line."""

from __future__ import annotations

import errno
import ipaddress
import socket
from pathlib import Path

from ..core import _compiled
from ..core.errors import ParameterError
from ..core.presets import load_preset
from ..explorer import DEFAULT_LESSON, DEFAULT_PRESET, RUN_BUDGET_S
from ._common import CommandError, say

DEFAULT_PORT = 8080
PORTS_TRIED = 20  # without --port: the first free one of 8080, 8081, ...


def port_free(host: str, port: int) -> bool:
    """Whether a server could listen on `port` now: as the server binds, with SO_REUSEADDR, so the closed
    connections of a server just stopped (TIME-WAIT) do not count as in use; a listening socket does."""
    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind((host, port))
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                return False
            raise CommandError(f"--host: cannot listen on {host}:{port}: {exc.strerror or exc}") from None
    return True


def choose_port(host: str, port: int | None) -> int:
    """The port to serve on: --port as given (an error when it is busy), else the first free one from 8080."""
    if port is not None:
        if not 0 < port < 65536:
            raise ParameterError("--port", f"{port} is outside the allowed range [1, 65535]")
        if not port_free(host, port):
            raise CommandError(f"--port: port {port} is in use (stop what uses it, or give another --port)")
        return port
    for candidate in range(DEFAULT_PORT, DEFAULT_PORT + PORTS_TRIED):
        if port_free(host, candidate):
            if candidate != DEFAULT_PORT:
                say("serve", f"port {DEFAULT_PORT} is in use; using {candidate}")
            return candidate
    raise CommandError(f"ports {DEFAULT_PORT} to {DEFAULT_PORT + PORTS_TRIED - 1} are all in use; give one with --port")


def exposure_warning(host: str, port: int) -> str | None:
    """What to say when the explorer listens beyond this machine (None for loopback)."""
    try:
        loopback = host == "localhost" or ipaddress.ip_address(host).is_loopback
    except ValueError:  # a host name: it may resolve to any interface
        loopback = False
    if loopback:
        return None
    return (
        f"warning: listening on {host}, so anyone who can reach this machine on port {port} can use the "
        "explorer (and its CPU); no password protects it. Use it on a class network, not the open internet."
    )


def check_replay(path: str) -> None:
    """A recording that cannot be replayed fails here, as one line, before the server starts."""
    if not Path(path).is_file():
        raise CommandError(f"--replay: no such recording {path!r}")
    try:
        from ..recording import load_recording
    except ImportError:
        raise CommandError("--replay: recordings unavailable (tetherviz.recording is not installed)") from None
    load_recording(path)  # RecordingError: "... cannot be read as a rerun recording"


def cmd_serve(args) -> None:
    from ..explorer import serve  # viser loads on first use

    lesson = None
    if args.lesson is not None:
        if args.replay is not None or args.preset is not None:
            raise CommandError(
                "--lesson opens the presets of its steps: give --lesson alone, not with --preset or --replay"
            )
        from ..study.lessons import load_lesson

        lesson = load_lesson(args.lesson)  # a bad lesson fails here, as one line naming the step and field
    if args.replay is not None:
        if args.preset is not None:
            raise CommandError("--replay shows the recorded maneuver: give --replay or --preset, not both")
        check_replay(args.replay)
    else:
        load_preset(args.preset or DEFAULT_PRESET)  # a bad name fails here, as one line, before the server starts
    if not 0.1 <= args.budget <= 3600:
        raise ParameterError("--budget", f"{args.budget:g} s is outside the allowed range [0.1, 3600] s")
    port = choose_port(args.host, args.port)
    warning = exposure_warning(args.host, port)
    if warning:
        say("serve", warning)
    if args.replay is None:  # the first maneuver compiles them, if need be, while the server already listens
        _compiled.when_compiling(lambda: say("serve", _compiled.COMPILING))
    serve(
        preset=args.preset or DEFAULT_PRESET,
        host=args.host,
        port=port,
        replay=args.replay,
        shared=args.shared,
        run_budget_s=args.budget,
        lesson=lesson,
    )


def register(sub) -> None:
    p = sub.add_parser("serve", help="start the browser explorer (prints its URL)")
    p.add_argument("--preset", help=f"preset to open (default {DEFAULT_PRESET})")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=int, help=f"port (default: {DEFAULT_PORT}, or the next free one when it is in use)")
    p.add_argument("--replay", metavar="FILE.rrd", help="replay a recording instead of simulating")
    p.add_argument(
        "--lesson",
        nargs="?",
        const=DEFAULT_LESSON,
        metavar="LESSON",
        help=f"open on the Lesson screen, a guided lesson (a name, default {DEFAULT_LESSON}, or a lesson file "
        "FILE.toml); the page switches to the Lab and back",
    )
    p.add_argument(
        "--shared",
        action="store_true",
        help="one maneuver shown to every tab (a projector, a presenter); prints a read-only address for the "
        "audience. Default: each tab has its own maneuver",
    )
    p.add_argument(
        "--budget",
        type=float,
        default=RUN_BUDGET_S,
        metavar="SECONDS",
        help=f"wall time one simulation may take before it is stopped, so no tab holds the machine "
        f"(default {RUN_BUDGET_S:g})",
    )
    # a build of the fast start on the way out would hold Ctrl-C for some 10 s; the other commands make it
    p.set_defaults(func=cmd_serve, prepares_fast_start=False)
