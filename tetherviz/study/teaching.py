"""The teaching presets: what each one shows, written as claims that a flight of it checks.

Each teaching preset is a published design made for a lesson (sized with a small strength margin,
trimmed for the model it is flown with, or the rigid design flown flexibly as it is). Its
description is written from its claims by `tools/make_teaching_presets.py`, and
`tests/test_teaching_presets.py` flies each preset and checks every claim, so the description
says only what the model shows. The numbers in a claim's words are its own bounds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.errors import TetherVizError
from ..core.maneuver import simulate
from ..core.params import Maneuver, with_model
from ..core.presets import load_preset
from ..core.result import BREAK_TOLERANCE, ManeuverResult
from ..design.sizing import size_tether
from ..design.trim import trim_alpha0
from ._measures import bending, peak_tension_after_closest_approach_s
from .published import PUBLISHED_RIGID

STRENGTH_MARGIN = 1.01  # sized to carry 1 % more than the peak: more and the Jupiter dumbbell goes slack
DESIGN_ROUNDS = 30  # sizing and trim in turns; each round cuts the diameter change about fivefold
DESIGN_TOLERANCE = 1e-6  # relative change of the diameter at which a design is done (sizing's own)


# The numbers a claim may be about: every flight's, and a flexible flight's bending (`watch_numbers` gives them).
WATCHED = (
    "outcome",
    "alpha_min_deg",
    "eccentricity_miss",
    "peak_tension_over_breaking_load",
    "lowest_tension_over_peak",
    "peak_tension_after_closest_approach_s",
    "lowest_tension_after_closest_approach_s",
    "largest_end_normal_over_peak",
    "largest_bending_deg",
)
WATCHED_BENDING = ("bending_during_deg", "bending_after_deg", "bending_after_over_during", "bending_during_over_after")


def watch_numbers(result: ManeuverResult) -> dict:
    """The numbers the claims are about, from one flight."""
    s, m = result.summary, result.maneuver
    numbers = {
        "outcome": s.outcome,
        "alpha_min_deg": s.alpha_min_deg,
        "eccentricity_miss": abs(s.e_final - m.target_eccentricity),
        "peak_tension_over_breaking_load": s.max_tension_N / s.breaking_load_N,
        "lowest_tension_over_peak": s.min_tension_N / s.max_tension_N,
        "peak_tension_after_closest_approach_s": peak_tension_after_closest_approach_s(result),
        "lowest_tension_after_closest_approach_s": _lowest_tension_after_closest_approach_s(result),
        "largest_end_normal_over_peak": max(s.max_normal_at_orbiter_N, s.max_normal_at_probe_N) / s.max_tension_N,
        "largest_bending_deg": s.max_rod_angle_spread_deg,
    }
    if m.rods > 1:
        bend = bending(result)
        numbers |= {
            "bending_during_deg": bend["during_deg"],
            "bending_after_deg": bend["after_deg"],
            "bending_after_over_during": bend["after_deg"] / bend["during_deg"],
            "bending_during_over_after": bend["during_deg"] / max(bend["after_deg"], 1e-9),
        }
    return numbers


def _lowest_tension_after_closest_approach_s(result: ManeuverResult) -> float:
    """When the tension is lowest anywhere along the tether (after the spring's start-up transient), in seconds
    after closest approach."""
    h, s = result.history, result.summary
    settled = np.flatnonzero(h.time_s >= h.time_s[0] + s.min_tension_ignores_first_s)
    lowest = settled[int(np.argmin(h.tension_profile_N[settled].min(axis=1)))]
    return float(h.time_s[lowest] - s.time_of_closest_approach_s)


@dataclass(frozen=True)
class Claim:
    """One thing to watch: its words (`{low}` and `{high}` in them are the bounds) and the number that shows it."""

    words_template: str
    quantity: str  # a key of `watch_numbers`
    low: float = -math.inf
    high: float = math.inf

    @property
    def words(self) -> str:
        return self.words_template.format(low=self.low, high=self.high)

    def measured(self, numbers: dict) -> float:
        return numbers[self.quantity]

    def holds(self, numbers: dict) -> bool:
        return self.low <= numbers[self.quantity] <= self.high


@dataclass(frozen=True)
class OutcomeClaim:
    """The outcome the preset shows (captured, break, ...), in words."""

    words: str
    outcome: str

    def measured(self, numbers: dict) -> str:
        return numbers["outcome"]

    def holds(self, numbers: dict) -> bool:
        return numbers["outcome"] == self.outcome


@dataclass(frozen=True)
class TeachingPreset:
    """A published design made for one lesson, and what a teacher should point at."""

    name: str
    base: str  # the published preset it is made from
    introduction: str  # what the preset is, in plain words
    claims: tuple[Claim | OutcomeClaim, ...]
    rods: int = 1  # 1: the rigid model; more: the flexible one with that many rods, spring starting unstretched
    redesigned: bool = True  # trimmed and sized for the model it is flown with; else the rigid design, flown as is

    @property
    def title(self) -> str:
        return "Teaching: " + self.name.removeprefix("teach-").replace("-", " ")

    @property
    def description(self) -> str:
        return " ".join([self.introduction, "Watch:", *(claim.words for claim in self.claims)])

    def check(self, result: ManeuverResult) -> dict[str, tuple[object, bool]]:
        """Every claim's words -> (its measured value, whether it holds) for a flight of this preset."""
        numbers = watch_numbers(result)
        return {claim.words: (claim.measured(numbers), claim.holds(numbers)) for claim in self.claims}


def sized_and_trimmed(maneuver: Maneuver) -> Maneuver:
    """Size the tether and trim alpha0 (staying on the same kind of maneuver), in turns until the diameter settles;
    the last step is a trim, so e_f is on target."""
    current, previous_diameter = maneuver, maneuver.tether_diameter_m
    for _ in range(DESIGN_ROUNDS):
        alpha_min = simulate(current).summary.alpha_min_deg
        sized = size_tether(current).maneuver
        current = trim_alpha0(sized, alpha_min_deg=alpha_min).maneuver
        if abs(sized.tether_diameter_m / previous_diameter - 1.0) < DESIGN_TOLERANCE:
            return current
        previous_diameter = sized.tether_diameter_m
    raise TetherVizError(f"{maneuver.name}: sizing and trim did not settle in {DESIGN_ROUNDS} rounds")


def make(preset: TeachingPreset) -> Maneuver:
    """The preset's maneuver: the published design sized with the strength margin for the rigid model, then
    flown with the preset's model (and, when `redesigned`, trimmed and sized again for it)."""
    rigid = sized_and_trimmed(load_preset(preset.base).replace(safety_factor=STRENGTH_MARGIN))
    maneuver = rigid
    if preset.rods > 1:
        maneuver = with_model(rigid, "flexible", preset.rods)  # the spring starts unstretched
        if preset.redesigned:
            maneuver = sized_and_trimmed(maneuver)
    return maneuver.replace(name=preset.title, description=preset.description)


def _probe(case: str) -> str:
    return f"{PUBLISHED_RIGID[case].probe_area_m2:g} m^2"


MARGIN_WORDS = f"sized with a {STRENGTH_MARGIN - 1:.0%} strength margin"
CAPTURES = OutcomeClaim("The tether holds and the orbiter is captured (outcome: captured).", "captured")
BREAKS = OutcomeClaim(
    "The summary says break: this tether, designed for the rigid model, is too thin (the model flies it to the end "
    "and reports the overload).",
    "break",
)
OFF_TARGET = Claim(
    "The orbit ends off target: the final eccentricity misses the target by more than {low:.5f}.",
    "eccentricity_miss",
    5e-5,
)

TEACHING = (
    TeachingPreset(
        "teach-inclined-vs-dumbbell-mars",
        "mars-matched",
        "Inclined maneuver (pair with teach-inclined-vs-dumbbell-jupiter): the published Mars design "
        f"({_probe('mars-matched')} probe), rigid tether, {MARGIN_WORDS}.",
        (
            Claim(
                "In the Rod angles plot, the tether leans between {low:g} and {high:g} deg from the local vertical "
                "at closest approach.",
                "alpha_min_deg",
                40.0,
                60.0,
            ),
            Claim(
                "The tension peaks within {high:g} s of closest approach.",
                "peak_tension_after_closest_approach_s",
                -40.0,
                40.0,
            ),
            Claim(
                "The tension never falls below {low:.0%} of its peak: the spinning tether stays taut.",
                "lowest_tension_over_peak",
                0.25,
            ),
            CAPTURES,
        ),
    ),
    TeachingPreset(
        "teach-inclined-vs-dumbbell-jupiter",
        "jupiter-matched",
        "Vertical dumbbell (pair with teach-inclined-vs-dumbbell-mars): the published Jupiter design "
        f"({_probe('jupiter-matched')} probe), rigid tether, {MARGIN_WORDS}.",
        (
            Claim(
                "In the Rod angles plot, the tether passes within {high:g} deg of the local vertical at closest "
                "approach, hanging straight down into the atmosphere.",
                "alpha_min_deg",
                -5.0,
                5.0,
            ),
            Claim(
                "There the tension almost vanishes, to below {high:.0%} of its peak:",
                "lowest_tension_over_peak",
                0.0,
                0.02,
            ),
            Claim(
                "the lowest tension comes within {high:g} s of closest approach,",
                "lowest_tension_after_closest_approach_s",
                -30.0,
                30.0,
            ),
            Claim(
                "and the peak {low:g} to {high:g} s after it, as the probe climbs out.",
                "peak_tension_after_closest_approach_s",
                30.0,
                120.0,
            ),
            CAPTURES,
        ),
    ),
    TeachingPreset(
        "teach-rigid-vs-flexible-rigid",
        "jupiter-matched",
        "Rigid model (pair with teach-rigid-vs-flexible-flexible): the published Jupiter design "
        f"({_probe('jupiter-matched')} probe), {MARGIN_WORDS}.",
        (
            Claim(
                "The peak tension reaches {low:.0%} to {high:.0%} of the breaking load (the dashed line of the "
                "Tension plot).",
                "peak_tension_over_breaking_load",
                0.97,
                1.0 + BREAK_TOLERANCE,
            ),
            Claim(
                "In the Normal force plot, the forces across the tether at its two ends stay below {high:.0%} of "
                "the peak tension.",
                "largest_end_normal_over_peak",
                0.0,
                0.05,
            ),
            CAPTURES,
        ),
    ),
    TeachingPreset(
        "teach-rigid-vs-flexible-flexible",
        "jupiter-matched",
        "Flexible model (pair with teach-rigid-vs-flexible-rigid): the same tether and maneuver, flown as a chain "
        "of 3 hinged rods.",
        (
            Claim(
                "The peak tension climbs past {low:.0%} of the breaking load.",
                "peak_tension_over_breaking_load",
                1.3,
            ),
            BREAKS,
            Claim(
                "In the Rod angles plot, the rods bend apart by more than {low:g} deg during the pass",
                "bending_during_deg",
                5.0,
            ),
            Claim(
                "and keep swinging after it, still spread by more than {low:.0%} of that.",
                "bending_after_over_during",
                0.25,
            ),
            Claim(
                "The normal forces at the two ends stay below {high:.0%} of the peak tension, as for the rigid tether.",
                "largest_end_normal_over_peak",
                0.0,
                0.05,
            ),
            OFF_TARGET,
        ),
        rods=3,
        redesigned=False,
    ),
    TeachingPreset(
        "teach-jupiter-bending",
        "jupiter-unmatched",
        f"Bending at Jupiter: the published Jupiter design for a {_probe('jupiter-unmatched')} probe, {MARGIN_WORDS} "
        "for the rigid model, flown as a chain of 10 hinged rods. Set 'Bending x' to 10 in the follow view.",
        (
            Claim(
                "The tether bows as the probe drags through the atmosphere: the rod angles spread by more than "
                "{low:g} deg during the pass.",
                "bending_during_deg",
                5.0,
            ),
            Claim(
                "The tension peaks {low:g} to {high:g} s after closest approach, as the probe climbs out,",
                "peak_tension_after_closest_approach_s",
                20.0,
                100.0,
            ),
            Claim(
                "to more than {low:.0%} of the breaking load.",
                "peak_tension_over_breaking_load",
                1.15,
            ),
            BREAKS,
            OFF_TARGET,
        ),
        rods=10,
        redesigned=False,
    ),
    TeachingPreset(
        "teach-matched-vs-unmatched-matched",
        "mars-matched",
        f"Matched probe (pair with teach-matched-vs-unmatched-unmatched): {_probe('mars-matched')}, so that probe "
        "and tether slow down alike in the atmosphere; the published Mars design flown as 3 hinged rods, trimmed "
        f"and {MARGIN_WORDS}.",
        (
            Claim(
                "The three rod angles stay within {high:g} deg of each other all along, so in the Rod angles plot "
                "their curves lie on top of one another and only one of them shows: the tether stays straight.",
                "largest_bending_deg",
                0.0,
                1.0,
            ),
            CAPTURES,
        ),
        rods=3,
    ),
    TeachingPreset(
        "teach-matched-vs-unmatched-unmatched",
        "mars-unmatched",
        f"Unmatched probe (pair with teach-matched-vs-unmatched-matched): {_probe('mars-unmatched')}, so the probe "
        "slows down less than the tether; the published Mars design flown as 3 hinged rods, trimmed and "
        f"{MARGIN_WORDS}. Set 'Bending x' to 30 to see the bending in the scene.",
        (
            Claim(
                "In the Rod angles plot, the rod angles spread apart by more than {low:g} deg during the pass",
                "bending_during_deg",
                3.0,
            ),
            Claim(
                "and come back together afterwards (after the pass the spread is under 1/{low:g} of that).",
                "bending_during_over_after",
                5.0,
            ),
            CAPTURES,
        ),
        rods=3,
    ),
)
