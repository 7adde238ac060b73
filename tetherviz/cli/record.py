"""`tetherviz record PRESET -o OUT.rrd`: fly a maneuver and write it as a rerun recording."""

from __future__ import annotations

import argparse

from ..core.result import format_summary
from ..design import fly
from ._common import (
    Heartbeat,
    add_maneuver_arguments,
    add_output,
    flying,
    maneuver_from_args,
    outcome_status,
    print_json,
    summary_dict,
)


def cmd_record(args: argparse.Namespace) -> None:
    from ..recording import check_target, write_recording  # rerun loads on first use

    check_target(args.output, force=args.force)  # before the simulation, not after it (main() checks it too)
    maneuver = maneuver_from_args(args)
    with Heartbeat("record", flying(maneuver)):
        result = fly(maneuver)
    path = write_recording(result, args.output, force=args.force)
    if args.json:
        print_json({**summary_dict(result), "recording": str(path)})
    else:
        print(format_summary(result))
        print(f"  recording written to {path} ({path.stat().st_size / 1e6:.1f} MB); replay it with: rerun {path}")
    return outcome_status("record", args, result)


def register(sub) -> None:
    p = sub.add_parser("record", help="fly one maneuver and record it as a rerun .rrd (replay: rerun OUT.rrd)")
    add_maneuver_arguments(p)
    add_output(p, "-o", "--output", metavar="OUT.rrd", required=True, help="recording to write")
    p.set_defaults(func=cmd_record)
