"""Trim: alpha0 for e_f = e_t, every root listed, the documented rule picks one."""

from __future__ import annotations

import pytest

from tetherviz.design.trim import TrimError, trim_alpha0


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
