"""The explorer: a viser server whose every tab has its own maneuver, or (shared) one for all.

`Explorer` owns the server, the pool that runs every session's simulations, the study engine and
the playback clock. A `Session` is one maneuver and everything that shows it: the design
(`maneuver`), the last good result, the history on screen (partial while a run streams in), the
playback time, and its controls, readouts, plots and scene. By default each browser tab gets a
session of its own (viser's per-client GUI and scene) that ends when the tab closes; in shared
mode one session draws on the server's broadcast GUI and scene, so every tab shows the same,
and tabs opened at the watch address follow it without controls.
"""

from __future__ import annotations

import asyncio
import contextlib
import functools
import itertools
import re
import socket
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import viser

from ..core.environment import get_body
from ..core.errors import ParameterError, SimulationBudgetError
from ..core.maneuver import Budget
from ..core.params import Maneuver, apply_overrides
from ..core.presets import load_preset as read_preset
from ..core.presets import to_toml
from ..core.result import History, ManeuverResult
from ..design import fly, optimize, trim_alpha0, with_model
from . import DEFAULT_PRESET, RUN_BUDGET_S
from ._controls import (
    DESCRIPTION_SHOWN_CHARS,
    PAUSE_ICON,
    PLAY_ICON,
    TEACHING_PAIRS,
    Controls,
    asked_bending,
    in_control_units,
    what_to_watch,
)
from ._lesson import LessonScreen
from ._plots import Plots
from ._pool import Job, RunPool
from ._readouts import comparison_markdown, glossary_markdown, readouts_markdown
from ._scene import CAMERA, SceneView, legend_html
from ._study import StudyPanel, StudyService
from ._viser_gate import MessageGate, added_at_top, button_hints_html

if TYPE_CHECKING:  # the study layer loads its engines on import: only `serve --lesson` pays for it
    from ..study.lessons import Lesson

PLAYBACK_HZ = 20.0
PLAYBACK_PAINTS_PER_S = 200.0  # for all tabs together: thirty tabs playing at once get about 7 frames a second
PLOT_CURSOR_HZ = 5.0
STREAM_AFTER_S = 0.1  # a run done sooner appears whole: one browser frame, not a partial one and then the rest
STREAM_INTERVAL_S = 0.05  # at most this often does a streaming run repaint
TRIM_BUDGET_S = 60.0
OPTIMISE_BUDGET_S = 300.0  # then the lightest design so far is kept, as on Cancel
RESULT_CACHE_SIZE = 32  # complete results kept by maneuver: a class opening the same preset flies it once
VIEWER_MOUNT_TIMEOUT_S = 5.0
WATCH_PATH = "/watch"  # the websocket path of a read-only tab in shared mode
WILDCARD_HOSTS = ("0.0.0.0", "", "::")  # bound to every interface
# A planet with no Hohmann approach speed from Earth (Earth itself) is approached as on the way home
# from Mars: the Hohmann transfer's arrival excess speed at Earth.
APPROACH_SPEED_M_S = {"Earth": 2_945.0}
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


@dataclass
class Outcome:
    """What a finished job hands back: the result to show and, for actions, the maneuver to adopt."""

    result: ManeuverResult
    adopt: Maneuver | None = None
    message: str = ""
    reused: bool = False  # flown before (by this tab or another) and taken from the explorer's results
    reference: ManeuverResult | None = None  # a teaching pair's reference result, pinned with it


def aim_camera(camera) -> None:
    """Look down on the orbit plane from +z, flight direction to the right."""
    camera.up_direction = CAMERA["up"]
    camera.position, camera.look_at = CAMERA["position"], CAMERA["look_at"]


def playback_hz(playing_tabs: int) -> float:
    """Frames a second each playing tab gets: PLAYBACK_HZ, less when many tabs share the server."""
    return min(PLAYBACK_HZ, PLAYBACK_PAINTS_PER_S / max(1, playing_tabs))


class Explorer:
    """The server: sessions, one run pool for all of them, the study engine and the playback clock."""

    def __init__(
        self,
        preset: str = DEFAULT_PRESET,
        host: str = "127.0.0.1",
        port: int = 8080,
        replay=None,
        shared: bool = False,
        run_budget_s: float = RUN_BUDGET_S,
        threads: int | None = None,
        lesson: Lesson | None = None,
    ):
        """`lesson`: every tab opens on the Lesson screen of this lesson (and can switch to the Lab)."""
        self.preset = preset
        self.shared = shared
        self.lesson = lesson
        self.run_budget = Budget(wall_s=run_budget_s)
        self.replayed = None
        if replay is not None:
            from ..recording import load_recording

            self.replayed = (str(replay), load_recording(replay))
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.gate = MessageGate(self.server, read_only_path=WATCH_PATH if shared else None)
        initial = self.server.initial_camera
        initial.position, initial.look_at, initial.up = CAMERA["position"], CAMERA["look_at"], CAMERA["up"]
        self.pool = RunPool(threads)
        self.studies = StudyService()
        self._results: dict[Maneuver, ManeuverResult] = {}  # complete results, newest last
        self._results_lock = threading.Lock()
        self._sessions_lock = threading.Lock()
        self.sessions: dict[int, Session] = {}  # by viser client id, in the order the tabs connected
        self.watchers = self.gate.watchers  # shared mode: client ids of read-only tabs
        self.session: Session | None = None  # shared mode: the one session every tab shows
        self._stop = threading.Event()
        self._builder = ThreadPoolExecutor(1, thread_name_prefix="tetherviz-sessions")  # new tabs, one at a time
        self._player = threading.Thread(target=self._play_loop, name="tetherviz-playback", daemon=True)
        self._warm = None
        if shared:
            self.session = Session(self, self.server.gui, self.server.scene)
        elif self.replayed is None:  # a replay flies nothing
            self._warm = threading.Thread(target=self._fly_preset_once, daemon=True)
            self._warm.start()
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)
        self._player.start()

    @functools.cached_property
    def urls(self) -> list[str]:
        """The explorer's addresses: this machine's first, then its network address when bound to all."""
        port = self.server.get_port()
        return [
            f"http://{f'[{host}]' if ':' in host else host}:{port}" for host in browser_hosts(self.server.get_host())
        ]

    @property
    def url(self) -> str:
        return self.urls[0]

    @property
    def watch_url(self) -> str:
        """Shared mode: the address of a read-only tab on this machine."""
        return watch_address(self.url)

    def wait_until_idle(self, timeout: float = 120.0) -> bool:
        """True once every session's runs are done (per tab: and the default preset has flown once)."""
        deadline = time.monotonic() + timeout
        if self.session is not None:
            return self.session.wait_until_idle(timeout)
        if self._warm is not None:
            self._warm.join(timeout)
        return all(s.wait_until_idle(max(0.0, deadline - time.monotonic())) for s in self.all_sessions())

    def all_sessions(self) -> list:
        if self.session is not None:
            return [self.session]
        with self._sessions_lock:
            return list(self.sessions.values())

    def stop(self) -> None:
        self._stop.set()
        self._builder.shutdown(wait=False, cancel_futures=True)
        for session in self.all_sessions():
            session.close()
        self.pool.stop()
        self.studies.stop()
        self._player.join(timeout=2)
        self.server.stop()

    # Sessions --------------------------------------------------------------------------
    async def _connect(self, client) -> None:
        """In viser's event loop, waiting for nothing: a tab's connect never holds another tab's change."""
        aim_camera(client.camera)
        if self.shared:
            if client.client_id in self.watchers and self.lesson is None:  # a lesson's watchers read its steps
                client.gui.main_panel.minimize()  # this tab only; were it opened again, its changes are undone
            return
        # Scene nodes sent before the page's viewer has mounted are lost (labels first of all): the
        # session is built once the page reports its camera from the mounted viewer (or after a while).
        asked: list[bool] = []

        def build_once(*_) -> None:  # in the event loop, both ways: no race between the two
            if not asked:
                asked.append(True)
                self._builder.submit(self._open_session, client)

        reports = itertools.count()

        async def on_camera(camera) -> None:
            if next(reports):  # the first is the report that connected the tab, which viser hands on too
                build_once()

        client.camera.on_update(on_camera)
        asyncio.get_running_loop().call_later(VIEWER_MOUNT_TIMEOUT_S, build_once)

    def _open_session(self, client) -> None:
        """Build a tab's session (on the explorer's own thread, not viser's callback pool)."""
        if client.client_id not in self.server.get_clients():
            return  # the tab closed before its session began
        session = Session(self, client.gui, client.scene, client=client)
        with self._sessions_lock:  # viser drops the client before it calls _disconnect, which takes this lock
            if self._stop.is_set() or client.client_id not in self.server.get_clients():
                session.close()
                return
            self.sessions[client.client_id] = session

    def _disconnect(self, client) -> None:
        with self._sessions_lock:
            session = self.sessions.pop(client.client_id, None)
        if session is not None:
            session.close()

    def accepts(self, client) -> bool:
        """Whether a change from this tab is taken: not from a read-only tab, nor from the program itself."""
        return client is not None and client.client_id not in self.watchers

    # Results shared by sessions ------------------------------------------------------
    def _fly_preset_once(self) -> None:
        """Fly what the tabs open before any tab asks (the default preset, or every step of the lesson): the first
        tab, and the thirtieth, find it done."""
        names = dict.fromkeys(step.preset for step in self.lesson.steps) if self.lesson is not None else [self.preset]
        for name in names:
            with contextlib.suppress(Exception):  # a tab that opens shows the error of its own run
                self.fly_cached(read_preset(name))

    def known_result(self, maneuver):
        with self._results_lock:
            return self._results.get(maneuver)

    def fly_cached(self, maneuver, cancel=None, **options) -> tuple:
        """(result, reused): the result any tab flew before for this maneuver, else flown and kept
        under the maneuver asked for (an auto-sized result carries the sized one)."""
        result = self.known_result(maneuver)
        if result is not None:
            return result, True
        result = fly(maneuver, cancel=cancel, budget=self.run_budget, **options)
        with self._results_lock:
            self._results.pop(maneuver, None)
            self._results[maneuver] = result
            while len(self._results) > RESULT_CACHE_SIZE:
                self._results.pop(next(iter(self._results)))
        return result, False

    # Playback --------------------------------------------------------------------------
    def _play_loop(self) -> None:
        last, period = time.perf_counter(), 1.0 / PLAYBACK_HZ
        while not self._stop.wait(period):
            now = time.perf_counter()
            dt, last = now - last, now
            sessions = self.all_sessions()
            for session in sessions:
                session.tick(dt, now)
            period = 1.0 / playback_hz(sum(1 for s in sessions if s.playing))


class Session:
    """One maneuver and what shows it: a tab's own, or in shared mode every tab's."""

    def __init__(self, explorer: Explorer, gui, scene, client=None):
        """`gui` and `scene` are a client's (per tab: `client`, the tab) or the server's (shared)."""
        self._lock = threading.RLock()
        self.explorer = explorer
        self.server = explorer.server
        self.client = client
        self._target = client if client is not None else explorer.server  # groups and flushes the messages
        self.replay = explorer.replayed is not None
        self.maneuver: Maneuver  # set below, by _start_replay or load_preset, before any control can change it
        self.preset_maneuver: Maneuver | None = None  # as loaded: the maneuver is "modified" once it differs
        self.result: ManeuverResult | None = None  # last good, complete result
        self.history: History | None = None  # on screen: the result's, or a partial one while streaming
        self.streaming = False
        # A projector's shared maneuver plays from the start; a student's tab opens paused at closest
        # approach, the big Play one click away (and thirty tabs do not all repaint at once).
        self.playing = explorer.shared
        self._open_at: Callable[[ManeuverResult], float] | None = None  # the time the next result opens on
        if not self.playing:
            self.open_at(lambda result: result.summary.time_of_closest_approach_s)
        self.speed = 20.0
        self.time_s = 0.0
        self.run_number = 0
        self.closed = False
        self.reference: ManeuverResult | None = None  # a pinned result, drawn pale and compared
        self.pair_reference = False  # the reference came with a teaching pair (and goes with it)
        self.pair_title: str | None = None
        self._pair_text = self._pair_lead = ""
        self._last_paint = 0.0
        self._last_cursor = 0.0
        self._idle = threading.Event()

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
        with added_at_top(gui) as lab:
            self.controls = Controls(gui, self, replay=self.replay, opened=explorer.preset)
        self._show_playing()
        self.results_panel = gui.add_panel()
        with self.results_panel.add_tab("Results"):
            self.readouts = gui.add_markdown("")
            self.legend = gui.add_html("")
            with gui.add_folder("What am I seeing?", expand_by_default=False):  # one click away, plots stay in view
                gui.add_markdown(WHAT_AM_I_SEEING)
            with gui.add_folder("What the words mean", expand_by_default=False):
                gui.add_markdown(glossary_markdown())
            self.plots = Plots(gui)
        self.study = None
        if not self.replay:
            with self.results_panel.add_tab("Study"):
                self.study = StudyPanel(gui, self, explorer.studies)
        self.results_panel.dock_right()
        self.results_panel.set_width(460)
        gui.add_html(button_hints_html(gui))  # once every button is built

        gui.main_panel.dock_left()
        self.scene = SceneView(scene)
        self.lane = explorer.pool.lane(self._on_done, self._on_error, self._on_cancelled)

        self.lesson = LessonScreen(gui, self, explorer.lesson, lab) if explorer.lesson is not None else None
        if explorer.replayed is not None:
            self._start_replay(*explorer.replayed)
        elif self.lesson is not None:
            self.lesson.open_step(0)
        else:
            self.load_preset(explorer.preset)

    # Lifecycle ---------------------------------------------------------------------
    @property
    def url(self) -> str:
        return self.explorer.url

    def wait_until_idle(self, timeout: float = 120.0) -> bool:
        return self._idle.wait(timeout)

    def accepts(self, client) -> bool:
        return self.explorer.accepts(client)

    def close(self) -> None:
        """The tab closed (or the server stops): its runs and studies end, nothing is left behind."""
        with self._lock:  # a frame being painted finishes first; none follows
            self.closed = True
        self.lane.close()
        if self.study is not None:
            self.study.cancel()
        self._idle.set()

    def _start_replay(self, path: str, result) -> None:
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
        """Load a preset, or a teaching pair: its second maneuver on screen, its first as the reference.
        Only a name the Preset control offers: no other file is ever read."""
        with self._lock:
            if name not in self.controls.preset.options:
                self._show_error(f"Preset: {name!r} is not one of the presets offered")
                return
            pair = TEACHING_PAIRS.get(name)
            try:
                maneuver = read_preset(pair[1] if pair else name)
                reference = read_preset(pair[0]) if pair else None
            except ParameterError as exc:
                self._show_error(str(exc))
                return
            if self.reference is not None and (self.pair_reference or pair):  # a pair's goes with it; one pinned stays
                self.clear_reference()
            self.pair_title = name if pair else None
            self.maneuver = self.preset_maneuver = maneuver
            self.controls.sync(maneuver, preset_name=name)
            self._describe(reference)
            self.controls.exaggeration.value = f"{asked_bending(maneuver.description):g}"  # none carried over
            self.scene.set_exaggeration(asked_bending(maneuver.description))
            self.time_s = 0.0
            self._simulate(reference)

    def _describe(self, reference_maneuver=None) -> None:
        """The preset's text, marked "modified" once the maneuver on screen is not the preset."""
        if self.study is not None:  # a study of another design is marked so
            self.study.design_changed(self.maneuver)
        preset = self.preset_maneuver or self.maneuver
        modified, made_for, flown_at = self.maneuver != preset, preset.planet, self.maneuver.planet
        if self.pair_title is None:
            self.controls.describe(preset.name, preset.description, modified, made_for, flown_at)
            return
        if reference_maneuver is not None:
            halves = (("In colour", preset), ("Pale (the reference)", reference_maneuver))
            self._pair_text = "  \n".join(f"{how}, **{m.name}**: {m.description}" for how, m in halves)
            self._pair_lead = "  \n".join(
                f"{how}, **{m.name}** ({m.planet}): {what_to_watch(m.description, DESCRIPTION_SHOWN_CHARS // 2)}"
                for how, m in halves
            )
        self.controls.describe(self.pair_title, self._pair_text, modified, made_for, flown_at, lead=self._pair_lead)

    # Comparing -----------------------------------------------------------------------
    def pin_reference(self) -> None:
        """Keep the maneuver on screen as the reference: drawn pale, compared in plots and readouts."""
        with self._lock:
            if self.result is not None and not self.streaming:
                self._set_reference(self.result, from_pair=False)

    def clear_reference(self) -> None:
        with self._lock:
            self._set_reference(None, from_pair=False)

    def _set_reference(self, reference, from_pair: bool, redraw: bool = True) -> None:
        self.reference = reference
        self.pair_reference = from_pair and reference is not None
        self.controls.unpin.disabled = reference is None
        self.scene.set_reference(*((reference.maneuver, reference.history) if reference is not None else ()))
        self.plots.set_reference(reference.history if reference is not None else None, redraw=redraw)
        if redraw and self.result is not None and not self.streaming:
            self._show_readouts(self.result)
            self._repaint()

    def change(self, **fields) -> None:
        with self._lock:
            try:
                maneuver = self.maneuver.replace(**fields)
            except ParameterError as exc:
                self._show_error(in_control_units(exc, fields))
                return
            self.maneuver = maneuver
            self._describe()
            self._simulate()
            if self.explorer.shared:  # tabs moving sliders at once: the session's maneuver is what all tabs show
                self.controls.sync(maneuver)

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
            self.adopt(maneuver)

    def adopt(self, maneuver: Maneuver) -> None:
        """Put a whole design on screen (an override's, a study's): the controls follow it and it flies."""
        with self._lock:
            self.maneuver = maneuver
            self.controls.sync(maneuver)
            self._describe()
            self._simulate()

    # Background jobs -----------------------------------------------------------------
    def _submit(self, kind: str, run, keeps_best_on_cancel: bool = False, time_budget_s: float | None = None) -> Job:
        self._idle.clear()
        job = self.lane.submit(Job(kind, run, keeps_best_on_cancel=keeps_best_on_cancel, time_budget_s=time_budget_s))
        self.run_number = job.generation
        self.controls.set_busy(True)
        self._clear_error()
        return job

    def _simulate(self, reference=None) -> None:
        """Fly the maneuver on screen (and first a teaching pair's `reference`, to pin beside it)."""
        maneuver, explorer = self.maneuver, self.explorer

        def run(job):
            cancel = lambda: job.cancelled  # noqa: E731
            pinned = explorer.fly_cached(reference, cancel)[0] if reference is not None else None
            result, reused = explorer.fly_cached(
                maneuver,
                cancel,
                on_frames=lambda history, fraction: self._on_frames(job, maneuver, history, fraction),
                stream_after_s=STREAM_AFTER_S,
            )
            return Outcome(result, reused=reused, reference=pinned)

        ahead = self.explorer.pool.queued  # other tabs' runs waiting for a thread
        job = self._submit("simulate", run)
        self._set_status(f"Run {job.generation}: computing…" + (f" (after {ahead} other runs)" if ahead else ""), 0.0)

    def trim(self) -> None:
        with self._lock:
            maneuver = self.maneuver

            def run(job):
                def fly_cancellable(m):
                    return fly(m, cancel=lambda: job.cancelled, budget=self.explorer.run_budget)  # scans: not kept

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

            job = self._submit("trim", run, time_budget_s=TRIM_BUDGET_S)
            self._set_status(f"Run {job.generation}: trimming alpha0…", 0.0)

    def optimise(self) -> None:
        with self._lock:
            maneuver = self.maneuver

            def run(job):
                shown = None

                def progress(info):
                    nonlocal shown
                    best = f"{info.best_mass_kg:.2f} kg" if info.best_mass_kg is not None else "none feasible yet"
                    status = (
                        f"Run {job.generation}: optimising, start {info.start}/{info.starts}, "
                        f"{info.evaluations} designs tried, lightest {best} ({info.elapsed_s:.0f} s)"
                    )
                    if info.best_result is not None and info.best_result is not shown:
                        shown = info.best_result
                        self._show_best_so_far(job, info.best_result, status)
                    else:
                        self._set_status(status, None)

                rods = maneuver.rods if maneuver.model == "flexible" else 3
                optimum = optimize(
                    maneuver, model=maneuver.model, rods=rods, progress=progress, cancel=lambda: job.cancelled
                )
                return Outcome(optimum.result, optimum.maneuver, _optimise_message(optimum, job.over_time))

            job = self._submit("optimise", run, keeps_best_on_cancel=True, time_budget_s=OPTIMISE_BUDGET_S)
            self._set_status(f"Run {job.generation}: optimising…", None)

    def cancel(self) -> None:
        self.lane.cancel()

    def _show_best_so_far(self, job: Job, result, status: str) -> None:
        """The optimiser's lightest design so far, on screen while it searches on (adopted when it ends)."""
        with self._lock:
            if self.lane.is_latest(job):
                self.controls.feedback.content = (
                    f"**Lightest so far: {result.summary.tether_mass_kg:.2f} kg** (shown; Cancel keeps it)"
                )
                self._show_result(result, status, finished=False)

    def _on_frames(self, job: Job, maneuver, history, fraction: float) -> None:
        now = time.perf_counter()
        if fraction >= 1.0:  # the complete result is painted next
            return
        with self._lock:
            if not self.lane.is_latest(job) or job.kind != "simulate":
                return
            if self.streaming and now - self._last_paint < STREAM_INTERVAL_S:
                return
            self.streaming = True
            self._last_paint = now
            with self._target.atomic():
                self._paint(maneuver, history, history.frames - 1, complete=False)
                self._set_status(f"Run {job.generation}: streaming {100 * fraction:.0f} %", 100.0 * fraction)
            self._target.flush()

    def _on_done(self, job: Job, outcome: Outcome) -> None:
        with self._lock:
            if not self.lane.is_latest(job):
                return
            if outcome.adopt is not None:
                self.maneuver = outcome.adopt
                self.controls.sync(outcome.adopt)
                self._describe()
            if outcome.reference is not None:  # drawn with the result just below, not before it
                self._set_reference(outcome.reference, from_pair=True, redraw=False)
            self.controls.feedback.content = f"**{outcome.message}**" if outcome.message else ""
            summary = outcome.result.summary
            note = f" · {outcome.message}" if outcome.message else ""
            took = f"{1e3 * summary.compute_time_s:.0f} ms"
            done = f"complete (flown before, in {took})" if outcome.reused else f"complete in {took}"
            self._show_result(outcome.result, f"Run {job.generation}: {done}{note}")

    def _on_error(self, job: Job, exc: Exception) -> None:
        with self._lock:
            if not self.lane.is_latest(job):
                return
            self.streaming = False
            kept = " (showing the last good maneuver)" if self.result is not None else ""
            if isinstance(exc, SimulationBudgetError):
                budget = self.explorer.run_budget.wall_s
                self._show_error(f"this maneuver is too slow for the explorer's {budget:g} s per run: {exc}{kept}")
            else:
                self._show_error(f"{type(exc).__name__}: {exc}{kept}")
            self._set_status(f"Run {job.generation}: failed", 0.0)
            if self.result is not None:
                self._paint(self.result.maneuver, self.result.history, self._frame_index(), complete=True)
            self._finish_job()

    def _on_cancelled(self, job: Job) -> None:
        with self._lock:
            if job.generation == self.run_number and not self.closed:  # by the button or its budget, not superseded
                self.streaming = False
                if job.over_time:
                    why = f"stopped after its {job.time_budget_s:g} s budget"
                    self._set_status(f"Run {job.generation}: {job.kind} {why}", 0.0)
                    self.controls.feedback.content = (
                        f"**{job.kind.capitalize()} {why}**: the maneuver on screen is unchanged"
                    )
                else:
                    self._set_status(f"Run {job.generation}: cancelled", 0.0)
                    self.controls.feedback.content = "**Cancelled**: the maneuver on screen is unchanged"
                if self.result is not None:
                    self._paint(self.result.maneuver, self.result.history, self._frame_index(), complete=True)
                self._finish_job()

    def _finish_job(self) -> None:
        self.controls.set_busy(False)
        self._idle.set()

    # Showing things ------------------------------------------------------------------
    def _show_result(self, result, status: str, finished: bool = True) -> None:
        self.result = result
        self.streaming = False
        history = self.history = result.history
        if self._open_at is not None:
            self.time_s, self._open_at = self._open_at(result), None
        self.time_s = min(self.time_s, float(history.time_s[-1]))
        self.controls.time.max = float(np.floor(history.time_s[-1]))
        self.controls.time.value = float(min(np.floor(self.time_s), self.controls.time.max))  # never stale
        with self._target.atomic():
            self._show_readouts(result)
            self._paint(result.maneuver, history, self._frame_index(), complete=True)
            self.plots.set_history(history, result.summary.breaking_load_N, self._frame_index())
            self.controls.show_field(result.maneuver, "tether_diameter_m")
            if self.lesson is not None:
                self.lesson.show_result(result)
            self._set_status(status, 100.0 if finished else None)
        self._target.flush()  # send now, not at the end of viser's 1/60 s message window
        if finished:
            self._finish_job()

    def _show_readouts(self, result) -> None:
        text = readouts_markdown(result)
        if self.reference is not None:
            text = comparison_markdown(result, self.reference) + "\n\n" + text
        self.readouts.content = text

    def _paint(self, maneuver, history, frame: int, complete: bool) -> None:
        """Put one frame of `history` on screen: the whole maneuver, or (not `complete`) the part
        of a run streamed in so far, whose arrow scales are then provisional."""
        breaking = maneuver.breaking_load_N
        self.history = history
        self.scene.set_result(maneuver, history, provisional=not complete)
        bends = maneuver.rods > 1  # a one-rod tether is straight, whatever the factor asked
        legend = legend_html(
            breaking,
            self.scene.exaggeration if bends else 1.0,
            self.scene.exaggeration_drawn if bends else 1.0,
            self.scene.view,
            reference_name=self.reference.maneuver.name if self.reference is not None else None,
            temperature_range_K=self.scene.temperature_range_K,
        )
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

    def tick(self, dt: float, now: float) -> None:
        """Advance playback by `dt` wall seconds (called by the explorer's clock)."""
        if not self.playing:
            return
        if self.client is not None and self.client.client_id not in self.server.get_clients():
            return  # the tab is gone; its session closes when viser says so
        with self._lock:
            if not self.playing or self.streaming or self.result is None or self.history is None or self.closed:
                return
            end = float(self.history.time_s[-1])
            self.time_s = self.time_s + dt * self.speed
            if self.time_s > end:
                self.time_s = 0.0  # loop, so a projected lecture keeps going
            self._show_time(cursor_due=now - self._last_cursor >= 1.0 / PLOT_CURSOR_HZ)

    def _show_time(self, cursor_due: bool = True) -> None:
        frame = self._frame_index()
        with self._target.atomic():
            self.scene.show(self.history, frame)
            self.controls.time.value = float(min(np.floor(self.time_s), self.controls.time.max))
            if cursor_due:
                self._last_cursor = time.perf_counter()
                self.plots.set_cursor(frame)
                if self.lesson is not None:
                    self.lesson.show_time(self.time_s)

    def toggle_playing(self) -> None:
        with self._lock:
            self.playing = not self.playing
            self._show_playing()

    def _show_playing(self) -> None:
        self.controls.play.label = "Pause" if self.playing else "Play"
        self.controls.play.icon = PAUSE_ICON if self.playing else PLAY_ICON

    def open_at(self, moment: Callable[[ManeuverResult], float]) -> None:
        """Open the next result at `moment(result)` (a lesson step's time), not where playback was."""
        self._open_at = moment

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

    def set_colouring(self, colour_by: str) -> None:
        """Colour the tether by "tension" or by "temperature" (the latter where it was flown with heating on)."""
        with self._lock:
            self.scene.colour_by = colour_by
            self._repaint()

    def set_show_forces(self, show: bool) -> None:
        with self._lock:
            self.scene.show_forces = show
            self._repaint()

    def _repaint(self) -> None:
        if self.result is not None and not self.streaming:
            self._paint(self.result.maneuver, self.result.history, self._frame_index(), complete=True)

    def reset_camera(self, client) -> None:
        if client is not None:
            aim_camera(client.camera)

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


def serve(**options) -> None:
    """Start the explorer (`options` as `Explorer` takes them), print its URLs as soon as it listens (the
    first maneuver flies meanwhile), and serve until Ctrl-C, which stops it at any moment."""
    explorer = None
    try:
        explorer = Explorer(**options)
        print("\n".join(address_lines(explorer.urls, explorer.shared)), flush=True)
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        if explorer is not None:
            explorer.stop()


def browser_hosts(bound: str) -> list[str]:
    """Hosts a browser can reach a server bound to `bound` at: for a wildcard, loopback and the network address."""
    if bound not in WILDCARD_HOSTS:
        return [bound]
    hosts = ["127.0.0.1"]
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        try:
            probe.connect(("192.0.2.1", 9))  # a UDP connect sends nothing: it picks the interface that routes out
            hosts.append(probe.getsockname()[0])
        except OSError:  # no route out: the addresses the machine's name resolves to, if any
            with contextlib.suppress(OSError):
                hosts += socket.gethostbyname_ex(socket.gethostname())[2]
    return list(dict.fromkeys(host for host in hosts if host == "127.0.0.1" or not host.startswith("127.")))


def address_lines(urls: list[str], shared: bool) -> list[str]:
    """What `serve` prints: where to open the explorer, and in shared mode where to watch it."""
    here, *network = urls
    lines = [f"tetherviz explorer: {here}", *(f"  from other machines: {url}" for url in network)]
    if shared:
        lines.append("  every tab shows the same maneuver; to follow it without controls:")
        lines += [f"    {watch_address(url)}" for url in urls]
    return lines


def watch_address(url: str) -> str:
    """Shared mode: the address of a read-only tab (the page asks viser's client for the watch socket)."""
    return f"{url}/?websocket={url.replace('http', 'ws', 1)}{WATCH_PATH}"


def _design_fields(maneuver) -> dict:
    """The model fields of a maneuver, as `change` takes them."""
    return {"rods": maneuver.rods, "spring": maneuver.spring}


def _optimise_message(optimum, over_time: bool = False) -> str:
    """What Optimise did, in plain words (a cancelled search shows its lightest design so far)."""
    tried = f"{optimum.evaluations} designs tried"
    mass = f"{optimum.result.summary.tether_mass_kg:.1f} kg"
    if optimum.message == "interrupted" and over_time:
        return (
            f"Optimise stopped after its {OPTIMISE_BUDGET_S:g} s budget: "
            f"showing the lightest tether found so far, {mass} ({tried})"
        )
    if optimum.message == "interrupted":
        return f"Optimise cancelled: showing the lightest tether found so far, {mass} ({tried})"
    if optimum.converged:
        return f"Optimise: the lightest tether that captures, {mass} ({tried})"
    return f"Optimise stopped before it converged: the lightest tether found, {mass} ({tried})"
