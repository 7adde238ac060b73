"""Study figures tell outcomes apart without relying on hue alone: Okabe-Ito colours and a marker each."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from tetherviz.display import OKABE_ITO, hex_colour
from tetherviz.study import STUDY_OUTCOMES, monte_carlo
from tetherviz.study._plots import OUTCOME_COLORS, OUTCOME_MARKERS, plot_monte_carlo


def test_every_outcome_has_its_own_okabe_ito_colour_and_marker():
    okabe_ito = {hex_colour(rgb) for rgb in OKABE_ITO.values()}
    assert set(OUTCOME_COLORS) == set(OUTCOME_MARKERS) == set(STUDY_OUTCOMES)
    assert set(OUTCOME_COLORS.values()) <= okabe_ito
    assert len(set(OUTCOME_COLORS.values())) == len(set(OUTCOME_MARKERS.values())) == len(STUDY_OUTCOMES)


@pytest.fixture(scope="module")
def odds(rigid):
    return monte_carlo(rigid.replace(auto_size=True), cases=60, seed=1, workers=0)


def _pixels(path) -> set[tuple[int, int, int]]:
    return {tuple(int(c) for c in rgb) for rgb in np.asarray(Image.open(path).convert("RGB")).reshape(-1, 3)}


def test_monte_carlo_figure_draws_each_outcome_in_its_colour(odds, tmp_path):
    shown = _pixels(plot_monte_carlo(odds, tmp_path / "odds.png"))
    rgb_of = {hex_colour(rgb): rgb for rgb in OKABE_ITO.values()}
    for name, outcome in odds.outcomes.items():
        if outcome.count:  # its share bar is solid in the outcome's colour
            assert rgb_of[OUTCOME_COLORS[name]] in shown, name
