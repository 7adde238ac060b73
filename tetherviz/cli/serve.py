"""`tetherviz serve`: the browser explorer on the command line."""

from __future__ import annotations

from pathlib import Path

from ..core.presets import load_preset
from ..explorer import DEFAULT_PRESET
from ._common import CommandError


def cmd_serve(args) -> None:
    from ..explorer import serve  # viser loads on first use

    if args.replay is not None:
        if not Path(args.replay).is_file():
            raise CommandError(f"--replay: no such recording {args.replay!r}")
        try:
            import tetherviz.recording  # noqa: F401  (recordings are optional in a build)
        except ImportError:
            raise CommandError("--replay: recordings unavailable (tetherviz.recording is not installed)") from None
    else:
        load_preset(args.preset)  # a bad name fails here, as one line, before the server starts
    serve(preset=args.preset, host=args.host, port=args.port, replay=args.replay)


def register(sub) -> None:
    p = sub.add_parser("serve", help="start the browser explorer (prints its URL)")
    p.add_argument("--preset", default=DEFAULT_PRESET, help=f"preset to open (default {DEFAULT_PRESET})")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=int, default=8080, help="port (default 8080)")
    p.add_argument("--replay", metavar="FILE.rrd", help="replay a recording instead of simulating")
    p.set_defaults(func=cmd_serve)
