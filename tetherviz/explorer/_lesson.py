"""The Lesson screen: a guided lesson for a class, as PhET's Intro screens are (few controls, plain words, big type).

It sits in a session beside the Lab, on the same maneuver and scene: the switch at the top of the panel shows one
screen and hides the other (hidden controls are refused by the explorer's `MessageGate`, as any hidden control is).
The Lesson shows a step of the lesson (what to watch, a question to ask the class), opens the step's preset at the
step's moment, and offers Play/Pause, Reset, Jump to closest approach and three sliders: spin, periapsis, length.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..core.result import summary_rows
from ._controls import CONTROL_OF_FIELD, PAUSE_ICON, PLAY_ICON, RESET_ICON, clicked, periapsis_range_km, user_change
from ._viser_gate import added_at_top, default_width

if TYPE_CHECKING:  # the study layer loads its engines on import: only `serve --lesson` pays for it
    from ..study.lessons import Lesson

SCREENS = ("Lesson", "Lab")
STEPPING = ("◀ Back", "Next ▶")
LESSON_SLIDERS = ("spin_rate_rad_s", "periapsis_radius_m", "tether_length_m")
SCREEN_SWITCH_ORDER = -1.0  # viser orders by a global counter from 1: the switch comes first, above everything
READING_WIDTH_PX = 380
CONTROLS_WIDTH_PX = 420  # the panel of the Lesson's controls: a slider's track stays long enough to drag
TEXT_PX = 20  # all text on the Lesson screen: nothing is smaller than MIN_TEXT_PX
HEADING_PX = 26
MIN_TEXT_PX = 18
LESSON_CSS = f"""<style>
body:has(.tetherviz-lesson) * {{ font-size: {TEXT_PX}px !important; }}
body:has(.tetherviz-lesson) h3 {{ font-size: {HEADING_PX}px !important; margin: 0.2em 0; }}
body:has(.tetherviz-lesson) .mantine-Button-root {{ min-height: 44px; }}
body:has(.tetherviz-lesson) .mantine-Slider-thumb {{ width: 22px; height: 22px; }}
body:has(.tetherviz-lesson) .mantine-NumberInput-root {{ width: 4.2em !important; flex-shrink: 0; }}
body:has(.tetherviz-lesson) .mantine-Slider-markLabel {{ display: none; }}
</style><span class="tetherviz-lesson"></span>"""  # only while the Lesson is shown: the marker goes with it


class LessonScreen:
    """The Lesson screen of one session (`session`, shown on `gui`), and which screen is on."""

    def __init__(self, gui, session, lesson: Lesson, lab: list):
        """`lab`: the Lab's top-level controls, hidden while the Lesson is on (with the session's results panel)."""
        self.gui, self.session, self.lesson, self.lab = gui, session, lesson, lab
        self.step = 0
        self.screen = SCREENS[0]
        self._outcome_lines = ""  # the shown result's outcome, above the time
        self._lab_shown = {id(handle): handle.visible for handle in lab}
        self.switch = gui.add_button_group(
            "Screen", SCREENS, order=SCREEN_SWITCH_ORDER, hint="Lesson: a guided lesson; Lab: every control"
        )
        self.switch.on_click(user_change(session, self.show_screen))
        with added_at_top(gui) as self.shown:  # the Lesson's controls, in the panel beside the scene
            gui.add_html(LESSON_CSS)
            self.stepping = gui.add_button_group("Step", STEPPING, hint="the lesson's next or previous step")
            self.stepping.on_click(user_change(session, self._step_by))
            self.play = gui.add_button("Play", color="green", icon=PLAY_ICON, hint="play the pass, or pause it")
            self.play.on_click(clicked(session, lambda client: self.toggle_playing()))
            self.closest = gui.add_button(
                "Jump to closest approach", hint="the moment the tether is deepest in the air"
            )
            self.closest.on_click(clicked(session, lambda client: session.playback.jump_to_closest_approach()))
            self.reset = gui.add_button("Reset", color="gray", icon=RESET_ICON, hint="this step again, as it opened")
            self.reset.on_click(clicked(session, lambda client: self.open_step(self.step)))
            self.sliders = {field: self._add_slider(gui, field) for field in LESSON_SLIDERS}
        self.reading = gui.add_panel()  # the step's words, on the scene's other side: what the teacher reads out
        with self.reading.add_tab(lesson.title):
            self.text = gui.add_markdown("")
            self.outcome = gui.add_markdown("")
        self.reading.dock_right()
        self.reading.set_width(READING_WIDTH_PX)
        self.show_screen(self.screen)

    def _add_slider(self, gui, field: str):
        control = CONTROL_OF_FIELD[field]
        slider = control.add_to(gui)
        slider.on_update(
            user_change(self.session, lambda value: self.session.change(**{field: control.field_value(value)}))
        )
        return slider

    # Steps --------------------------------------------------------------------------
    def open_step(self, index: int) -> None:
        """Show step `index`: its words, its preset opened paused at the step's moment."""
        session = self.session
        with session.lock:
            self.step = index
            step = self.lesson.steps[index]
            self.text.content = step_markdown(self.lesson, index)
            self._outcome_lines = self.outcome.content = "*Computing…*  \n"
            if session.playback.playing:
                self.toggle_playing()
            session.playback.open_at(step.opening_time_s)
            session.load_preset(step.preset)

    def _step_by(self, direction: str) -> None:
        index = self.step + (1 if direction == STEPPING[1] else -1)
        if 0 <= index < len(self.lesson.steps):
            self.open_step(index)

    def toggle_playing(self) -> None:
        self.session.playback.toggle_playing()
        self.show_playing()

    def show_playing(self) -> None:
        playing = self.session.playback.playing
        self.play.label, self.play.icon = ("Pause", PAUSE_ICON) if playing else ("Play", PLAY_ICON)

    # What the session shows ----------------------------------------------------------
    def show_result(self, result) -> None:
        """A run finished: its outcome in plain words, the sliders on its maneuver."""
        maneuver, summary = result.maneuver, result.summary
        load = summary.max_tension_N / summary.breaking_load_N
        self._outcome_lines = (
            f"---\n\n**Outcome**: {outcome_words(result)}  \n"
            f"**Largest pull**: {100 * load:.0f} % of what the tether can carry  \n"
        )
        self.show_time(self.session.playback.time_s)
        periapsis = self.sliders["periapsis_radius_m"]
        periapsis.min, periapsis.max = periapsis_range_km(maneuver.planet)
        for field, slider in self.sliders.items():
            value = CONTROL_OF_FIELD[field].shown(getattr(maneuver, field))
            slider.value = float(np.clip(value, slider.min, slider.max))

    def show_time(self, time_s: float) -> None:
        """The result's outcome and the time on screen, as playback moves it."""
        closest = self.session.result.summary.time_of_closest_approach_s
        self.outcome.content = f"{self._outcome_lines}**Time**: {time_s:.0f} s (closest approach at {closest:.0f} s)"

    def show_screen(self, screen: str) -> None:
        """Show the Lesson or the Lab: the other's controls are hidden (and so refused by the gate)."""
        lesson = screen == SCREENS[0]
        if lesson:  # remember what the Lab itself had hidden, to give it back as it was
            self._lab_shown = {id(handle): handle.visible for handle in self.lab}
        for handle in self.lab:
            handle.visible = not lesson and self._lab_shown[id(handle)]
        self.session.view.results_panel.visible = not lesson
        self.reading.visible = lesson
        for handle in self.shown:
            handle.visible = lesson
        self.switch.value = screen
        if lesson:
            self.gui.main_panel.set_width(CONTROLS_WIDTH_PX)
            self.show_playing()
        else:
            default_width(self.gui.main_panel)
        self.screen = screen  # last: a screen said to be on takes its controls (the gate reads their visibility)


def outcome_words(result) -> str:
    """The outcome as the class reads it: captured, or what went wrong and why, in one sentence."""
    return summary_rows(result)[0][1].partition("; to fix")[0]


def step_markdown(lesson: Lesson, index: int) -> str:
    """A step as the class reads it: where in the lesson, what to watch, what to ask, and what it opens on."""
    step = lesson.steps[index]
    opens = f"t = {step.opens_at:g} s" if isinstance(step.opens_at, float) else f"the {step.opens_at}"
    return (
        f"### Step {index + 1} of {len(lesson.steps)}: {step.title}\n\n"
        f"**Watch**: {step.watch}\n\n**Ask the class**: {step.ask}\n\n"
        f"*Opens on the preset {step.preset}, at {opens}.*"
    )
