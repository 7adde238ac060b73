"""One acceptance check for a trimmed maneuver, shared by trim and the optimiser.

Strength is not part of it: sizing follows trim, so an unsized tether may still be over its load.
"""

from __future__ import annotations

from ..core.result import ManeuverResult, Summary

CLEARANCE_SLACK_M = 10.0  # a maneuver counts as clear this close below the clearance target
ECCENTRICITY_TOLERANCE = 1e-6  # |e_f - e_t| of a maneuver that counts as trimmed


def overheating_K(summary: Summary) -> float:
    """How far the tether's peak temperature is above its material's service limit (0 unheated or below it)."""
    if summary.peak_tether_temperature_K is None or summary.tether_service_temperature_K is None:
        return 0.0
    return max(0.0, summary.peak_tether_temperature_K - summary.tether_service_temperature_K)


def shortfalls(result: ManeuverResult) -> dict:
    """How far a flown maneuver is from acceptable: clearance and compression shortfalls, e_f miss, impact,
    and (with heating on) the temperature above the service limit."""
    s, m = result.summary, result.maneuver
    return {
        "clearance_m": max(0.0, m.clearance_target_m - s.clearance_m),
        "compression_N": max(0.0, -s.min_tension_N),
        "e_miss": abs(s.e_final - m.target_eccentricity),
        "impact": s.outcome == "surface impact",
        "overheat_K": overheating_K(s),
    }


def acceptable(result: ManeuverResult, trimmed: bool = False, thermal: bool = True) -> bool:
    """Captured, no surface impact, no compression, no overheat (unless not `thermal`), clearance met (within
    the slack); with `trimmed`, also e_f at the target."""
    short = shortfalls(result)
    return (
        result.summary.e_final < 1.0
        and not short["impact"]
        and not result.summary.compressed
        and (not thermal or short["overheat_K"] == 0.0)
        and short["clearance_m"] <= CLEARANCE_SLACK_M
        and (not trimmed or short["e_miss"] <= ECCENTRICITY_TOLERANCE)
    )
