"""Judging: every verdict of the robust-design report is a stated criterion applied to the numbers of one run."""

from __future__ import annotations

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
