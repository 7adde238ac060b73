"""Judging: every verdict of the robust-design report is a stated criterion applied to the numbers of one run."""

from __future__ import annotations

import math

from .._montecarlo import MonteCarloResult
from .._robust import RobustResult, lower_bound
from ..reproduce import Verdict


def odds_verdict(odds: MonteCarloResult, probability: float, confidence: float) -> Verdict:
    """Whether the deterministic optimum already succeeds with the asked probability under the dispersions."""
    s = odds.success
    bound = lower_bound(s.count, odds.cases, confidence)
    return Verdict(
        f"the published optimum succeeds with probability >= {probability:g}",
        f"lower Wilson bound at {confidence:g} confidence of its success share >= {probability:g}"
        + ("" if odds.complete else " (and every case flown)"),
        f"{s.count} of {odds.cases} ({100 * s.p:.1f} %), lower bound {bound:.4f}",
        bound >= probability and odds.complete,
        published=False,
    )


def reaches_verdict(result: RobustResult) -> Verdict:
    """Whether the search ended by itself with a design whose bound reaches the asked probability."""
    best = result.best
    measured = (
        f"{best.successes} of {best.cases}, lower bound {best.lower_bound:.4f}; {result.message}"
        if best is not None
        else result.message
    )
    return Verdict(
        f"a design reaches P(success) >= {result.probability:g}",
        f"the search ended by itself (not stopped) and its design's lower Wilson bound at {result.confidence:g} "
        f"confidence on the {result.cases} common cases >= {result.probability:g}",
        measured,
        result.found and result.final,
        published=False,
    )


def lighter_than_propellant_verdict(result: RobustResult) -> Verdict:
    """Whether the robust tether weighs less than the propellant it replaces (a propulsive capture into the same
    target orbit); judged only for a design that reaches the bound."""
    _, propellant = result.propellant
    reaches = reaches_verdict(result).holds
    mass = result.best.tether_mass_kg if reaches and result.best is not None else float("nan")
    return Verdict(
        "the robust tether is lighter than the propellant of a propulsive capture into its orbit",
        "a design reaches the bound (above) and its tether mass < that propellant",
        f"{mass:.1f} kg against {propellant:.0f} kg" if reaches else "no design reaches the bound",
        reaches and mass < propellant,
        published=False,
    )


def guidance_saves_verdict(unguided: RobustResult, guided: RobustResult) -> Verdict:
    """Whether the guided robust design is lighter than the unguided one of the same case and model; judged only
    when both reach the bound. The saving is `guidance_saving` (computed here, never typed)."""
    both = reaches_verdict(unguided).holds and reaches_verdict(guided).holds
    saved = guidance_saving(unguided, guided)
    measured = (
        f"{guided.best.tether_mass_kg:.1f} kg guided against {unguided.best.tether_mass_kg:.1f} kg unguided: "
        + (f"{saved[0]:.1f} kg ({saved[1]:.0%}) saved" if saved[0] > 0 else f"{-saved[0]:.1f} kg heavier")
        if both and guided.best is not None and unguided.best is not None
        else "no pair: " + " and ".join(
            f"{label} reaches no design" for label, r in (("unguided", unguided), ("guided", guided))
            if not reaches_verdict(r).holds
        )
    )  # fmt: skip
    return Verdict(
        f"guidance makes the robust design lighter at P(success) >= {guided.probability:g}",
        "both searches reach the bound (above) and the guided design's tether mass < the unguided one's",
        measured,
        both and saved[0] > 0.0,
        published=False,
    )


def guidance_saving(unguided: RobustResult, guided: RobustResult) -> tuple[float, float]:
    """The tether mass guidance saves (kg) and its share of the unguided design's; NaN unless both reach the bound."""
    if not (reaches_verdict(unguided).holds and reaches_verdict(guided).holds):
        return math.nan, math.nan
    assert unguided.best is not None and guided.best is not None
    saved = unguided.best.tether_mass_kg - guided.best.tether_mass_kg
    return saved, saved / unguided.best.tether_mass_kg
