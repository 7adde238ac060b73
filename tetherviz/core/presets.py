"""Presets: one maneuver per flat TOML file, validated on load; written atomically."""

from __future__ import annotations

import difflib
import os
import tomllib
from pathlib import Path

from .errors import ParameterError
from .files import atomic_write
from .params import REQUIRED_FIELDS, Maneuver, from_dict

PRESET_DIR = Path(__file__).resolve().parent.parent / "presets"  # package data; `presets/` at the top links here


def preset_names() -> list[str]:
    return sorted(p.stem for p in PRESET_DIR.glob("*.toml"))


def resolve_preset_path(name_or_path: str | os.PathLike) -> Path:
    """A path, or a name under presets/ (matched case-insensitively); a near miss gets "did you mean"."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    text = str(name_or_path)
    for candidate in (PRESET_DIR / f"{text}.toml", PRESET_DIR / text):
        if candidate.is_file():
            return candidate
    names = preset_names()
    stem = text[:-5] if text.lower().endswith(".toml") else text
    folded = {n.lower(): n for n in names}
    if stem.lower() in folded:
        return PRESET_DIR / f"{folded[stem.lower()]}.toml"
    near = difflib.get_close_matches(stem.lower(), list(folded), n=1, cutoff=0.6)
    hint = f" (did you mean {folded[near[0]]!r}?)" if near else ""
    raise ParameterError("preset", f"no preset file or name {text!r}{hint}; available: {', '.join(names)}")


def _read_table(path: Path) -> dict:
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("preset", f"{path} is not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise ParameterError("preset", f"{path} is not a text file") from None


def _preset_data(path: Path, chain: tuple[Path, ...] = ()) -> dict:
    """The fields of a preset file, those of the preset it `extends` under its own."""
    data = _read_table(path)
    parent = data.pop("extends", None)
    if parent is None:
        return data
    if not isinstance(parent, str):
        raise ParameterError("extends", f"expected the name or path of a preset, got {parent!r} (in {path})")
    try:
        parent_path = resolve_preset_path(parent if Path(parent).is_absolute() else path.parent / parent)
    except ParameterError:
        parent_path = resolve_preset_path(parent)
    if parent_path.resolve() in {p.resolve() for p in (*chain, path)}:
        raise ParameterError("extends", f"{path} extends itself (through {parent!r})")
    inherited = _preset_data(parent_path, (*chain, path))
    inherited.pop("name", None)  # the name and description are the file's own, not its parent's
    inherited.pop("description", None)
    return {"name": path.stem, "description": f"{parent} with changes", **inherited, **data}


def load_preset(name_or_path: str | os.PathLike) -> Maneuver:
    """A validated maneuver from a preset file. Every physical field (`REQUIRED_FIELDS`) is in the
    file or in the preset it `extends`: no value is taken silently from the defaults."""
    path = resolve_preset_path(name_or_path)
    data = _preset_data(path)
    missing = [k for k in REQUIRED_FIELDS if k not in data]
    if missing:
        raise ParameterError(
            missing[0],
            f"missing from {path} (missing: {', '.join(missing)}); a preset names every physical field, or "
            'extends a preset that does (e.g. extends = "jupiter-matched") and gives only the differences',
        )
    data.setdefault("name", path.stem)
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
