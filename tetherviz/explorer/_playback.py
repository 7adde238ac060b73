"""Playback: the time on screen of one session, Play/Pause, the time slider, and the clock that moves every tab.

A `Playback` holds a session's time, whether it plays and how fast; it shows a time by moving the
scene, the time slider, the plots' cursor and the lesson's step to it. The explorer's `Clock` ticks
every playing session from one thread, fewer times a second when many tabs play at once.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np

from ..core.result import ManeuverResult
from ._controls import PAUSE_ICON, PLAY_ICON

PLAYBACK_HZ = 20.0
PLAYBACK_PAINTS_PER_S = 200.0  # for all tabs together: thirty tabs playing at once get about 7 frames a second
PLOT_CURSOR_HZ = 5.0
PLAYBACK_SPEED = 20.0  # flown seconds per wall second, until the Speed control says otherwise


def playback_hz(playing_tabs: int) -> float:
    """Frames a second each playing tab gets: PLAYBACK_HZ, less when many tabs share the server."""
    return min(PLAYBACK_HZ, PLAYBACK_PAINTS_PER_S / max(1, playing_tabs))


class Clock:
    """One thread that advances every playing session, `sessions()` asked afresh at each tick."""

    def __init__(self, sessions: Callable[[], list]):
        self._sessions = sessions
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="tetherviz-playback", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        last, period = time.perf_counter(), 1.0 / PLAYBACK_HZ
        while not self._stop.wait(period):
            now = time.perf_counter()
            dt, last = now - last, now
            sessions = self._sessions()
            for session in sessions:
                session.playback.tick(dt, now)
            period = 1.0 / playback_hz(sum(1 for s in sessions if s.playback.playing))

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)


class Playback:
    """The time on screen of `session` and its Play/Pause state."""

    def __init__(self, session, playing: bool):
        """`playing`: start playing (a projector's shared maneuver) or paused (a student's tab)."""
        self.session = session
        self.playing = playing
        self.speed = PLAYBACK_SPEED
        self.time_s = 0.0
        self._open_at: Callable[[ManeuverResult], float] | None = None  # the time the next result opens on
        self._last_cursor = 0.0

    def frame_index(self) -> int:
        """The frame of the history on screen at the time on screen."""
        history = self.session.view.history
        if history is None or history.frames == 0:
            return 0
        return int(np.clip(np.searchsorted(history.time_s, self.time_s), 0, history.frames - 1))

    def place(self, result: ManeuverResult) -> None:
        """Put the time on screen within a new result (where it opens, if asked) and the slider with it."""
        if self._open_at is not None:
            self.time_s, self._open_at = self._open_at(result), None
        end = float(result.history.time_s[-1])
        self.time_s = min(self.time_s, end)
        time_slider = self.session.controls.time
        time_slider.max = float(np.floor(end))
        time_slider.value = float(min(np.floor(self.time_s), time_slider.max))  # never stale

    def tick(self, dt: float, now: float) -> None:
        """Advance playback by `dt` wall seconds (called by the explorer's clock)."""
        session = self.session
        if not self.playing or not session.is_open():
            return
        with session.lock:
            view = session.view
            if not self.playing or view.streaming or view.result is None or view.history is None or session.closed:
                return
            self.time_s = self.time_s + dt * self.speed
            if self.time_s > float(view.history.time_s[-1]):
                self.time_s = 0.0  # loop, so a projected lecture keeps going
            self.show_time(cursor_due=now - self._last_cursor >= 1.0 / PLOT_CURSOR_HZ)

    def show_time(self, cursor_due: bool = True) -> None:
        """Move everything that shows a time to the time on screen (the plots' cursor when `cursor_due`)."""
        session, frame = self.session, self.frame_index()
        with session.target.atomic():
            session.view.scene.show(session.view.history, frame)
            time_slider = session.controls.time
            time_slider.value = float(min(np.floor(self.time_s), time_slider.max))
            if cursor_due:
                self._last_cursor = time.perf_counter()
                session.view.plots.set_cursor(frame)
                if session.lesson is not None:
                    session.lesson.show_time(self.time_s)

    def toggle_playing(self) -> None:
        with self.session.lock:
            self.playing = not self.playing
            self.show_playing()

    def show_playing(self) -> None:
        play = self.session.controls.play
        play.label = "Pause" if self.playing else "Play"
        play.icon = PAUSE_ICON if self.playing else PLAY_ICON

    def open_at(self, moment: Callable[[ManeuverResult], float]) -> None:
        """Open the next result at `moment(result)` (a lesson step's time), not where playback was."""
        self._open_at = moment

    def jump_to_closest_approach(self) -> None:
        with self.session.lock:
            result = self.session.view.result
            if result is not None:
                self.seek(result.summary.time_of_closest_approach_s)

    def set_speed(self, speed: float) -> None:
        self.speed = speed

    def seek(self, time_s: float) -> None:
        with self.session.lock:
            self.time_s = float(time_s)
            if self.session.view.history is not None and not self.session.view.streaming:
                self.show_time()
