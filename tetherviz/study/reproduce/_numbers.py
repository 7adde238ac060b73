"""The numbers of one run: read from a `Reproduction` as plain numbers, with every fact the report states.

The report's writers only format: what rises, falls, breaks, goes slack or stays unresolved is decided
here, by functions of plain numbers that fly nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...design.optimize import OptimizationResult
from .._measures import bending, peak_tension_after_closest_approach_s
from ..published import CASES, PUBLISHED_RIGID
from ._compute import (
    FLEXIBLE_OPTIMUM_DESIGN,
    JUPITER_MATCHED,
    JUPITER_UNMATCHED,
    MARS,
    PUBLISHED_DESIGN,
    RIGID_OPTIMUM_DESIGN,
    RODS_COMPARED,
    STUDY_RODS,
    Reproduction,
)
from ._verdicts import MASS_RESOLUTION_PCT

ACTIVE_SLACK_FRACTION = 0.01  # T_min >= 0 counts as the active constraint when T_min is below this fraction of F_max

# --- parts 1 and 2: the rigid optima --------------------------------------------------------------------------------


def rigid_flight_numbers(r: Reproduction) -> dict[str, dict]:
    """Part 1's numbers: each published rigid optimum flown, against its tabulated row."""
    numbers = {}
    for name, flight in r.rigid_flights.items():
        s, p = flight.summary, PUBLISHED_RIGID[name]
        numbers[name] = {
            "f_max_over_breaking": s.max_tension_N / s.breaking_load_N,
            "alpha_min_change_deg": s.alpha_min_deg - p.alpha_min_deg,
            "clearance_over_target_m": s.clearance_m - p.clearance_target_m,
            "delta_v_change": s.delta_v_m_s / (1e3 * p.delta_v_km_s) - 1.0,
            "propellant_change": s.propellant_mass_kg / p.propellant_kg - 1.0,
            "broke": s.outcome == "break",
        }
    return numbers


def calibration_spread(flown: dict[str, dict]) -> float:
    """The largest fraction by which a published optimum's F_max misses its breaking load (part 1's rows)."""
    return max(abs(row["f_max_over_breaking"] - 1.0) for row in flown.values())


def start_spread_pct(*optima: OptimizationResult) -> float:
    """How far apart (per cent of mass) optimisations of one case from different starts ended."""
    masses = [opt.result.summary.tether_mass_kg for opt in optima]
    return 100 * (max(masses) / min(masses) - 1)


def rigid_optimum_numbers(r: Reproduction) -> dict[str, dict]:
    """Part 2's numbers: each rigid optimum found from away from the published one."""
    numbers = {}
    for name, opt in r.rigid_optima.items():
        s, o = opt.result.summary, opt.maneuver
        numbers[name] = {
            "mass_kg": s.tether_mass_kg,
            "alpha_min_deg": s.alpha_min_deg,
            "e_miss": abs(s.e_final - o.target_eccentricity),
            "clearance_over_target_m": s.clearance_m - o.clearance_target_m,
            "t_min_N": s.min_tension_N,
            "f_max_N": s.max_tension_N,
            "breaking_load_N": s.breaking_load_N,
            "start_spread_pct": start_spread_pct(opt, r.rigid_optima_from_published[name]),
        }
    return numbers


def lighter_than_published(optima: dict[str, dict]) -> list[str]:
    """The cases whose rigid optimum (part 2's rows) is lighter than the published one."""
    return [name for name, row in optima.items() if row["mass_kg"] < PUBLISHED_RIGID[name].mass_kg]


def slack_at_closest_approach(optima: dict[str, dict]) -> list[str]:
    """The cases where T_min >= 0 is the active constraint: T_min below `ACTIVE_SLACK_FRACTION` of F_max."""
    return [name for name, row in optima.items() if row["t_min_N"] < ACTIVE_SLACK_FRACTION * row["f_max_N"]]


# --- part 3: the flexible study -------------------------------------------------------------------------------------


def rigid_spin_change(r: Reproduction) -> dict[str, float]:
    """Spin tension after the pass / before it - 1, of each published rigid optimum flown."""
    return {
        name: flight.summary.spin_tension_after_N / flight.summary.spin_tension_before_N - 1.0
        for name, flight in r.rigid_flights.items()
    }


def by_rods(variants: dict[tuple, dict], name: str, key: str) -> tuple[float, ...]:
    """One number of a case's unstretched flights at 3, 10 and 20 rods (`variants`: `flight_row`s by
    (case, rods, spring start))."""
    return tuple(variants[name, rods, "unstretched"][key] for rods in RODS_COMPARED)


def grows_with_rods(variants: dict[tuple, dict], key: str) -> bool:
    """In every case the number rises from 3 to 10 to 20 rods."""
    return all(a < b < c for a, b, c in (by_rods(variants, name, key) for name in CASES))


def falls_with_rods(variants: dict[tuple, dict], key: str) -> bool:
    """In every case the number falls from 3 to 10 to 20 rods."""
    return all(a > b > c for a, b, c in (by_rods(variants, name, key) for name in CASES))


def _shift(row: dict) -> float:
    return row["e_flexible"] - row["e_rigid"]


def sign_follows_spring(variants: dict[tuple, dict]) -> bool:
    """At Mars the e_f shift of the unstretched and the prestretched spring start have opposite signs."""
    return all(
        _shift(variants[name, STUDY_RODS, "unstretched"]) * _shift(variants[name, STUDY_RODS, "prestretched"]) < 0
        for name in MARS
    )


def _spin_change(row: dict) -> float:
    return row["spin_after_N"] / row["spin_before_N"] - 1.0


@dataclass(frozen=True)
class FlexibleStudy:
    """Part 3's numbers and facts: every flexible variant of the published designs, against the rigid flights."""

    variants: dict[tuple[str, int, str], dict]  # flight_row by (case, rods, spring start)
    rigid_spin_change: dict[str, float]  # by case
    flexible_spin_change: dict[str, float]  # by case, 3 rods unstretched
    largest_rigid_spin_change: float
    largest_flexible_spin_change: float
    flexible_spin_larger: bool
    mars_shift: float  # the largest abs(e_f shift) at Mars
    mars_unstretched_escapes: bool  # both Mars cases end with e_f > 1
    sign_follows_spring: bool
    rods_gap_points: float  # F_max change at 3 rods against 20, the largest over the cases
    rods_e_gap: float  # e_f at 3 rods against 20, the largest over the cases
    bending_grows_with_rods: bool
    normals_fall_with_rods: bool
    jupiter_matched_bends_more: bool  # than the unmatched
    jupiter_matched_rises_more: bool

    def study(self, name: str) -> dict:
        """The flight of the study itself: 3 rods, spring unstretched."""
        return self.variants[name, STUDY_RODS, "unstretched"]

    def prestretched(self, name: str) -> dict:
        return self.variants[name, STUDY_RODS, "prestretched"]


def flexible_study_facts(variants: dict[tuple, dict], rigid_spin: dict[str, float]) -> FlexibleStudy:
    """Part 3's facts from plain numbers: `variants` are `flight_row`s by (case, rods, spring start)."""
    study = {name: variants[name, STUDY_RODS, "unstretched"] for name in CASES}
    finest = {name: variants[name, RODS_COMPARED[-1], "unstretched"] for name in CASES}
    flexible_spin = {name: _spin_change(row) for name, row in study.items()}
    largest_rigid, largest_flexible = max(map(abs, rigid_spin.values())), max(map(abs, flexible_spin.values()))
    matched, unmatched = study[JUPITER_MATCHED], study[JUPITER_UNMATCHED]
    return FlexibleStudy(
        variants=variants,
        rigid_spin_change=rigid_spin,
        flexible_spin_change=flexible_spin,
        largest_rigid_spin_change=largest_rigid,
        largest_flexible_spin_change=largest_flexible,
        flexible_spin_larger=largest_flexible > largest_rigid,
        mars_shift=max(abs(_shift(study[name])) for name in MARS),
        mars_unstretched_escapes=all(study[name]["e_flexible"] > 1 for name in MARS),
        sign_follows_spring=sign_follows_spring(variants),
        rods_gap_points=max(abs(finest[n]["f_max_change_pct"] - study[n]["f_max_change_pct"]) for n in CASES),
        rods_e_gap=max(abs(finest[n]["e_flexible"] - study[n]["e_flexible"]) for n in CASES),
        bending_grows_with_rods=grows_with_rods(variants, "bending_during_deg"),
        normals_fall_with_rods=falls_with_rods(variants, "normal_orbiter_N")
        and falls_with_rods(variants, "normal_probe_N"),
        jupiter_matched_bends_more=matched["bending_during_deg"] > unmatched["bending_during_deg"],
        jupiter_matched_rises_more=matched["f_max_change_pct"] > unmatched["f_max_change_pct"],
    )


def flexible_study_numbers(r: Reproduction) -> FlexibleStudy:
    """Part 3's facts of a run."""
    return flexible_study_facts({key: r.flight(*key) for key in r.flexible_flights}, rigid_spin_change(r))


# --- part 4: the flexible optimisation ------------------------------------------------------------------------------


def flexible_optimum_numbers(r: Reproduction) -> dict[str, dict]:
    """Part 4's numbers: each flexible optimum (3 and 10 rods) against the rigid optimum it started from and
    against the flexible flight of the published rigid design (part 3)."""
    numbers = {}
    for name in r.published:
        rigid, flown = r.rigid_optima[name], r.flight(name)
        three, ten = r.flexible_optima[name, 3], r.flexible_optima[name, 10]
        s, rigid_mass = three.result.summary, rigid.result.summary.tether_mass_kg
        numbers[name] = {
            "increase_pct": 100 * (s.tether_mass_kg / rigid_mass - 1),
            "increase_10_rods_pct": 100 * (ten.result.summary.tether_mass_kg / rigid_mass - 1),
            "spin_change_pct": 100 * (three.maneuver.spin_rate_rad_s / rigid.maneuver.spin_rate_rad_s - 1),
            "spin_change_10_rods_pct": 100 * (ten.maneuver.spin_rate_rad_s / rigid.maneuver.spin_rate_rad_s - 1),
            "alpha_min_deg": s.alpha_min_deg,
            "rigid_alpha_min_deg": rigid.result.summary.alpha_min_deg,
            "peak_tension_after_closest_approach_s": peak_tension_after_closest_approach_s(three.result),
            "bending_during_deg": bending(three.result)["during_deg"],
            "normal_orbiter_N": s.max_normal_at_orbiter_N,
            "flown_bending_during_deg": flown["bending_during_deg"],
            "flown_normal_orbiter_N": flown["normal_orbiter_N"],
            "tether_kg": s.tether_mass_kg,
            "propellant_kg": s.propellant_mass_kg,
        }
    return numbers


def rods_gap_points(row: dict) -> float:
    """How many percentage points the mass increase moves from 3 rods to 10."""
    return row["increase_10_rods_pct"] - row["increase_pct"]


def largest_rods_gap(optima: dict[str, dict]) -> str:
    """The case whose mass increase moves most from 3 rods to 10."""
    return max(optima, key=lambda name: abs(rods_gap_points(optima[name])))


def mars_unresolved(optima: dict[str, dict]) -> bool:
    """Both Mars mass increases within the mass resolution: their sign and ordering are not resolved."""
    return all(abs(optima[name]["increase_pct"]) <= MASS_RESOLUTION_PCT for name in MARS)


# --- parts 5 and 6: corridors and design maps -----------------------------------------------------------------------


@dataclass(frozen=True)
class Corridors:
    """Part 5's facts: the optimised designs' corridors, and the published designs without one."""

    optimised: int  # corridors of optimised designs (parts 2 and 4)
    widest_m: float  # of the optimised designs
    broken_below: int  # optimised designs that break just below their lower edge
    escape_above: int  # ... and escape just above their upper edge
    tolerance_m: float  # the coarsest edge tolerance
    none_published: list[str]  # published designs with no corridor at all
    none_broken_throughout: bool  # those break at both ends

    @property
    def no_strength_margin(self) -> bool:
        """Every optimised design breaks below its corridor and escapes above it."""
        return self.optimised > 0 and self.broken_below == self.escape_above == self.optimised


def corridor_numbers(r: Reproduction) -> Corridors:
    optimised = [
        c for (_, design), c in r.corridors.items() if design in (RIGID_OPTIMUM_DESIGN, FLEXIBLE_OPTIMUM_DESIGN)
    ]
    without = {
        name: c for (name, design), c in r.corridors.items() if design == PUBLISHED_DESIGN and c.lower_edge_m is None
    }
    return Corridors(
        optimised=len(optimised),
        widest_m=max((c.width_m for c in optimised), default=0.0),
        broken_below=sum(c.lower_cause == "break" for c in optimised),
        escape_above=sum(c.upper_cause == "escape" for c in optimised),
        tolerance_m=max((c.tolerance_m for c in r.corridors.values()), default=10.0),
        none_published=list(without),
        none_broken_throughout=all(c.lower_cause == c.upper_cause == "break" for c in without.values()),
    )


def design_map_numbers(r: Reproduction) -> dict[str, dict]:
    """Per case: the optimum's mass and the lightest feasible point of its map."""
    out = {}
    for name, found in r.design_maps.items():
        lightest = found.lightest_feasible()
        out[name] = {
            "optimum_kg": r.rigid_optima[name].result.summary.tether_mass_kg,
            "lightest_kg": lightest.mass_kg if lightest is not None else math.inf,
            "feasible": sum(p.feasible for p in found.points),
            "points": len(found.points),
        }
    return out
