"""The robust-design report's verdicts: stated criteria applied to numbers built by hand (nothing flies)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from tetherviz.study._montecarlo import share_of
from tetherviz.study.robust_report import (
    guidance_saves_verdict,
    guidance_saving,
    lighter_than_propellant_verdict,
    odds_verdict,
    reaches_verdict,
)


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


def test_guidance_saves_only_where_both_searches_reach_the_bound_and_the_saving_is_computed():
    unguided = search(997, 1000, 0.9913, meets=True, final=True, mass=329.0, propellant=416.0)
    guided = search(998, 1000, 0.9927, meets=True, final=True, mass=185.0, propellant=346.0)
    assert guidance_saving(unguided, guided) == pytest.approx((144.0, 144.0 / 329.0))
    verdict = guidance_saves_verdict(unguided, guided)
    assert verdict.holds and verdict.measured == "185.0 kg guided against 329.0 kg unguided: 144.0 kg (44%) saved"
    heavier = guidance_saves_verdict(guided, unguided)  # the pair the other way round: guidance adds mass
    assert not heavier.holds and heavier.measured.endswith("144.0 kg heavier")
    short = search(900, 1000, 0.88, meets=False, final=True, mass=90.0, propellant=330.0)
    assert all(math.isnan(x) for x in guidance_saving(short, guided))  # a design that misses the bound saves nothing
    assert not guidance_saves_verdict(short, guided).holds
    assert guidance_saves_verdict(short, guided).measured == "no pair: unguided reaches no design"
