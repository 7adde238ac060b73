"""Trim: the tether angle at the start, alpha0, that gives the target eccentricity.

e_f(alpha0) is periodic and usually has several roots (inclined and dumbbell maneuvers,
and roots where the tether goes slack). `trim_alpha0` scans a grid of alpha0, refines
every sign change with Brent's method and returns all roots with their maneuvers.

Which root is chosen:
1. when `alpha_min_deg` is requested, the root whose alpha at closest approach is nearest;
2. otherwise the *acceptable* root (`acceptance.acceptable`: captured, no compression, no
   impact, clearance met) with the smallest F_max, i.e. the lightest tether; if none is acceptable, the
   root with the largest minimum tension.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.errors import TetherVizError
from ..core.params import Maneuver, wrap_deg
from ..core.result import ManeuverResult
from .acceptance import acceptable
from .sizing import fly


class TrimError(TetherVizError, RuntimeError):
    """No alpha0 reaches the target eccentricity."""


@dataclass
class TrimRoot:
    alpha0_deg: float
    result: ManeuverResult

    @property
    def acceptable(self) -> bool:
        return acceptable(self.result)


@dataclass
class TrimResult:
    maneuver: Maneuver  # with the chosen alpha0
    result: ManeuverResult
    roots: list[TrimRoot]
    evaluations: int
    rule: str

    @property
    def alpha0_deg(self) -> float:
        return self.maneuver.alpha0_deg


def trim_alpha0(
    maneuver: Maneuver,
    alpha_min_deg: float | None = None,
    grid_points: int = 24,
    xtol_deg: float = 1e-7,
    simulate_fn=fly,
    progress=None,
) -> TrimResult:
    target = maneuver.target_eccentricity
    evaluations = 0
    cache: dict[float, ManeuverResult] = {}

    def fly(alpha0: float) -> ManeuverResult:
        nonlocal evaluations
        key = wrap_deg(alpha0)
        if key not in cache:
            evaluations += 1
            cache[key] = simulate_fn(maneuver.replace(alpha0_deg=key))
        return cache[key]

    from scipy.optimize import brentq  # loads with the first trim, not with the CLI

    def miss(alpha0: float) -> float:
        return fly(alpha0).summary.e_final - target

    grid = np.linspace(-180.0, 180.0, grid_points + 1)[1:]  # (-180, 180]
    values = []
    for i, a in enumerate(grid):
        values.append(miss(float(a)))
        if progress is not None:
            progress(i + 1, grid_points)
    roots: list[TrimRoot] = []
    for i in range(grid_points):
        a0, a1 = float(grid[i]), float(grid[(i + 1) % grid_points]) + (360.0 if i == grid_points - 1 else 0.0)
        v0, v1 = values[i], values[(i + 1) % grid_points]
        if not (math.isfinite(v0) and math.isfinite(v1)) or v0 * v1 > 0:
            continue
        root = brentq(miss, a0, a1, xtol=xtol_deg, rtol=1e-12, maxiter=100)
        roots.append(TrimRoot(wrap_deg(root), fly(root)))
    if not roots:
        closest = grid[int(np.argmin(np.abs(values)))]
        raise TrimError(
            f"alpha0_deg: no tether angle in (-180, 180] reaches e_f = {target}; e_f ranges over "
            f"[{min(values) + target:.6f}, {max(values) + target:.6f}] (closest at alpha0 = {closest:.1f} deg). "
            "Change spin_rate_rad_s, periapsis_radius_m or tether_length_m."
        )
    if alpha_min_deg is not None:
        chosen = min(roots, key=lambda r: abs(wrap_deg(r.result.summary.alpha_min_deg - alpha_min_deg)))
        rule = f"nearest alpha_min to {alpha_min_deg:g} deg"
    else:
        acceptable = [r for r in roots if r.acceptable]
        if acceptable:
            chosen = min(acceptable, key=lambda r: r.result.summary.max_tension_N)
            rule = "acceptable root (no compression, clearance met) with the smallest F_max"
        else:
            chosen = max(roots, key=lambda r: r.result.summary.min_tension_N)
            rule = "no acceptable root: the one with the largest minimum tension"
    return TrimResult(chosen.result.maneuver, chosen.result, roots, evaluations, rule)
