"""Lessons say only what the model shows (every step flown and its claims checked), and a lesson file is
untrusted input: every refusal is one line naming the step and the field."""

from __future__ import annotations

import functools

import pytest

from tetherviz.core.errors import ParameterError
from tetherviz.core.maneuver import simulate
from tetherviz.core.presets import MAX_PRESET_BYTES, load_preset
from tetherviz.study.lessons import LESSON_DIR, MAX_STEPS, MOMENTS, lesson_names, load_lesson
from tetherviz.study.teaching import WATCHED, WATCHED_BENDING, watch_numbers

BENDING = load_lesson("bending")


@functools.cache
def flight(preset: str):
    return simulate(load_preset(preset))


def test_the_bending_lesson_has_five_to_eight_steps_each_with_a_question_and_a_check():
    assert 5 <= len(BENDING.steps) <= 8
    assert all(step.watch and step.ask.endswith("?") and step.claims for step in BENDING.steps)


@pytest.mark.parametrize("number", range(1, len(BENDING.steps) + 1))
def test_every_claim_of_every_step_holds_in_flight(number):
    step = BENDING.steps[number - 1]
    result = flight(step.preset)
    failing = {words: measured for words, (measured, holds) in step.check(result).items() if not holds}
    assert not failing, f"step {number} ({step.title}): claims the flight does not show: {failing}"
    if step.opens_at not in MOMENTS:  # a time in seconds lies within the flight, not clamped to its end
        assert step.opening_time_s(result) == step.opens_at


def test_a_claim_the_flight_contradicts_fails():
    """The check can fail: step 6's straight tether is not the unmatched probe's."""
    straight = BENDING.steps[5]
    assert not all(holds for _, holds in straight.check(flight("teach-matched-vs-unmatched-unmatched")).values())


def test_a_step_opens_at_its_moment():
    result = flight("teach-rigid-vs-flexible-rigid")
    closest, peak = (step.opening_time_s(result) for step in BENDING.steps[:2])
    assert closest == result.summary.time_of_closest_approach_s
    assert 20 <= peak - closest <= 100  # the peak tension, a minute after the deepest point


def test_the_quantities_a_check_may_name_are_those_a_flight_measures():
    assert tuple(watch_numbers(flight("teach-rigid-vs-flexible-flexible"))) == WATCHED + WATCHED_BENDING


def test_the_shipped_lessons_are_listed_and_load():
    assert "bending" in lesson_names() and (LESSON_DIR / "bending.toml").is_file()


STEP = """
[[steps]]
title = "One"
preset = "mars-matched"
opens_at = "closest approach"
watch = "the tether"
ask = "why?"
checks = [{ outcome = "captured" }]
"""


@pytest.mark.parametrize(
    ("text", "field", "words"),
    [
        (
            'title = "L"\n' + STEP.replace("mars-matched", "mars-matchd"),
            "step 1: preset",
            "did you mean 'mars-matched'",
        ),
        ('title = "L"\n' + STEP.replace("mars-matched", "/etc/passwd"), "step 1: preset", "not a shipped preset"),
        ('title = "L"\n' + STEP.replace('title = "One"', 'tittle = "One"'), "step 1: 'tittle'", "did you mean 'title'"),
        ('title = "L"\n' + STEP.replace('"closest approach"', '"noon"'), "step 1: opens_at", "'start'"),
        ('title = "L"\n' + STEP.replace('"closest approach"', "-3"), "step 1: opens_at", "seconds >= 0"),
        ('title = "L"\n' + STEP.replace('"captured"', '"won"'), "step 1: check 1: outcome", "one of surface impact"),
        (
            'title = "L"\n' + STEP.replace('{ outcome = "captured" }', '{ quantity = "fun", low = 1 }'),
            "step 1: check 1: quantity",
            "allowed",
        ),
        (
            'title = "L"\n' + STEP.replace('{ outcome = "captured" }', '{ quantity = "alpha_min_deg" }'),
            "step 1: check 1: low",
            "low <= high",
        ),
        (
            'title = "L"\n'
            + STEP.replace('{ outcome = "captured" }', '{ quantity = "alpha_min_deg", low = 5, high = 1 }'),
            "step 1: check 1: low",
            "low <= high",
        ),
        (
            'title = "L"\n' + STEP.replace('{ outcome = "captured" }', '{ quantity = "alpha_min_deg", low = inf }'),
            "step 1: check 1: low",
            "finite",
        ),
        ('title = "L"\n' + STEP.replace('checks = [{ outcome = "captured" }]', ""), "step 1: checks", "1 to 10 tables"),
        ('title = "L"\n' + STEP.replace('ask = "why?"', 'ask = ""'), "step 1: ask", "some text"),
        ('title = "L"\n' + STEP.replace('ask = "why?"', f'ask = "{"x" * 5000}"'), "step 1: ask", "at most 4000"),
        ('title = "L"\n' + STEP * (MAX_STEPS + 1), "steps", f"at most {MAX_STEPS}"),
        ('title = "L"\nsteps = 3\n', "steps", "1 to 20 tables"),
        (STEP, "title", "missing"),
        ("title = " + "[" * 5000 + "]" * 5000, "lesson", "nested too deeply"),
        ("title = 1" + "0" * 5000, "lesson", "longer than Python reads"),
        ('title = "L"\nsteps = [1, 2]\n', "steps", "1 to 20 tables"),
        ("title = \x00", "lesson", "not valid TOML"),
        (b"\xff\xfe".decode("latin-1"), "lesson", "not a text file"),
    ],
)
def test_a_bad_lesson_is_one_line_naming_the_step_and_field(tmp_path, text, field, words):
    path = tmp_path / "mine.toml"
    path.write_bytes(text.encode("latin-1") if text.startswith("\xff") else text.encode())
    with pytest.raises(ParameterError) as caught:
        load_lesson(path)
    message = str(caught.value)
    assert caught.value.field == field and words in message and "\n" not in message, message
    assert str(path) in message


def test_a_lesson_file_larger_than_a_preset_may_be_is_refused_unread(tmp_path):
    path = tmp_path / "big.toml"
    path.write_text("# " + "x" * MAX_PRESET_BYTES)
    with pytest.raises(ParameterError, match="larger than"):
        load_lesson(path)


def test_an_unknown_lesson_name_gets_did_you_mean():
    with pytest.raises(ParameterError, match="did you mean 'bending'"):
        load_lesson("bendng")


def test_a_teachers_own_lesson_loads(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('title = "Mine"\n' + STEP)
    lesson = load_lesson(path)
    assert lesson.name == "mine" and lesson.steps[0].preset == "mars-matched"
    assert lesson.steps[0].claims[0].outcome == "captured"
