"""Guided lessons: a sequence of steps, each a preset opened at a moment, what to watch, a question for the class,
and the claims a flight of the preset must show (checked as the teaching presets' claims are).

A lesson is one TOML file (`tetherviz/lessons/NAME.toml`, or a teacher's own path), untrusted input like a preset:
read with the presets' guards (size, nesting, numbers Python cannot read), every refusal one line naming the step
and the field. A step may name only a shipped preset.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from ..core.errors import ParameterError, did_you_mean, shown
from ..core.params import MAX_TEXT_CHARS
from ..core.presets import preset_names, read_table
from ..core.result import OUTCOMES, ManeuverResult
from ._measures import peak_tension_after_closest_approach_s
from .teaching import WATCHED, WATCHED_BENDING, Claim, OutcomeClaim, watch_numbers

LESSON_DIR = Path(__file__).resolve().parent.parent / "lessons"  # package data
MAX_STEPS = 20  # a lesson is one class period; a longer one is a mistake
MAX_CHECKS = 10  # claims per step
MAX_TITLE_CHARS = 120  # a title fits on one line of the Lesson screen
MOMENTS = ("start", "closest approach", "peak tension")  # named times a step may open on
LESSON_KEYS = ("title", "description", "steps")
STEP_KEYS = ("title", "preset", "opens_at", "watch", "ask", "checks")
CHECK_KEYS = ("outcome", "quantity", "low", "high")


@dataclass(frozen=True)
class LessonStep:
    """One step: the preset it opens, when, what the class watches and is asked, and what the flight shows."""

    title: str
    preset: str
    opens_at: str | float  # one of MOMENTS, or seconds from the start of the flight
    watch: str
    ask: str
    claims: tuple[Claim | OutcomeClaim, ...]

    def opening_time_s(self, result: ManeuverResult) -> float:
        """The time of the flight this step opens on, within the flight."""
        closest = result.summary.time_of_closest_approach_s
        times = {"start": 0.0, "closest approach": closest}
        if self.opens_at == "peak tension":
            times["peak tension"] = closest + peak_tension_after_closest_approach_s(result)
        time_s = times[self.opens_at] if isinstance(self.opens_at, str) else self.opens_at
        return min(max(float(time_s), 0.0), float(result.history.time_s[-1]))

    def check(self, result: ManeuverResult) -> dict[str, tuple[object, bool]]:
        """Every claim's words -> (its measured value, whether it holds) for a flight of this step's preset."""
        numbers = watch_numbers(result)
        return {claim.words: (claim.measured(numbers), claim.holds(numbers)) for claim in self.claims}


@dataclass(frozen=True)
class Lesson:
    name: str  # the file's stem
    title: str
    description: str
    steps: tuple[LessonStep, ...]


def lesson_names() -> list[str]:
    return sorted(p.stem for p in LESSON_DIR.glob("*.toml"))


def resolve_lesson_path(name_or_path: str | os.PathLike) -> Path:
    """A path, or the name of a shipped lesson; a near miss gets "did you mean"."""
    path = Path(name_or_path)
    try:
        if path.suffix == ".toml" and path.is_file():
            return path
    except (OSError, ValueError):  # a name no file can have
        pass
    names = lesson_names()
    if str(name_or_path) in names:
        return LESSON_DIR / f"{name_or_path}.toml"
    hint = did_you_mean(str(name_or_path), names)
    raise ParameterError(
        "lesson", f"no lesson file or name {shown(str(name_or_path))}{hint}; shipped lessons: {', '.join(names)}"
    )


def load_lesson(name_or_path: str | os.PathLike) -> Lesson:
    """A validated lesson; every refusal is one `ParameterError` naming the file, the step and the field."""
    path = resolve_lesson_path(name_or_path)
    data = read_table(path, kind="lesson")
    try:
        _known_keys(data, LESSON_KEYS, "")
        steps = _table_list(data.get("steps"), "steps", MAX_STEPS, "steps")
        return Lesson(
            name=path.stem,
            title=_text(data, "title", "", MAX_TITLE_CHARS),
            description=_text(data, "description", "", MAX_TEXT_CHARS, required=False),
            steps=tuple(_step(step, f"step {number}: ") for number, step in enumerate(steps, 1)),
        )
    except ParameterError as exc:
        raise exc.where(f"in {path}") from None


def _step(data: dict, where: str) -> LessonStep:
    _known_keys(data, STEP_KEYS, where)
    preset = _text(data, "preset", where, MAX_TITLE_CHARS)
    if preset not in preset_names():
        hint = did_you_mean(preset, preset_names())
        raise ParameterError(
            f"{where}preset", f"{shown(preset)} is not a shipped preset{hint} (see `tetherviz presets`)"
        )
    checks = _table_list(data.get("checks"), "checks", MAX_CHECKS, f"{where}checks")
    return LessonStep(
        title=_text(data, "title", where, MAX_TITLE_CHARS),
        preset=preset,
        opens_at=_moment(data.get("opens_at"), f"{where}opens_at"),
        watch=_text(data, "watch", where, MAX_TEXT_CHARS),
        ask=_text(data, "ask", where, MAX_TEXT_CHARS),
        claims=tuple(_claim(check, f"{where}check {number}: ") for number, check in enumerate(checks, 1)),
    )


def _claim(data: dict, where: str) -> Claim | OutcomeClaim:
    """A check: `outcome = "captured"`, or a `quantity` with its bounds `low` and/or `high`."""
    _known_keys(data, CHECK_KEYS, where)
    if "outcome" in data:
        outcome = data["outcome"]
        if set(data) != {"outcome"} or outcome not in OUTCOMES:
            raise ParameterError(f"{where}outcome", f"{shown(outcome)} alone; allowed: one of {', '.join(OUTCOMES)}")
        return OutcomeClaim(f"outcome: {outcome}", outcome)
    quantity = data.get("quantity")
    allowed = WATCHED[1:] + WATCHED_BENDING
    if quantity not in allowed:
        hint = did_you_mean(str(quantity), allowed) if isinstance(quantity, str) else ""
        raise ParameterError(
            f"{where}quantity", f"{shown(quantity)}{hint}; allowed: an outcome, or one of {', '.join(allowed)}"
        )
    low, high = (_bound(data, key, where) for key in ("low", "high"))
    if low is None and high is None or (low is not None and high is not None and low > high):
        raise ParameterError(f"{where}low", f"{quantity}: give low, high or both, with low <= high")
    if low is not None and high is not None:
        return Claim(f"{quantity} from {{low:g}} to {{high:g}}", quantity, low, high)
    if low is not None:
        return Claim(f"{quantity} at least {{low:g}}", quantity, low=low)
    return Claim(f"{quantity} at most {{high:g}}", quantity, high=math.inf if high is None else high)


def _bound(data: dict, key: str, where: str) -> float | None:
    value = data.get(key)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(f"{where}{key}", f"{shown(value)}; allowed: a finite number")
    return float(value)


def _moment(value, field: str) -> str | float:
    if value in MOMENTS:
        return value
    if isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) and value >= 0:
        return float(value)
    raise ParameterError(field, f"{shown(value)}; allowed: {', '.join(map(repr, MOMENTS))}, or seconds >= 0")


def _text(data: dict, key: str, where: str, longest: int, required: bool = True) -> str:
    value = data.get(key)
    if value is None and not required:
        return ""
    if not isinstance(value, str) or not value.strip():
        raise ParameterError(f"{where}{key}", f"{'missing' if value is None else shown(value)}; allowed: some text")
    if len(value) > longest:
        raise ParameterError(f"{where}{key}", f"{len(value)} characters of text; at most {longest} are allowed")
    return value.strip()


def _table_list(value, key: str, longest: int, field: str) -> list[dict]:
    """An array of tables (`[[steps]]`, `checks = [{...}]`), 1 to `longest` of them."""
    if not isinstance(value, list) or not value or not all(isinstance(item, dict) for item in value):
        raise ParameterError(field, f"{'missing' if value is None else shown(value)}; allowed: 1 to {longest} tables")
    if len(value) > longest:
        raise ParameterError(field, f"{len(value)} {key}; at most {longest} are allowed")
    return value


def _known_keys(data: dict, known: tuple[str, ...], where: str) -> None:
    for key in data:
        if key not in known:
            raise ParameterError(
                f"{where}{shown(key)}", f"unknown key{did_you_mean(str(key), known)}; allowed: {', '.join(known)}"
            )
