"""The readouts' words, without a browser: the outcome up front, the glossary, the compare table, the notes."""

from __future__ import annotations

import pytest

from tetherviz import load_preset, simulate
from tetherviz.core.environment import get_body
from tetherviz.core.result import summary_notes
from tetherviz.explorer import DEFAULT_PRESET
from tetherviz.explorer._readouts import (
    GLOSSARY,
    comparison_markdown,
    difference_text,
    glossary_markdown,
    outcome_sentence,
    readouts_markdown,
)


@pytest.fixture(scope="module")
def published_break():
    return simulate(load_preset("mars-matched"))  # F_max 101.3 % of the breaking load


def test_the_explorer_opens_on_a_maneuver_that_captures():
    result = simulate(load_preset(DEFAULT_PRESET))
    assert result.summary.outcome == "captured"
    assert readouts_markdown(result).startswith("**Captured**: ")
    if not result.summary.apoapsis_within_limit:  # the e_f row says "not a success": the sentence says why
        assert "beyond Mars's sphere of influence" in outcome_sentence(result)


def test_a_design_that_breaks_says_why_in_one_plain_sentence_first(published_break):
    first = readouts_markdown(published_break).split("\n")[0]
    assert first == outcome_sentence(published_break)
    assert first.startswith("**Breaks**: ") and "101.3 % of its breaking load" in first and "snap" in first
    assert first.count(". ") == 0 and first.endswith(".")  # one sentence


def test_a_surface_impact_names_the_end_that_hit():
    mars = load_preset("mars-unmatched")
    result = simulate(mars.replace(periapsis_radius_m=mars.body.radius_m + 20e3, alpha0_deg=0.0, output_step_s=5.0))
    assert result.summary.outcome == "surface impact"
    assert result.history.altitude_orbiter_m[-1] <= 0.0 < result.history.altitude_probe_m[-1]  # the orbiter hit
    assert "the orbiter reached Mars's surface" in outcome_sentence(result)


@pytest.mark.parametrize("term", ["e_f", "F_max", "T_min", "clearance", "alpha_min", "compression"])
def test_every_word_of_the_readouts_is_explained_on_screen(published_break, term):
    assert f"**{term}**: {GLOSSARY[term]}." in glossary_markdown()
    if term != "compression":  # a word of the notes, not a label
        assert f'title="{GLOSSARY[term]}"' in readouts_markdown(published_break).replace("&#x27;", "'")


def test_a_difference_that_rounds_to_nothing_is_written_0(published_break):
    assert (
        difference_text(-1e-9, 7) == "0"
        and difference_text(0.12, 3) == "+0.120"
        and difference_text(-3.04, 1) == "-3.0"
    )
    table = comparison_markdown(published_break, published_break)
    assert "-0.0" not in table and "+0.0" not in table


def test_each_note_is_a_line_of_its_own():
    mars = load_preset("mars-unmatched")
    old, venus = mars.body.atmosphere, get_body("Venus").atmosphere
    depth = (mars.periapsis_radius_m - old.radius_ref_m) / old.scale_height_m
    result = simulate(
        mars.replace(
            planet="Venus", v_inf_m_s=0.0, periapsis_radius_m=venus.radius_ref_m + depth * venus.scale_height_m
        )
    )
    notes = summary_notes(result)
    assert len(notes) >= 2  # they ran together into one paragraph
    lines = readouts_markdown(result).split("\n")
    for note in notes:
        assert f"- _Note: {note}._" in lines
