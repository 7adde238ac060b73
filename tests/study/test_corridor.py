"""The capture corridor against brute force, and what it says about the published optima."""

import math

import numpy as np
import pytest

from tetherviz.study import StudySpec, corridor, corridor_sweep, parse_axis, run_study

TOLERANCE_M = 10.0


@pytest.fixture(scope="module")
def found(margin_design):
    return corridor(margin_design, workers=0, tolerance_m=TOLERANCE_M)


def test_edges_match_a_brute_force_scan_every_10_m(found, margin_design):
    assert found.complete and found.width_m > 1e3
    radii = np.arange(found.lower_edge_m - 300.0, found.upper_edge_m + 300.0, TOLERANCE_M)
    scan = run_study(StudySpec.explicit(margin_design, [{"periapsis_radius_m": float(r)} for r in radii]), workers=0)
    outcomes = scan.column("outcome")
    captured = np.flatnonzero(outcomes == "captured")
    assert np.all(np.diff(captured) == 1)  # one band, no holes
    first, last = radii[captured[0]], radii[captured[-1]]
    assert abs(first - found.lower_edge_m) <= TOLERANCE_M + 1e-6
    assert abs(last - found.upper_edge_m) <= TOLERANCE_M + 1e-6
    assert outcomes[captured[0] - 1] == found.lower_cause == "break"
    assert outcomes[captured[-1] + 1] == found.upper_cause == "escape"


def test_corridor_table_lists_every_radius_flown_in_order(found):
    radii = found.table.column("periapsis_radius_m")
    assert np.all(np.diff(radii) > 0) and len(radii) == found.to_dict()["maneuvers_flown"]
    assert found.table.spec.case_inputs(3) == {"periapsis_radius_m": radii[3]}


def test_a_denser_atmosphere_moves_the_corridor_up_by_h_ln_2(margin_design):
    sweep = corridor_sweep(margin_design.replace(auto_size=True), parse_axis("density_factor=1:2:2"), workers=0)
    low, high = sweep.corridors
    assert low.maneuver.tether_diameter_m == high.maneuver.tether_diameter_m  # one tether, not re-sized per atmosphere
    shift = margin_design.atmosphere.scale_height_m * math.log(2.0)
    assert high.lower_edge_m - low.lower_edge_m == pytest.approx(shift, rel=0.05)
    assert high.upper_edge_m - low.upper_edge_m == pytest.approx(shift, rel=0.05)
    assert sweep.to_dict()["corridors"][1]["density_factor"] == 2.0


def test_a_published_optimum_sized_without_margin_sits_at_both_edges(rigid):
    published = corridor(rigid.replace(auto_size=True), workers=0, tolerance_m=TOLERANCE_M)
    assert published.width_m <= 2 * TOLERANCE_M
    assert (published.lower_cause, published.upper_cause) == ("break", "escape")
    assert published.lower_edge_m <= rigid.periapsis_radius_m <= published.upper_edge_m + TOLERANCE_M


def test_flown_as_tabulated_the_published_optimum_has_no_corridor(rigid):
    tabulated = corridor(rigid, workers=0, scan_points=11)
    assert tabulated.lower_edge_m is None and tabulated.width_m == 0.0
    assert tabulated.lower_cause == "break"  # its rounded diameter carries 101 % of the breaking load
