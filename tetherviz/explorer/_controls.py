"""The control panel: preset, design parameters, actions and playback.

Widgets only *show* the maneuver held by the session; a user's change is turned into a field
change (`app.change(field=value)`) and the session decides what happens. Updates the session
makes itself arrive with `event.client is None` and are ignored, so syncing never loops. What a
browser may send at all (nothing from a read-only tab, only values a control offers) is decided
before viser applies it, by the explorer's `MessageGate`.
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass
from typing import Any

from ..core.environment import bodies, get_body
from ..core.errors import ParameterError
from ..core.params import MODELS
from ..core.presets import preset_names
from ._scene import VIEWS

SPEEDS = ("1x", "5x", "10x", "20x", "50x", "100x")
EXAGGERATIONS = ("1", "3", "10", "30", "100")
SPRING_STARTS = ("unstretched", "prestretched")
BENDING_LABEL = "Bending x"  # a preset's description asks for a factor by this name: "Set 'Bending x' to 10"
WATCH = "Watch:"  # where a teaching preset's description says what to watch
DESCRIPTION_SHOWN_CHARS = 200  # about four lines of the panel: the rest is one click away, the sliders stay in view
PAUSE_ICON, PLAY_ICON, RESET_ICON = "player-pause", "player-play", "refresh"
ICONS = (PAUSE_ICON, PLAY_ICON, RESET_ICON)  # every icon the explorer's buttons show


# The teaching pairs, opened as a comparison: (reference, drawn pale; on screen, in colour).
TEACHING_PAIRS = {
    "compare: rigid vs flexible": ("teach-rigid-vs-flexible-rigid", "teach-rigid-vs-flexible-flexible"),
    "compare: matched vs unmatched probe": (
        "teach-matched-vs-unmatched-matched",
        "teach-matched-vs-unmatched-unmatched",
    ),
    "compare: inclined vs dumbbell": ("teach-inclined-vs-dumbbell-mars", "teach-inclined-vs-dumbbell-jupiter"),
}


def offered_presets(opened: str | None = None) -> list[str]:
    """The shipped presets, then the teaching pairs, then the preset the explorer was started with if it
    is none of them (a file the teacher named): all a tab may load."""
    names = preset_names() + list(TEACHING_PAIRS)
    return names + [opened] if opened is not None and opened not in names else names


def periapsis_range_km(planet: str) -> tuple[float, float]:
    """A slider range about the atmosphere's reference radius, above the surface."""
    body = get_body(planet)
    atm = body.atmosphere
    lo = max(body.radius_m + 1e3, atm.radius_ref_m - 15 * atm.scale_height_m)
    hi = atm.radius_ref_m + 25 * atm.scale_height_m
    return math.floor(lo / 1e3), math.ceil(hi / 1e3)


INITIAL_PLANET = "Mars"  # what the panel shows before the first maneuver arrives
PERIAPSIS_LOW_KM, PERIAPSIS_HIGH_KM = periapsis_range_km(INITIAL_PLANET)  # until a maneuver is shown


@dataclass(frozen=True)
class FieldControl:
    """A control that edits one preset field, shown in `unit`: `scale` of them to the field's SI unit."""

    field: str
    name: str  # the handle's attribute on Controls
    folder: str
    label: str
    unit: str
    scale: float  # a power of ten, so the conversions are exact: 19.3 km is 19300.0 m
    initial: float
    step: float
    hint: str
    low: float | None = None  # a slider from `low` to `high`; a number input when there is no range
    high: float | None = None

    @property
    def title(self) -> str:
        return f"{self.label} ({self.unit})"

    def shown(self, si_value: float) -> float:
        """The field's SI value in the control's unit."""
        return si_value * self.scale if self.scale >= 1 else si_value / round(1 / self.scale)

    def field_value(self, value: float) -> float:
        """The control's value as the field's SI value."""
        return value / self.scale if self.scale >= 1 else value * round(1 / self.scale)

    def add_to(self, gui):
        """This control in `gui`: a slider where it has a range, else a number input."""
        if self.low is None:
            return gui.add_number(self.title, self.initial, step=self.step, hint=self.hint)
        return gui.add_slider(
            self.title, min=self.low, max=self.high, step=self.step, initial_value=self.initial, hint=self.hint
        )

    def refusal(self, exc: ParameterError, si_value: float) -> str:
        """The field's error as the control says it: "Diameter: 0 mm is not allowed (allowed: above 0 mm, up to 100 mm)"."""
        bounds = re.fullmatch(r"([\[(])([-\d.e+]+), ([-\d.e+]+)([\])])", exc.allowed or "")
        allowed = ""
        if bounds:
            low, high = (self.shown(float(bounds.group(i))) for i in (2, 3))
            above = "above" if bounds.group(1) == "(" else "from"
            allowed = f" (allowed: {above} {low:g} {self.unit}, up to {high:g} {self.unit})"
        return f"{self.label}: {self.shown(si_value):g} {self.unit} is not allowed{allowed}"


# The controls that edit preset fields, in the order each folder shows them.
FIELD_CONTROLS = (
    FieldControl(
        field="spin_rate_rad_s",
        name="spin",
        folder="Design",
        label="Spin",
        unit="mrad/s",
        scale=1e3,
        initial=17.4,
        step=0.01,
        hint="how fast the tether turns end over end; spin keeps it taut",
        low=0.0,
        high=40.0,
    ),
    FieldControl(
        field="periapsis_radius_m",
        name="periapsis",
        folder="Design",
        label="Periapsis radius",
        unit="km",
        scale=1e-3,
        initial=3484.0,
        step=0.1,
        hint="closest approach of the centre of mass, as a radius from the planet's centre",
        low=PERIAPSIS_LOW_KM,
        high=PERIAPSIS_HIGH_KM,
    ),
    FieldControl(
        field="tether_length_m",
        name="length",
        folder="Design",
        label="Length",
        unit="km",
        scale=1e-3,
        initial=19.0,
        step=0.1,
        hint="the tether's length; the probe at its lower end dips deeper into the air",
        low=1.0,
        high=100.0,
    ),
    FieldControl(
        field="alpha0_deg",
        name="alpha0",
        folder="More design",
        label="alpha0",
        unit="deg",
        scale=1.0,
        initial=0.0,
        step=0.01,
        hint="the tether's angle from the local vertical at the start (Trim sets it)",
        low=-180.0,
        high=180.0,
    ),
    FieldControl(
        field="probe_area_m2",
        name="area",
        folder="More design",
        label="Probe area",
        unit="m²",
        scale=1.0,
        initial=560.0,
        step=1.0,
        hint="the probe's drag area: larger brakes harder",
        low=0.0,
        high=3000.0,
    ),
    FieldControl(
        field="tether_diameter_m",
        name="diameter",
        folder="More design",
        label="Diameter",
        unit="mm",
        scale=1e3,
        initial=1.52,
        step=0.001,
        hint="the tether's thickness; ignored when Auto-size is on",
    ),
    FieldControl(
        field="nose_radius_m",
        name="nose_radius",
        folder="More design",
        label="Nose radius",
        unit="m",
        scale=1.0,
        initial=1.0,
        step=0.1,
        hint="the probe's nose radius, for its heat rate (with Heating on): a blunter nose heats less",
    ),
)
CONTROL_OF_FIELD = {control.field: control for control in FIELD_CONTROLS}
TETHER_COLOURINGS = ("tension", "temperature")


def in_control_units(exc: ParameterError, fields: dict) -> str:
    """An error from a change of `fields`, in the words and unit of the field's control when it has one."""
    control = CONTROL_OF_FIELD.get(exc.field)
    return control.refusal(exc, fields[exc.field]) if control and exc.field in fields else str(exc)


def user_change(app, callback):
    """An on_update handler: `callback(value)` only for changes a person made in a browser that may change things."""

    def handler(event):
        if app.accepts(event.client):
            callback(event.target.value)

    return handler


def clicked(app, callback):
    """An on_click handler: `callback(client)` for a click from a tab that may change things."""

    def handler(event):
        if app.accepts(event.client):
            callback(event.client)

    return handler


class Controls:
    """The widgets of one tab's panel; a field control's handle is `fields[field]`, also named as the table says."""

    def __init__(self, gui, app, replay: bool, opened: str | None = None):
        self.gui = gui
        self._user = functools.partial(user_change, app)
        self._clicked = functools.partial(clicked, app)
        self.fields: dict[str, Any] = {}  # viser's input handles, by the preset field they edit
        self._add_playback(app)
        self._add_maneuver(app, replay, opened)
        with gui.add_folder("Design", visible=not replay):
            self._add_field_controls(app, "Design")
            self._add_model(app)  # one folder deep, below the sliders a lesson moves
        self._add_view(app)  # below the design: the sliders stay in view under a long description
        self._add_actions(app, replay)
        self.advanced = gui.add_folder("Advanced", expand_by_default=False)
        with self.advanced:
            self._add_playback_options(app)
            with gui.add_folder("More design", visible=not replay):
                self._add_spring(app)
                self._add_field_controls(app, "More design")
                self._add_switches_and_override(app)
            self._add_downloads(app)

    def _add_playback(self, app) -> None:
        gui, clicked = self.gui, self._clicked
        self.play = gui.add_button("Pause", color="green", icon=PAUSE_ICON)
        self.play.on_click(clicked(lambda client: app.playback.toggle_playing()))
        self.closest = gui.add_button(
            "Jump to closest approach", color="gray", hint="show the moment the tether is deepest in the air"
        )
        self.closest.on_click(clicked(lambda client: app.playback.jump_to_closest_approach()))
        self.time = gui.add_slider(
            "Time (s)", min=0.0, max=1.0, step=1.0, initial_value=0.0, hint="seconds since the start of the flythrough"
        )
        self.time.on_update(self._user(app.playback.seek))

    def _add_maneuver(self, app, replay: bool, opened: str | None) -> None:
        gui = self.gui
        self.design = gui.add_folder("Maneuver", visible=not replay)
        with self.design:
            names = offered_presets(opened)
            self.preset = gui.add_dropdown(
                "Preset",
                names,
                initial_value=names[0],
                hint="a ready-made maneuver; teach-* presets come with a lesson, compare: * shows a pair at once",
            )
            self.preset.on_update(self._user(app.load_preset))
            self.description = gui.add_markdown("")
            self.whole_description_folder = gui.add_folder("The whole description", expand_by_default=False)
            with self.whole_description_folder:
                self.whole_description = gui.add_markdown("")
            self.reset = gui.add_button(
                "Reset", color="gray", hint="load the preset again, as published", icon=RESET_ICON
            )
            self.reset.on_click(self._clicked(lambda client: app.load_preset(self.preset.value)))

    def _add_view(self, app) -> None:
        gui = self.gui
        with gui.add_folder("View"):
            self.view = gui.add_dropdown(
                "View",
                VIEWS,
                initial_value="follow",
                hint="follow: ride along with the tether, straight up is away from the planet; "
                "orbit: the whole pass past the planet",
            )
            self.view.on_update(self._user(app.view.set_view))
            self.exaggeration = gui.add_dropdown(
                BENDING_LABEL,
                EXAGGERATIONS,
                initial_value="1",
                hint="draw the tether's bend magnified sideways (1: true to scale); capped so it never folds",
            )
            self.exaggeration.on_update(self._user(lambda v: app.view.set_exaggeration(float(v))))
            self.colouring = gui.add_dropdown(
                "Tether colour",
                TETHER_COLOURINGS,
                initial_value="tension",
                hint="tension, or temperature (with Heating on, in More design)",
            )
            self.colouring.on_update(self._user(app.view.set_colouring))

    def _add_field_controls(self, app, folder: str) -> None:
        """The field controls of `folder`, from the table: a slider where the control has a range."""
        for control in FIELD_CONTROLS:
            if control.folder != folder:
                continue
            handle = control.add_to(self.gui)
            handle.on_update(self._user(_field_change(app, control)))
            self.fields[control.field] = handle
            setattr(self, control.name, handle)

    def _add_actions(self, app, replay: bool) -> None:
        gui, clicked = self.gui, self._clicked
        self.actions = gui.add_folder("Actions")
        with self.actions:
            self.trim = gui.add_button(
                "Trim alpha0",
                hint="find the starting angle alpha0 that ends in the target orbit",
                visible=not replay,
            )
            self.trim.on_click(clicked(lambda client: app.runs.trim()))
            self.optimise = gui.add_button(
                "Optimise",
                hint="search spin, periapsis and length for the lightest tether that captures (can take minutes)",
                visible=not replay,
            )
            self.optimise.on_click(clicked(lambda client: app.runs.optimise()))
            self.pin = gui.add_button(
                "Pin as reference",
                hint="keep the maneuver on screen to compare with: it stays drawn pale and thin, its curves in the plots",
                visible=not replay,
            )
            self.pin.on_click(clicked(lambda client: app.pin_reference()))
            self.unpin = gui.add_button("Clear reference", disabled=True, visible=not replay)
            self.unpin.on_click(clicked(lambda client: app.clear_reference()))
            self.cancel = gui.add_button("Cancel", disabled=True, color="red")
            self.cancel.on_click(clicked(lambda client: app.runs.cancel()))
            self.feedback = gui.add_markdown("")  # what the last action did, next to its button

    def _add_playback_options(self, app) -> None:
        gui = self.gui
        self.speed = gui.add_dropdown(
            "Speed", SPEEDS, initial_value="20x", hint="playback, simulated seconds per second"
        )
        self.speed.on_update(self._user(lambda v: app.playback.set_speed(float(v.rstrip("x")))))
        self.forces = gui.add_checkbox("Force arrows", True, hint="draw the forces on the two end masses")
        self.forces.on_update(self._user(app.view.set_show_forces))
        self.reset_camera = gui.add_button("Reset camera")
        self.reset_camera.on_click(self._clicked(lambda client: app.view.reset_camera(client)))

    def _add_model(self, app) -> None:
        gui, user = self.gui, self._user
        self.planet = gui.add_dropdown(
            "Planet", tuple(bodies()), initial_value=INITIAL_PLANET, hint="the planet whose air brakes the tether"
        )
        self.planet.on_update(user(app.change_planet))
        self.model = gui.add_dropdown(
            "Model",
            MODELS,
            initial_value="rigid",
            hint="rigid: one straight rod; flexible: hinged rods that can bend; pinned-chain: hinged rods, no spring",
        )
        self.model.on_update(user(lambda v: app.change_model(model=v)))
        self.rods = gui.add_slider(
            "Rods", min=1, max=100, step=1, initial_value=3, hint="how many hinged rods the tether is made of"
        )
        self.rods.on_update(user(lambda v: app.change_model(rods=int(v))))

    def _add_spring(self, app) -> None:
        self.spring = self.gui.add_dropdown(
            "Spring start",
            SPRING_STARTS,
            initial_value="unstretched",
            hint="the spring at the orbiter end: starting unstretched or already stretched by the spin",
        )
        self.spring.on_update(self._user(lambda v: app.change_model(spring=v)))

    def _add_switches_and_override(self, app) -> None:
        gui, user = self.gui, self._user
        self.auto_size = gui.add_checkbox(
            "Auto-size", False, hint="make the tether just thick enough to carry its peak tension"
        )
        self.auto_size.on_update(user(lambda v: app.change(auto_size=v)))
        self.damper = gui.add_checkbox(
            "Damper", True, hint="damping in the orbiter's spring (flexible model), calms oscillations"
        )
        self.damper.on_update(user(lambda v: app.change(damper=v)))
        self.heating = gui.add_checkbox(
            "Heating", False, hint="heat the probe and tether by the air (an upper bound): peak temperatures, overheat"
        )
        self.heating.on_update(user(lambda v: app.change(heating="on" if v else "off")))
        self.override = gui.add_text("Set field", "", hint="any preset field: KEY=VALUE, e.g. v_inf_m_s=3000")
        self.apply_override = gui.add_button("Apply")
        self.apply_override.on_click(self._clicked(lambda client: app.apply_override(self.override.value)))

    def _add_downloads(self, app) -> None:
        gui, clicked = self.gui, self._clicked
        self.save = gui.add_button("Save recording (.rrd)", hint="replay offline: rerun FILE.rrd")
        self.save.on_click(clicked(lambda client: app.view.download(client, "rrd")))
        self.save_preset = gui.add_button(
            "Save preset (.toml)", hint="the maneuver on screen: tetherviz serve --preset FILE.toml"
        )
        self.save_preset.on_click(clicked(lambda client: app.view.download(client, "toml")))
        self.save_history = gui.add_button("Save time history (.csv)", hint="every output time, every force")
        self.save_history.on_click(clicked(lambda client: app.view.download(client, "csv")))
        self.save_scene = gui.add_button(
            "Save scene (.html)", hint="the scene as one page that plays in any browser, with no Python or network"
        )
        self.save_scene.on_click(clicked(lambda client: app.view.download(client, "html")))

    def sync(self, maneuver, preset_name: str | None = None) -> None:
        """Show `maneuver` in the widgets (callbacks ignore these programmatic updates)."""
        if preset_name is not None and preset_name in self.preset.options:
            self.preset.value = preset_name
        self.planet.value = maneuver.body.name
        self.model.value = maneuver.model
        self.rods.value = maneuver.rods if maneuver.model != "rigid" else max(self.rods.value, 1)
        self.rods.visible = maneuver.model != "rigid"  # one rod: nothing to count
        if maneuver.spring in SPRING_STARTS:
            self.spring.value = maneuver.spring
        self.spring.disabled = maneuver.model != "flexible"
        self.exaggeration.disabled = maneuver.rods == 1  # one straight rod: nothing to magnify
        periapsis = self.fields["periapsis_radius_m"]
        periapsis.min, periapsis.max = periapsis_range_km(maneuver.planet)
        for control in FIELD_CONTROLS:
            self.show_field(maneuver, control.field)
        self.auto_size.value = maneuver.auto_size
        self.damper.value = maneuver.damper
        self.heating.value = maneuver.heating == "on"

    def show_field(self, maneuver, field: str) -> None:
        """Show `maneuver`'s value of `field` in its control, within a slider's range."""
        control, handle = CONTROL_OF_FIELD[field], self.fields[field]
        value = control.shown(getattr(maneuver, field))
        handle.value = round(value, 6) if control.low is None else _clamped(handle, value)

    def describe(
        self, name: str, description: str, modified: bool, made_for: str, flown_at: str, lead: str | None = None
    ) -> None:
        """The preset's name, the planet it was made for and the `lead` of its lesson (by default what to
        watch; the whole of it one click away); once edited, marked so; at another planet, said plainly."""
        shown = what_to_watch(description, DESCRIPTION_SHOWN_CHARS) if lead is None else lead
        if flown_at != made_for:
            text = (
                f"**{name}** was made for {made_for}; it is now flown at **{flown_at}**, so its description "
                f"(about {made_for}) does not apply. Reset goes back to {made_for}."
            )
        else:
            marker = "  \n*Modified: the text above describes the preset, not what is on screen; Reset restores it.*"
            planet = f" (made for {made_for})" if lead is None else ""  # a pair's halves name their own
            text = f"**{name}**{planet}: {shown}" + (marker if modified else "")
        self.description.content = text
        self.whole_description.content = description
        self.whole_description_folder.visible = shown != description

    def set_busy(self, busy: bool) -> None:
        self.cancel.disabled = not busy


def lead_sentences(text: str, limit: int) -> str:
    """The sentences `text` starts with, as many as fit in `limit` characters (at least the first), with "…"
    when some are left out."""
    sentences = re.split(r"(?<=[.!?])\s+", text.strip())
    lead = sentences[0]
    for sentence in sentences[1:]:
        if len(lead) + 1 + len(sentence) > limit:
            return lead + " …"
        lead += " " + sentence
    return lead


def what_to_watch(description: str, limit: int) -> str:
    """The part of a description a class needs first: from its "Watch:" on when it has one (the teaching
    presets), else its start; as many sentences as fit in `limit` characters."""
    start = description.find(WATCH)
    return lead_sentences(description[start:] if start >= 0 else description, limit)


def asked_bending(description: str) -> float:
    """The bending factor a preset's description asks for ("Set 'Bending x' to 30"), else true to scale."""
    asked = re.search(rf"Set '{re.escape(BENDING_LABEL)}' to (\d+)", description)
    return float(asked.group(1)) if asked and asked.group(1) in EXAGGERATIONS else 1.0


def _clamped(slider, value: float) -> float:
    return min(max(value, slider.min), slider.max)


def _field_change(app, control: FieldControl):
    """A control's value turned into the change of its preset field."""
    return lambda value: app.change(**{control.field: control.field_value(value)})
