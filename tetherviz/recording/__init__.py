"""Recordings of whole maneuvers as rerun `.rrd` files, for offline replay and for the explorer.

write_recording(result, "flyby.rrd")   # atomic; `rerun flyby.rrd` replays it
recording_bytes(result)                # the same file as bytes (a browser download)
load_recording("flyby.rrd")            # -> ManeuverResult, without re-simulating
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ._schema import RecordingError

if TYPE_CHECKING:
    from ._reader import load_recording
    from ._writer import check_target, recording_bytes, write_recording

__all__ = ["RecordingError", "check_target", "load_recording", "recording_bytes", "write_recording"]

_LAZY = {
    "write_recording": "_writer",
    "recording_bytes": "_writer",
    "check_target": "_writer",
    "load_recording": "_reader",
}


def __getattr__(name: str):
    # rerun takes about a second to import: load it on first use, not with every `tetherviz` command
    if name in _LAZY:
        from importlib import import_module

        return getattr(import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})  # the names loaded on first use too
