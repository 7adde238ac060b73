"""Everything the explorer needs from viser beyond its public API, in one place (tested against the pinned viser).

viser applies whatever a browser's `GuiUpdateMessage` names before any callback runs: any attribute
of the control (`update_cb`, `removed`), a dropdown value among no options, a slider value out of
range. It also acts on messages the explorer never offers (a share tunnel, forms, uploads). A
`MessageGate` sits in viser's incoming dispatch, the server's and each connection's
`_handle_incoming_message`, and lets through only a tab's own camera and, from a tab that may
change things, a control's new value that the control offers (a button: its click). A refused value
is sent back to its tab as the control's own, so every refusal looks the same.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterable, Iterator

import numpy as np
from viser import _gui_handles as handles
from viser import _icons as icons
from viser import _image_encoding as image_encoding
from viser import _messages as messages

EMBEDDED_SCENE = "<script>window.__VISER_EMBED_DATA__="  # how viser's offline page (as_html) is handed its scene
MAX_TEXT_CHARS = 200  # a "Set field" line is some 30 characters; nothing a person types is longer


class MessageGate:
    """Installed on a `viser.ViserServer`: drops every message a tab may not send, before viser applies it.

    Tabs whose websocket asked for `read_only_path` are watchers: only their camera is taken.
    """

    def __init__(self, server, read_only_path: str | None = None):
        self._server = server
        self._websock = server._websock_server
        self._read_only_path = read_only_path
        self.watchers: set[int] = set()  # client ids of read-only tabs
        self._connections: dict = {}  # client id -> viser's connection, to answer that tab alone
        self._websock._handle_incoming_message = self._guarded(self._websock._handle_incoming_message, answer=True)
        # viser runs these before it reads the connection's first message: no message passes ungated
        self._websock.on_client_connect(self._on_connect)
        self._websock.on_client_disconnect(self._on_disconnect)

    def _on_connect(self, connection) -> None:
        client_id = connection.client_id
        self._connections[client_id] = connection
        if self._read_only_path is not None and websocket_path(self._server, client_id) == self._read_only_path:
            self.watchers.add(client_id)
        connection._handle_incoming_message = self._guarded(connection._handle_incoming_message, answer=False)

    def _on_disconnect(self, connection) -> None:
        self._connections.pop(connection.client_id, None)
        self.watchers.discard(connection.client_id)

    def _guarded(self, dispatch, answer: bool):
        """`dispatch` for admitted messages only; `answer`: send a refused value back (once: the server's gate)."""

        async def gated(client_id, message) -> None:
            if self.admits(client_id, message):
                await dispatch(client_id, message)
            elif answer and isinstance(message, messages.GuiUpdateMessage):
                self._send_back(client_id, message.uuid)

        return gated

    def admits(self, client_id: int, message) -> bool:
        """Whether viser may act on `message` from tab `client_id`."""
        if isinstance(message, messages.ViewerCameraMessage):
            return True  # moves this tab's own camera, nothing shared
        if client_id in self.watchers or not isinstance(message, messages.GuiUpdateMessage):
            return False
        handle = self._control(client_id, message.uuid)
        return handle is not None and isinstance(message.updates, dict) and offered(handle, message.updates)

    def _control(self, client_id: int, uuid):
        """The input handle `uuid` names, in the server's GUI or this tab's own (None when neither has it)."""
        handle = self._server.gui._gui_input_handle_from_uuid.get(uuid)
        client = self._server.get_clients().get(client_id)
        if handle is None and client is not None:
            handle = client.gui._gui_input_handle_from_uuid.get(uuid)
        return handle

    def _send_back(self, client_id: int, uuid) -> None:
        """Show the refusing tab its control's value again (its browser moved it already)."""
        handle = self._control(client_id, uuid)
        connection = self._connections.get(client_id)
        if handle is None or connection is None or isinstance(handle, handles.GuiButtonHandle):
            return
        connection.queue_message(messages.GuiUpdateMessage(uuid_of(handle), {"value": handle.value}))


def uuid_of(handle) -> str:
    """The id a browser names a control by."""
    return handle._impl.uuid


def offered(handle, updates: dict) -> bool:
    """Whether `updates` is exactly a new value that this shown, enabled control offers."""
    if set(updates) != {"value"} or not _shown(handle):
        return False
    value = updates["value"]
    if isinstance(handle, handles.GuiButtonHandle):
        return value is True
    if isinstance(handle, (handles.GuiDropdownHandle, handles.GuiButtonGroupHandle)):
        return isinstance(value, str) and value in handle.options
    if isinstance(handle, handles.GuiCheckboxHandle):
        return isinstance(value, bool)
    if isinstance(handle, handles.GuiTextHandle):
        return isinstance(value, str) and len(value) <= MAX_TEXT_CHARS
    if isinstance(handle, (handles.GuiSliderHandle, handles.GuiNumberHandle)):
        number = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
        return number and (handle.min is None or value >= handle.min) and (handle.max is None or value <= handle.max)
    return False  # the explorer has no other kind of control


def _shown(handle) -> bool:
    """Enabled, visible, and in no hidden folder, tab group or panel (a replay hides the design; the Lesson screen
    hides the Lab's)."""
    if handle.disabled or not handle.visible:
        return False
    gui_api, parent = handle._impl.gui_api, handle._impl.parent_container_id
    while (container := _container(gui_api, parent)) is not None:
        if not container.visible:
            return False
        parent = container._impl.parent_container_id
    return True


def _container(gui_api, uuid):
    """The folder, tab group or panel that container `uuid` is (a tab: the group or panel holding it); None at the top."""
    container = gui_api._container_handle_from_uuid.get(uuid)
    if isinstance(container, handles.GuiTabHandle):
        return container._parent
    return container if isinstance(container, handles.GuiFolderHandle) else None


@contextlib.contextmanager
def added_at_top(gui) -> Iterator[list]:
    """The GUI elements placed at the top level of `gui`'s panel inside the block (viser lists them only privately)."""
    root = gui._container_handle_from_uuid["root"]
    before = set(root._children)
    added: list = []
    yield added
    added.extend(handle for uuid, handle in root._children.items() if uuid not in before)


def websocket_path(server, client_id: int) -> str:
    """The path a tab's websocket asked for ("/watch" for a read-only tab); viser's handle does not expose it."""
    connection = server._websock_server._live_connections.get(client_id)
    request = getattr(connection, "request", None)
    return (getattr(request, "path", "") or "").partition("?")[0].rstrip("/") or "/"


def split_offline_page(page: str) -> tuple[str, str]:
    """viser's offline scene page (`as_html`) as (its player page, the script that hands the player its scene):
    one player serves many scenes."""
    start = page.index(EMBEDDED_SCENE)
    end = page.index("</script>", start) + len("</script>")
    return page[:start] + page[end:], page[start:end]


def preload(icon_names: Iterable[str]) -> None:
    """Load what viser loads on first use, which the first tab's session would wait for (some 0.3 s): each icon,
    read from an archive of thousands, and its image encoder (the Study panel's figure is an image)."""
    for name in icon_names:
        icons.svg_from_icon(name)
    image_encoding.cv2_imencode_with_fallback("png", np.zeros((2, 2, 3), np.uint8), None, "rgb")


def default_width(panel) -> None:
    """Give a panel (`gui.main_panel`) back the width viser's theme gives it: `set_width` takes no None, its reset
    sends this."""
    panel._queue_placement(messages.GuiSetPanelWidthMessage(panel._placement_uuid, None, counter=0, run_id=""))


HINT_CSS = (
    "position:absolute;left:0;right:0;top:calc(100% + 2px);z-index:1000;pointer-events:none;text-align:left;"
    "background:#2c2e33;color:#f1f3f5;border:1px solid #5c5f66;border-radius:4px;padding:6px 9px;"
    "font-size:15px;line-height:1.35;white-space:normal;opacity:0;animation:tetherviz-hint 0s 0.4s forwards"
)


def button_hints_html(gui) -> str:
    """A stylesheet that shows each button's hint below it on hover: viser 1.1 takes a button's `hint` but
    its client draws no tooltip for buttons (only for inputs). Keyed by the id its client gives a button's
    element, the control's uuid."""
    rules = ["@keyframes tetherviz-hint { to { opacity: 1; } }"]
    for handle in list(gui._gui_input_handle_from_uuid.values()):
        if isinstance(handle, handles.GuiButtonHandle) and handle.hint:
            button = f'button[id="{uuid_of(handle)}"]'  # already relative; visible, so the hint shows below it
            rules.append(f"{button} {{ overflow: visible !important; }}")
            rules.append(f"{button}:hover::after {{ content: {_css_string(handle.hint)}; {HINT_CSS}; }}")
    return "<style>\n" + "\n".join(rules) + "\n</style>"


def _css_string(text: str) -> str:
    """`text` as a quoted CSS string (nothing in it can end the string or the stylesheet)."""
    escaped = "".join(ch if ch.isalnum() or ch in " .,:;()'-–=+%" else f"\\{ord(ch):x} " for ch in text)
    return f'"{escaped}"'
