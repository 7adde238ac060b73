"""The explorer: a viser server whose every tab has its own maneuver, or (shared) one for all.

`Explorer` owns the server, the pool that runs every session's simulations, the study engine and
the playback clock. A `Session` is one maneuver and everything that shows it: the design
(`maneuver`) and its controls, composed with its `View` (what is on screen: `_view`), its
`Playback` (the time on screen: `_playback`) and its `Runs` (background runs: `_runs`). By default each browser tab gets a
session of its own (viser's per-client GUI and scene) that ends when the tab closes; in shared
mode one session draws on the server's broadcast GUI and scene, so every tab shows the same,
and tabs opened at the watch address follow it without controls.
"""

from __future__ import annotations

import asyncio
import contextlib
import functools
import itertools
import socket
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from typing import TYPE_CHECKING

import viser

from ..core.environment import get_body
from ..core.errors import ParameterError
from ..core.maneuver import Budget
from ..core.params import Maneuver, apply_overrides
from ..core.presets import load_preset as read_preset
from ..core.result import ManeuverResult
from ..design import fly, with_model
from . import DEFAULT_PRESET, RUN_BUDGET_S
from ._controls import (
    DESCRIPTION_SHOWN_CHARS,
    ICONS,
    TEACHING_PAIRS,
    Controls,
    asked_bending,
    in_control_units,
    what_to_watch,
)
from ._lesson import LessonScreen
from ._playback import Clock, Playback
from ._pool import RunPool
from ._runs import Runs
from ._scene import CAMERA, prime_label_glyphs
from ._study import StudyPanel, StudyService
from ._view import View, aim_camera
from ._viser_gate import MessageGate, added_at_top, button_hints_html, preload

if TYPE_CHECKING:  # the study layer loads its engines on import: only `serve --lesson` pays for it
    from ..study.lessons import Lesson

RESULT_CACHE_SIZE = 32  # complete results kept by maneuver: a class opening the same preset flies it once
VIEWER_MOUNT_TIMEOUT_S = 5.0
WATCH_PATH = "/watch"  # the websocket path of a read-only tab in shared mode
WILDCARD_HOSTS = ("0.0.0.0", "", "::")  # bound to every interface
# A planet with no Hohmann approach speed from Earth (Earth itself) is approached as on the way home
# from Mars: the Hohmann transfer's arrival excess speed at Earth.
APPROACH_SPEED_M_S = {"Earth": 2_945.0}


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
        self._warm = None
        if shared:
            self.session = Session(self, self.server.gui, self.server.scene)
        elif self.replayed is None:  # a replay flies nothing
            self._warm = threading.Thread(target=self._fly_preset_once, daemon=True)
            self._warm.start()
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)
        self._clock = Clock(self.all_sessions)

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
        self._clock.stop()
        self.server.stop()

    # Sessions --------------------------------------------------------------------------
    async def _connect(self, client) -> None:
        """In viser's event loop, waiting for nothing: a tab's connect never holds another tab's change."""
        aim_camera(client.camera)
        if self.shared:
            if client.client_id in self.watchers and self.lesson is None:  # a lesson's watchers read its steps
                client.gui.main_panel.minimize()  # this tab only; were it opened again, its changes are undone
            return
        prime_label_glyphs(client.scene)  # at once: drawn while the page sets up (were it lost, only drawn later)
        client.flush()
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
        """Load what a tab's session uses and fly what the tabs open before any tab asks (the default preset, or
        every step of the lesson): the first tab, and the thirtieth, find it done."""
        preload(ICONS)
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


class Session:
    """One maneuver and what shows it: a tab's own, or in shared mode every tab's.

    The session owns the design on screen and its changes (presets, controls, the reference); it
    composes a `View` (what is shown), a `Playback` (the time on screen) and `Runs` (the background
    runs that fly it), which reach each other through it, under its one `lock`.
    """

    def __init__(self, explorer: Explorer, gui, scene, client=None):
        """`gui` and `scene` are a client's (per tab: `client`, the tab) or the server's (shared)."""
        self.lock = threading.RLock()
        self.explorer = explorer
        self.server = explorer.server
        self.client = client
        self.target = client if client is not None else explorer.server  # groups and flushes the messages
        self.replay = explorer.replayed is not None
        self.maneuver: Maneuver  # set below, by _start_replay or load_preset, before any control can change it
        self.preset_maneuver: Maneuver | None = None  # as loaded: the maneuver is "modified" once it differs
        self.closed = False
        self.pair_reference = False  # the reference came with a teaching pair (and goes with it)
        self.pair_title: str | None = None
        self._pair_text = self._pair_lead = ""
        # A projector's shared maneuver plays from the start; a student's tab opens paused at closest
        # approach, the big Play one click away (and thirty tabs do not all repaint at once).
        self.playback = Playback(self, playing=explorer.shared)
        if not self.playback.playing:
            self.playback.open_at(lambda result: result.summary.time_of_closest_approach_s)
        self.view = View(self, gui, scene)
        with added_at_top(gui) as lab:
            self.controls = Controls(gui, self, replay=self.replay, opened=explorer.preset)
        self.playback.show_playing()
        self.view.add_results(gui)
        self.study = None
        if not self.replay:
            with self.view.results_panel.add_tab("Study"):
                self.study = StudyPanel(gui, self, explorer.studies)
        self.view.dock(gui)
        gui.add_html(button_hints_html(gui))  # once every button is built
        self.runs = Runs(self)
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

    @property
    def result(self) -> ManeuverResult | None:
        """The last good, complete result on screen."""
        return self.view.result

    def wait_until_idle(self, timeout: float = 120.0) -> bool:
        return self.runs.wait_until_idle(timeout)

    def accepts(self, client) -> bool:
        return self.explorer.accepts(client)

    def is_open(self) -> bool:
        """Whether the tab is still there (its session closes when viser says it has gone)."""
        return self.client is None or self.client.client_id in self.server.get_clients()

    def close(self) -> None:
        """The tab closed (or the server stops): its runs and studies end, nothing is left behind."""
        with self.lock:  # a frame being painted finishes first; none follows
            self.closed = True
        self.runs.close()
        if self.study is not None:
            self.study.cancel()

    def _start_replay(self, path: str, result) -> None:
        self.adopt(result.maneuver)
        self.runs.run_number = 1
        self.view.show_result(
            result, f"Run 1: complete · Replaying {path} (recorded by tetherviz {result.software_version})"
        )
        self.runs.finish_job()

    # Design changes (from the controls) ---------------------------------------------
    def load_preset(self, name: str) -> None:
        """Load a preset, or a teaching pair: its second maneuver on screen, its first as the reference.
        Only a name the Preset control offers: no other file is ever read."""
        with self.lock:
            if name not in self.controls.preset.options:
                self.view.show_error(f"Preset: {name!r} is not one of the presets offered")
                return
            pair = TEACHING_PAIRS.get(name)
            try:
                maneuver = read_preset(pair[1] if pair else name)
                reference = read_preset(pair[0]) if pair else None
            except ParameterError as exc:
                self.view.show_error(str(exc))
                return
            if self.view.reference is not None and (self.pair_reference or pair):  # a pair's goes; one pinned stays
                self.clear_reference()
            self.pair_title = name if pair else None
            self.maneuver = self.preset_maneuver = maneuver
            self.controls.sync(maneuver, preset_name=name)
            self._describe(reference)
            self.controls.exaggeration.value = f"{asked_bending(maneuver.description):g}"  # none carried over
            self.view.scene.set_exaggeration(asked_bending(maneuver.description))
            self.playback.time_s = 0.0
            self.runs.simulate(maneuver, reference)

    def adopt(self, maneuver: Maneuver) -> None:
        """Make `maneuver` (found by a run, or replayed) the design on screen, its controls and text with it."""
        self.maneuver = maneuver
        self.controls.sync(maneuver)
        self._describe()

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

    def change(self, **fields) -> None:
        with self.lock:
            try:
                maneuver = self.maneuver.replace(**fields)
            except ParameterError as exc:
                self.view.show_error(in_control_units(exc, fields))
                return
            self.maneuver = maneuver
            self._describe()
            self.runs.simulate(maneuver)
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
        with self.lock:
            self.controls.sync(self.maneuver)

    def change_planet(self, planet: str) -> None:
        """Keep the periapsis as deep in the new atmosphere (in scale heights) as in the old."""
        with self.lock:
            old, new = self.maneuver.body.atmosphere, get_body(planet).atmosphere
            depth = (self.maneuver.periapsis_radius_m - old.radius_ref_m) / old.scale_height_m
            self.change(
                planet=planet,
                v_inf_m_s=APPROACH_SPEED_M_S.get(planet, 0.0),  # 0: the planet's Hohmann speed
                periapsis_radius_m=new.radius_ref_m + depth * new.scale_height_m,
            )
            self.controls.sync(self.maneuver)

    def apply_override(self, text: str) -> None:
        with self.lock:
            try:
                maneuver = apply_overrides(self.maneuver, [text.strip()])
            except ParameterError as exc:
                self.view.show_error(str(exc))
                return
            self.fly_design(maneuver)

    def fly_design(self, maneuver: Maneuver) -> None:
        """Put a whole design on screen (an override's, a study's) and fly it: the controls follow it."""
        with self.lock:
            self.adopt(maneuver)
            self.runs.simulate(maneuver)

    # Comparing -----------------------------------------------------------------------
    def pin_reference(self) -> None:
        """Keep the maneuver on screen as the reference: drawn pale, compared in plots and readouts."""
        with self.lock:
            if self.view.result is not None and not self.view.streaming:
                self.set_reference(self.view.result, from_pair=False)

    def clear_reference(self) -> None:
        with self.lock:
            self.set_reference(None, from_pair=False)

    def set_reference(self, reference, from_pair: bool, redraw: bool = True) -> None:
        self.pair_reference = from_pair and reference is not None
        self.controls.unpin.disabled = reference is None
        self.view.set_reference(reference, redraw=redraw)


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
