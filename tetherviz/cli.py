"""The `tetherviz` command line: simulate, trim, size, optimize, reproduce, record, serve.

Every command takes a PRESET (a path or a name under presets/) and reports bad input as a
one-line error naming the field and the allowed range, with exit status 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from .params import Maneuver, ParameterError, apply_overrides, atomic_write, load_preset

JSON_KEYS = (
    "outcome", "captured", "e_final", "max_tension_N", "min_tension_N", "breaking_load_N", "clearance_m",
    "alpha_min_deg", "min_probe_altitude_m", "tether_mass_kg", "diameter_m", "delta_v_m_s",
    "propellant_mass_kg", "apoapsis_radius_m", "peak_dynamic_pressure_Pa", "spin_tension_before_N",
    "spin_tension_after_N", "max_normal_at_orbiter_N", "max_normal_at_probe_N", "model", "rods",
    "spring_start", "compute_time_s",
)


class CommandError(Exception):
    """An error to print as one line (no traceback)."""


def _maneuver_from_args(args) -> Maneuver:
    maneuver = load_preset(args.preset)
    overrides = list(getattr(args, "set", None) or [])
    if getattr(args, "rods", None) is not None:
        overrides.append(f"rods={args.rods}")
        if args.rods > 1 and maneuver.spring == "locked" and not any(o.startswith("spring=") for o in overrides):
            overrides.append('spring="unstretched"')  # --rods N > 1 means the flexible model
    return apply_overrides(maneuver, overrides) if overrides else maneuver


def _km(x):
    return f"{x / 1e3:,.2f} km"


def format_summary(result) -> str:
    s = result.summary
    m = result.maneuver
    atm = m.body.atmosphere
    lines = [
        f"{m.name}: {m.planet}, {s.model} model" + (f" ({s.rods} rods, spring {s.spring_start})" if s.model == "flexible" else ""),
        f"  outcome            {s.outcome}" + (f"  ({s.message})" if s.message else ""),
        f"  final eccentricity {s.e_final:.7f}   (target {m.target_eccentricity})"
        + (f", apoapsis {_km(s.apoapsis_radius_m)}" if s.apoapsis_radius_m else ""),
        f"  F_max              {s.max_tension_N / 1e3:.3f} kN   vs breaking load {s.breaking_load_N / 1e3:.3f} kN"
        f"  ({100 * s.max_tension_N / s.breaking_load_N:.1f} %)",
        f"  T_min              {s.min_tension_N / 1e3:.3f} kN" + ("   SLACK: the tether is in compression" if s.min_tension_N < 0 else ""),
        f"  clearance          {_km(s.clearance_m)}   (target {_km(m.clearance_target_m)})",
        f"  alpha_min          {s.alpha_min_deg:.2f} deg at closest approach",
        f"  min probe altitude {_km(s.min_probe_altitude_m)}, peak dynamic pressure {s.peak_dynamic_pressure_Pa:.2f} Pa",
        f"  tether             {m.tether_length_m / 1e3:.2f} km x {m.tether_diameter_m * 1e3:.3f} mm {m.material}: "
        f"{s.tether_mass_kg:.1f} kg   vs propellant {s.propellant_mass_kg:.0f} kg (dV {s.delta_v_m_s / 1e3:.3f} km/s)",
        f"  simulated          {s.duration_s:.1f} s in {s.frames} frames, computed in {1e3 * s.compute_time_s:.0f} ms",
    ]
    if not atm.calibrated:
        lines.append(f"  note: the {m.planet} atmosphere is an illustrative exponential fit, not calibrated")
    return "\n".join(lines)


def summary_dict(result) -> dict:
    data = result.summary.as_dict()
    out = {k: data[k] for k in JSON_KEYS}
    out["name"] = result.maneuver.name
    out["tolerance"] = result.maneuver.tolerance
    return out


def _finite(obj):
    """JSON has no inf/nan: write them as null."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_finite(v) for v in obj]
    return obj


def _print_json(data: dict):
    print(json.dumps(_finite(data), indent=2))


def cmd_simulate(args):
    from .maneuver import simulate

    result = simulate(_maneuver_from_args(args))
    if args.csv:
        atomic_write(args.csv, result.to_csv())
    if args.json:
        _print_json(summary_dict(result))
    else:
        print(format_summary(result))
        if args.csv:
            print(f"  time history written to {args.csv}")


def cmd_trim(args):
    from .trim import trim_alpha0

    maneuver = _maneuver_from_args(args)
    trimmed = trim_alpha0(maneuver, alpha_min_deg=args.alpha_min)
    if args.output:
        from .params import save_preset

        save_preset(trimmed.maneuver, args.output)
    if args.json:
        data = summary_dict(trimmed.result)
        data.update(
            alpha0_deg=trimmed.alpha0_deg,
            evaluations=trimmed.evaluations,
            rule=trimmed.rule,
            roots=[{"alpha0_deg": r.alpha0_deg, "alpha_min_deg": r.result.summary.alpha_min_deg,
                    "outcome": r.result.summary.outcome, "max_tension_N": r.result.summary.max_tension_N,
                    "min_tension_N": r.result.summary.min_tension_N} for r in trimmed.roots],
        )
        _print_json(data)
        return
    print(f"alpha0 = {trimmed.alpha0_deg:.6f} deg  ({trimmed.rule}; {trimmed.evaluations} maneuvers flown)")
    for r in trimmed.roots:
        s = r.result.summary
        mark = "*" if r.alpha0_deg == trimmed.alpha0_deg else " "
        print(f" {mark} root alpha0 = {r.alpha0_deg:9.4f} deg: alpha_min {s.alpha_min_deg:7.2f} deg, "
              f"F_max {s.max_tension_N / 1e3:.3f} kN, T_min {s.min_tension_N / 1e3:.3f} kN, {s.outcome}")
    print(format_summary(trimmed.result))


def cmd_size(args):
    from .sizing import size_tether

    sized = size_tether(_maneuver_from_args(args))
    if args.output:
        from .params import save_preset

        save_preset(sized.maneuver, args.output)
    if args.json:
        data = summary_dict(sized.result)
        data.update(iterations=sized.iterations, converged=sized.converged, diameters_m=sized.diameters_m)
        _print_json(data)
        return
    print(f"diameter {sized.diameter_m * 1e3:.4f} mm after {sized.iterations} iterations "
          f"({' -> '.join(f'{d * 1e3:.4f}' for d in sized.diameters_m)} mm)")
    print(format_summary(sized.result))


def _add_common(p, rods=True):
    p.add_argument("preset", help="preset file or name (see presets/)")
    if rods:
        p.add_argument("--rods", type=int, help="number of rods (> 1 selects the flexible model)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a preset field (repeatable)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="tetherviz", description=__doc__.splitlines()[0])
    from ._version import __version__

    parser.add_argument("--version", action="version", version=f"tetherviz {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("simulate", help="fly one maneuver and summarise it")
    _add_common(p)
    p.add_argument("--csv", metavar="FILE", help="write the whole time history as CSV")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("trim", help="find alpha0 so that e_f equals the target eccentricity")
    _add_common(p)
    p.add_argument("--alpha-min", type=float, help="pick the root whose alpha at closest approach is nearest this (deg)")
    p.add_argument("-o", "--output", metavar="OUT.toml", help="write the trimmed maneuver as a preset")
    p.set_defaults(func=cmd_trim)

    p = sub.add_parser("size", help="size the diameter so that F_max equals the breaking load")
    _add_common(p)
    p.add_argument("-o", "--output", metavar="OUT.toml", help="write the sized maneuver as a preset")
    p.set_defaults(func=cmd_size)

    # Feature commands live beside their feature and register themselves here.
    for register in _feature_registrations():
        register(sub)
    return parser


def _feature_registrations():
    # imported late: these modules import this one for its helpers
    from .explorer.commands import register as register_serve
    from .optimize_cli import register as register_optimize
    from .recording.commands import register as register_record

    return register_record, register_serve, register_optimize


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    from .maneuver import SimulationError
    from .sizing import SizingError
    from .trim import TrimError

    try:
        args.func(args)
    except (ParameterError, SizingError, TrimError, SimulationError, CommandError) as exc:
        print(f"tetherviz {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except (BrokenPipeError, KeyboardInterrupt):
        return 130
    except OSError as exc:
        print(f"tetherviz {args.command}: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
