"""The table of field controls: the unit a control shows, and a refused value worded in it."""

from tetherviz.core.errors import ParameterError
from tetherviz.explorer._controls import CONTROL_OF_FIELD, in_control_units


def test_a_refused_value_is_worded_from_the_errors_range_not_its_message():
    exc = ParameterError("tether_length_m", "is too long for this test", allowed="(0, 1e+06]", unit="m")
    assert in_control_units(exc, {"tether_length_m": 2e6}) == (
        "Length: 2000 km is not allowed (allowed: above 0 km, up to 1000 km)"
    )


def test_a_field_without_a_control_keeps_the_fields_own_words():
    exc = ParameterError(
        "v_inf_m_s", "-1 is outside the allowed range [0, 1e+05] m/s", allowed="[0, 1e+05]", unit="m/s"
    )
    assert in_control_units(exc, {"v_inf_m_s": -1}) == str(exc)


def test_a_controls_value_is_the_fields_value_exactly():
    length, diameter = CONTROL_OF_FIELD["tether_length_m"], CONTROL_OF_FIELD["tether_diameter_m"]
    assert length.field_value(1.4) == 1400.0  # 1.4 / 1e-3 would be 1399.9999999999998
    assert length.shown(63992.0) == 63.992  # 63992.0 * 1e-3 would be 63.992000000000004
    assert diameter.field_value(1.52) == 1.52 / 1e3 and diameter.shown(0.00152) == 0.00152 * 1e3


def test_a_preset_opens_with_the_bending_its_description_asks_for_and_no_other():
    from tetherviz.core.presets import load_preset
    from tetherviz.explorer._controls import asked_bending

    assert asked_bending(load_preset("teach-matched-vs-unmatched-unmatched").description) == 30.0
    assert asked_bending(load_preset("teach-jupiter-bending").description) == 10.0
    assert asked_bending(load_preset("mars-unmatched").description) == 1.0  # nothing carried over from the last


def test_every_offered_description_leaves_the_sliders_in_view():
    from tetherviz.core.presets import load_preset
    from tetherviz.explorer._controls import (
        DESCRIPTION_SHOWN_CHARS,
        TEACHING_PAIRS,
        lead_sentences,
        offered_presets,
        what_to_watch,
    )

    for name in offered_presets():
        parts = TEACHING_PAIRS.get(name, (name,))
        shown = [what_to_watch(load_preset(part).description, DESCRIPTION_SHOWN_CHARS // len(parts)) for part in parts]
        longest_first_sentence = max(len(s.split(". ")[0]) for s in shown)
        assert sum(map(len, shown)) <= DESCRIPTION_SHOWN_CHARS + 2 * longest_first_sentence, name
        assert all(s.startswith("Watch:") for s in shown) or not name.startswith(("teach", "compare"))  # first
    long = "One. " * 100
    assert lead_sentences(long, 20).endswith(" …") and len(lead_sentences(long, 20)) <= 22


def test_bending_follows_the_preset_and_a_one_rod_tether_is_drawn_true_to_scale():
    from test_jobs import idle_explorer

    with idle_explorer("teach-jupiter-bending") as app:
        assert app.view.scene.exaggeration == 10.0 and app.controls.exaggeration.value == "10"  # as its text asks
        app.load_preset("teach-matched-vs-unmatched-unmatched")
        assert app.wait_until_idle(60)
        assert app.view.scene.exaggeration == 30.0 and app.controls.exaggeration.value == "30"  # it kept 10
        app.load_preset("mars-unmatched")
        assert app.wait_until_idle(60)
        app.view.set_exaggeration(10.0)  # asked on a rigid tether (the control itself is disabled there)
        assert app.controls.exaggeration.disabled
        assert (
            "Bending drawn true to scale." in app.view.legend.content
            and "Bending drawn &times;" not in app.view.legend.content
        )
