"""Whole maneuvers: the published rigid optima, outcomes, streaming, export."""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import pytest

from tetherviz import SimulationCancelled, simulate
from tetherviz.core.result import COMPRESSION_TOLERANCE, format_summary
from tetherviz.core.summary import propellant_comparison
from tetherviz.design.acceptance import acceptable
from tetherviz.study.published import PUBLISHED_RIGID

# case: (tabulated diameter m, tabulated alpha_min deg)
PUBLISHED = {case: (row.tether_diameter_m, row.alpha_min_deg) for case, row in PUBLISHED_RIGID.items()}


@pytest.mark.parametrize("case", PUBLISHED)
def test_published_rigid_rows(published, case):
    diameter, alpha_min = PUBLISHED[case]
    m = published[case]
    assert m.tether_diameter_m == diameter
    s = simulate(m).summary
    breaking = m.material_data.ultimate_strength_Pa * math.pi * diameter**2 / 4
    assert s.max_tension_N == pytest.approx(breaking, rel=0.08)
    assert s.alpha_min_deg == pytest.approx(alpha_min, abs=3.0)
    assert s.e_final == pytest.approx(0.9999, abs=1e-6)
    assert s.clearance_m == pytest.approx(m.tether_length_m * math.cos(math.radians(s.alpha_min_deg)), abs=500.0)
    assert s.min_tension_N > 0 and s.e_final < 1.0
    assert s.outcome == ("break" if s.max_tension_N > breaking * 1.001 else "captured")  # rounded diameters


def test_published_kinds_of_maneuver(published):
    """Mars optima are inclined, Jupiter optima vertical dumbbells."""
    assert simulate(published["mars-matched"]).summary.alpha_min_deg > 40
    assert abs(simulate(published["jupiter-matched"]).summary.alpha_min_deg) < 10


@pytest.mark.parametrize("case", PUBLISHED)
def test_propellant_comparison_matches_the_published_rows(case):
    from tetherviz import Maneuver

    row = PUBLISHED_RIGID[case]
    dv, mass = propellant_comparison(
        Maneuver(planet=row.planet, periapsis_radius_m=row.periapsis_radius_m, v_inf_m_s=row.v_inf_m_s)
    )
    # dV is tabulated to two significant figures (0.27 km/s: +-1.9 %)
    assert dv == pytest.approx(1e3 * row.delta_v_km_s, rel=0.02)
    assert mass == pytest.approx(row.propellant_kg, rel=0.02)


def test_history_is_complete_and_consistent(published):
    m = published["jupiter-unmatched"].replace(rods=3, spring="unstretched")
    result = simulate(m)
    h = result.history
    frames = h.frames
    assert np.all(np.diff(h.time_s) > 0) and np.allclose(np.diff(h.time_s[:-1]), m.output_step_s)
    assert h.joint_positions_m.shape == (frames, 4, 2)
    assert h.hinge_tension_N.shape == (frames, 2) and h.rod_angles_deg.shape == (frames, 3)
    assert np.allclose(h.joint_positions_m[:, 0], h.probe_position_m)
    # orbiter = end of rod N plus the spring stretch along rod N
    gap = np.linalg.norm(h.orbiter_position_m - h.joint_positions_m[:, -1], axis=1)
    assert gap == pytest.approx(np.abs(h.spring_stretch_m), abs=1e-6)
    rod_lengths = np.linalg.norm(np.diff(h.joint_positions_m, axis=1), axis=2)
    assert rod_lengths == pytest.approx(m.tether_length_m / 3, rel=1e-12)
    assert np.all((h.rod_angles_deg > -180) & (h.rod_angles_deg <= 180))
    assert h.density_at_probe_kg_m3.max() > 1e3 * h.density_at_probe_kg_m3[0]
    assert result.summary.max_tension_N >= h.tension_at_orbiter_N.max() - 1e-9
    # the end is outside the atmosphere again, on the start radius
    r_cm = np.linalg.norm(h.cm_position_m, axis=1)
    assert r_cm[-1] == pytest.approx(r_cm[0], abs=1e-3)


def test_surface_impact_ends_cleanly(published):
    m = published["mars-matched"]
    low = m.replace(periapsis_radius_m=m.body.radius_m + 5e3)
    result = simulate(low)
    assert result.outcome == "surface impact"
    assert not result.summary.captured
    h = result.history
    points = np.vstack([h.joint_positions_m[-1], h.orbiter_position_m[-1:]])
    assert (
        np.linalg.norm(points, axis=1).min() <= m.body.radius_m < np.linalg.norm(h.joint_positions_m[0], axis=1).min()
    )
    assert "impact" in result.summary.message


def test_escape_is_reported(published):
    result = simulate(published["mars-matched"].replace(alpha0_deg=0.0, strength_factor=2.0))  # intact: no break
    assert result.outcome == "escape" and result.summary.e_final > 1.0
    assert result.summary.apoapsis_radius_m is None


def test_compression_is_reported(published):
    result = simulate(published["mars-matched"].replace(alpha0_deg=150.0, strength_factor=10.0))  # intact: no break
    assert result.outcome == "compression" and result.summary.min_tension_N < 0


def test_a_tether_trimmed_to_the_edge_of_compression_counts_as_taut(published):
    # T_min = 0 is the active constraint of the Jupiter optima: re-flown, they must not read "compression" by rounding
    base = published["jupiter-matched"].replace(strength_factor=2.0)  # intact: no break

    def flown(factor):
        return simulate(base.replace(spin_rate_rad_s=base.spin_rate_rad_s * factor))

    taut, slack = 1.0, 1.01  # spin factors with T_min +22 N and -55 N
    edge = COMPRESSION_TOLERANCE * flown(taut).summary.breaking_load_N
    for _ in range(40):
        middle = flown((taut + slack) / 2)
        if -edge < middle.summary.min_tension_N < 0.0:
            break
        taut, slack = ((taut + slack) / 2, slack) if middle.summary.min_tension_N >= 0.0 else (taut, (taut + slack) / 2)
    assert -edge < middle.summary.min_tension_N < 0.0
    assert middle.outcome == "captured" and acceptable(middle) and "SLACK" not in format_summary(middle)
    assert flown(1.01).outcome == "compression" and not acceptable(flown(1.01))


def test_streaming_delivers_growing_history_and_can_cancel(published):
    m = published["mars-matched"].replace(rods=3, spring="unstretched")
    seen = []
    result = simulate(m, on_frames=lambda hist, fraction: seen.append((hist.frames, fraction)))
    frames = [f for f, _ in seen]
    assert len(seen) > 5 and frames == sorted(frames) and frames[-1] == result.history.frames
    assert seen[-1][1] == 1.0
    calls = []
    with pytest.raises(SimulationCancelled):
        simulate(m, on_frames=lambda hist, fraction: calls.append(fraction), cancel=lambda: len(calls) >= 2)
    assert len(calls) == 2


def test_streaming_starts_only_after_stream_after_s(published):
    m = published["mars-matched"].replace(rods=3, spring="unstretched")
    whole = simulate(m)
    calls = []
    late = simulate(m, on_frames=lambda hist, fraction: calls.append(fraction), stream_after_s=60.0)
    assert calls == []  # done long before a minute: never streamed
    np.testing.assert_array_equal(late.history.tension_profile_N, whole.history.tension_profile_N)
    assert late.summary.e_final == whole.summary.e_final


def test_prestretched_start_carries_the_spin_tension(published):
    m = published["mars-matched"].replace(rods=3)
    unstretched = simulate(m.replace(spring="unstretched"))
    prestretched = simulate(m.replace(spring="prestretched"))
    assert unstretched.history.tension_at_orbiter_N[0] == pytest.approx(0.0, abs=1e-6)
    spin = prestretched.history.tension_at_orbiter_N
    assert spin[0] == pytest.approx(unstretched.summary.spin_tension_before_N, rel=0.02)
    assert prestretched.summary.spring == "prestretched"
    assert prestretched.summary.e_final != pytest.approx(unstretched.summary.e_final, abs=1e-4)


def test_exports(published, tmp_path):
    result = simulate(published["jupiter-matched"].replace(rods=2, spring="unstretched"))
    rows = result.to_csv().splitlines()
    header = rows[0].split(",")
    assert len(rows) == result.history.frames + 1
    for column in ("time_s", "tension_at_orbiter_N", "normal_at_probe_N", "hinge_tension_N_1", "rod_angles_deg_2"):
        assert column in header
    summary = json.loads(result.summary_json())
    assert summary["outcome"] == result.outcome and summary["rods"] == 2


def test_density_and_scale_height_factors_change_the_atmosphere_everywhere(published):
    m = published["mars-unmatched"].replace(output_step_s=10.0)
    nominal, denser = simulate(m).history, simulate(m.replace(density_factor=2.0)).history
    assert denser.density_at_probe_kg_m3[0] == pytest.approx(2.0 * nominal.density_at_probe_kg_m3[0], rel=1e-12)
    thicker = m.replace(scale_height_factor=1.1)
    atmosphere = thicker.body.atmosphere
    r = np.hypot(*simulate(thicker).history.probe_position_m[0])
    expected = atmosphere.density_ref_kg_m3 * math.exp(
        -(r - atmosphere.radius_ref_m) / (1.1 * atmosphere.scale_height_m)
    )
    assert simulate(thicker).history.density_at_probe_kg_m3[0] == pytest.approx(expected, rel=1e-12)
    assert simulate(m.replace(density_factor=1.3)).summary.e_final < simulate(m).summary.e_final  # more drag


def test_a_weaker_tether_breaks_and_a_sized_one_does_not(published):
    from tetherviz.design import size_tether

    m = published["mars-unmatched"].replace(output_step_s=5.0)
    flown = simulate(m).summary
    weak = simulate(m.replace(strength_factor=0.9)).summary
    assert weak.max_tension_N == flown.max_tension_N and weak.breaking_load_N == pytest.approx(
        0.9 * flown.breaking_load_N
    )
    assert weak.outcome == "break" and flown.outcome == "captured"
    sized = size_tether(m)
    assert sized.result.summary.outcome != "break"  # sized exactly to its load: intact
    margin = size_tether(m.replace(safety_factor=1.5)).result.summary
    assert margin.breaking_load_N / margin.max_tension_N == pytest.approx(1.5, rel=1e-5)


@pytest.mark.parametrize(
    "field, value",
    [("density_factor", 0.0), ("scale_height_factor", 20.0), ("strength_factor", -1.0), ("safety_factor", 0.5)],
)
def test_dispersion_factors_are_validated(published, field, value):
    from tetherviz import ParameterError

    with pytest.raises(ParameterError, match=f"{field}: .* outside the allowed range"):
        published["mars-matched"].replace(**{field: value})


def test_a_flight_only_summarised_recovers_two_frames_and_its_history_when_read(published, monkeypatch):
    """The history is recovered on first use, once, and equals the one a streamed flight recovers as it goes; a
    summary recovers only the two frames it reads; a pickled result carries its history."""
    from tetherviz.core.dynamics import TetherSystem

    recovered_rows = []
    recover = TetherSystem.recover
    monkeypatch.setattr(
        TetherSystem,
        "recover",
        lambda self, states, *rule: recovered_rows.append(len(states)) or recover(self, states, *rule),
    )
    lazy = simulate(published["mars-matched"])
    assert recovered_rows == [2]
    history = lazy.history
    assert lazy.history is history and sum(recovered_rows) == 2 + history.frames
    streamed = simulate(published["mars-matched"], on_frames=lambda history, fraction: None)
    for name, value in vars(streamed.history).items():
        np.testing.assert_array_equal(getattr(history, name), value, err_msg=name)
    assert lazy.summary.as_dict() | {"compute_time_s": 0} == streamed.summary.as_dict() | {"compute_time_s": 0}
    again = pickle.loads(pickle.dumps(simulate(published["mars-matched"])))
    np.testing.assert_array_equal(again.history.tension_profile_N, history.tension_profile_N)
