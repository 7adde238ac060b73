"""`tetherviz simulate`, `trim` and `size`: one maneuver flown, trimmed or sized."""

from __future__ import annotations

import sys

from ..core.presets import to_toml
from ..core.result import format_summary
from ..design import size_tether, trim_alpha0
from ._common import (
    STDOUT,
    Heartbeat,
    add_maneuver_arguments,
    add_output,
    fly_with_progress,
    maneuver_from_args,
    outcome_status,
    print_json,
    summary_dict,
    write_output,
)


def cmd_simulate(args):
    result = fly_with_progress("simulate", maneuver_from_args(args))
    if args.csv:
        where = write_output(args.csv, result.to_csv())
    if args.json:
        print_json(summary_dict(result))
    else:
        out = sys.stderr if args.csv == STDOUT else sys.stdout  # stdout carries the CSV then
        print(format_summary(result), file=out)
        if args.csv:
            print(f"  time history written to {where}", file=out)
    return outcome_status("simulate", args, result)


def cmd_trim(args):
    maneuver = maneuver_from_args(args)
    with Heartbeat("trim", f"trimming alpha0 of {maneuver.name}"):
        trimmed = trim_alpha0(maneuver, alpha_min_deg=args.alpha_min)
    if args.output:
        write_output(args.output, to_toml(trimmed.maneuver))
    if args.json:
        data = summary_dict(trimmed.result)
        data.update(
            alpha0_deg=trimmed.alpha0_deg,
            evaluations=trimmed.evaluations,
            rule=trimmed.rule,
            roots=[
                {
                    "alpha0_deg": r.alpha0_deg,
                    "alpha_min_deg": r.result.summary.alpha_min_deg,
                    "outcome": r.result.summary.outcome,
                    "max_tension_N": r.result.summary.max_tension_N,
                    "min_tension_N": r.result.summary.min_tension_N,
                }
                for r in trimmed.roots
            ],
        )
        print_json(data)
        return outcome_status("trim", args, trimmed.result)
    print(f"alpha0 = {trimmed.alpha0_deg:.6f} deg  ({trimmed.rule}; {trimmed.evaluations} maneuvers flown)")
    for r in trimmed.roots:
        s = r.result.summary
        mark = "*" if r.alpha0_deg == trimmed.alpha0_deg else " "
        print(
            f" {mark} root alpha0 = {r.alpha0_deg:9.4f} deg: alpha_min {s.alpha_min_deg:7.2f} deg, "
            f"F_max {s.max_tension_N / 1e3:.3f} kN, T_min {s.min_tension_N / 1e3:.3f} kN, {s.outcome}"
        )
    print(format_summary(trimmed.result))
    _written(args)
    return outcome_status("trim", args, trimmed.result)


def _written(args) -> None:
    if args.output and args.output != STDOUT:
        print(f"  preset written to {args.output}")


def cmd_size(args):
    maneuver = maneuver_from_args(args)
    with Heartbeat("size", f"sizing the tether of {maneuver.name}"):
        sized = size_tether(maneuver)
    if args.output:
        write_output(args.output, to_toml(sized.maneuver))
    if args.json:
        data = summary_dict(sized.result)
        data.update(iterations=sized.iterations, converged=sized.converged, diameters_m=sized.diameters_m)
        print_json(data)
        return outcome_status("size", args, sized.result)
    print(
        f"diameter {sized.diameter_m * 1e3:.4f} mm after {sized.iterations} iterations "
        f"({' -> '.join(f'{d * 1e3:.4f}' for d in sized.diameters_m)} mm)"
    )
    print(format_summary(sized.result))
    _written(args)
    return outcome_status("size", args, sized.result)


def register(sub) -> None:
    p = sub.add_parser("simulate", help="fly one maneuver and summarise it")
    add_maneuver_arguments(p)
    add_output(p, "--csv", metavar="FILE", help="write the whole time history as CSV", stdout=True)
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("trim", help="find alpha0 so that e_f equals the target eccentricity")
    add_maneuver_arguments(p)
    p.add_argument(
        "--alpha-min", type=float, help="pick the root whose alpha at closest approach is nearest this (deg)"
    )
    add_output(p, "-o", "--output", metavar="OUT.toml", help="write the trimmed maneuver as a preset")
    p.set_defaults(func=cmd_trim)

    p = sub.add_parser("size", help="size the diameter so that F_max equals the breaking load")
    add_maneuver_arguments(p)
    add_output(p, "-o", "--output", metavar="OUT.toml", help="write the sized maneuver as a preset")
    p.set_defaults(func=cmd_size)
