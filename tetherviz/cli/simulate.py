"""`tetherviz simulate`, `trim` and `size`: one maneuver flown, trimmed or sized."""

from __future__ import annotations

from ..core.files import atomic_write
from ..core.presets import save_preset
from ..core.result import format_summary
from ..design import fly, size_tether, trim_alpha0
from ._common import add_maneuver_arguments, maneuver_from_args, print_json, summary_dict


def cmd_simulate(args):
    result = fly(maneuver_from_args(args))
    if args.csv:
        atomic_write(args.csv, result.to_csv())
    if args.json:
        print_json(summary_dict(result))
    else:
        print(format_summary(result))
        if args.csv:
            print(f"  time history written to {args.csv}")


def cmd_trim(args):
    maneuver = maneuver_from_args(args)
    trimmed = trim_alpha0(maneuver, alpha_min_deg=args.alpha_min)
    if args.output:
        save_preset(trimmed.maneuver, args.output)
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
        return
    print(f"alpha0 = {trimmed.alpha0_deg:.6f} deg  ({trimmed.rule}; {trimmed.evaluations} maneuvers flown)")
    for r in trimmed.roots:
        s = r.result.summary
        mark = "*" if r.alpha0_deg == trimmed.alpha0_deg else " "
        print(
            f" {mark} root alpha0 = {r.alpha0_deg:9.4f} deg: alpha_min {s.alpha_min_deg:7.2f} deg, "
            f"F_max {s.max_tension_N / 1e3:.3f} kN, T_min {s.min_tension_N / 1e3:.3f} kN, {s.outcome}"
        )
    print(format_summary(trimmed.result))


def cmd_size(args):
    sized = size_tether(maneuver_from_args(args))
    if args.output:
        save_preset(sized.maneuver, args.output)
    if args.json:
        data = summary_dict(sized.result)
        data.update(iterations=sized.iterations, converged=sized.converged, diameters_m=sized.diameters_m)
        print_json(data)
        return
    print(
        f"diameter {sized.diameter_m * 1e3:.4f} mm after {sized.iterations} iterations "
        f"({' -> '.join(f'{d * 1e3:.4f}' for d in sized.diameters_m)} mm)"
    )
    print(format_summary(sized.result))


def register(sub) -> None:
    p = sub.add_parser("simulate", help="fly one maneuver and summarise it")
    add_maneuver_arguments(p)
    p.add_argument("--csv", metavar="FILE", help="write the whole time history as CSV")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("trim", help="find alpha0 so that e_f equals the target eccentricity")
    add_maneuver_arguments(p)
    p.add_argument(
        "--alpha-min", type=float, help="pick the root whose alpha at closest approach is nearest this (deg)"
    )
    p.add_argument("-o", "--output", metavar="OUT.toml", help="write the trimmed maneuver as a preset")
    p.set_defaults(func=cmd_trim)

    p = sub.add_parser("size", help="size the diameter so that F_max equals the breaking load")
    add_maneuver_arguments(p)
    p.add_argument("-o", "--output", metavar="OUT.toml", help="write the sized maneuver as a preset")
    p.set_defaults(func=cmd_size)
