"""Measures of one flown maneuver that the reproduction report, the teaching presets and the lessons
share: light to import (no study engine, no figures), as `serve --lesson` starts with them."""

from __future__ import annotations

import numpy as np

from ..core.result import ManeuverResult

PASS_FRACTION = 0.01  # "during the pass": dynamic pressure at the probe above 1 % of its peak


def bending(result: ManeuverResult) -> dict:
    """Largest spread of the rod angles (deg) during the pass and after it, and the pass window."""
    h = result.history
    spread = h.rod_angle_spread_deg()
    q = h.dynamic_pressure_at_probe_Pa
    in_pass = np.flatnonzero(q >= PASS_FRACTION * q.max())
    first, last = in_pass[0], in_pass[-1]
    after = spread[last + 1 :]
    return {
        "during_deg": float(spread[first : last + 1].max()),
        "after_deg": float(after.max()) if after.size else 0.0,
        "pass_s": (float(h.time_s[first]), float(h.time_s[last])),
    }


def peak_tension_after_closest_approach_s(result: ManeuverResult) -> float:
    """When the tension peaks anywhere along the tether, in seconds after closest approach (negative: before)."""
    h = result.history
    peak = int(np.argmax(h.tension_profile_N.max(axis=1)))
    return float(h.time_s[peak] - result.summary.time_of_closest_approach_s)
