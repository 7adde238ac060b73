"""Tether sizing: the diameter that makes the tether just strong enough (docs/model.md, sizing)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..core.errors import TetherVizError
from ..core.maneuver import simulate
from ..core.params import Maneuver
from ..core.result import ManeuverResult


class SizingError(TetherVizError, RuntimeError):
    """The fixed-point iteration on the diameter did not converge."""


@dataclass
class SizingResult:
    maneuver: Maneuver  # with the converged diameter
    result: ManeuverResult  # the maneuver flown with it
    iterations: int
    converged: bool
    diameters_m: list[float] = field(default_factory=list)

    @property
    def diameter_m(self) -> float:
        return self.maneuver.tether_diameter_m


def sized_diameter(maneuver: Maneuver, max_tension_N: float) -> float:
    """The diameter whose nominal strength carries `max_tension_N` times the safety factor:
    A = k F_max / sigma_u (k = 1 as published)."""
    strength = maneuver.material_data.ultimate_strength_Pa
    return math.sqrt(4.0 * maneuver.safety_factor * max_tension_N / (math.pi * strength))


def peak_tensions(result: ManeuverResult) -> tuple[float, float]:
    """The largest tension before and after the probe's closest approach; F_max is the larger.

    Each is a smooth function of the design, their maximum is not: where the two peaks are equal,
    F_max (and so the sized mass) has a ridge, and the lightest designs lie on it. Read, like every
    peak, from the integrator's samples (`Summary`), so they do not depend on the output step.
    """
    s = result.summary
    return s.max_tension_before_closest_approach_N, s.max_tension_after_closest_approach_N


def size_tether(maneuver: Maneuver, rtol: float = 1e-6, max_iterations: int = 40, simulate_fn=simulate) -> SizingResult:
    """Iterate A = k F_max(A) / sigma_u (k the safety factor) to a fixed point.

    The tether's mass, drag and (flexible model) spring constants change with A, which
    changes F_max; the map is a contraction in every published case (2-4 iterations to 1e-6).

    Parameters
    ----------
    maneuver : Maneuver
        The design; its `tether_diameter_m` is the first guess (`auto_size` is ignored).
    rtol : float
        Converged when the diameter changes by less than this fraction.
    max_iterations : int
    simulate_fn : callable
        ``simulate_fn(maneuver) -> ManeuverResult``; default `simulate`.

    Returns
    -------
    SizingResult
        The maneuver with the sized diameter (m), its flight, the iterations and every diameter tried.

    Raises
    ------
    SizingError
        F_max is not positive and finite, the diameter leaves (0, 0.1] m or grows apart, or
        `max_iterations` pass without convergence.
    SimulationError, SimulationCancelled, ParameterError
        From `simulate_fn`, unchanged.
    """
    current = maneuver.replace(auto_size=False)
    diameters = [current.tether_diameter_m]
    for iteration in range(1, max_iterations + 1):
        result = simulate_fn(current)
        f_max = result.summary.max_tension_N
        if not (f_max > 0 and math.isfinite(f_max)):
            raise SizingError(f"tether_diameter_m: F_max = {f_max} N at iteration {iteration}; cannot size")
        diameter = sized_diameter(current, f_max)
        if not 0 < diameter <= 0.1:
            raise SizingError(
                f"tether_diameter_m: sizing diverged (diameter {diameter * 1e3:.3g} mm at iteration {iteration}, "
                "allowed range (0, 100] mm)"
            )
        diameters.append(diameter)
        change = abs(diameter - current.tether_diameter_m) / diameter
        current = current.replace(tether_diameter_m=diameter)
        if change < rtol:
            return SizingResult(current, simulate_fn(current), iteration, True, diameters)
        if iteration >= 3 and abs(diameters[-1] - diameters[-2]) > abs(diameters[-2] - diameters[-3]) * 1.5:
            raise SizingError(
                f"tether_diameter_m: sizing diverges (diameters {[f'{d * 1e3:.4f}' for d in diameters]} mm)"
            )
    raise SizingError(f"tether_diameter_m: sizing did not converge in {max_iterations} iterations")


def fly(maneuver: Maneuver, **simulate_options) -> ManeuverResult:
    """Fly a maneuver as its preset means it: sized first when `auto_size` is set.

    Parameters
    ----------
    maneuver : Maneuver
    **simulate_options
        Keyword arguments of `simulate` (``on_frames``, ``cancel``, ``tolerance``, ``budget``, ...),
        for the flight that is returned; ``cancel`` also stops the sizing flights, which take the
        defaults otherwise.

    Returns
    -------
    ManeuverResult
        The flight of the maneuver, with the sized diameter when `auto_size` is set.

    Raises
    ------
    SizingError
        `auto_size` is set and the sizing does not converge (see `size_tether`).
    ParameterError, SimulationError, SimulationBudgetError, SimulationCancelled
        As `simulate` raises them.
    """
    if maneuver.auto_size:
        cancel = simulate_options.get("cancel")
        maneuver = size_tether(maneuver, simulate_fn=lambda m: simulate(m, cancel=cancel)).maneuver
    return simulate(maneuver, **simulate_options)
