"""A tab without a browser: viser's wire protocol spoken over a raw websocket, to send what no page would."""

from __future__ import annotations

import time

import msgspec
import viser
import zstandard
from websockets.sync.client import connect

LINGER_S = 0.3  # after the awaited message: long enough for a second answer to show
CAMERA = {  # what a mounted viewer reports first: viser counts the tab as connected from then on
    "type": "ViewerCameraMessage",
    "wxyz": [1.0, 0.0, 0.0, 0.0],
    "position": [0.0, 0.0, 10.0],
    "fov": 1.0,
    "near": 0.01,
    "far": 1000.0,
    "image_height": 600,
    "image_width": 800,
    "look_at": [0.0, 0.0, 0.0],
    "up_direction": [0.0, 1.0, 0.0],
}


class RawTab:
    """One websocket to an explorer at `url` (http://host:port), optionally at `path` ("/watch")."""

    def __init__(self, url: str, path: str = "/", camera: bool = True):
        self.socket = connect(
            url.replace("http", "ws", 1) + path,
            subprotocols=[f"viser-v{viser.__version__}"],
            max_size=None,
            max_queue=None,  # a tab that reads late still answers the server's pings
            ping_interval=None,
        )
        if camera:
            self.send(CAMERA)

    def send(self, message: dict) -> None:
        self.socket.send(msgspec.msgpack.encode(message))

    def update(self, uuid: str, **updates) -> None:
        self.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": updates})

    def received(self, seconds: float, until=None) -> list[dict]:
        """The messages the server sent this tab within `seconds` (or until one satisfies `until`)."""
        return [message for window in self.received_windows(seconds, until) for message in window]

    def received_windows(self, seconds: float, until=None) -> list[list[dict]]:
        """The message windows (one websocket frame each) the server sent this tab within `seconds` (or until
        a message satisfies `until`)."""
        out: list[list[dict]] = []
        deadline = time.monotonic() + seconds
        while (left := deadline - time.monotonic()) > 0:
            try:
                frame = self.socket.recv(timeout=left)
            except TimeoutError:
                break
            size, packed = int.from_bytes(frame[:8], "little"), int.from_bytes(frame[8:16], "little")
            payload = zstandard.ZstdDecompressor().decompress(frame[16 : 16 + packed], max_output_size=size)
            out.append(msgspec.msgpack.decode(payload)["messages"])
            if until is not None and any(until(m) for m in out[-1]):
                deadline = min(deadline, time.monotonic() + LINGER_S)
        return out

    def updates_of(self, uuid: str, seconds: float) -> list[dict]:
        """The GUI updates the server sent this tab for control `uuid`: the first within `seconds`, and any
        that follow it closely."""

        def names(m):
            return m["type"] == "GuiUpdateMessage" and m["uuid"] == uuid

        return [m["updates"] for m in self.received(seconds, until=names) if names(m)]

    def close(self) -> None:
        self.socket.close()
