"""Judging: every verdict of the report is a stated criterion applied to plain numbers of one run.

The `*_verdicts` functions take the numbers that `_numbers` reads from a `Reproduction` (or numbers built by
hand, as the tests do) and fly nothing.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ...core.result import COMPRESSION_TOLERANCE, in_compression
from ...design.acceptance import CLEARANCE_SLACK_M, ECCENTRICITY_TOLERANCE
from ...design.optimize import maneuver_kind
from ..published import PUBLISHED_FORCE_RISE_PCT, PUBLISHED_RIGID, PUBLISHED_SPIN_MATCHING
from ._compute import JUPITER_MATCHED, JUPITER_UNMATCHED, MARS, MARS_MATCHED, MARS_UNMATCHED

CALIBRATION_TOLERANCE = 0.08  # a published optimum's F_max within this fraction of the breaking load sigma_u A
ALPHA_MIN_TOLERANCE_DEG = 3.0  # alpha_min at closest approach within this of the tabulated one
PROPULSION_TOLERANCE = 0.05  # dV and capture propellant within this fraction of the tabulated ones
MASS_TOLERANCE = 0.10  # a rigid optimum's mass within this fraction of the published one
SPIN_MATCH_TOLERANCE = 0.10  # "about equal": spin tension after the pass within this fraction of before it
SLIGHT_RISE_PCT = 10.0  # "rises slightly": F_max up, by at most this
SLIGHT_SHIFT_ALPHA0_DEG = 5.0  # "shifts slightly": the rigid tether gets the e_f shift from an alpha0 change this small
NO_BENDING_DEG = 1.0  # "no bending": rod-angle spread during the pass below this
VISIBLE_BENDING_DEG = 2.0  # "visible bending": rod-angle spread during the pass at least this
GONE_AFTER_FACTOR = 5.0  # "gone afterwards": spread during the pass at least this many times the spread after it
LARGER_RISE_FACTOR = 3.0  # "larger tension" at Jupiter: F_max rise at least this many times the largest Mars rise
NORMAL_FORCE_FACTOR = 2.0  # "large at the orbiter, much smaller at the probe": orbiter at least this many times probe
OSCILLATIONS_LEFT_DEG = 1.0  # "oscillations left": rod-angle spread after the pass at least this ...
OSCILLATIONS_LEFT_FRACTION = 0.25  # ... and at least this fraction of the spread during it
LARGE_BENDING_DEG = 5.0  # "large bending": rod-angle spread during the pass at least this
E_MISSED = 1e-5  # "e_t missed": e_f off the rigid (trimmed) e_f by at least this, a tenth of e_t's gap to 1
MASS_RESOLUTION_PCT = 0.5  # mass differences below this are not resolved: the optimiser's starts must agree to it
SMALL_INCREASE_PCT = 5.0  # "close to the rigid optimum, small mass increase": within this of the rigid mass
HIGHER_SPIN_PCT = 0.5  # "higher spin": spin up by at least this over the rigid optimum
INCLINED_LIKE_DEG = 1.0  # "alpha_min > 0": alpha_min at least this
AT_CLOSEST_APPROACH_S = 20.0  # "peak tension at closest approach": the peak within this of closest approach
MUCH_REDUCED_FACTOR = 0.5  # "much reduced": at most this fraction of the flexible flight of the rigid design
LIGHTER_FACTOR = 2.0  # "much lighter than the propellant": capture propellant at least this many times the tether
RODS_AGREE_POINTS = 1.0  # 3 rods suffice: mass increase at 3 and 10 rods within this many percentage points


@dataclass(frozen=True)
class Verdict:
    """One statement judged by a stated criterion applied to the numbers of one run."""

    statement: str  # what is judged, in the words of the published study (or of this report, when `published` is off)
    criterion: str  # the test applied to the numbers, thresholds included
    measured: str  # the numbers it was applied to; a case that fails the test is marked "(fails)"
    holds: bool
    published: bool = True

    @property
    def word(self) -> str:
        if self.published:
            return "reproduced" if self.holds else "not reproduced"
        return "holds" if self.holds else "does not hold"


def _per_case(
    statement: str,
    criterion: str,
    values: dict[str, float],
    passes: Callable[[str, float], bool],
    show: Callable[[float], str],
    published: bool = True,
) -> Verdict:
    """A verdict that holds when every case passes; the measured text lists every case."""
    failing = {name for name, value in values.items() if not passes(name, value)}
    measured = ", ".join(f"{name} {show(v)}" + (" (fails)" if name in failing else "") for name, v in values.items())
    return Verdict(statement, criterion, measured, not failing, published)


def _pct(value: float) -> str:
    return f"{value:+.1f} %"


def rigid_flight_verdicts(flown: dict[str, dict]) -> dict[str, Verdict]:
    def column(key: str) -> dict[str, float]:
        return {name: row[key] for name, row in flown.items()}

    return {
        "calibration": _per_case(
            "each optimum is sized to its load (F_max = sigma_u A)",
            f"F_max / (sigma_u A) of the tabulated diameter within {CALIBRATION_TOLERANCE:.0%} of 1",
            column("f_max_over_breaking"),
            lambda name, ratio: abs(ratio - 1.0) <= CALIBRATION_TOLERANCE,
            lambda ratio: f"{ratio:.3f}",
        ),
        "alpha_min": _per_case(
            "alpha_min as tabulated",
            f"alpha_min within {ALPHA_MIN_TOLERANCE_DEG:g} deg of the tabulated value",
            column("alpha_min_change_deg"),
            lambda name, change: abs(change) <= ALPHA_MIN_TOLERANCE_DEG,
            lambda change: f"{change:+.2f} deg",
        ),
        "clearance": _per_case(
            "each optimum meets its clearance target",
            f"clearance at least Delta_h_t - {CLEARANCE_SLACK_M:g} m",
            column("clearance_over_target_m"),
            lambda name, over: over >= -CLEARANCE_SLACK_M,
            lambda over: f"{over:+.0f} m",
        ),
        "delta_v": _per_case(
            "dV of the capture burn as tabulated",
            f"dV within {PROPULSION_TOLERANCE:.0%} of the tabulated value",
            {name: 100 * change for name, change in column("delta_v_change").items()},
            lambda name, change: abs(change) <= 100 * PROPULSION_TOLERANCE,
            _pct,
        ),
        "propellant": _per_case(
            "capture propellant as tabulated",
            f"m_prop within {PROPULSION_TOLERANCE:.0%} of the tabulated value",
            {name: 100 * change for name, change in column("propellant_change").items()},
            lambda name, change: abs(change) <= 100 * PROPULSION_TOLERANCE,
            _pct,
        ),
    }


def rigid_optimum_verdicts(optima: dict[str, dict]) -> dict[str, Verdict]:
    def met(row: dict) -> bool:
        return (
            row["e_miss"] <= ECCENTRICITY_TOLERANCE
            and row["clearance_over_target_m"] >= -CLEARANCE_SLACK_M
            and not in_compression(row["t_min_N"], row["breaking_load_N"])
        )

    constraints = ", ".join(
        f"{name} e miss {row['e_miss']:.0e}, clearance {row['clearance_over_target_m']:+.0f} m, "
        f"T_min {row['t_min_N']:.1f} N" + ("" if met(row) else " (fails)")
        for name, row in optima.items()
    )
    return {
        "kind": _per_case(
            "the published kind of maneuver (Mars inclined, Jupiter vertical dumbbell)",
            "the kind of the optimum (vertical dumbbell when abs(alpha_min) < 20 deg) is the published row's",
            {name: row["alpha_min_deg"] for name, row in optima.items()},
            lambda name, alpha: maneuver_kind(alpha) == maneuver_kind(PUBLISHED_RIGID[name].alpha_min_deg),
            lambda alpha: f"{alpha:.2f} deg ({maneuver_kind(alpha)})",
        ),
        "mass": _per_case(
            "the published minimum mass",
            f"m_t within {MASS_TOLERANCE:.0%} of the published m_t",
            {name: 100 * (row["mass_kg"] / PUBLISHED_RIGID[name].mass_kg - 1) for name, row in optima.items()},
            lambda name, change: abs(change) <= 100 * MASS_TOLERANCE,
            _pct,
        ),
        "constraints": Verdict(
            "the constraints met at the optimum",
            f"abs(e_f - e_t) <= {ECCENTRICITY_TOLERANCE:g}, clearance at least Delta_h_t - {CLEARANCE_SLACK_M:g} m, "
            f"T_min >= -{COMPRESSION_TOLERANCE:g} sigma_u A",
            constraints,
            all(met(row) for row in optima.values()),
        ),
        "starts agree": _per_case(
            "the optimiser's starts end at one minimum",
            f"the optima from the perturbed start and from the published optimum within {MASS_RESOLUTION_PCT:g} % "
            "of mass of each other",
            {name: row["start_spread_pct"] for name, row in optima.items()},
            lambda name, spread: spread <= MASS_RESOLUTION_PCT,
            lambda spread: f"{spread:.2f} %",
            published=False,
        ),
    }


def flexible_flight_verdicts(
    flights: dict[str, dict], rigid_spin_change: dict[str, float], alpha0_equivalent_deg: float
) -> dict[str, Verdict]:
    """Part 3: `flights` are `flight_row`s (3 rods, spring unstretched) by case; `rigid_spin_change` is the
    rigid flight's spin tension after / before - 1; `alpha0_equivalent_deg` the alpha0 change that gives the
    rigid Mars matched tether the flexible one's e_f shift."""
    spin_matching = _per_case(
        f"rigid optima: {PUBLISHED_SPIN_MATCHING}",
        f"spin tension after the pass within {SPIN_MATCH_TOLERANCE:.0%} of before it",
        {name: 100 * change for name, change in rigid_spin_change.items()},
        lambda name, change: abs(change) <= 100 * SPIN_MATCH_TOLERANCE,
        lambda change: f"{change:+.0f} %",
    )
    return (
        {"spin matching": spin_matching}
        | _mars_flight_verdicts(flights, alpha0_equivalent_deg)
        | _jupiter_flight_verdicts(flights)
    )


def _mars_flight_verdicts(flights: dict[str, dict], alpha0_equivalent_deg: float) -> dict[str, Verdict]:
    matched, unmatched = flights[MARS_MATCHED], flights[MARS_UNMATCHED]
    e_shift = matched["e_flexible"] - matched["e_rigid"]
    during, after = unmatched["bending_during_deg"], unmatched["bending_after_deg"]
    return {
        "mars rise": _per_case(
            "Mars: tension rises slightly",
            f"F_max rises, by at most {SLIGHT_RISE_PCT:g} %",
            {name: flights[name]["f_max_change_pct"] for name in MARS},
            lambda name, rise: 0.0 < rise <= SLIGHT_RISE_PCT,
            _pct,
        ),
        "mars shift": Verdict(
            "Mars: e_f shifts slightly",
            f"the rigid tether gets Mars matched's e_f shift from an alpha0 change of at most "
            f"{SLIGHT_SHIFT_ALPHA0_DEG:g} deg",
            f"shift {e_shift:+.1e}, as from {alpha0_equivalent_deg:.2f} deg of alpha0",
            alpha0_equivalent_deg <= SLIGHT_SHIFT_ALPHA0_DEG,
        ),
        "mars matched bending": Verdict(
            "Mars matched: rod angles indistinguishable (no bending)",
            f"rod-angle spread during the pass below {NO_BENDING_DEG:g} deg",
            f"{matched['bending_during_deg']:.2f} deg",
            matched["bending_during_deg"] < NO_BENDING_DEG,
        ),
        "mars unmatched bending": Verdict(
            "Mars unmatched: visible bending during the pass, gone afterwards",
            f"spread during the pass at least {VISIBLE_BENDING_DEG:g} deg and at least {GONE_AFTER_FACTOR:g} x "
            "the spread after it",
            f"{during:.2f} deg during, {after:.2f} deg after",
            during >= VISIBLE_BENDING_DEG and during >= GONE_AFTER_FACTOR * after,
        ),
    }


def _jupiter_flight_verdicts(flights: dict[str, dict]) -> dict[str, Verdict]:
    matched, unmatched = flights[JUPITER_MATCHED], flights[JUPITER_UNMATCHED]
    mars_rise = max(flights[name]["f_max_change_pct"] for name in MARS)
    miss = abs(unmatched["e_flexible"] - unmatched["e_rigid"])
    during, after = matched["bending_during_deg"], matched["bending_after_deg"]
    return {
        "jupiter matched rise": Verdict(
            "Jupiter matched: larger tension",
            f"F_max rise at least {LARGER_RISE_FACTOR:g} x the largest Mars rise",
            f"{matched['f_max_change_pct']:+.1f} % vs Mars {mars_rise:+.1f} %",
            matched["f_max_change_pct"] >= LARGER_RISE_FACTOR * mars_rise,
        ),
        "jupiter matched normal forces": Verdict(
            "Jupiter matched: large normal forces at the orbiter, much smaller at the probe",
            f"largest normal force at the orbiter at least {NORMAL_FORCE_FACTOR:g} x that at the probe",
            f"orbiter {matched['normal_orbiter_N']:.1f} N, probe {matched['normal_probe_N']:.1f} N",
            matched["normal_orbiter_N"] >= NORMAL_FORCE_FACTOR * matched["normal_probe_N"],
        ),
        "jupiter matched oscillations": Verdict(
            "Jupiter matched: small oscillations left after the pass",
            f"rod-angle spread after the pass at least {OSCILLATIONS_LEFT_DEG:g} deg and at least "
            f"{OSCILLATIONS_LEFT_FRACTION:.0%} of the spread during it",
            f"{during:.2f} deg during, {after:.2f} deg after",
            after >= OSCILLATIONS_LEFT_DEG and after >= OSCILLATIONS_LEFT_FRACTION * during,
        ),
        "jupiter unmatched bending": Verdict(
            "Jupiter unmatched: large bending (matched: small bending)",
            f"spread during the pass at least {LARGE_BENDING_DEG:g} deg and larger than Jupiter matched's",
            f"unmatched {unmatched['bending_during_deg']:.2f} deg, matched {during:.2f} deg",
            unmatched["bending_during_deg"] >= LARGE_BENDING_DEG and unmatched["bending_during_deg"] > during,
        ),
        "jupiter unmatched rise": Verdict(
            f"Jupiter unmatched: tether forces up by more than {PUBLISHED_FORCE_RISE_PCT:g} %",
            f"F_max rise above {PUBLISHED_FORCE_RISE_PCT:g} %",
            f"{unmatched['f_max_change_pct']:+.1f} %",
            unmatched["f_max_change_pct"] > PUBLISHED_FORCE_RISE_PCT,
        ),
        "jupiter unmatched e_t": Verdict(
            "Jupiter unmatched: target eccentricity missed",
            f"e_f off the rigid flight's (trimmed to e_t) by at least {E_MISSED:g}",
            f"{unmatched['e_flexible']:.6f} vs {unmatched['e_rigid']:.6f} (off by {miss:.1e})",
            miss >= E_MISSED,
        ),
    }


def flexible_optimum_verdicts(optima: dict[str, dict]) -> dict[str, Verdict]:
    """Part 4: `optima` from `flexible_optimum_numbers`."""
    return _mars_optimum_verdicts(optima) | _jupiter_optimum_verdicts(optima) | _every_optimum_verdicts(optima)


def _mars_optimum_verdicts(optima: dict[str, dict]) -> dict[str, Verdict]:
    matched, unmatched = optima[MARS_MATCHED], optima[MARS_UNMATCHED]
    return {
        "mars increase": _per_case(
            "Mars: close to the rigid optimum, small mass increase",
            f"mass within {SMALL_INCREASE_PCT:g} % of the rigid optimum, still inclined",
            {name: optima[name]["increase_pct"] for name in MARS},
            lambda name, change: (
                abs(change) <= SMALL_INCREASE_PCT and maneuver_kind(optima[name]["alpha_min_deg"]) == "inclined"
            ),
            _pct,
        ),
        "mars ordering": Verdict(
            "Mars: mass increase larger for the unmatched probe than for the matched",
            f"unmatched increase above matched by more than the mass resolution, {MASS_RESOLUTION_PCT:g} %",
            f"unmatched {unmatched['increase_pct']:+.1f} %, matched {matched['increase_pct']:+.1f} %",
            unmatched["increase_pct"] - matched["increase_pct"] > MASS_RESOLUTION_PCT,
        ),
    }


def _jupiter_optimum_verdicts(optima: dict[str, dict]) -> dict[str, Verdict]:
    matched, unmatched = optima[JUPITER_MATCHED], optima[JUPITER_UNMATCHED]
    mars_increase = max(optima[name]["increase_pct"] for name in MARS)
    peak = unmatched["peak_tension_after_closest_approach_s"]
    return {
        "jupiter matched increase": Verdict(
            "Jupiter matched: noticeably larger mass increase",
            f"increase above every Mars increase by more than the mass resolution, {MASS_RESOLUTION_PCT:g} %",
            f"{matched['increase_pct']:+.1f} % vs Mars up to {mars_increase:+.1f} %",
            matched["increase_pct"] - mars_increase > MASS_RESOLUTION_PCT,
        ),
        "jupiter matched spin": Verdict(
            "Jupiter matched: higher spin",
            f"spin above the rigid optimum's by at least {HIGHER_SPIN_PCT:g} % (3 rods)",
            f"{matched['spin_change_pct']:+.1f} %",
            matched["spin_change_pct"] >= HIGHER_SPIN_PCT,
        ),
        "jupiter unmatched alpha_min": Verdict(
            "Jupiter unmatched: turns inclined-like, alpha_min > 0",
            f"alpha_min at least {INCLINED_LIKE_DEG:g} deg",
            f"{unmatched['alpha_min_deg']:.2f} deg (rigid optimum {unmatched['rigid_alpha_min_deg']:.2f} deg)",
            unmatched["alpha_min_deg"] >= INCLINED_LIKE_DEG,
        ),
        "jupiter unmatched peak": Verdict(
            "Jupiter unmatched: peak tension at closest approach",
            f"tension peaks within {AT_CLOSEST_APPROACH_S:g} s of closest approach",
            f"{peak:+.0f} s",
            abs(peak) <= AT_CLOSEST_APPROACH_S,
        ),
        "jupiter unmatched reduced": Verdict(
            "Jupiter unmatched: bending and orbiter normal forces much reduced",
            f"spread during the pass and largest orbiter normal force each at most {MUCH_REDUCED_FACTOR:g} x those "
            "of the published rigid optimum flown flexibly (part 3)",
            f"bending {unmatched['bending_during_deg']:.1f} vs {unmatched['flown_bending_during_deg']:.1f} deg, "
            f"normal force {unmatched['normal_orbiter_N']:.1f} vs {unmatched['flown_normal_orbiter_N']:.1f} N",
            unmatched["bending_during_deg"] <= MUCH_REDUCED_FACTOR * unmatched["flown_bending_during_deg"]
            and unmatched["normal_orbiter_N"] <= MUCH_REDUCED_FACTOR * unmatched["flown_normal_orbiter_N"],
        ),
    }


def _every_optimum_verdicts(optima: dict[str, dict]) -> dict[str, Verdict]:
    return {
        "propellant": _per_case(
            "the tether much lighter than the capture propellant it replaces",
            f"capture propellant at least {LIGHTER_FACTOR:g} x the flexible tether's mass",
            {name: row["propellant_kg"] / row["tether_kg"] for name, row in optima.items()},
            lambda name, ratio: ratio >= LIGHTER_FACTOR,
            lambda ratio: f"{ratio:.1f} x",
        ),
        "rods": _per_case(
            "3 rods suffice for the flexible optimum",
            f"mass increase at 3 and at 10 rods within {RODS_AGREE_POINTS:g} percentage point",
            {name: row["increase_10_rods_pct"] - row["increase_pct"] for name, row in optima.items()},
            lambda name, gap: abs(gap) <= RODS_AGREE_POINTS,
            lambda gap: f"{gap:+.2f} points",
            published=False,
        ),
    }


def design_map_verdicts(maps: dict[str, dict]) -> dict[str, Verdict]:
    return {
        "none lighter": _per_case(
            "the optimiser's answer is the minimum of its problem",
            f"no feasible point of the scan lighter than the optimum by more than {MASS_RESOLUTION_PCT} %",
            {name: 100 * (row["lightest_kg"] / row["optimum_kg"] - 1) for name, row in maps.items()},
            lambda name, pct: pct >= -MASS_RESOLUTION_PCT,
            lambda pct: f"lightest of the scan {pct:+.2f} %",
            published=False,
        )
    }
