"""`tetherviz record PRESET -o OUT.rrd`: fly a maneuver and write it as a rerun recording."""

from __future__ import annotations

import argparse

from ._common import (
    add_maneuver_arguments,
    add_output,
    fly_with_progress,
    maneuver_from_args,
    outcome_status,
    print_result,
)


def cmd_record(args: argparse.Namespace) -> int:
    from ..recording import check_target, write_recording  # rerun loads on first use

    check_target(args.output, force=args.force)  # before the simulation, not after it (main() checks it too)
    result = fly_with_progress("record", maneuver_from_args(args))
    path = write_recording(result, args.output, force=args.force)
    args.kept = f"the recording {path} is complete"  # what a Ctrl-C from here until the process ends says
    size_mb = path.stat().st_size / 1e6
    print_result(
        args,
        result,
        f"recording written to {path} ({size_mb:.1f} MB); replay it with: rerun {path}",
        recording=str(path),
    )
    return outcome_status("record", args, result)


def register(sub) -> None:
    p = sub.add_parser("record", help="fly one maneuver and record it as a rerun .rrd (replay: rerun OUT.rrd)")
    add_maneuver_arguments(p)
    add_output(p, "-o", "--output", metavar="OUT.rrd", required=True, help="recording to write")
    p.set_defaults(func=cmd_record)
