"""The reproduction report's verdicts and facts are computed: fed numbers that fail a criterion, it says "not
reproduced"; fed numbers that fall, it does not say they rise.

No maneuver is flown: the verdict and fact functions take plain numbers, built here directly.
"""

from __future__ import annotations

import pytest

from tetherviz.study.published import CASES, PUBLISHED_FORCE_RISE_PCT, PUBLISHED_RIGID
from tetherviz.study.reproduce import (
    FLEXIBLE_VARIANTS,
    Verdict,
    design_map_verdicts,
    falls_with_rods,
    flexible_flight_verdicts,
    flexible_optimum_verdicts,
    flexible_study_facts,
    grows_with_rods,
    largest_rods_gap,
    lighter_than_published,
    mars_unresolved,
    rigid_flight_verdicts,
    rigid_optimum_verdicts,
    sign_follows_spring,
    slack_at_closest_approach,
    verdict_table,
)


def _words(verdicts: dict[str, Verdict]) -> dict[str, str]:
    return {key: v.word for key, v in verdicts.items()}


# --- part 1: the published rigid optima flown ----------------------------------------------------------------------


def rigid_flights(**changes) -> dict[str, dict]:
    """Flights that match every published row; `changes` maps case -> {number: value} to spoil one."""
    flights = {
        case: {
            "f_max_over_breaking": 1.02,
            "alpha_min_change_deg": 0.5,
            "clearance_over_target_m": 60.0,
            "delta_v_change": -0.01,
            "propellant_change": -0.01,
        }
        for case in CASES
    }
    for case, numbers in changes.items():
        flights[case.replace("_", "-")] |= numbers
    return flights


def test_rigid_flights_that_match_are_reproduced():
    assert set(_words(rigid_flight_verdicts(rigid_flights())).values()) == {"reproduced"}


@pytest.mark.parametrize(
    ("key", "spoilt"),
    [
        ("calibration", {"f_max_over_breaking": 1.2}),
        ("alpha_min", {"alpha_min_change_deg": -4.0}),
        ("clearance", {"clearance_over_target_m": -100.0}),
        ("delta_v", {"delta_v_change": 0.08}),
        ("propellant", {"propellant_change": -0.08}),
    ],
)
def test_a_rigid_flight_off_its_row_is_not_reproduced(key, spoilt):
    verdicts = rigid_flight_verdicts(rigid_flights(mars_unmatched=spoilt))
    assert verdicts[key].word == "not reproduced"
    assert "mars-unmatched" in verdicts[key].measured and "(fails)" in verdicts[key].measured
    assert [k for k, word in _words(verdicts).items() if word != "reproduced"] == [key]


# --- part 2: the rigid optimisation ---------------------------------------------------------------------------------


def rigid_optima(mass_factor: float = 0.97, **changes) -> dict[str, dict]:
    optima = {
        case: {
            "mass_kg": mass_factor * PUBLISHED_RIGID[case].mass_kg,
            "alpha_min_deg": PUBLISHED_RIGID[case].alpha_min_deg,
            "e_miss": 1e-12,
            "clearance_over_target_m": 5.0,
            "t_min_N": 1.0,
            "breaking_load_N": 1000.0,
            "start_spread_pct": 0.1,
        }
        for case in CASES
    }
    for case, numbers in changes.items():
        optima[case.replace("_", "-")] |= numbers
    return optima


def test_rigid_optima_near_the_published_are_reproduced():
    assert set(_words(rigid_optimum_verdicts(rigid_optima())).values()) == {"reproduced", "holds"}


def test_an_optimum_on_the_edge_of_compression_meets_its_constraints():
    edge = rigid_optima(jupiter_matched={"t_min_N": -0.05})  # T_min = 0 is active there: rounding, not slack
    assert rigid_optimum_verdicts(edge)["constraints"].word == "reproduced"


def test_starts_that_end_apart_do_not_hold():
    verdicts = rigid_optimum_verdicts(rigid_optima(jupiter_matched={"start_spread_pct": 141.1}))
    assert verdicts["starts agree"].word == "does not hold"
    assert "jupiter-matched 141.10 % (fails)" in verdicts["starts agree"].measured
    assert {v.word for key, v in verdicts.items() if key != "starts agree"} == {"reproduced"}


def test_a_rigid_optimum_far_from_the_published_mass_is_not_reproduced():
    verdicts = rigid_optimum_verdicts(rigid_optima(mass_factor=0.85))
    assert verdicts["mass"].word == "not reproduced"
    assert "-15.0 %" in verdicts["mass"].measured and "10%" in verdicts["mass"].criterion


def test_an_optimum_of_the_other_kind_is_not_reproduced():
    verdicts = rigid_optimum_verdicts(rigid_optima(mars_matched={"alpha_min_deg": 5.0}))
    assert verdicts["kind"].word == "not reproduced" and verdicts["mass"].word == "reproduced"


@pytest.mark.parametrize("spoilt", [{"e_miss": 1e-4}, {"clearance_over_target_m": -500.0}, {"t_min_N": -3.0}], ids=str)
def test_an_optimum_that_breaks_a_constraint_is_not_reproduced(spoilt):
    assert rigid_optimum_verdicts(rigid_optima(jupiter_matched=spoilt))["constraints"].word == "not reproduced"


def test_lighter_and_slack_are_read_from_the_numbers():
    optima = rigid_optima(
        mass_factor=1.01,
        mars_unmatched={"mass_kg": 0.9 * PUBLISHED_RIGID["mars-unmatched"].mass_kg},
        jupiter_matched={"t_min_N": 0.5, "f_max_N": 1000.0},  # below 1 % of F_max: just avoids going slack
    )
    for row in optima.values():
        row.setdefault("f_max_N", 10.0)  # T_min 1 N is 10 % of it: not slack
    assert lighter_than_published(optima) == ["mars-unmatched"]
    assert slack_at_closest_approach(optima) == ["jupiter-matched"]


# --- part 3: the rigid optima flown flexibly ------------------------------------------------------------------------


def flight(rise: float, during: float, after: float, orbiter: float = 10.0, probe: float = 10.0, shift: float = 0.0):
    return {
        "f_max_change_pct": rise,
        "e_rigid": 0.9999,
        "e_flexible": 0.9999 + shift,
        "bending_during_deg": during,
        "bending_after_deg": after,
        "normal_orbiter_N": orbiter,
        "normal_probe_N": probe,
    }


AS_PUBLISHED = {  # flights that do what the published study says
    "mars-matched": flight(3.0, 0.3, 0.1, shift=1e-3),
    "mars-unmatched": flight(3.0, 7.0, 0.5, shift=1e-3),
    "jupiter-matched": flight(40.0, 6.0, 3.0, orbiter=80.0, probe=10.0),
    "jupiter-unmatched": flight(120.0, 12.0, 4.0, shift=-2e-4),
}
RIGID_SPIN_CHANGE = dict.fromkeys(CASES, 0.05)


def test_flexible_flights_as_published_are_reproduced():
    verdicts = flexible_flight_verdicts(AS_PUBLISHED, RIGID_SPIN_CHANGE, alpha0_equivalent_deg=1.5)
    assert set(_words(verdicts).values()) == {"reproduced"}


def test_todays_flexible_flights_are_judged_by_the_numbers():
    """The numbers of the flexible study as this model gives them: forces up by a fifth, equal end normal forces,
    the matched Jupiter probe bending more than the unmatched."""
    flights = {
        "mars-matched": flight(2.8, 0.45, 0.18, 12.0, 21.0, shift=1.4e-3),
        "mars-unmatched": flight(2.9, 6.9, 0.58, 92.0, 293.0, shift=1.7e-3),
        "jupiter-matched": flight(41.8, 10.1, 4.9, 15.0, 15.0, shift=-1.0e-4),
        "jupiter-unmatched": flight(20.7, 7.5, 3.7, 8.0, 26.0, shift=-1.1e-4),
    }
    verdicts = flexible_flight_verdicts(flights, RIGID_SPIN_CHANGE, alpha0_equivalent_deg=1.5)
    failing = {key for key, word in _words(verdicts).items() if word == "not reproduced"}
    assert failing == {"jupiter matched normal forces", "jupiter unmatched rise", "jupiter unmatched bending"}
    assert f"above {PUBLISHED_FORCE_RISE_PCT:g} %" in verdicts["jupiter unmatched rise"].criterion
    assert "+20.7 %" in verdicts["jupiter unmatched rise"].measured


@pytest.mark.parametrize(
    ("key", "case", "spoilt"),
    [
        ("mars rise", "mars-unmatched", flight(15.0, 7.0, 0.5)),
        ("mars rise", "mars-matched", flight(-1.0, 0.3, 0.1)),
        ("mars matched bending", "mars-matched", flight(3.0, 2.0, 0.1)),
        ("mars unmatched bending", "mars-unmatched", flight(3.0, 7.0, 3.0)),  # not gone afterwards
        ("jupiter matched oscillations", "jupiter-matched", flight(40.0, 6.0, 0.2, orbiter=80.0)),
        ("jupiter unmatched e_t", "jupiter-unmatched", flight(120.0, 12.0, 4.0, shift=1e-7)),
    ],
)
def test_a_flexible_flight_unlike_the_published_is_not_reproduced(key, case, spoilt):
    verdicts = flexible_flight_verdicts(AS_PUBLISHED | {case: spoilt}, RIGID_SPIN_CHANGE, alpha0_equivalent_deg=1.5)
    assert verdicts[key].word == "not reproduced"


def test_a_large_eccentricity_shift_or_unequal_spin_tension_is_not_reproduced():
    verdicts = flexible_flight_verdicts(AS_PUBLISHED, RIGID_SPIN_CHANGE | {"jupiter-matched": 0.3}, 12.0)
    assert verdicts["mars shift"].word == "not reproduced" and "12.00 deg" in verdicts["mars shift"].measured
    assert verdicts["spin matching"].word == "not reproduced" and "jupiter-matched +30 % (fails)" in (
        verdicts["spin matching"].measured
    )


def variants(bending_by_rods=(1.0, 2.0, 3.0), normal_by_rods=(30.0, 20.0, 10.0), prestretched_shift=-1e-3):
    """Flight rows of every variant of every case; the study's own row (3 rods unstretched) as AS_PUBLISHED."""
    rows = {}
    for case in CASES:
        for rods, spring in FLEXIBLE_VARIANTS:
            index = (3, 10, 20).index(rods)
            row = AS_PUBLISHED[case] | {
                "bending_during_deg": bending_by_rods[index],
                "normal_orbiter_N": normal_by_rods[index],
                "normal_probe_N": normal_by_rods[index],
                "spin_before_N": 100.0,
                "spin_after_N": 120.0,
            }
            if spring == "prestretched":
                row |= {"e_flexible": row["e_rigid"] + prestretched_shift}
            rows[case, rods, spring] = row
    return rows


def test_trends_with_the_number_of_rods_are_read_from_the_numbers():
    rising = variants()
    assert grows_with_rods(rising, "bending_during_deg") and not falls_with_rods(rising, "bending_during_deg")
    assert falls_with_rods(rising, "normal_orbiter_N") and not grows_with_rods(rising, "normal_orbiter_N")
    flat = variants(bending_by_rods=(2.0, 3.0, 3.0))  # not strictly rising from 10 to 20 rods
    assert not grows_with_rods(flat, "bending_during_deg")


def test_the_shift_follows_the_spring_start_only_when_its_sign_turns():
    assert sign_follows_spring(variants(prestretched_shift=-1e-3))  # the Mars rows shift by +1e-3 unstretched
    assert not sign_follows_spring(variants(prestretched_shift=+1e-3))


def test_the_flexible_study_facts_come_from_the_numbers():
    facts = flexible_study_facts(variants(), RIGID_SPIN_CHANGE)
    assert facts.bending_grows_with_rods and facts.normals_fall_with_rods and facts.sign_follows_spring
    assert facts.flexible_spin_larger  # +20 % against the rigid +5 %
    assert facts.mars_shift == pytest.approx(1e-3) and facts.mars_unstretched_escapes  # 0.9999 + 1e-3 > 1
    assert not facts.jupiter_matched_bends_more  # every case bends alike here
    assert not facts.jupiter_matched_rises_more  # +40 % against the unmatched +120 %
    falling = flexible_study_facts(variants(bending_by_rods=(3.0, 2.0, 1.0)), RIGID_SPIN_CHANGE | {"mars-matched": 0.5})
    assert not falling.bending_grows_with_rods and not falling.flexible_spin_larger


# --- part 4: the flexible optimisation ------------------------------------------------------------------------------


def optimum(increase: float, alpha_min: float, **numbers) -> dict:
    return {
        "increase_pct": increase,
        "increase_10_rods_pct": increase + 0.3,
        "spin_change_pct": 0.0,
        "alpha_min_deg": alpha_min,
        "rigid_alpha_min_deg": 0.0,
        "peak_tension_after_closest_approach_s": 40.0,
        "bending_during_deg": 6.0,
        "normal_orbiter_N": 10.0,
        "flown_bending_during_deg": 7.0,
        "flown_normal_orbiter_N": 9.0,
        "tether_kg": 20.0,
        "propellant_kg": 100.0,
    } | numbers


OPTIMA_AS_PUBLISHED = {
    "mars-matched": optimum(1.0, 44.0),
    "mars-unmatched": optimum(4.0, 43.0),
    "jupiter-matched": optimum(15.0, 1.0, spin_change_pct=3.0),
    "jupiter-unmatched": optimum(
        12.0,
        8.0,
        peak_tension_after_closest_approach_s=5.0,
        bending_during_deg=3.0,
        normal_orbiter_N=2.0,
        flown_bending_during_deg=12.0,
        flown_normal_orbiter_N=60.0,
    ),
}


def test_flexible_optima_as_published_are_reproduced():
    verdicts = flexible_optimum_verdicts(OPTIMA_AS_PUBLISHED)
    assert set(_words(verdicts).values()) == {"reproduced", "holds"}
    assert verdicts["rods"].word == "holds"  # this report's own check, not a published statement


def test_todays_flexible_optima_are_judged_by_the_numbers():
    """This model's flexible optima (the run of 15 Dec 2026): Mars increases inside the mass resolution, the
    Jupiter matched spin up by less than 0.5 %, the unmatched tension peaking 35 s before closest approach and its
    bending and normal forces not halved, 3 and 10 rods 1.05 points apart at Jupiter unmatched."""
    optima = {
        "mars-matched": optimum(-0.1, 42.3, increase_10_rods_pct=-0.1),
        "mars-unmatched": optimum(-0.2, 40.4, increase_10_rods_pct=-0.1),
        "jupiter-matched": optimum(7.7, 7.9, spin_change_pct=0.3, increase_10_rods_pct=8.5),
        "jupiter-unmatched": optimum(
            10.6,
            9.2,
            increase_10_rods_pct=11.65,
            peak_tension_after_closest_approach_s=-35.0,
            bending_during_deg=5.3,
            normal_orbiter_N=8.4,
            flown_bending_during_deg=7.5,
            flown_normal_orbiter_N=8.5,
        ),
    }
    verdicts = flexible_optimum_verdicts(optima)
    failing = {key for key, word in _words(verdicts).items() if word in ("not reproduced", "does not hold")}
    assert failing == {
        "mars ordering",
        "jupiter matched spin",
        "jupiter unmatched peak",
        "jupiter unmatched reduced",
        "rods",
    }
    assert verdicts["rods"].word == "does not hold" and "jupiter-unmatched +1.05 points (fails)" in (
        verdicts["rods"].measured
    )
    assert "0.5 %" in verdicts["mars ordering"].criterion


def test_the_mass_resolution_and_the_rods_gap_are_read_from_the_numbers():
    assert not mars_unresolved(OPTIMA_AS_PUBLISHED)  # +1 % and +4 %: above the 0.5 % resolution
    unresolved = OPTIMA_AS_PUBLISHED | {"mars-matched": optimum(-0.1, 42.0), "mars-unmatched": optimum(0.4, 40.0)}
    assert mars_unresolved(unresolved)
    gap = OPTIMA_AS_PUBLISHED | {"jupiter-matched": optimum(15.0, 1.0, increase_10_rods_pct=13.0)}
    assert largest_rods_gap(gap) == "jupiter-matched"  # -2 points, the largest in size


def test_a_heavy_flexible_tether_is_not_reproduced():
    optima = OPTIMA_AS_PUBLISHED | {"mars-unmatched": optimum(4.0, 43.0, tether_kg=80.0, propellant_kg=100.0)}
    verdicts = flexible_optimum_verdicts(optima)
    assert verdicts["propellant"].word == "not reproduced" and "mars-unmatched 1.2 x (fails)" in (
        verdicts["propellant"].measured
    )


def test_a_scan_that_finds_a_lighter_design_says_the_optimum_is_not_the_minimum():
    row = {"optimum_kg": 60.0, "feasible": 20, "points": 25}
    holds = design_map_verdicts({"mars-matched": {**row, "lightest_kg": 59.8}})["none lighter"]
    fails = design_map_verdicts({"mars-matched": {**row, "lightest_kg": 59.0}})["none lighter"]
    assert holds.word == "holds" and fails.word == "does not hold"
    assert fails.measured == "mars-matched lightest of the scan -1.67 % (fails)"


# --- the report's table ---------------------------------------------------------------------------------------------


def test_the_verdict_table_prints_criterion_numbers_and_verdict():
    verdict = Verdict("tension rises slightly", "F_max rises, by at most 10 %", "mars-matched +15.0 % (fails)", False)
    header, _, row = verdict_table({"rise": verdict})
    assert header == "| statement | criterion | measured | verdict |"
    assert row == (
        "| tension rises slightly | F_max rises, by at most 10 % | mars-matched +15.0 % (fails) | **not reproduced** |"
    )
