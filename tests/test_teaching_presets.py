"""The teaching presets say only what the model shows: each is flown and every claim of its description checked.

The claims are declared once, in `tetherviz.study.teaching`; `tools/make_teaching_presets.py` writes the
descriptions from them, so a preset whose description is not its claims' words is stale.
"""

from __future__ import annotations

import pytest

from tetherviz.core.maneuver import simulate
from tetherviz.core.presets import PRESET_DIR, load_preset
from tetherviz.study.teaching import TEACHING

PRESETS = {preset.name: preset for preset in TEACHING}


def test_every_teaching_preset_file_is_declared():
    assert sorted(path.stem for path in PRESET_DIR.glob("teach-*.toml")) == sorted(PRESETS)


@pytest.mark.parametrize("name", PRESETS)
def test_the_description_is_the_claims(name):
    assert load_preset(name).description == PRESETS[name].description, (
        f"{name}: description out of date; run `python tools/make_teaching_presets.py`"
    )


@pytest.mark.parametrize("name", PRESETS)
def test_every_claim_holds_in_flight(name):
    checked = PRESETS[name].check(simulate(load_preset(name)))
    failing = {words: measured for words, (measured, holds) in checked.items() if not holds}
    assert not failing, f"{name}: claims the flight does not show (claim: measured): {failing}"


def test_a_claim_that_the_flight_contradicts_fails():
    """The check can fail: the matched pair's 'tether stays straight' is false for the unmatched probe."""
    straight = PRESETS["teach-matched-vs-unmatched-matched"]
    checked = straight.check(simulate(load_preset("teach-matched-vs-unmatched-unmatched")))
    assert not all(holds for _, holds in checked.values())
