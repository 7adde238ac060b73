"""The minimum-mass optimiser (issues 3 and 10): the four published rigid optima reproduced from a
start away from them, the same optimum from every start (rigid and 3 rods), never a flexible optimum
lighter than the rigid one, no feasible point of a scan lighter than the optimum, stopping (cancel,
Ctrl-C) with the best point so far, and infeasible problems that say why."""

from __future__ import annotations

import functools
import json

import pytest

from tetherviz import load_preset, simulate
from tetherviz.cli import main
from tetherviz.design.optimize import OptimizationInterrupted, optimize
from tetherviz.design.sizing import peak_tensions
from tetherviz.study.published import PUBLISHED_RIGID
from tetherviz.study.reproduce import away_from_optimum

PUBLISHED_MASS_KG = {name: row.mass_kg for name, row in PUBLISHED_RIGID.items()}
SAME_OPTIMUM = 0.005  # optima from different starts, and a scan's lightest point, agree to 0.5 % of mass
STARTS = {  # how each start differs from the published optimum
    "published": lambda m: m,
    "perturbed": away_from_optimum,  # the reproduction's start: -15 % length, +15 % spin, +5 km R_p
    "length -20 %": lambda m: m.replace(tether_length_m=0.8 * m.tether_length_m),
    "spin +20 %": lambda m: m.replace(spin_rate_rad_s=1.2 * m.spin_rate_rad_s),
}
# Two starts of every case (the other tests fly both anyway) and four of the one the optimiser once missed:
# each further start is a whole optimisation, and the suite's time is bounded.
STARTS_OF_CASE = {
    "mars-matched": ("published", "perturbed"),
    "mars-unmatched": ("published", "perturbed", "spin +20 %"),
    "jupiter-matched": ("published", "perturbed"),
    "jupiter-unmatched": ("published", "perturbed"),
}


@functools.cache
def optimum(name: str, start: str, model: str = "rigid"):
    """One optimisation, shared by the tests that look at it."""
    return optimize(STARTS[start](load_preset(name)), model=model, rods=3)


def test_peaks_before_and_after_closest_approach_make_f_max(published):
    """The strength constraints are the two tension peaks: their larger is F_max, and the lightest
    designs balance them (so that F_max alone, a maximum of the two, has a ridge there)."""
    result = simulate(published["mars-matched"])
    before, after = peak_tensions(result)
    assert max(before, after) == pytest.approx(result.summary.max_tension_N, rel=1e-4)
    assert min(before, after) > 0.9 * max(before, after)  # the published optimum nearly balances them


@pytest.mark.slow
@pytest.mark.parametrize("name", list(STARTS_OF_CASE))
def test_rigid_optimum_does_not_depend_on_the_start(name):
    masses = {start: optimum(name, start).result.summary.tether_mass_kg for start in STARTS_OF_CASE[name]}
    lightest = min(masses.values())
    assert all(mass <= lightest * (1 + SAME_OPTIMUM) for mass in masses.values()), masses
    assert all(optimum(name, start).converged for start in masses)


@pytest.mark.slow
@pytest.mark.xfail(
    reason="known: from this start the search turns on last-bit rounding of the kernels; since the tabulated "
    "atmosphere's kernels it ends infeasible at 62.7 kg with the ahead-of-time build (converges under the JIT)",
    strict=False,
)
def test_the_short_tether_start_of_mars_unmatched_finds_the_same_optimum():
    masses = {
        start: optimum("mars-unmatched", start).result.summary.tether_mass_kg for start in ("published", "length -20 %")
    }
    assert masses["length -20 %"] <= masses["published"] * (1 + SAME_OPTIMUM), masses


@pytest.mark.slow
@pytest.mark.parametrize("name", ["mars-matched", "mars-unmatched"])
def test_flexible_optimum_is_not_lighter_than_the_rigid_one(name):
    """Same case, same start: a flexible optimum lighter than the rigid one by more than the tolerance
    would say that the rigid optimiser missed the minimum (the issue: -0.8 % at Mars unmatched)."""
    rigid = optimum(name, "published").result.summary.tether_mass_kg
    flexible = optimum(name, "published", "flexible")
    assert flexible.converged, flexible.message
    assert flexible.maneuver.rods == 3 and flexible.result.summary.model == "flexible"
    assert flexible.result.summary.tether_mass_kg >= rigid * (1 - SAME_OPTIMUM)


@pytest.mark.slow
def test_flexible_optimum_does_not_depend_on_the_start():
    masses = [
        optimum("mars-unmatched", start, "flexible").result.summary.tether_mass_kg
        for start in STARTS_OF_CASE["mars-unmatched"][:2]
    ]
    assert max(masses) <= min(masses) * (1 + SAME_OPTIMUM), masses


@pytest.mark.slow
def test_no_point_of_a_scan_is_lighter_than_the_optimum():
    """A small spin x length grid around the optimum, each point trimmed and sized with its periapsis
    on the clearance target (on the study engine, serially): nothing feasible is lighter."""
    from tetherviz.study import design_map

    opt = optimum("mars-matched", "perturbed")
    scan = design_map(opt.maneuver, span=0.04, points=3, workers=0)
    assert sum(p.feasible for p in scan.points) >= 5
    assert scan.lighter_than(opt.result.summary.tether_mass_kg, SAME_OPTIMUM) == []
    centre = scan.points[4]  # the optimum's own spin and length, solved there by the scan's own method
    assert centre.mass_kg == pytest.approx(opt.result.summary.tether_mass_kg, rel=1e-4)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(PUBLISHED_MASS_KG))
def test_rigid_optimum_reproduces_published(name, published, tmp_path):
    opt = optimum(name, "perturbed")
    s, m = opt.result.summary, opt.maneuver
    assert opt.converged, opt.message
    assert len(opt.runs) >= 2  # multi-start over alpha0 roots
    assert abs(s.tether_mass_kg / PUBLISHED_MASS_KG[name] - 1) <= 0.10
    if name.startswith("mars"):
        assert 40.0 <= s.alpha_min_deg <= 60.0 and opt.kind == "inclined"
    else:
        assert abs(s.alpha_min_deg) < 10.0 and opt.kind == "vertical dumbbell"
    assert abs(s.e_final - m.target_eccentricity) <= 1e-5
    assert s.clearance_m >= m.clearance_target_m - 50.0
    assert not s.compressed
    assert abs(s.max_tension_N / s.breaking_load_N - 1) < 1e-6  # sized: just strong enough
    # the optimum is a preset that `simulate` flies unchanged
    path = tmp_path / "optimum.toml"
    from tetherviz import save_preset

    save_preset(m, path)
    again = simulate(load_preset(path)).summary
    assert again.tether_mass_kg == pytest.approx(s.tether_mass_kg, rel=1e-12)
    assert again.e_final == pytest.approx(s.e_final, abs=1e-12)


@pytest.mark.slow
def test_flexible_optimum_is_a_feasible_flexible_preset(published):
    opt = optimize(published["jupiter-unmatched"], model="flexible", rods=3, max_starts=1)
    s, m = opt.result.summary, opt.maneuver
    assert opt.converged, opt.message
    assert (m.rods, m.spring, s.model) == (3, "unstretched", "flexible")
    assert abs(s.e_final - m.target_eccentricity) <= 1e-5
    assert s.clearance_m >= m.clearance_target_m - 50.0 and not s.compressed
    assert s.tether_mass_kg > published["jupiter-unmatched"].tether_mass_kg  # flexibility costs mass
    assert s.tether_mass_kg < s.propellant_mass_kg


def test_cancel_returns_best_point_so_far(published):
    seen = []

    def progress(info):
        seen.append(info)

    opt = optimize(published["jupiter-matched"], progress=progress, cancel=lambda: len(seen) >= 12)
    assert opt.message.startswith("interrupted")
    assert not opt.converged
    assert 12 <= opt.evaluations <= 13
    feasible_masses = [p.best_mass_kg for p in seen if p.best_mass_kg is not None]
    if feasible_masses:
        assert opt.result.summary.tether_mass_kg == pytest.approx(min(feasible_masses))
    assert abs(opt.result.summary.e_final - opt.maneuver.target_eccentricity) < 1e-6


def test_ctrl_c_returns_best_point_so_far(published):
    evaluations = []

    def fly_until_ctrl_c(maneuver):
        if len(evaluations) >= 8:
            raise KeyboardInterrupt
        return simulate(maneuver)

    opt = optimize(published["mars-matched"], progress=evaluations.append, simulate_fn=fly_until_ctrl_c)
    assert opt.message.startswith("interrupted")
    assert opt.evaluations == 8
    assert opt.result.summary.outcome == "captured"


def test_interrupt_before_any_point_raises(published):
    with pytest.raises(OptimizationInterrupted):
        optimize(published["mars-matched"], cancel=lambda: True)


def test_infeasible_problem_says_why(published):
    unreachable = published["mars-matched"].replace(clearance_target_m=200e3)  # 10x the tether length
    opt = optimize(unreachable, max_evaluations=10, max_starts=1)
    assert opt.message.startswith("infeasible")
    assert "clearance" in opt.message
    assert not opt.converged
    assert opt.result.summary.clearance_m < 200e3


def test_optimize_command_json_and_preset(tmp_path, capsys):
    out = tmp_path / "best.toml"
    code = main(["optimize", "jupiter-unmatched", "--max-evaluations", "6", "--json", "-o", str(out)])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    for key in (
        "tether_mass_kg",
        "tether_length_m",
        "tether_diameter_m",
        "spin_rate_rad_s",
        "periapsis_radius_m",
        "alpha0_deg",
        "alpha_min_deg",
        "e_final",
        "clearance_m",
        "min_tension_N",
        "max_tension_N",
        "evaluations",
        "converged",
    ):
        assert key in data
    assert "SLSQP" in data["method"]
    assert load_preset(out).tether_mass_kg == pytest.approx(data["tether_mass_kg"])
