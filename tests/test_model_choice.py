"""The model a run uses is the model its user chose, and every summary names it."""

import pytest

from tetherviz import ParameterError, load_preset, simulate, with_model
from tetherviz.core.params import apply_overrides
from tetherviz.core.result import format_summary, model_label


@pytest.fixture(scope="module")
def rigid():
    return load_preset("jupiter-unmatched")


def test_setting_rods_on_a_rigid_preset_selects_the_flexible_model(rigid):
    chosen = apply_overrides(rigid, ["rods=3"])
    assert (chosen.model, chosen.rods, chosen.spring) == ("flexible", 3, "unstretched")
    assert chosen == with_model(rigid, "flexible", 3)


def test_a_pinned_chain_is_chosen_explicitly(rigid):
    pinned = apply_overrides(rigid, ["rods=3", "spring=locked"])
    assert pinned.model == "pinned-chain"
    assert pinned == with_model(rigid, "pinned-chain", 3)
    with pytest.raises(ParameterError, match="rods"):
        with_model(rigid, "pinned-chain", 1)


def test_rods_out_of_range_are_named(rigid):
    with pytest.raises(ParameterError, match="rods.*outside the allowed range"):
        apply_overrides(rigid, ["rods=101"])


def test_every_summary_names_its_model(rigid):
    flexible = simulate(apply_overrides(rigid, ["rods=3"]))
    pinned = simulate(apply_overrides(rigid, ["rods=3", "spring=locked"]))
    assert model_label(flexible.summary) == "flexible, 3 rods, spring unstretched"
    assert model_label(pinned.summary) == "pinned chain, 3 rods, no spring"
    assert "pinned chain" in format_summary(pinned) and "pinned chain" not in format_summary(flexible)
    # the two models are different physics: the spring carries the load the pinned chain snaps with
    assert pinned.summary.max_tension_N > 1.3 * flexible.summary.max_tension_N
