"""The explorer's scene of one maneuver as a self-contained HTML file: no Python, no network.

The scene is drawn by the explorer's own `SceneView` on a private viser server that no browser
joins; viser's scene serializer records it frame by frame, and its HTML player (inlined, with the
recording in base64) plays it back with play/pause and a time scrub.
"""

from __future__ import annotations

import contextlib
import io
import socket

import numpy as np
import viser

from ..core.files import atomic_write
from ..core.result import ManeuverResult
from ._scene import CAMERA, TETHER_UNITS, SceneView

PLAYBACK_S = 20.0  # a whole flythrough plays in this long
MAX_FRAMES = 250  # frames drawn into the file: smooth playback, a file of a few MB


def scene_html(result: ManeuverResult, view: str = "follow", exaggeration: float = 1.0, start_s: float = 0.0) -> str:
    """The maneuver on screen as one HTML document that plays it in any browser, from `start_s` to the end."""
    history = result.history
    with contextlib.redirect_stdout(io.StringIO()):  # viser prints a banner for a server nobody will visit
        server = viser.ViserServer(host="127.0.0.1", port=_free_port(), verbose=False)
    try:
        initial = server.initial_camera
        initial.position, initial.look_at, initial.up = CAMERA["position"], CAMERA["look_at"], CAMERA["up"]
        scene = SceneView(server.scene)
        scene.view = view
        scene.set_result(result.maneuver, history)
        scene.set_exaggeration(exaggeration)
        # the player's clock counts playback seconds: the maneuver's own time is written in the scene
        clock = server.scene.add_label("/clock", "", font_screen_scale=1.4, position=(-TETHER_UNITS, TETHER_UNITS, 0.0))
        first = min(int(np.searchsorted(history.time_s, start_s)), history.frames - 1)
        shown = history.frames - first
        frames = np.unique(np.linspace(first, history.frames - 1, min(MAX_FRAMES, shown)).round().astype(int))

        def show(frame: int) -> None:
            scene.show(history, frame)
            clock.text = f"{result.maneuver.name}\nt = {history.time_s[frame]:.0f} s"

        show(int(frames[0]))
        serializer = server.get_scene_serializer()  # the scene as now, then every change after it
        for frame in frames[1:]:
            serializer.insert_sleep(PLAYBACK_S / len(frames))
            show(int(frame))
        serializer.insert_sleep(PLAYBACK_S / len(frames))
        return serializer.as_html()
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()


def save_scene_html(result: ManeuverResult, path, **options) -> str:
    """Write `scene_html(result)` to `path` whole or not at all; returns the path written."""
    return str(atomic_write(path, scene_html(result, **options)))


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]
