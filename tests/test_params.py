"""Parameters and presets: validation names the field and the allowed range."""

from __future__ import annotations

import time

import pytest

from tetherviz import Maneuver, ParameterError, load_preset, save_preset
from tetherviz.core.params import apply_overrides
from tetherviz.core.presets import MAX_EXTENDS_DEPTH, MAX_PRESET_BYTES, PRESET_DIR, list_presets, to_toml
from tetherviz.study.published import PUBLISHED_RIGID

REQUIRED_KEYS = [
    "name",
    "description",
    "planet",
    "orbiter_mass_kg",
    "probe_mass_kg",
    "probe_area_m2",
    "orbiter_area_m2",
    "tether_length_m",
    "tether_diameter_m",
    "material",
    "rods",
    "spring",
    "alpha0_deg",
    "spin_rate_rad_s",
    "periapsis_radius_m",
    "start_before_periapsis_s",
    "target_eccentricity",
    "clearance_target_m",
    "drag_coefficient",
]


@pytest.mark.parametrize(
    "changes, field, words",
    [
        ({"tether_length_m": -5.0}, "tether_length_m", "(0, 1e+06] m"),
        ({"rods": 0}, "rods", "[1, 100]"),
        ({"planet": "Vulcan"}, "planet", "Mars"),
        ({"periapsis_radius_m": 3000e3}, "periapsis_radius_m", "above the surface of Mars"),
        ({"spring": "bouncy"}, "spring", "unstretched"),
        ({"atmosphere_rotation": "eastward"}, "atmosphere_rotation", "none, prograde, retrograde"),
        ({"material": "cheese"}, "material", "graphite"),
        ({"alpha0_deg": 270.0}, "alpha0_deg", "(-180, 180] deg"),
        ({"rods": 2.5}, "rods", "whole number"),
        ({"spin_rate_rad_s": "fast"}, "spin_rate_rad_s", "number"),
        ({"damper": "yes"}, "damper", "true or false"),
        ({"target_eccentricity": 1.0}, "target_eccentricity", "(0, 1)"),
        ({"tether_diameter_m": float("nan")}, "tether_diameter_m", "outside"),
        ({"planet": "Earth", "periapsis_radius_m": 6478e3}, "v_inf_m_s", "no Hohmann excess speed"),
        ({"start_before_periapsis_s": 1e5, "output_step_s": 0.01}, "output_step_s", "use at least 2 s"),
    ],
)
def test_bad_values_name_field_and_range(changes, field, words):
    with pytest.raises(ParameterError) as info:
        Maneuver(**changes)
    assert info.value.field == field
    assert str(info.value).startswith(f"{field}: ") and words in str(info.value)


def test_every_preset_loads_and_has_the_documented_keys():
    presets = list_presets()
    assert len(presets) >= 4
    for path in PRESET_DIR.glob("*.toml"):
        text = path.read_text()
        for key in REQUIRED_KEYS:
            assert f"\n{key} = " in f"\n{text}", (path.name, key)


def test_preset_round_trip(tmp_path):
    m = load_preset("jupiter-matched").replace(rods=7, spring="prestretched", description='say "hi"\nthere')
    path = save_preset(m, tmp_path / "x.toml")
    assert load_preset(path) == m
    assert not list(tmp_path.glob(".*tmp"))  # the temporary file was renamed away


def test_malformed_preset_files(tmp_path):
    broken = tmp_path / "broken.toml"
    broken.write_text("planet = Mars\n")  # unquoted string
    with pytest.raises(ParameterError, match="not valid TOML"):
        load_preset(broken)
    unknown = tmp_path / "unknown.toml"
    unknown.write_text(to_toml(Maneuver()) + "warp_factor = 9\n")
    with pytest.raises(ParameterError, match="warp_factor: unknown parameter"):
        load_preset(unknown)
    bad_range = tmp_path / "range.toml"
    bad_range.write_text(to_toml(Maneuver()).replace("rods = 1", "rods = 0"))
    with pytest.raises(ParameterError, match=r"rods: .*\[1, 100\].*range.toml"):
        load_preset(bad_range)
    with pytest.raises(ParameterError, match="available: .*mars-matched"):
        load_preset("no-such-preset")


def test_overrides_parse_toml_values():
    m = apply_overrides(
        Maneuver(), ["rods=3", 'spring="unstretched"', "damper=false", "planet=Jupiter", "periapsis_radius_m=71877e3"]
    )
    assert (m.rods, m.spring, m.damper, m.planet) == (3, "unstretched", False, "Jupiter")
    with pytest.raises(ParameterError, match="nonsense: unknown parameter"):
        apply_overrides(Maneuver(), ["nonsense=1"])
    with pytest.raises(ParameterError, match="expected KEY=VALUE"):
        apply_overrides(Maneuver(), ["rods"])


def test_derived_quantities():
    m = load_preset("mars-matched")
    assert m.model == "rigid" and m.replace(rods=3, spring="unstretched").model == "flexible"
    assert m.replace(rods=3).model == "pinned-chain"
    published = PUBLISHED_RIGID["mars-matched"]
    assert m.tether_mass_kg == pytest.approx(published.mass_kg, abs=0.2)
    assert m.breaking_load_N == pytest.approx(3.6e9 * 3.14159265 * published.tether_diameter_m**2 / 4)


def test_the_excess_speed_flown_is_the_given_one_or_the_hohmann_value():
    m = Maneuver(planet="Mars")
    assert m.v_inf_m_s == 0.0 and m.effective_v_inf_m_s == m.body.hohmann_v_inf_m_s
    assert m.replace(v_inf_m_s=3000.0).effective_v_inf_m_s == 3000.0


def test_saved_files_are_readable_like_any_other(tmp_path):
    import os
    import stat

    path = save_preset(Maneuver(), tmp_path / "shared.toml")
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask


QUICK_S = 5.0  # a hang, not a speed: a refusal takes ~2 ms, the old deep recursion took 47 s (0.5 s seen under load)


def refused(load, *args) -> ParameterError:
    """The ParameterError that `load(*args)` raises, within QUICK_S."""
    started = time.perf_counter()
    with pytest.raises(ParameterError) as info:
        load(*args)
    assert time.perf_counter() - started < QUICK_S, str(info.value)
    assert "\n" not in str(info.value) and len(str(info.value)) < 1000
    return info.value


def extending(tmp_path, name: str, lines: str) -> str:
    path = tmp_path / f"{name}.toml"
    path.write_text(f'extends = "mars-matched"\n{lines}\n')
    return str(path)


@pytest.mark.parametrize(
    "lines, field, words",
    [
        ("planet = " + "[" * 5000 + "]" * 5000, "planet", "nested too deeply; allowed: one of Venus"),
        ("probe_mass_kg = " + "9" * 400, "probe_mass_kg", "401 digits is outside the allowed range (0, 1e+06] kg"),
        ("rods = " + "9" * 400, "rods", "401 digits is outside the allowed range [1, 100]"),
        ("probe_mass_kg = " + "9" * 5001, "probe_mass_kg", "4300 digits is outside the allowed range (0, 1e+06] kg"),
        ("spin_rate = 0.018", "spin_rate", "did you mean 'spin_rate_rad_s'?"),
        ("planet = 7", "planet", "expected text, got 7"),
        ("description = '" + "x" * 5000 + "'", "description", "at most 4000"),
        ("planet = '" + "x" * 100_000 + "'", "planet", "unknown body 'xxx"),
    ],
)
def test_hostile_preset_values_are_one_line_naming_file_field_and_range(tmp_path, lines, field, words):
    path = extending(tmp_path, "hostile", lines)
    error = refused(load_preset, path)
    assert error.field == field and words in str(error) and path in str(error)


def test_a_preset_too_large_is_refused_before_it_is_parsed(tmp_path):
    path = extending(tmp_path, "huge", "#" * MAX_PRESET_BYTES)
    assert "larger than 1,000,000 bytes" in str(refused(load_preset, path))


def test_extends_chains_are_bounded_and_cycles_found(tmp_path):
    (tmp_path / "c0.toml").write_text('extends = "mars-matched"\nrods = 1\n')
    for i in range(1, 3000):
        (tmp_path / f"c{i}.toml").write_text(f'extends = "c{i - 1}.toml"\n')
    assert load_preset(tmp_path / f"c{MAX_EXTENDS_DEPTH - 2}.toml").description == "c13.toml with changes"
    error = refused(load_preset, tmp_path / f"c{MAX_EXTENDS_DEPTH - 1}.toml")
    assert error.field == "extends" and "more than 16 presets" in str(error)
    assert "more than 16 presets" in str(refused(load_preset, tmp_path / "c2999.toml"))
    (tmp_path / "a.toml").write_text('extends = "b.toml"\n')
    (tmp_path / "b.toml").write_text('extends = "a.toml"\n')
    assert "a.toml extends itself (a.toml -> b.toml -> a.toml)" in str(refused(load_preset, tmp_path / "a.toml"))
    (tmp_path / "far.toml").write_text("extends = '" + "x" * 5000 + "'\n")
    assert "no preset file or name 'xxx" in str(refused(load_preset, tmp_path / "far.toml"))


@pytest.mark.parametrize(
    "assignment, field, words",
    [
        ("spin_rate=0.018", "spin_rate", "unknown parameter (did you mean 'spin_rate_rad_s'?)"),
        ("probe_mass_kg=" + "9" * 400, "probe_mass_kg", "401 digits is outside the allowed range (0, 1e+06] kg"),
        ("rods=" + "9" * 400, "rods", "allowed range [1, 100]"),
        ("rods=1e300", "rods", "allowed range [1, 100]"),
        ("tether_length_m=" + "9" * 5001, "tether_length_m", "4300 digits is outside the allowed range (0, 1e+06] m"),
        ("planet=" + "[" * 5000, "planet", "nested too deeply; allowed: one of"),
        ("planet=" + "[" * 5000 + "]" * 5000, "planet", "nested too deeply"),
        ("x" * 5000 + "=1", "'xxx", "unknown parameter"),
    ],
)
def test_hostile_overrides_are_one_line_naming_field_and_range(assignment, field, words):
    error = refused(apply_overrides, Maneuver(), [assignment])
    assert error.field.startswith(field) and words in str(error)


def test_parameter_error_carries_range_and_unit():
    with pytest.raises(ParameterError) as info:
        Maneuver(tether_length_m=-5.0)
    assert (info.value.allowed, info.value.unit) == ("(0, 1e+06]", "m")
    assert str(info.value) == "tether_length_m: -5.0 is outside the allowed range (0, 1e+06] m"
    with pytest.raises(ParameterError) as info:
        Maneuver(planet="Vulcan")
    assert info.value.allowed.startswith("Venus, Earth, Mars") and info.value.unit is None
