"""Trim (alpha0 for e_f = e_t) and sizing (A = F_max / sigma_u)."""

from __future__ import annotations

import pytest

from tetherviz.sizing import SizingError, size_tether
from tetherviz.trim import TrimError, trim_alpha0


def test_trim_finds_the_published_root_from_anywhere(published):
    m = published["mars-matched"]
    trimmed = trim_alpha0(m.replace(alpha0_deg=33.0))
    assert trimmed.alpha0_deg == pytest.approx(m.alpha0_deg, abs=1e-4)
    assert trimmed.result.summary.e_final == pytest.approx(m.target_eccentricity, abs=1e-8)
    assert len(trimmed.roots) >= 2  # the slack root on the far side is listed too
    assert all(abs(r.result.summary.e_final - m.target_eccentricity) < 1e-7 for r in trimmed.roots)
    assert "smallest F_max" in trimmed.rule


def test_trim_picks_the_requested_alpha_min(published):
    m = published["jupiter-unmatched"]
    every = trim_alpha0(m).roots
    for root in every:
        wanted = root.result.summary.alpha_min_deg
        assert trim_alpha0(m, alpha_min_deg=wanted).alpha0_deg == pytest.approx(root.alpha0_deg, abs=1e-6)


def test_trim_without_a_root_says_so(published):
    m = published["mars-matched"].replace(periapsis_radius_m=3700e3)  # too high to capture at all
    with pytest.raises(TrimError, match="alpha0_deg: no tether angle"):
        trim_alpha0(m, grid_points=8)


@pytest.mark.parametrize("case", ["mars-matched", "jupiter-unmatched"])
def test_sizing_converges_to_breaking_load(published, case):
    m = published[case].replace(tether_diameter_m=1e-3)
    sized = size_tether(m)
    s = sized.result.summary
    assert sized.converged and 2 <= sized.iterations <= 10
    assert s.max_tension_N == pytest.approx(s.breaking_load_N, rel=1e-5)
    # the published diameter is within a few percent (its F_max was within a few percent)
    assert sized.diameter_m == pytest.approx(published[case].tether_diameter_m, rel=0.05)


def test_sizing_flexible_changes_spring_with_diameter(published):
    m = published["mars-unmatched"].replace(rods=3, spring="unstretched")
    sized = size_tether(m)
    assert sized.converged and sized.diameter_m > published["mars-unmatched"].tether_diameter_m


def test_sizing_divergence_is_an_error(published):
    def runaway(maneuver):
        class S:  # F_max grows faster than the area: no fixed point
            max_tension_N = 1e12 * maneuver.tether_diameter_m**1.5

        class R:
            summary = S()

        return R()

    with pytest.raises(SizingError, match="tether_diameter_m: sizing diverge"):
        size_tether(published["mars-matched"], simulate_fn=runaway)
