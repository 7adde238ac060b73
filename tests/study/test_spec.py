"""What varies in a study: --vary axes, dispersion files, and the per-case random streams."""

import math

import numpy as np
import pytest

from tetherviz.core.errors import ParameterError
from tetherviz.study import DEFAULT_DISPERSIONS, StudySpec, load_dispersions, parse_axis
from tetherviz.study._spec import parse_dispersion


def test_axis_parses_and_grid_varies_first_key_slowest(rigid):
    spec = StudySpec.grid(rigid, [parse_axis("spin_rate_rad_s=0.016:0.018:3"), parse_axis("rods=1:3:2")])
    assert spec.cases == 6
    inputs = spec.all_inputs()
    assert inputs[:2] == [{"spin_rate_rad_s": 0.016, "rods": 1}, {"spin_rate_rad_s": 0.016, "rods": 3}]
    assert [spec.case_inputs(i) for i in range(6)] == inputs
    assert isinstance(inputs[0]["rods"], int)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("spin_rat=0:1:3", "spin_rat: unknown parameter; allowed: orbiter_mass_kg"),
        ("planet=0:1:3", "planet: not a number that can be varied; allowed:"),
        ("spin_rate_rad_s=0:1", "expected KEY=START:STOP:COUNT"),
        ("spin_rate_rad_s=a:1:3", "expected KEY=START:STOP:COUNT"),
        ("spin_rate_rad_s=0:1:0", "COUNT must be at least 1"),
    ],
)
def test_bad_axis_names_what_is_wrong(text, message):
    with pytest.raises(ParameterError, match=message):
        parse_axis(text)


def test_axis_outside_allowed_range_is_refused_before_flying(rigid):
    with pytest.raises(ParameterError, match=r"spin_rate_rad_s: 2.0 is outside the allowed range \[-1, 1\] rad/s"):
        StudySpec.grid(rigid, [parse_axis("spin_rate_rad_s=0.01:2:3")])


def test_default_dispersions_are_the_spec_values():
    by_field = {d.field: d for d in load_dispersions()}
    assert by_field["density_factor"].distribution == "lognormal"
    assert math.exp(by_field["density_factor"].width) == pytest.approx(1.3)
    assert (by_field["periapsis_radius_m"].width, by_field["periapsis_radius_m"].relative) == (300.0, False)
    assert (by_field["spin_rate_rad_s"].width, by_field["spin_rate_rad_s"].relative) == (0.01, True)
    assert (by_field["alpha0_deg"].width, by_field["alpha0_deg"].relative) == (0.5, False)
    assert (by_field["probe_area_m2"].width, by_field["probe_area_m2"].relative) == (0.05, True)
    assert by_field["scale_height_factor"].width == 0.03
    assert by_field["strength_factor"].width == 0.05
    assert DEFAULT_DISPERSIONS.parent.name == "dispersions"  # not a maneuver preset: kept out of presets/*.toml


@pytest.mark.parametrize(
    ("name", "entry", "message"),
    [
        ("densty_factor", {"distribution": "normal", "sigma": 0.1}, "densty_factor: unknown parameter; allowed:"),
        ("rods", {"distribution": "normal", "sigma": 1}, "rods: not a number that can be varied"),
        ("density_factor", {"distribution": "gauss", "sigma": 0.1}, "'gauss' is not one of normal, uniform, lognormal"),
        ("density_factor", {"distribution": "normal"}, "needs exactly one of sigma or relative_sigma"),
        ("density_factor", {"distribution": "normal", "sigma": 0.1, "relative_sigma": 0.1}, "exactly one of"),
        ("density_factor", {"distribution": "uniform", "sigma": 0.1}, "not a parameter of a uniform distribution"),
        ("density_factor", {"distribution": "lognormal", "sigma_log": -1}, "-1 is outside the allowed range"),
        ("density_factor", {"distribution": "normal", "sigma": "big"}, "expected a number from 0 to 99.99, got 'big'"),
        ("density_factor", 0.3, "expected a table"),
    ],
)
def test_malformed_dispersion_names_field_and_what_is_allowed(name, entry, message):
    with pytest.raises(ParameterError, match=message):
        parse_dispersion(name, entry)


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        (
            'distribution = "lognormal"\nsigma_log = 300',
            "sigma_log: 300 is outside the allowed range: expected a number from 0 to 3",
        ),
        (
            'distribution = "normal"\nsigma = ' + "9" * 400,
            r"sigma: 9999.*9999 is outside the allowed range: expected a number from 0 to 99.99",
        ),
        ('distribution = "normal"\nsigma = -0.1', "sigma: -0.1 is outside the allowed range"),
        ('distribution = "normal"\nsigma = inf', "sigma: inf is outside the allowed range"),
        (
            'distribution = "uniform"\nrelative_half_width = 2.5',
            "relative_half_width: 2.5 is outside the allowed range: expected a number from 0 to 1",
        ),
        ('distribution = "normal"\nsigma = [[[1]]]', r"sigma: expected a number from 0 to 99.99, got \[\[\[1\]\]\]"),
    ],
)
def test_absurd_dispersion_widths_are_refused_in_one_line(tmp_path, entry, message):
    path = tmp_path / "d.toml"
    path.write_text(f"[density_factor]\n{entry}\n")
    with pytest.raises(ParameterError, match=f"^density_factor.{message}") as error:
        load_dispersions(path)
    assert "\n" not in str(error.value) and len(str(error.value)) < 200


def test_deeply_nested_dispersion_file_is_one_line(tmp_path):
    path = tmp_path / "d.toml"
    path.write_text("x = " + "[" * 100_000 + "]" * 100_000 + "\n")
    with pytest.raises(ParameterError, match="^dispersions: .* nests too deeply"):
        load_dispersions(path)


def test_dispersion_file_errors(tmp_path):
    with pytest.raises(ParameterError, match="no such file"):
        load_dispersions(tmp_path / "missing.toml")
    broken = tmp_path / "broken.toml"
    broken.write_text("[density_factor\n")
    with pytest.raises(ParameterError, match="is not valid TOML"):
        load_dispersions(broken)


def test_each_case_draws_its_own_stream(rigid):
    spec = StudySpec.random(rigid, load_dispersions(), 50, seed=7)
    children = np.random.SeedSequence(7).spawn(50)
    for index in (0, 13, 49):
        rng = np.random.default_rng(children[index])
        expected = {d.field: d.draw(getattr(rigid, d.field), rng) for d in spec.dispersions if d.scalar}
        assert spec.case_inputs(index) == expected  # the same as SeedSequence(seed).spawn()[index]
    assert spec.case_inputs(3) == StudySpec.random(rigid, load_dispersions(), 5, seed=7).case_inputs(3)
    assert spec.case_inputs(3) != StudySpec.random(rigid, load_dispersions(), 5, seed=8).case_inputs(3)


def test_distributions_have_their_documented_shape(rigid, tmp_path):
    path = tmp_path / "d.toml"
    path.write_text(
        '[density_factor]\ndistribution = "lognormal"\nsigma_log = 0.2\n'
        '[alpha0_deg]\ndistribution = "uniform"\nhalf_width = 2.0\n'
        '[probe_area_m2]\ndistribution = "normal"\nrelative_sigma = 0.1\n'
    )
    spec = StudySpec.random(rigid, load_dispersions(path), 4000, seed=1)
    draws = spec.all_inputs()
    density = np.array([d["density_factor"] for d in draws])
    alpha = np.array([d["alpha0_deg"] for d in draws]) - rigid.alpha0_deg
    area = np.array([d["probe_area_m2"] for d in draws]) / rigid.probe_area_m2
    assert np.median(density) == pytest.approx(1.0, abs=0.02)
    assert np.std(np.log(density)) == pytest.approx(0.2, rel=0.05)
    assert alpha.min() >= -2.0 and alpha.max() <= 2.0 and np.std(alpha) == pytest.approx(2 / math.sqrt(3), rel=0.05)
    assert np.std(area) == pytest.approx(0.1, rel=0.05)


def test_spec_survives_the_file_metadata(rigid):
    spec = StudySpec.random(rigid, load_dispersions(), 10, seed=3)
    again = StudySpec.from_saved(spec.base_toml(), spec.to_json())
    assert again == spec and again.all_inputs() == spec.all_inputs()
    grid = StudySpec.grid(rigid, [parse_axis("density_factor=0.5:2:4")], trim=True)
    assert StudySpec.from_saved(grid.base_toml(), grid.to_json()) == grid


PROFILE = '[density_perturbation]\ndistribution = "profile"\namplitude = {}\ncorrelation_length_m = 5000.0\n'


def _without_profile(tmp_path):
    """The default dispersion file less its density-perturbation entry, as it was before it."""
    text = DEFAULT_DISPERSIONS.read_text().split("[density_perturbation]")[0]
    (tmp_path / "before.toml").write_text(text)
    return load_dispersions(tmp_path / "before.toml")


def test_the_default_profile_is_off_and_changes_no_draw(rigid, tmp_path):
    default = StudySpec.random(rigid, load_dispersions(), 20, seed=5)
    before = StudySpec.random(rigid, _without_profile(tmp_path), 20, seed=5)
    assert next(d for d in default.dispersions if not d.scalar).width == 0.0
    assert default.all_inputs() == before.all_inputs() and default.input_keys == before.input_keys


def test_a_profile_gives_every_case_its_own_seed_and_leaves_the_other_draws(rigid, tmp_path):
    (tmp_path / "p.toml").write_text(DEFAULT_DISPERSIONS.read_text().split("[density_perturbation]")[0])
    with (tmp_path / "p.toml").open("a") as file:
        file.write(PROFILE.format(0.1))
    spec = StudySpec.random(rigid, load_dispersions(tmp_path / "p.toml"), 20, seed=5)
    before = StudySpec.random(rigid, _without_profile(tmp_path), 20, seed=5).all_inputs()
    inputs = spec.all_inputs()
    seeds = [case.pop("density_perturbation_seed") for case in inputs]
    assert len(set(seeds)) == 20 and seeds == [c["density_perturbation_seed"] for c in spec.all_inputs()]
    for case, old in zip(inputs, before, strict=True):
        assert case == {**old, "density_perturbation": 0.1, "density_perturbation_length_m": 5000.0}
    assert "density_perturbation_seed" in spec.input_keys
    again = StudySpec.from_saved(spec.base_toml(), spec.to_json())
    assert again == spec and again.all_inputs() == spec.all_inputs()


@pytest.mark.parametrize(
    ("name", "entry", "message"),
    [
        ("density_factor", {"distribution": "profile", "amplitude": 0.1}, '"profile" disperses only'),
        ("density_perturbation", {"distribution": "profile", "amplitude": 0.1}, "needs both amplitude and"),
        ("density_perturbation", {"distribution": "profile", "amplitude": 2, "correlation_length_m": 5e3}, "2 is out"),
        (
            "density_perturbation",
            {"distribution": "profile", "amplitude": 0.1, "correlation_length_m": 10},
            r"correlation_length_m: 10 is outside the allowed range \[1000, 1e\+06\] m",
        ),
        ("density_perturbation", {"distribution": "profile", "amplitude": 0.1, "sigma": 1}, "not a parameter of a"),
    ],
)
def test_a_bad_profile_names_what_is_wrong(name, entry, message):
    with pytest.raises(ParameterError, match=message):
        parse_dispersion(name, entry)
