"""Sobol' sensitivity: the sample has the dispersions' distributions, and the indices find a known driver."""

import numpy as np
import pytest

from tetherviz.core.errors import ParameterError
from tetherviz.study import Dispersion, check_samples, sensitivity

# Only the density is wide; the other inputs move by a millionth: success and e_f are the density's alone.
ONE_DRIVER = (
    Dispersion("density_factor", "lognormal", 0.3, True),
    Dispersion("spin_rate_rad_s", "normal", 1e-6, True),
    Dispersion("probe_area_m2", "uniform", 1e-6, True),
)
INDEX_TOLERANCE = 0.25  # the 95 % bootstrap half-widths at 64 samples are about this wide
NEGLIGIBLE = 0.02


@pytest.fixture(scope="module")
def one_driver(rigid):
    """A tether that never breaks, at the knife edge of capture: the density decides success (64 x 5 flights)."""
    return sensitivity(rigid.replace(strength_factor=3.0), samples=64, seed=3, dispersions=ONE_DRIVER, workers=0)


def test_the_one_input_that_decides_success_takes_all_the_variance(one_driver):
    assert len(one_driver.table) == 64 * (3 + 2) and one_driver.complete
    assert 0.2 < one_driver.success.p < 0.8  # success varies: there is variance to attribute
    for output in ("success", "e_final"):
        density = one_driver.indices[output]["density_factor"]
        assert density.total == pytest.approx(1.0, abs=INDEX_TOLERANCE), output
        assert density.first_order == pytest.approx(1.0, abs=INDEX_TOLERANCE), output
        for name in ("spin_rate_rad_s", "probe_area_m2"):
            other = one_driver.indices[output][name]
            assert abs(other.total) < NEGLIGIBLE and abs(other.first_order) < NEGLIGIBLE, (output, name, other)


def test_json_shape(one_driver):
    data = one_driver.to_dict()
    assert data["cases"] == 320 and data["samples"] == 64 and data["seed"] == 3
    assert data["success"].keys() == {"count", "p", "ci95"}
    assert set(data["indices"]) == {"success", "max_tension_over_breaking_load", "e_final"}
    assert data["indices"]["success"]["density_factor"].keys() == {"S1", "S1_ci95", "ST", "ST_ci95"}


@pytest.mark.parametrize("dispersion", [*ONE_DRIVER, Dispersion("alpha0_deg", "normal", 0.5, False)])
def test_the_sample_has_the_distribution_a_monte_carlo_draws(dispersion):
    """The inverse CDF of each dispersion, at probabilities p, against the p-quantiles of its random draws."""
    rng = np.random.default_rng(0)
    draws = np.array([dispersion.draw(2.0, rng) for _ in range(20_000)])
    probabilities = np.array([0.05, 0.25, 0.5, 0.75, 0.95])
    mapped = [dispersion.quantile(2.0, p) for p in probabilities]
    spread = np.quantile(draws, 0.95) - np.quantile(draws, 0.05)
    assert np.allclose(mapped, np.quantile(draws, probabilities), atol=0.02 * spread)


@pytest.mark.parametrize("samples", [0, 4, 100, 255])
def test_samples_must_be_a_power_of_two(samples):
    with pytest.raises(ParameterError, match="samples: expected a power of 2, at least 8"):
        check_samples(samples)


def test_a_stopped_study_gives_no_indices_and_says_why(rigid):
    result = sensitivity(rigid, samples=8, dispersions=ONE_DRIVER, workers=0, cancel=lambda: True)
    assert not result.complete and result.indices == {}
    assert all(why.startswith("the study is incomplete") for why in result.missing.values())


def test_the_figure_draws_both_indices_in_colour_blind_safe_colours(one_driver, tmp_path):
    from PIL import Image

    from tetherviz.display import OKABE_ITO
    from tetherviz.study import plot_sensitivity

    image = np.asarray(Image.open(plot_sensitivity(one_driver, tmp_path / "s.png")).convert("RGB")).reshape(-1, 3)
    shown = {tuple(int(c) for c in rgb) for rgb in image}
    for name in ("blue", "orange"):  # S1 and ST bars
        assert tuple(OKABE_ITO[name]) in shown, name


def test_flights_that_fail_leave_their_outputs_without_indices(rigid):
    """A diameter drawn below zero cannot be flown: an error row, not a success, and no F_max or e_f to attribute."""
    too_wide = (
        Dispersion("tether_diameter_m", "normal", 0.002, False),
        Dispersion("density_factor", "lognormal", 0.3, True),
    )
    result = sensitivity(rigid, samples=8, dispersions=too_wide, workers=0)
    errors = result.table.outcome_counts()["error"]
    assert 0 < errors < len(result.table)
    for output in ("max_tension_over_breaking_load", "e_final"):
        assert (
            result.missing[output]
            == f"{errors} flights have no value (cases that failed: see the table's error column)"
        )


def test_every_panel_with_indices_names_the_inputs_even_when_the_first_has_none(one_driver, tmp_path, monkeypatch):
    import dataclasses

    from tetherviz.study import _plots, plot_sensitivity

    first = next(iter(one_driver.indices))
    without_first = dataclasses.replace(
        one_driver,
        indices={k: v for k, v in one_driver.indices.items() if k != first},
        missing={**one_driver.missing, first: "every flight gives 0: no variance to attribute"},
    )
    drawn = []
    monkeypatch.setattr(_plots, "_save", lambda fig, path: drawn.append(fig) or path)
    plot_sensitivity(without_first, tmp_path / "s.png")
    (figure,) = drawn
    figure.canvas.draw()
    panels = [ax for ax in figure.axes if ax.axison and ax.get_yticks().size]
    assert panels
    for ax in panels:
        assert [t.get_text() for t in ax.get_yticklabels()] == list(one_driver.inputs)
