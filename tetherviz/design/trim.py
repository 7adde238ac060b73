"""Trim: the tether angle at the start, alpha0, that gives the target eccentricity.

e_f(alpha0) is periodic and usually has several roots (inclined and dumbbell maneuvers,
and roots where the tether goes slack). `trim_alpha0` scans a grid of alpha0, refines
every sign change with Brent's method and returns all roots with their maneuvers.

Which root is chosen:
1. when `alpha_min_deg` is requested, the root whose alpha at closest approach is nearest;
2. otherwise the *acceptable* root (`acceptance.acceptable`: captured, no compression, no
   impact, no overheat, clearance met) with the smallest F_max, i.e. the lightest tether; else (heating
   on) the root acceptable but for its temperature with the smallest F_max; if none is either, the root
   with the largest minimum tension.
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

    @property
    def acceptable_but_for_its_temperature(self) -> bool:
        return acceptable(self.result, thermal=False)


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
    """Every alpha0 in (-180, 180] deg that gives the target eccentricity, and the chosen one.

    Parameters
    ----------
    maneuver : Maneuver
        The maneuver to trim; its own `alpha0_deg` is not used.
    alpha_min_deg : float, optional
        Choose the root whose alpha at closest approach (deg) is nearest this; default: the rule in
        the module docstring (the acceptable root with the smallest F_max).
    grid_points : int
        alpha0 values scanned, evenly over (-180, 180] deg; each sign change of e_f - e_t between
        neighbours is refined to a root.
    xtol_deg : float
        Brent's absolute tolerance on each root (deg).
    simulate_fn : callable
        ``simulate_fn(maneuver) -> ManeuverResult``; default `fly` (sized first when `auto_size` is set).
    progress : callable, optional
        ``progress(done, grid_points)`` after each flight of the scan.

    Returns
    -------
    TrimResult
        The chosen maneuver and its flight, every root, the number of flights and the rule that chose.

    Raises
    ------
    TrimError
        No alpha0 reaches e_t; the message gives the range of e_f over the scan.
    SimulationError, SimulationCancelled, ParameterError, SizingError
        From `simulate_fn`, unchanged.
    """
    flights = _Flights(maneuver, simulate_fn)
    grid = np.linspace(-180.0, 180.0, grid_points + 1)[1:]  # (-180, 180]
    values = []
    for i, a in enumerate(grid):
        values.append(flights.miss(float(a)))
        if progress is not None:
            progress(i + 1, grid_points)
    roots = _roots(flights, grid, values, xtol_deg)
    if not roots:
        target = maneuver.target_eccentricity
        closest = grid[int(np.argmin(np.abs(values)))]
        raise TrimError(
            f"alpha0_deg: no tether angle in (-180, 180] reaches e_f = {target}; e_f ranges over "
            f"[{min(values) + target:.6f}, {max(values) + target:.6f}] (closest at alpha0 = {closest:.1f} deg). "
            "Change spin_rate_rad_s, periapsis_radius_m or tether_length_m."
        )
    chosen, rule = _choose(roots, alpha_min_deg)
    return TrimResult(chosen.result.maneuver, chosen.result, roots, flights.evaluations, rule)


class _Flights:
    """The maneuver flown at each alpha0 asked for, once each (wrapped to (-180, 180] deg)."""

    def __init__(self, maneuver: Maneuver, simulate_fn):
        self.maneuver = maneuver
        self.simulate_fn = simulate_fn
        self.cache: dict[float, ManeuverResult] = {}
        self.evaluations = 0

    def fly(self, alpha0: float) -> ManeuverResult:
        key = wrap_deg(alpha0)
        if key not in self.cache:
            self.evaluations += 1
            self.cache[key] = self.simulate_fn(self.maneuver.replace(alpha0_deg=key))
        return self.cache[key]

    def miss(self, alpha0: float) -> float:
        """e_f - e_t at `alpha0`."""
        return self.fly(alpha0).summary.e_final - self.maneuver.target_eccentricity


def _roots(flights: _Flights, grid: np.ndarray, values: list[float], xtol_deg: float) -> list[TrimRoot]:
    """Every sign change of e_f - e_t between neighbours of the periodic scan, refined by Brent's method."""
    from scipy.optimize import brentq  # loads with the first trim, not with the CLI

    n = len(grid)
    roots: list[TrimRoot] = []
    for i in range(n):
        a0, a1 = float(grid[i]), float(grid[(i + 1) % n]) + (360.0 if i == n - 1 else 0.0)
        v0, v1 = values[i], values[(i + 1) % n]
        if not (math.isfinite(v0) and math.isfinite(v1)) or v0 * v1 > 0:
            continue
        root = brentq(flights.miss, a0, a1, xtol=xtol_deg, rtol=1e-12, maxiter=100)
        roots.append(TrimRoot(wrap_deg(root), flights.fly(root)))
    return roots


def _choose(roots: list[TrimRoot], alpha_min_deg: float | None) -> tuple[TrimRoot, str]:
    """The root the module docstring's rule picks, and the rule in words."""
    if alpha_min_deg is not None:
        chosen = min(roots, key=lambda r: abs(wrap_deg(r.result.summary.alpha_min_deg - alpha_min_deg)))
        return chosen, f"nearest alpha_min to {alpha_min_deg:g} deg"
    acceptable = [r for r in roots if r.acceptable]
    if acceptable:
        chosen = min(acceptable, key=lambda r: r.result.summary.max_tension_N)
        return chosen, "acceptable root (no compression, clearance met) with the smallest F_max"
    hot = [r for r in roots if r.acceptable_but_for_its_temperature]
    if hot:
        chosen = min(hot, key=lambda r: r.result.summary.max_tension_N)
        return chosen, "no acceptable root: the one acceptable but for its temperature with the smallest F_max"
    chosen = max(roots, key=lambda r: r.result.summary.min_tension_N)
    return chosen, "no acceptable root: the one with the largest minimum tension"
