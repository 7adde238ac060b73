"""Presets: one maneuver per flat TOML file, validated on load; written atomically."""

from __future__ import annotations

import os
import tomllib
from pathlib import Path

from .errors import ParameterError
from .files import atomic_write
from .params import Maneuver, from_dict

PRESET_DIR = Path(__file__).resolve().parent.parent / "presets"  # package data; `presets/` at the top links here


def resolve_preset_path(name_or_path: str | os.PathLike) -> Path:
    path = Path(name_or_path)
    if path.is_file():
        return path
    for candidate in (PRESET_DIR / f"{name_or_path}.toml", PRESET_DIR / str(name_or_path)):
        if candidate.is_file():
            return candidate
    available = ", ".join(sorted(p.stem for p in PRESET_DIR.glob("*.toml")))
    raise ParameterError("preset", f"no preset file or name {str(name_or_path)!r}; available: {available}")


def load_preset(name_or_path: str | os.PathLike) -> Maneuver:
    path = resolve_preset_path(name_or_path)
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("preset", f"{path} is not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise ParameterError("preset", f"{path} is not a text file") from None
    try:
        return from_dict(data)
    except ParameterError as exc:
        raise ParameterError(exc.field, f"{exc.args[0].split(': ', 1)[1]} (in {path})") from None
    except TypeError as exc:
        raise ParameterError("preset", f"{path}: {exc}") from None


def list_presets() -> list[Maneuver]:
    return [load_preset(p) for p in sorted(PRESET_DIR.glob("*.toml"))]


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        escaped = value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
        return f'"{escaped}"'
    if isinstance(value, float):
        return repr(value)
    return str(value)


def to_toml(m: Maneuver) -> str:
    return "".join(f"{key} = {_toml_value(value)}\n" for key, value in m.to_dict().items())


def save_preset(m: Maneuver, path: str | os.PathLike) -> Path:
    return atomic_write(path, to_toml(m))
