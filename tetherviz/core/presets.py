"""Presets: one maneuver per flat TOML file, validated on load; written atomically."""

from __future__ import annotations

import os
import re
import tomllib
from pathlib import Path

from .errors import ParameterError, did_you_mean, shown
from .files import atomic_write
from .params import FIELDS, REQUIRED_FIELDS, Maneuver, from_dict, nested_too_deeply, unreadable_number

PRESET_DIR = Path(__file__).resolve().parent.parent / "presets"  # package data; `presets/` at the top links here
MAX_PRESET_BYTES = 1_000_000  # a preset is a page of text; a larger file is refused before it is parsed
MAX_EXTENDS_DEPTH = 16  # presets in one `extends` chain, the file itself included
_ASSIGNMENT = re.compile(r"^\s*([\w.-]+)\s*=\s*(.*)$", re.MULTILINE)  # `key = value` on one line


def preset_names() -> list[str]:
    return sorted(p.stem for p in PRESET_DIR.glob("*.toml"))


def _is_file(path: Path) -> bool:
    """Whether `path` is a file; a name no file can have (too long, a NUL in it) is not one."""
    try:
        return path.is_file()
    except (OSError, ValueError):
        return False


def resolve_preset_path(name_or_path: str | os.PathLike) -> Path:
    """A path, or a name under presets/ (matched case-insensitively); a near miss gets "did you mean"."""
    path = Path(name_or_path)
    if _is_file(path):
        return path
    text = str(name_or_path)
    for candidate in (PRESET_DIR / f"{text}.toml", PRESET_DIR / text):
        if _is_file(candidate):
            return candidate
    names = preset_names()
    stem = text[:-5] if text.lower().endswith(".toml") else text
    folded = {n.lower(): n for n in names}
    if stem.lower() in folded:
        return PRESET_DIR / f"{folded[stem.lower()]}.toml"
    hint = did_you_mean(stem.lower(), folded, spelled=folded)
    raise ParameterError("preset", f"no preset file or name {shown(text)}{hint}; available: {', '.join(names)}")


def read_table(path: Path, kind: str = "preset") -> dict:
    """The table of one TOML file of `kind` (a preset, a lesson): at most MAX_PRESET_BYTES, each refusal one
    line naming the file."""
    try:
        with path.open("rb") as file:
            raw = file.read(MAX_PRESET_BYTES + 1)
    except OSError as exc:
        raise ParameterError(kind, f"{path}: cannot be read ({exc.strerror or exc})") from None
    if len(raw) > MAX_PRESET_BYTES:
        raise ParameterError(kind, f"{path} is larger than {MAX_PRESET_BYTES:,} bytes, the most a {kind} may be")
    try:
        return tomllib.loads(raw.decode())
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(kind, f"{path} is not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise ParameterError(kind, f"{path} is not a text file") from None
    except RecursionError:  # arrays or inline tables nested thousands deep
        name, value = _longest_value(raw.decode(), "[{")
        if name is None:
            raise ParameterError(kind, f"{path}: values nested too deeply") from None
        raise nested_too_deeply(name, value).where(f"in {path}") from None
    except ValueError:  # Python reads at most 4300 digits of a whole number from text
        name, _ = _longest_value(raw.decode(), "+-0123456789")
        if name is None:
            raise ParameterError(kind, f"{path}: a whole number longer than Python reads") from None
        raise unreadable_number(name).where(f"in {path}") from None


def _longest_value(text: str, starts: str) -> tuple[str | None, str]:
    """The field (and its value) with the longest value starting with one of `starts` on its line:
    the one that a parser gave up on, or (None, "") when that was no field's."""
    found = max(
        (m for m in _ASSIGNMENT.finditer(text) if m.group(2)[:1] in starts), key=lambda m: len(m.group(2)), default=None
    )
    return (found.group(1), found.group(2)) if found and found.group(1) in FIELDS else (None, "")


def _parent_path(parent, path: Path) -> Path:
    """The preset that `path` extends: relative to its folder first, then by name."""
    if not isinstance(parent, str):
        raise ParameterError("extends", f"expected the name or path of a preset, got {shown(parent)} (in {path})")
    try:
        return resolve_preset_path(parent if Path(parent).is_absolute() else path.parent / parent)
    except ParameterError:
        return resolve_preset_path(parent)


def _with_table_path(data: dict, path: Path) -> dict:
    """The preset's fields with an `atmosphere_table` path relative to its folder made absolute (a shipped name,
    or a path that is not beside the preset, is kept as written)."""
    table = data.get("atmosphere_table")
    if isinstance(table, str) and table and not Path(table).is_absolute() and _is_file(path.parent / table):
        return {**data, "atmosphere_table": str((path.parent / table).resolve())}
    return data


def _preset_data(first: Path) -> dict:
    """The fields of a preset file, those of the presets it `extends` under its own: the chain is read
    to its root (at most MAX_EXTENDS_DEPTH files, none twice), then merged from the root down."""
    chain: list[tuple[Path, dict, str | None]] = []  # (file, its own fields, the parent it names)
    seen: set[Path] = set()
    path: Path | None = first
    while path is not None:
        if path.resolve() in seen:
            loop = " -> ".join(p.name for p, _, _ in chain)
            raise ParameterError("extends", f"{chain[0][0]} extends itself ({loop} -> {path.name})")
        if len(chain) == MAX_EXTENDS_DEPTH:
            raise ParameterError(
                "extends",
                f"{chain[0][0]} extends a chain of more than {MAX_EXTENDS_DEPTH} presets (allowed: at most "
                f"{MAX_EXTENDS_DEPTH}, the file itself included)",
            )
        seen.add(path.resolve())
        data = _with_table_path(read_table(path), path)
        parent = data.pop("extends", None)
        chain.append((path, data, parent))
        path = None if parent is None else _parent_path(parent, path)
    merged = chain[-1][1]
    for path, data, parent in reversed(chain[:-1]):
        inherited = {k: v for k, v in merged.items() if k not in ("name", "description")}  # the file's own
        merged = {"name": path.stem, "description": f"{parent} with changes", **inherited, **data}
    return merged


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
        raise exc.where(f"in {path}") from None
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
