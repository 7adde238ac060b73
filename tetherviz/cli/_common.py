"""What every command shares: the maneuver arguments, one-line errors, JSON output."""

from __future__ import annotations

import json
import math

from ..core.errors import TetherVizError
from ..core.params import Maneuver, apply_overrides
from ..core.presets import load_preset
from ..design.model import with_rods

JSON_KEYS = (
    "outcome",
    "captured",
    "e_final",
    "max_tension_N",
    "min_tension_N",
    "breaking_load_N",
    "clearance_m",
    "alpha_min_deg",
    "min_probe_altitude_m",
    "tether_mass_kg",
    "diameter_m",
    "delta_v_m_s",
    "propellant_mass_kg",
    "apoapsis_radius_m",
    "peak_dynamic_pressure_Pa",
    "spin_tension_before_N",
    "spin_tension_after_N",
    "max_normal_at_orbiter_N",
    "max_normal_at_probe_N",
    "model",
    "rods",
    "spring_start",
    "compute_time_s",
)


class CommandError(TetherVizError):
    """An error to print as one line (no traceback)."""


def add_maneuver_arguments(parser, rods: bool = True) -> None:
    """PRESET, --rods N, --set KEY=VALUE and --json: the arguments of every command that flies a maneuver."""
    parser.add_argument("preset", help="preset file or name (see presets/)")
    if rods:
        parser.add_argument("--rods", type=int, help="number of rods (> 1 selects the flexible model)")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a preset field (repeatable)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def maneuver_from_args(args) -> Maneuver:
    maneuver = load_preset(args.preset)
    overrides = list(getattr(args, "set", None) or [])
    if overrides:
        maneuver = apply_overrides(maneuver, overrides)
    rods = getattr(args, "rods", None)
    if rods is not None and not any(o.strip().startswith("spring") for o in overrides):
        maneuver = with_rods(maneuver, rods)
    elif rods is not None:
        maneuver = maneuver.replace(rods=rods)
    return maneuver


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


def print_json(data: dict) -> None:
    print(json.dumps(_finite(data), indent=2))
