"""Sizing: A = F_max(A) / sigma_u, iterated to convergence."""

from __future__ import annotations

import pytest

from tetherviz.design.sizing import SizingError, size_tether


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
