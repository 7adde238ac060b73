"""`tetherviz export PRESET -o FILE.html`: the explorer's scene of a maneuver as one offline HTML file."""

from __future__ import annotations

import argparse

from ..core.errors import ParameterError
from ._common import (
    add_maneuver_arguments,
    add_output,
    fly_with_progress,
    maneuver_from_args,
    outcome_status,
    print_result,
)

VIEWS = ("follow", "orbit")
MAX_BENDING = 100.0  # the scene caps the drawn factor by geometry anyway


def cmd_export(args: argparse.Namespace) -> int:
    from ..explorer._offline import save_scene_html  # viser loads on first use

    if not 1.0 <= args.bending <= MAX_BENDING:
        raise ParameterError("--bending", f"{args.bending:g} is outside the allowed range [1, {MAX_BENDING:g}]")
    result = fly_with_progress("export", maneuver_from_args(args))
    path = save_scene_html(result, args.output, view=args.view, exaggeration=args.bending)
    args.kept = f"the scene {path} is complete"  # what a Ctrl-C from here until the process ends says
    print_result(
        args, result, f"scene written to {path}: open it in any browser (no Python, no network needed)", scene=path
    )
    return outcome_status("export", args, result)


def register(sub) -> None:
    p = sub.add_parser("export", help="fly one maneuver and save the explorer's scene as one offline HTML file")
    add_maneuver_arguments(p)
    p.add_argument("--view", choices=VIEWS, default="follow", help="follow the tether (default) or the whole orbit")
    p.add_argument("--bending", type=float, default=1.0, metavar="FACTOR", help="bending exaggeration (default 1)")
    add_output(p, "-o", "--output", metavar="FILE.html", required=True, help="HTML file to write")
    p.set_defaults(func=cmd_export)
