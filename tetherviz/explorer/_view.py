"""What one session shows: the status lines, the results panel (readouts, key, plots), the scene, downloads.

A `View` holds what is on screen: the last good result, the history drawn (partial while a run streams
in) and a pinned reference. It draws a result or a frame of it in one message window of viser's,
and redraws when a view option changes (view, bending, colouring, forces).
"""

from __future__ import annotations

import re

import numpy as np

from ..core.presets import to_toml
from ..core.result import History, ManeuverResult
from ._plots import Plots
from ._readouts import comparison_markdown, glossary_markdown, readouts_markdown
from ._scene import CAMERA, SceneView, legend_html

RESULTS_PANEL_WIDTH = 460
WHAT_AM_I_SEEING = """\
- **The tether** joins the **orbiter** (blue ball) to the **probe** (orange ball), the one that dips
  deepest into the planet's air at closest approach, spinning as the pair passes. Its **colour** is its
  tension (the key above).
- **Follow view**: you ride with the tether; straight up (dashed line) points away from the planet.
  The blue lines are the air: each one higher is e = 2.7 times thinner.
- **Arrows** are forces on the two ends, all drawn to one scale (see the key above).
- **Orbit view**: the whole pass; the green line is the path, bright where already flown.
- The **plots** show the same quantities over time; the grey line marks *now*.
"""
PROJECTOR_CSS = """<style>
.mantine-Text-root, .mantine-List-item, .mantine-Table-td, .mantine-Table-th, .mantine-Input-input,
.mantine-Select-option, .mantine-Button-label, .mantine-Tabs-tab, .mantine-InputWrapper-label,
.mantine-Checkbox-label, .mantine-Progress-label, .mantine-Paper-root, td, th, div[style*="font-size: 0.85em"] {
  font-size: 16px !important; }
.mantine-Slider-markLabel { font-size: 15px !important; }
.u-legend, .u-legend * { font-size: 15px !important; }
.u-title { font-size: 16px !important; }
</style>"""  # viser's sizes are made for a laptop screen; these read on a projector


def aim_camera(camera) -> None:
    """Look down on the orbit plane from +z, flight direction to the right."""
    camera.up_direction = CAMERA["up"]
    camera.position, camera.look_at = CAMERA["position"], CAMERA["look_at"]


class View:
    """What `session` shows on `gui` and `scene` (a tab's, or in shared mode the server's)."""

    def __init__(self, session, gui, scene):
        """The theme and the status lines at the top of the panel; the results panel comes with `add_results`."""
        self.session = session
        self.result: ManeuverResult | None = None  # last good, complete result
        self.history: History | None = None  # on screen: the result's, or a partial one while streaming
        self.streaming = False
        self.reference: ManeuverResult | None = None  # a pinned result, drawn pale and compared
        gui.configure_theme(
            dark_mode=True,
            control_width="large",
            show_share_button=False,
            show_logo=False,  # drawn like an axes widget over the scene's corner, where the lowest km label passes
            titlebar_content=None,
            brand_color=(255, 170, 40),
        )
        gui.add_html(PROJECTOR_CSS)
        self.status = gui.add_markdown("Starting…")
        self.progress = gui.add_progress_bar(0.0, animated=False)
        self.error = gui.add_markdown("", visible=False)
        self.scene = SceneView(scene)

    def add_results(self, gui) -> None:
        """The results panel, docked right: readouts, the scene's key, what it shows, and the plots."""
        self.results_panel = gui.add_panel()
        with self.results_panel.add_tab("Results"):
            self.readouts = gui.add_markdown("")
            self.legend = gui.add_html("")
            with gui.add_folder("What am I seeing?", expand_by_default=False):  # one click away, plots stay in view
                gui.add_markdown(WHAT_AM_I_SEEING)
            with gui.add_folder("What the words mean", expand_by_default=False):
                gui.add_markdown(glossary_markdown())
            self.plots = Plots(gui)

    def dock(self, gui) -> None:
        self.results_panel.dock_right()
        self.results_panel.set_width(RESULTS_PANEL_WIDTH)
        gui.main_panel.dock_left()

    # Results -----------------------------------------------------------------------
    def show_result(self, result: ManeuverResult, status: str, finished: bool = True) -> None:
        """Put a result on screen whole, in one message window: readouts, scene, plots, lesson and status."""
        session = self.session
        self.result = result
        self.streaming = False
        self.history = result.history
        session.playback.place(result)
        frame = session.playback.frame_index()
        with session.target.atomic():
            self.show_readouts(result)
            self.paint(result.maneuver, result.history, frame, complete=True)
            self.plots.set_history(result.history, result.summary.breaking_load_N, frame)
            session.controls.show_field(result.maneuver, "tether_diameter_m")
            if session.lesson is not None:
                session.lesson.show_result(result)
            self.set_status(status, 100.0 if finished else None)
        session.target.flush()  # send now, not at the end of viser's 1/60 s message window

    def show_readouts(self, result: ManeuverResult) -> None:
        text = readouts_markdown(result)
        if self.reference is not None:
            text = comparison_markdown(result, self.reference) + "\n\n" + text
        self.readouts.content = text

    def paint(self, maneuver, history, frame: int, complete: bool) -> None:
        """Put one frame of `history` on screen: the whole maneuver, or (not `complete`) the part
        of a run streamed in so far, whose arrow scales are then provisional."""
        scene = self.scene
        self.history = history
        scene.set_result(maneuver, history, provisional=not complete)
        bends = maneuver.rods > 1  # a one-rod tether is straight, whatever the factor asked
        legend = legend_html(
            maneuver.breaking_load_N,
            scene.exaggeration if bends else 1.0,
            scene.exaggeration_drawn if bends else 1.0,
            scene.view,
            reference_name=self.reference.maneuver.name if self.reference is not None else None,
            temperature_range_K=scene.temperature_range_K,
        )
        if legend != self.legend.content:
            self.legend.content = legend
        scene.show(history, frame)

    def repaint(self) -> None:
        """Draw the last good result again at the time on screen (unless a run is streaming in)."""
        if self.result is not None and not self.streaming:
            self.paint(self.result.maneuver, self.result.history, self.session.playback.frame_index(), complete=True)

    def set_reference(self, reference: ManeuverResult | None, redraw: bool = True) -> None:
        """Pin `reference` (None: none) to draw pale beside the result and compare in plots and readouts."""
        self.reference = reference
        self.scene.set_reference(*((reference.maneuver, reference.history) if reference is not None else ()))
        self.plots.set_reference(reference.history if reference is not None else None, redraw=redraw)
        if redraw and self.result is not None and not self.streaming:
            self.show_readouts(self.result)
            self.repaint()

    # Status lines ------------------------------------------------------------------
    def set_status(self, text: str, percent: float | None) -> None:
        self.status.content = f"**{text}**"
        if percent is None:
            self.progress.animated = True
            self.progress.value = 100.0
        else:
            self.progress.animated = False
            self.progress.value = float(np.clip(percent, 0.0, 100.0))

    def show_error(self, message: str) -> None:
        self.error.content = f"**Error** — {message}"
        self.error.visible = True
        self.session.controls.feedback.content = self.error.content  # also beside the buttons, where the eye is

    def clear_error(self) -> None:
        self.error.visible = False
        self.error.content = ""
        self.session.controls.feedback.content = ""

    # View options ------------------------------------------------------------------
    def set_view(self, view: str) -> None:
        with self.session.lock:
            self.scene.view = view
            self.repaint()

    def set_exaggeration(self, factor: float) -> None:
        with self.session.lock:
            self.scene.set_exaggeration(factor)
            self.repaint()

    def set_colouring(self, colour_by: str) -> None:
        """Colour the tether by "tension" or by "temperature" (the latter where it was flown with heating on)."""
        with self.session.lock:
            self.scene.colour_by = colour_by
            self.repaint()

    def set_show_forces(self, show: bool) -> None:
        with self.session.lock:
            self.scene.show_forces = show
            self.repaint()

    def reset_camera(self, client) -> None:
        if client is not None:
            aim_camera(client.camera)

    def download(self, client, kind: str) -> None:
        """Send the maneuver on screen to one browser: a recording ("rrd"), its preset ("toml"),
        its time history ("csv") or its scene as an offline page ("html"), named after the maneuver."""
        with self.session.lock:
            result = self.result
        if result is None or client is None:
            return
        if kind == "rrd":
            try:
                from ..recording import recording_bytes
            except ImportError:
                self.show_error("recordings unavailable (tetherviz.recording is not installed in this build)")
                return
            data = recording_bytes(result)
        elif kind == "toml":
            data = to_toml(result.maneuver).encode()
        elif kind == "html":
            from ._offline import scene_html  # the scene as it is drawn now: view and bending kept

            data = scene_html(result, view=self.scene.view, exaggeration=self.scene.exaggeration).encode()
        else:
            data = result.to_csv().encode()
        stem = re.sub(r"[^A-Za-z0-9_]+", "-", result.maneuver.name).strip("-") or "maneuver"
        client.send_file_download(f"{stem}.{kind}", data, save_immediately=True)
