"""The robust-design report's verdicts: stated criteria applied to numbers built by hand (nothing flies)."""

from __future__ import annotations

from types import SimpleNamespace

from tetherviz.study._montecarlo import share_of
from tetherviz.study.robust_report import lighter_than_propellant_verdict, odds_verdict, reaches_verdict


def odds(successes: int, cases: int, complete: bool = True):
    return SimpleNamespace(success=share_of(successes, cases), cases=cases, complete=complete)


def search(successes: int, cases: int, bound: float, *, meets: bool, final: bool, mass: float, propellant: float):
    best = SimpleNamespace(successes=successes, cases=cases, lower_bound=bound, meets=meets, tether_mass_kg=mass)
    return SimpleNamespace(
        best=best, message="converged" if final else "stopped: interrupted", probability=0.99, confidence=0.95,
        cases=cases, found=meets, final=final, propellant=(700.0, propellant),
    )  # fmt: skip


def test_the_published_optimum_holds_only_when_its_lower_bound_reaches_the_asked_probability():
    assert not odds_verdict(odds(33, 1000), 0.99, 0.95).holds
    assert odds_verdict(odds(1000, 1000), 0.99, 0.95).holds  # lower bound 0.9962
    assert not odds_verdict(odds(995, 1000), 0.99, 0.95).holds  # 99.5 % seen, lower bound 0.9884
    assert not odds_verdict(odds(1000, 1000, complete=False), 0.99, 0.95).holds  # not every case flown
    assert "lower bound 0.9962" in odds_verdict(odds(1000, 1000), 0.99, 0.95).measured


def test_a_robust_design_reaches_only_when_its_search_ended_by_itself_and_is_lighter_only_below_the_propellant():
    found = search(997, 1000, 0.9913, meets=True, final=True, mass=120.0, propellant=330.0)
    assert reaches_verdict(found).holds and lighter_than_propellant_verdict(found).holds
    stopped = search(997, 1000, 0.9913, meets=True, final=False, mass=120.0, propellant=330.0)
    assert not reaches_verdict(stopped).holds and not lighter_than_propellant_verdict(stopped).holds
    heavy = search(1000, 1000, 0.9962, meets=True, final=True, mass=386.0, propellant=330.0)
    assert reaches_verdict(heavy).holds and not lighter_than_propellant_verdict(heavy).holds
    assert lighter_than_propellant_verdict(heavy).measured == "386.0 kg against 330 kg"
    short = search(900, 1000, 0.88, meets=False, final=True, mass=90.0, propellant=330.0)
    assert not reaches_verdict(short).holds and not lighter_than_propellant_verdict(short).holds
    assert lighter_than_propellant_verdict(short).measured == "no design reaches the bound"  # its mass is no design's
