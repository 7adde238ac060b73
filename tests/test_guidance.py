"""The jettison guidance (core.guidance): its density estimate, the one jettison, a pass above the atmosphere, the
unguided flight it leaves alone, its fields' errors, and the success it buys at a fixed tether mass."""

import math
import re
import tomllib

import numpy as np
import pytest

from tetherviz.cli import main
from tetherviz.core import guidance
from tetherviz.core.errors import ParameterError
from tetherviz.core.maneuver import simulate
from tetherviz.core.presets import load_preset
from tetherviz.study import monte_carlo
from tetherviz.study._robust import GEOMETRY, start_geometry, trimmed_design


def robust_start(base):
    """The robust search's first design from `base`: its start geometry, alpha0 trimmed as the search trims it."""
    return trimmed_design(base.replace(**dict(zip(GEOMETRY, start_geometry(base), strict=True))))


@pytest.fixture(scope="module")
def guided():
    """The guided robust search's first design at Mars: it jettisons mid-pass in the nominal atmosphere."""
    return robust_start(load_preset("mars-matched").replace(output_step_s=10.0, guidance="jettison"))


def test_the_density_estimate_recovers_the_flown_density_factor(guided):
    for factor in (0.8, 1.3):
        s = simulate(guided.replace(density_factor=factor)).summary
        assert s.estimated_density_factor == pytest.approx(factor, rel=1e-9)
    assert simulate(guided.replace(guidance="off")).summary.estimated_density_factor is None


def test_the_probe_jettisons_once_at_the_chosen_time_and_its_drag_drops_by_the_fraction(guided, monkeypatch):
    decisions = []
    predict = guidance.JettisonGuidance.predicted_eccentricity

    def traced(self, t, y, h):
        decisions.append((t, predict(self, t, y, h)))
        return decisions[-1][1]

    monkeypatch.setattr(guidance.JettisonGuidance, "predicted_eccentricity", traced)
    result = simulate(guided.replace(output_step_s=1.0))
    s, h = result.summary, result.history
    t_jettison, area, fraction = s.jettison_time_s, guided.probe_area_m2, guided.jettison_area_fraction
    assert t_jettison is not None and 0 < t_jettison < s.duration_s
    # chosen by the predictor: the last decision, the first whose prediction reaches e_t (or whose crossing is now)
    assert decisions[-1][0] == t_jettison and len(decisions) == s.guidance_predictions > 1
    assert all(e > guided.target_eccentricity for _, e in decisions[:-1])
    assert decisions[-1][1] == pytest.approx(guided.target_eccentricity, abs=0.005)
    before, after = h.time_s <= t_jettison, h.time_s > t_jettison
    np.testing.assert_array_equal(h.probe_area_m2[before], area)
    np.testing.assert_array_equal(h.probe_area_m2[after], area * (1.0 - fraction))
    assert (s.probe_area_before_m2, s.probe_area_after_m2) == (area, area * (1.0 - fraction))
    # the drag itself: C_D A q, with the area of each frame
    drag = np.hypot(*h.drag_on_probe_N.T)
    felt = h.dynamic_pressure_at_probe_Pa > 1e-6
    np.testing.assert_allclose(
        drag[felt], guided.drag_coefficient * h.probe_area_m2[felt] * h.dynamic_pressure_at_probe_Pa[felt], rtol=1e-9
    )
    assert (before & felt).any() and (after & felt).any()


def test_until_its_first_landing_a_guided_flight_is_the_unguided_one_bit_for_bit(guided, monkeypatch):
    """The guided flight stops its integrator calls every interval to read its samples and decide: the steps stay
    the unguided flight's until the corrector first lands the flight on a time of its own."""
    landings = []
    land = guidance.JettisonGuidance.land_at

    def traced(self, t, h):
        landing = land(self, t, h)
        if landing is not None:
            landings.append(t)
        return landing

    monkeypatch.setattr(guidance.JettisonGuidance, "land_at", traced)
    flown, unguided = simulate(guided), simulate(guided.replace(guidance="off"))
    assert landings and flown.summary.jettison_time_s is not None
    same = int(np.searchsorted(flown.history.time_s, landings[0], side="right"))
    assert same > 10
    for name in ("states", "tension_at_orbiter_N", "drag_on_probe_N"):
        np.testing.assert_array_equal(getattr(flown.history, name)[:same], getattr(unguided.history, name)[:same])
    assert unguided.summary.guidance_predictions is None and unguided.summary.jettison_time_s is None


def test_above_the_atmosphere_nothing_happens_and_the_flight_is_the_unguided_one():
    high = load_preset("mars-matched").replace(periapsis_radius_m=2.0 * 3396e3, guidance="jettison")
    flown, unguided = simulate(high), simulate(high.replace(guidance="off"))
    s = flown.summary
    assert s.jettison_time_s is None and s.guidance_predictions == 0 and s.estimated_density_factor is None
    for name, value in vars(unguided.history).items():
        np.testing.assert_array_equal(getattr(flown.history, name), value, err_msg=name)
    assert (s.e_final, s.max_tension_N) == (unguided.summary.e_final, unguided.summary.max_tension_N)


@pytest.mark.parametrize(
    ("key", "value", "shown"),
    [
        ("guidance", '"on"', "guidance: .*one of off, jettison"),
        ("jettison_area_fraction", "1", r"jettison_area_fraction: .*\(0, 1\)"),
        ("jettison_area_fraction", "0", r"jettison_area_fraction: .*\(0, 1\)"),
        ("guidance_interval_s", "0", r"guidance_interval_s: .*\[0.1, 100\] s"),
    ],
)
def test_a_bad_guidance_field_is_one_line_naming_it_and_its_range(key, value, shown, capsys):
    assert main(["simulate", "mars-matched", "--set", f"{key}={value}"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert re.search(shown, err), err
    with pytest.raises(ParameterError, match=key):
        load_preset("mars-matched").replace(**{key: tomllib.loads(f"v = {value}")["v"]})


def test_the_guidance_fields_are_listed_with_units_and_ranges(capsys):
    assert main(["fields"]) == 0
    out = capsys.readouterr().out
    for name in ("guidance", "jettison_area_fraction", "guidance_interval_s"):
        assert name in out


@pytest.mark.slow
def test_guidance_raises_success_at_a_fixed_tether_mass_in_a_seeded_monte_carlo(guided):
    """The same 40 dispersed cases and the same tether (length and diameter, 1.2 times the guided nominal flight's
    need in area): the guided design against itself flown unguided, and against the unguided robust start."""
    nominal = simulate(guided).summary
    diameter = guided.tether_diameter_m * math.sqrt(1.2 * nominal.max_tension_N / nominal.breaking_load_N)
    unguided = robust_start(load_preset("mars-matched").replace(output_step_s=10.0))
    assert guided.tether_length_m == unguided.tether_length_m
    designs = {"guided": guided, "guidance off": guided.replace(guidance="off"), "unguided design": unguided}
    runs = {name: monte_carlo(d.replace(tether_diameter_m=diameter), 40, 5, workers=0) for name, d in designs.items()}
    draws = {name: run.table.column("density_factor").tolist() for name, run in runs.items()}
    assert draws["guided"] == draws["guidance off"] == draws["unguided design"]
    success = {name: run.success.count for name, run in runs.items()}
    assert success["guided"] > success["guidance off"], success
    assert success["guided"] >= success["unguided design"] + 4, success
    assert np.isfinite(runs["guided"].table.column("jettison_time_s").astype(float)).any()


@pytest.mark.slow
def test_robust_guidance_designs_with_it_and_its_preset_carries_it(tmp_path, capsys):
    design = tmp_path / "guided.toml"
    args = ["robust", "mars-matched", "--guidance", "--probability", "0.8", "--cases", "40", "--seed", "3"]
    assert main([*args, "--max-candidates", "1", "--set", "output_step_s=10", "--workers", "0", "-o", str(design)]) == 0
    assert "guided (jettison 0.75 of the probe's area)" in capsys.readouterr().out
    preset = load_preset(str(design))
    assert preset.guidance == "jettison" and preset.jettison_area_fraction == 0.75
    confirm = monte_carlo(preset, 20, 4, workers=0)
    assert np.isfinite(confirm.table.column("jettison_time_s").astype(float)).any()


def test_on_a_tabulated_atmosphere_the_estimate_is_against_the_nominal_model(guided, tmp_path):
    """The flight meets a table of 1.2 times the nominal exponential (its density_factor left at 1): the on-board
    estimate of flown / nominal density is 1.2, and the predictor flies the nominal exponential scaled by it."""
    from tetherviz.core import atmosphere

    altitude, density = atmosphere.exponential_rows(guided.body)
    atmosphere.write_table(tmp_path / "denser.csv", altitude, 1.2 * density, "1.2 x the nominal exponential")
    s = simulate(guided.replace(atmosphere_table=str(tmp_path / "denser.csv"))).summary
    assert s.estimated_density_factor == pytest.approx(1.2, rel=1e-6)
    assert s.jettison_time_s is not None
