"""The optimiser with heating on: the tether's peak temperature is one more constraint, service limit >= peak."""

import math

import pytest

from tetherviz import simulate
from tetherviz.design import acceptable, optimize, shortfalls
from tetherviz.design.optimize import _Problem


def test_heating_adds_the_temperature_constraint(published):
    """The published Mars design overheats (about 739 K against graphite's 673 K): the constraint is negative."""
    heated = published["mars-matched"].replace(heating="on", strength_factor=1.1)
    result = simulate(heated)
    problem = _Problem(heated, simulate, None)
    outputs = problem.outputs(result)
    assert problem.constraint_count == 5 and len(outputs) == 6
    assert outputs[-1] == pytest.approx(math.log(673.0 / result.summary.peak_tether_temperature_K)) and outputs[-1] < 0
    cold = _Problem(heated.replace(heating="off"), simulate, None)
    assert cold.constraint_count == 4 and len(cold.outputs(simulate(heated.replace(heating="off")))) == 5
    assert shortfalls(result)["overheat_K"] == pytest.approx(result.summary.peak_tether_temperature_K - 673.0)
    assert not acceptable(result) and acceptable(simulate(heated.replace(heating="off")))


@pytest.mark.slow
def test_the_heated_optimum_keeps_the_tether_at_its_service_limit(published):
    """Mars matched, graphite, the free-molecular upper bound: the lightest design that stays at or below 673 K
    (about 88 kg, where the tether without heating weighs about 58 kg) is not overheated and sits on the limit."""
    heated = published["mars-matched"].replace(heating="on")
    best = optimize(heated)
    s = best.result.summary
    assert best.converged and s.outcome == "captured"
    assert s.peak_tether_temperature_K == pytest.approx(673.0, abs=0.5)
    assert best.maneuver.tether_mass_kg > optimize(published["mars-matched"]).maneuver.tether_mass_kg


def test_trim_with_every_root_overheated_keeps_the_unheated_choice(published):
    """Heating on, no root of the published Mars design is acceptable (the inclined one overheats at 739 K, the
    other is in compression): trim still picks the lightest root acceptable but for its temperature, the one
    it picks with heating off, and says why."""
    from tetherviz.design import trim_alpha0

    mars = published["mars-matched"]
    cold, hot = trim_alpha0(mars), trim_alpha0(mars.replace(heating="on"))
    assert not any(r.acceptable for r in hot.roots)
    assert hot.result.summary.peak_tether_temperature_K > 673.0
    assert hot.maneuver.alpha0_deg == cold.maneuver.alpha0_deg
    assert hot.rule == "no acceptable root: the one acceptable but for its temperature with the smallest F_max"
