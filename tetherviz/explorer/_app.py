"""The explorer: one shared maneuver, simulated in the background, shown to every tab.

State lives here and nowhere else: the design (`maneuver`), the last good result, the
history on screen (partial while a run streams in) and the playback time. The GUI and the
scene are the server's broadcast ones, so every connected tab shows the same state.
"""

from __future__ import annotations

import re
import threading
import time
from dataclasses import dataclass

import numpy as np
import viser

from ..core.environment import get_body
from ..core.errors import ParameterError
from ..core.params import apply_overrides
from ..core.presets import load_preset as read_preset
from ..core.presets import to_toml
from ..design import fly, optimize, trim_alpha0, with_model
from . import DEFAULT_PRESET
from ._controls import PAUSE_ICON, PLAY_ICON, Controls
from ._plots import Plots
from ._readouts import readouts_markdown
from ._scene import CAMERA, SceneView, legend_html
from ._study import StudyPanel
from ._worker import Job, Worker

PLAYBACK_HZ = 20.0
PLOT_CURSOR_HZ = 5.0
STREAM_AFTER_S = 0.1  # a run done sooner appears whole: one browser frame, not a partial one and then the rest
STREAM_INTERVAL_S = 0.05  # at most this often does a streaming run repaint
# A planet with no Hohmann approach speed from Earth (Earth itself) is approached as on the way home
# from Mars: the Hohmann transfer's arrival excess speed at Earth.
APPROACH_SPEED_M_S = {"Earth": 2_945.0}
WHAT_AM_I_SEEING = """\
- **The tether** joins the **orbiter** (blue ball, above) to the **probe** (orange ball, below),
  spinning as it dips through the top of the planet's air. Its **colour** is its tension.
- **Follow view**: you ride with the tether; straight up (dashed line) points away from the planet.
  The blue lines are the air: each one higher is e = 2.7 times thinner.
- **Arrows** are forces on the two ends, all drawn to one scale (see the key below).
- **Orbit view**: the whole pass; the green line is the path, bright where already flown.
- The **plots** show the same quantities over time; the grey line marks *now*.
"""
# Fields that have a control: an error names the control, in its unit, not the preset field in SI.
CONTROL_UNITS = {
    "tether_diameter_m": ("Diameter", "mm", 1e3),
    "tether_length_m": ("Length", "km", 1e-3),
    "periapsis_radius_m": ("Periapsis radius", "km", 1e-3),
    "spin_rate_rad_s": ("Spin", "mrad/s", 1e3),
    "probe_area_m2": ("Probe area", "m²", 1.0),
    "alpha0_deg": ("alpha0", "deg", 1.0),
}
PROJECTOR_CSS = """<style>
.mantine-Slider-markLabel { font-size: 13px !important; }
.u-legend, .u-legend * { font-size: 14px !important; }
.u-title { font-size: 16px !important; }
</style>"""  # viser's sizes are made for a laptop screen; these read on a projector


@dataclass
class Outcome:
    """What a finished job hands back: the result to show and, for actions, the maneuver to adopt."""

    result: object
    adopt: object = None
    message: str = ""


class Explorer:
    def __init__(self, preset: str = DEFAULT_PRESET, host: str = "127.0.0.1", port: int = 8080, replay=None):
        self._lock = threading.RLock()
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.replay = replay is not None
        self.maneuver = None
        self.preset_maneuver = None  # as loaded: the maneuver is "modified" once it differs
        self.result = None  # last good, complete result
        self.history = None  # on screen: the result's, or a partial one while streaming
        self.streaming = False
        self.playing = True
        self.speed = 20.0
        self.time_s = 0.0
        self.run_number = 0
        self._last_paint = 0.0
        self._last_cursor = 0.0
        self._idle = threading.Event()

        gui = self.server.gui
        gui.configure_theme(
            dark_mode=True,
            control_width="large",
            show_share_button=False,
            titlebar_content=None,
            brand_color=(255, 170, 40),
        )
        gui.add_html(PROJECTOR_CSS)
        self.status = gui.add_markdown("Starting…")
        self.progress = gui.add_progress_bar(0.0, animated=False)
        self.error = gui.add_markdown("", visible=False)
        self.controls = Controls(gui, self, replay=self.replay)
        self.results_panel = gui.add_panel()
        with self.results_panel.add_tab("Results"):
            self.readouts = gui.add_markdown("")
            self.legend = gui.add_html("")
            with gui.add_folder("What am I seeing?", expand_by_default=False):  # one click away, plots stay in view
                gui.add_markdown(WHAT_AM_I_SEEING)
            self.plots = Plots(gui)
        self.study = None
        if not self.replay:
            with self.results_panel.add_tab("Study"):
                self.study = StudyPanel(gui, self)
        self.results_panel.dock_right()
        self.results_panel.set_width(460)

        gui.main_panel.dock_left()
        self.scene = SceneView(self.server.scene)
        initial = self.server.initial_camera
        initial.position, initial.look_at, initial.up = CAMERA["position"], CAMERA["look_at"], CAMERA["up"]
        self.server.on_client_connect(self.reset_camera)
        self.worker = Worker(self._on_done, self._on_error, self._on_cancelled)
        self._stop = threading.Event()
        self._player = threading.Thread(target=self._play_loop, name="tetherviz-playback", daemon=True)
        self._player.start()

        if replay is not None:
            self._start_replay(replay)
        else:
            self.load_preset(preset)

    # Lifecycle ---------------------------------------------------------------------
    @property
    def url(self) -> str:
        host = self.server.get_host()
        return f"http://{'127.0.0.1' if host in ('0.0.0.0', '') else host}:{self.server.get_port()}"

    def wait_until_idle(self, timeout: float = 120.0) -> bool:
        return self._idle.wait(timeout)

    def stop(self) -> None:
        self._stop.set()
        self.worker.stop()
        if self.study is not None:
            self.study.stop()
        self._player.join(timeout=2)
        self.server.stop()

    def _start_replay(self, path) -> None:
        from ..recording import load_recording

        result = load_recording(path)
        self.maneuver = result.maneuver
        self.controls.sync(result.maneuver)
        self._describe()
        self.run_number = 1
        self._show_result(
            result, f"Run 1: complete · Replaying {path} (recorded by tetherviz {result.software_version})"
        )
        self._idle.set()

    # Design changes (from the controls) ---------------------------------------------
    def load_preset(self, name: str) -> None:
        with self._lock:
            try:
                maneuver = read_preset(name)
            except ParameterError as exc:
                self._show_error(str(exc))
                return
            self.maneuver = self.preset_maneuver = maneuver
            self.controls.sync(maneuver, preset_name=name)
            self._describe()
            self.time_s = 0.0
            self._simulate()

    def _describe(self) -> None:
        """The preset's text, marked "modified" once the maneuver on screen is not the preset."""
        preset = self.preset_maneuver or self.maneuver
        self.controls.describe(preset.name, preset.description, modified=self.maneuver != preset)

    def change(self, **fields) -> None:
        with self._lock:
            try:
                maneuver = self.maneuver.replace(**fields)
            except ParameterError as exc:
                self._show_error(_in_control_units(exc, fields))
                return
            self.maneuver = maneuver
            self._describe()
            self._simulate()

    def change_model(self, model=None, rods=None, spring=None) -> None:
        model = model or self.controls.model.value
        if model == "rigid":
            self.change(**_design_fields(with_model(self.maneuver, "rigid")))
        else:
            spring = spring or self.controls.spring.value
            chosen = with_model(self.maneuver.replace(spring=spring), model, int(rods or self.controls.rods.value))
            self.change(**_design_fields(chosen))
        with self._lock:
            self.controls.sync(self.maneuver)

    def change_planet(self, planet: str) -> None:
        """Keep the periapsis as deep in the new atmosphere (in scale heights) as in the old."""
        with self._lock:
            old, new = self.maneuver.body.atmosphere, get_body(planet).atmosphere
            depth = (self.maneuver.periapsis_radius_m - old.radius_ref_m) / old.scale_height_m
            self.change(
                planet=planet,
                v_inf_m_s=APPROACH_SPEED_M_S.get(planet, 0.0),  # 0: the planet's Hohmann speed
                periapsis_radius_m=new.radius_ref_m + depth * new.scale_height_m,
            )
            self.controls.sync(self.maneuver)

    def apply_override(self, text: str) -> None:
        with self._lock:
            try:
                maneuver = apply_overrides(self.maneuver, [text.strip()])
            except ParameterError as exc:
                self._show_error(str(exc))
                return
            self.maneuver = maneuver
            self.controls.sync(maneuver)
            self._describe()
            self._simulate()

    # Background jobs -----------------------------------------------------------------
    def _submit(self, kind: str, run, keeps_best_on_cancel: bool = False) -> Job:
        self._idle.clear()
        job = self.worker.submit(Job(kind, run, keeps_best_on_cancel=keeps_best_on_cancel))
        self.run_number = job.generation
        self.controls.set_busy(True)
        self._clear_error()
        return job

    def _simulate(self) -> None:
        maneuver = self.maneuver

        def run(job):
            result = fly(
                maneuver,
                on_frames=lambda history, fraction: self._on_frames(job, maneuver, history, fraction),
                cancel=lambda: job.cancelled,
                stream_after_s=STREAM_AFTER_S,
            )
            return Outcome(result)

        job = self._submit("simulate", run)
        self._set_status(f"Run {job.generation}: computing…", 0.0)

    def trim(self) -> None:
        with self._lock:
            maneuver = self.maneuver

            def run(job):
                def fly_cancellable(m):
                    return fly(m, cancel=lambda: job.cancelled)

                def progress(done, total):
                    job.check()
                    self._set_status(
                        f"Run {job.generation}: trimming alpha0, scan {done}/{total}", 100.0 * done / total
                    )

                trimmed = trim_alpha0(maneuver, simulate_fn=fly_cancellable, progress=progress)
                choices = len(trimmed.roots)
                return Outcome(
                    trimmed.result,
                    trimmed.maneuver,
                    f"Trim: alpha0 = {trimmed.alpha0_deg:.2f}°, the starting angle that ends in the target orbit"
                    + (f" (one of {choices} that do)" if choices > 1 else ""),
                )

            job = self._submit("trim", run)
            self._set_status(f"Run {job.generation}: trimming alpha0…", 0.0)

    def optimise(self) -> None:
        with self._lock:
            maneuver = self.maneuver

            def run(job):
                def progress(info):
                    best = f"{info.best_mass_kg:.2f} kg" if info.best_mass_kg is not None else "none feasible yet"
                    self._set_status(
                        f"Run {job.generation}: optimising, start {info.start}/{info.starts}, "
                        f"{info.evaluations} designs tried, lightest {best} ({info.elapsed_s:.0f} s)",
                        None,
                    )

                rods = maneuver.rods if maneuver.model == "flexible" else 3
                optimum = optimize(
                    maneuver, model=maneuver.model, rods=rods, progress=progress, cancel=lambda: job.cancelled
                )
                return Outcome(optimum.result, optimum.maneuver, _optimise_message(optimum))

            job = self._submit("optimise", run, keeps_best_on_cancel=True)
            self._set_status(f"Run {job.generation}: optimising…", None)

    def cancel(self) -> None:
        self.worker.cancel()

    def _on_frames(self, job: Job, maneuver, history, fraction: float) -> None:
        now = time.perf_counter()
        if fraction >= 1.0:  # the complete result is painted next
            return
        with self._lock:
            if not self.worker.is_latest(job) or job.kind != "simulate":
                return
            if self.streaming and now - self._last_paint < STREAM_INTERVAL_S:
                return
            self.streaming = True
            self._last_paint = now
            with self.server.atomic():
                self._paint(maneuver, history, history.frames - 1, complete=False)
                self._set_status(f"Run {job.generation}: streaming {100 * fraction:.0f} %", 100.0 * fraction)
            self.server.flush()

    def _on_done(self, job: Job, outcome: Outcome) -> None:
        with self._lock:
            if not self.worker.is_latest(job):
                return
            if outcome.adopt is not None:
                self.maneuver = outcome.adopt
                self.controls.sync(outcome.adopt)
                self._describe()
            self.controls.feedback.content = f"**{outcome.message}**" if outcome.message else ""
            summary = outcome.result.summary
            note = f" · {outcome.message}" if outcome.message else ""
            self._show_result(
                outcome.result, f"Run {job.generation}: complete in {1e3 * summary.compute_time_s:.0f} ms{note}"
            )

    def _on_error(self, job: Job, exc: Exception) -> None:
        with self._lock:
            if not self.worker.is_latest(job):
                return
            self.streaming = False
            kept = " (showing the last good maneuver)" if self.result is not None else ""
            self._show_error(f"{type(exc).__name__}: {exc}{kept}")
            self._set_status(f"Run {job.generation}: failed", 0.0)
            if self.result is not None:
                self._paint(self.result.maneuver, self.result.history, self._frame_index(), complete=True)
            self._finish_job()

    def _on_cancelled(self, job: Job) -> None:
        with self._lock:
            if job.generation == self.run_number:  # cancelled by the button, not superseded
                self.streaming = False
                self._set_status(f"Run {job.generation}: cancelled", 0.0)
                self.controls.feedback.content = "**Cancelled**: the maneuver on screen is unchanged"
                if self.result is not None:
                    self._paint(self.result.maneuver, self.result.history, self._frame_index(), complete=True)
                self._finish_job()

    def _finish_job(self) -> None:
        self.controls.set_busy(False)
        self._idle.set()

    # Showing things ------------------------------------------------------------------
    def _show_result(self, result, status: str) -> None:
        self.result = result
        self.streaming = False
        history = result.history
        self.time_s = min(self.time_s, float(history.time_s[-1]))
        self.controls.time.max = float(np.floor(history.time_s[-1]))
        self.controls.time.value = float(min(np.floor(self.time_s), self.controls.time.max))  # never stale
        with self.server.atomic():
            self.readouts.content = readouts_markdown(result)
            self._paint(result.maneuver, history, self._frame_index(), complete=True)
            self.plots.set_history(history, result.summary.breaking_load_N, self._frame_index())
            self.controls.diameter.value = round(result.maneuver.tether_diameter_m * 1e3, 6)
            self._set_status(status, 100.0)
        self.server.flush()  # send now, not at the end of viser's 1/60 s message window
        self._finish_job()

    def _paint(self, maneuver, history, frame: int, complete: bool) -> None:
        """Put one frame of `history` on screen: the whole maneuver, or (not `complete`) the part
        of a run streamed in so far, whose arrow scales are then provisional."""
        breaking = maneuver.breaking_load_N
        self.history = history
        self.scene.set_result(maneuver, history, provisional=not complete)
        legend = legend_html(breaking, self.scene.exaggeration, self.scene.exaggeration_drawn, self.scene.view)
        if legend != self.legend.content:
            self.legend.content = legend
        self.scene.show(history, frame)

    def _set_status(self, text: str, percent: float | None) -> None:
        self.status.content = f"**{text}**"
        if percent is None:
            self.progress.animated = True
            self.progress.value = 100.0
        else:
            self.progress.animated = False
            self.progress.value = float(np.clip(percent, 0.0, 100.0))

    def _show_error(self, message: str) -> None:
        self.error.content = f"**Error** — {message}"
        self.error.visible = True
        self.controls.feedback.content = self.error.content  # also beside the buttons, where the eye is

    def _clear_error(self) -> None:
        self.error.visible = False
        self.error.content = ""
        self.controls.feedback.content = ""

    # Playback and view -------------------------------------------------------------
    def _frame_index(self) -> int:
        if self.history is None or self.history.frames == 0:
            return 0
        return int(np.clip(np.searchsorted(self.history.time_s, self.time_s), 0, self.history.frames - 1))

    def _play_loop(self) -> None:
        period = 1.0 / PLAYBACK_HZ
        last = time.perf_counter()
        while not self._stop.wait(period):
            now = time.perf_counter()
            dt, last = now - last, now
            with self._lock:
                if not self.playing or self.streaming or self.result is None:
                    continue
                end = float(self.history.time_s[-1])
                self.time_s = self.time_s + dt * self.speed
                if self.time_s > end:
                    self.time_s = 0.0  # loop, so a projected lecture keeps going
                self._show_time(cursor_due=now - self._last_cursor >= 1.0 / PLOT_CURSOR_HZ)

    def _show_time(self, cursor_due: bool = True) -> None:
        frame = self._frame_index()
        with self.server.atomic():
            self.scene.show(self.history, frame)
            self.controls.time.value = float(min(np.floor(self.time_s), self.controls.time.max))
            if cursor_due:
                self._last_cursor = time.perf_counter()
                self.plots.set_cursor(frame)

    def toggle_playing(self) -> None:
        with self._lock:
            self.playing = not self.playing
            self.controls.play.label = "Pause" if self.playing else "Play"
            self.controls.play.icon = PAUSE_ICON if self.playing else PLAY_ICON

    def jump_to_closest_approach(self) -> None:
        with self._lock:
            if self.result is not None:
                self.seek(self.result.summary.time_of_closest_approach_s)

    def set_speed(self, speed: float) -> None:
        self.speed = speed

    def seek(self, time_s: float) -> None:
        with self._lock:
            self.time_s = float(time_s)
            if self.history is not None and not self.streaming:
                self._show_time()

    def set_view(self, view: str) -> None:
        with self._lock:
            self.scene.view = view
            self._repaint()

    def set_exaggeration(self, factor: float) -> None:
        with self._lock:
            self.scene.set_exaggeration(factor)
            self._repaint()

    def set_show_forces(self, show: bool) -> None:
        with self._lock:
            self.scene.show_forces = show
            self._repaint()

    def _repaint(self) -> None:
        if self.result is not None and not self.streaming:
            self._paint(self.result.maneuver, self.result.history, self._frame_index(), complete=True)

    def reset_camera(self, client) -> None:
        """Look down on the orbit plane from +z, flight direction to the right."""
        if client is None:
            return
        client.camera.up_direction = CAMERA["up"]
        client.camera.position, client.camera.look_at = CAMERA["position"], CAMERA["look_at"]

    def download(self, client, kind: str) -> None:
        """Send the maneuver on screen to one browser: a recording ("rrd"), its preset ("toml"),
        its time history ("csv") or its scene as an offline page ("html"), named after the maneuver."""
        with self._lock:
            result = self.result
        if result is None or client is None:
            return
        if kind == "rrd":
            try:
                from ..recording import recording_bytes
            except ImportError:
                self._show_error("recordings unavailable (tetherviz.recording is not installed in this build)")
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


def serve(preset: str = DEFAULT_PRESET, host: str = "127.0.0.1", port: int = 8080, replay=None) -> None:
    """Start the explorer, print its URL, and serve until interrupted."""
    explorer = Explorer(preset=preset, host=host, port=port, replay=replay)
    explorer.wait_until_idle()
    print(f"tetherviz explorer: {explorer.url}", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        explorer.stop()


def _design_fields(maneuver) -> dict:
    """The model fields of a maneuver, as `change` takes them."""
    return {"rods": maneuver.rods, "spring": maneuver.spring}


def _optimise_message(optimum) -> str:
    """What Optimise did, in plain words (a cancelled search shows its lightest design so far)."""
    tried = f"{optimum.evaluations} designs tried"
    mass = f"{optimum.result.summary.tether_mass_kg:.1f} kg"
    if optimum.message == "interrupted":
        return f"Optimise cancelled: showing the lightest tether found so far, {mass} ({tried})"
    if optimum.converged:
        return f"Optimise: the lightest tether that captures, {mass} ({tried})"
    return f"Optimise stopped before it converged: the lightest tether found, {mass} ({tried})"


def _in_control_units(exc: ParameterError, fields: dict) -> str:
    """A field's error as its control says it: "Diameter: 0 mm is not allowed (allowed: above 0 mm, up to 100 mm)"."""
    if exc.field not in CONTROL_UNITS or exc.field not in fields:
        return str(exc)
    label, unit, factor = CONTROL_UNITS[exc.field]
    allowed = re.search(r"range ([\[(])([-\d.e+]+), ([-\d.e+]+)([\])])", str(exc))
    bounds = ""
    if allowed:
        low, high = (float(allowed.group(i)) * factor for i in (2, 3))
        above = "above" if allowed.group(1) == "(" else "from"
        bounds = f" (allowed: {above} {low:g} {unit}, up to {high:g} {unit})"
    return f"{label}: {fields[exc.field] * factor:g} {unit} is not allowed{bounds}"
