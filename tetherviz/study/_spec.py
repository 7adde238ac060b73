"""What a study flies: a base maneuver and, for each case index, the inputs that depart from it.

Three kinds of study: a full-factorial grid of varied keys (sweep), random draws from
dispersions (Monte Carlo) and an explicit list of points (the corridor's scan and bisection).
A case's inputs depend only on the spec and its index, so any worker can make them itself and
the table is the same for any number of workers or chunk size.
"""

from __future__ import annotations

import itertools
import json
import math
import reprlib
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from statistics import NormalDist

import numpy as np

from ..core.errors import ParameterError
from ..core.params import FIELDS, Maneuver, from_dict, wrap_deg
from ..core.presets import PRESET_DIR, to_toml

DISTRIBUTIONS = ("normal", "uniform", "lognormal", "profile")
# The one field a "profile" disperses: a random ln rho profile per case (core.atmosphere), of a stated amplitude
# and correlation length, drawn by its seed field from the case's own stream (PROFILE_STREAM), so that adding
# it changes no other field's draws.
PROFILE_FIELD = "density_perturbation"
PROFILE_LENGTH_KEY = "correlation_length_m"
PROFILE_LENGTH_FIELD, PROFILE_SEED_FIELD = "density_perturbation_length_m", "density_perturbation_seed"
PROFILE_STREAM = 1
DEFAULT_DISPERSIONS = PRESET_DIR / "dispersions" / "default.toml"
# Per distribution: the TOML keys of its width, and whether each is relative to the base value.
_WIDTH_KEYS = {
    "normal": {"sigma": False, "relative_sigma": True},
    "uniform": {"half_width": False, "relative_half_width": True},
    "lognormal": {"sigma_log": True},
    "profile": {"amplitude": False},
}
# The widest width that is still a distribution of sensible draws: a lognormal's one sigma multiplies by e^3 = 20,
# a relative width moves by the whole base value, an absolute one spans the field's allowed range.
MAX_SIGMA_LOG = 3.0
MAX_RELATIVE_WIDTH = 1.0


def numeric_fields() -> tuple[str, ...]:
    """The maneuver fields a study may vary: every number (not text, not true/false)."""
    return tuple(name for name, f in FIELDS.items() if f.type in ("float", float, "int", int))


def _check_numeric_field(name: str, floats_only: bool = False) -> None:
    """A field a sweep may vary (any number), or a dispersion draw (`floats_only`: a float, not a profile's own)."""
    allowed = [n for n in numeric_fields() if not floats_only or FIELDS[n].type in ("float", float)]
    if floats_only:
        allowed = [n for n in allowed if n not in (PROFILE_FIELD, PROFILE_LENGTH_FIELD)]
    if name not in allowed:
        what = "unknown parameter" if name not in FIELDS else "not a number that can be varied"
        raise ParameterError(name, f"{what}; allowed: {', '.join(allowed)}")


@dataclass(frozen=True)
class Axis:
    """One varied key of a grid: `count` values evenly spaced from `start` to `stop`."""

    key: str
    start: float
    stop: float
    count: int

    def values(self) -> list:
        values = np.linspace(self.start, self.stop, self.count).tolist()
        return [round(v) for v in values] if FIELDS[self.key].type in ("int", int) else values

    def check(self, base: Maneuver) -> None:
        """Raise ParameterError when the key is unknown or an end of the range is not allowed."""
        _check_numeric_field(self.key)
        if self.count < 1:
            raise ParameterError(self.key, f"COUNT must be at least 1, got {self.count}")
        for value in (self.values()[0], self.values()[-1]):
            base.replace(**{self.key: value})

    def to_dict(self) -> dict:
        return {"key": self.key, "start": self.start, "stop": self.stop, "count": self.count}


def parse_axis(text: str) -> Axis:
    """`KEY=START:STOP:COUNT` (as given to --vary)."""
    key, sep, rest = text.partition("=")
    key = key.strip()
    parts = rest.split(":")
    usage = f"expected KEY=START:STOP:COUNT (e.g. spin_rate_rad_s=0.016:0.019:4), got {text!r}"
    if not sep or not key or len(parts) != 3:
        raise ParameterError(key or "--vary", usage)
    _check_numeric_field(key)
    try:
        start, stop = float(parts[0]), float(parts[1])
        count = int(parts[2])
    except ValueError:
        raise ParameterError(key, usage) from None
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise ParameterError(key, usage)
    if count < 1:
        raise ParameterError(key, f"COUNT must be at least 1, got {count}")
    return Axis(key, start, stop, count)


@dataclass(frozen=True)
class Dispersion:
    """How one field is drawn around its base value.

    normal:    base + width z     (relative: base (1 + width z)),  z ~ N(0, 1)
    uniform:   base + width u     (relative: base (1 + width u)),  u ~ U(-1, 1)
    lognormal: base exp(width z): the median is the base value; one sigma multiplies or divides by exp(width)
    profile:   (density_perturbation only) a random ln rho profile of amplitude `width` and correlation
               length `length_m` per case, by a seed of its own (`profile_inputs`); amplitude 0 is none
    """

    field: str
    distribution: str
    width: float
    relative: bool
    length_m: float = 0.0  # a profile's correlation length

    @property
    def scalar(self) -> bool:
        """Whether a draw is one value of the field (not a profile)."""
        return self.distribution != "profile"

    def profile_inputs(self, seed: int, index: int) -> dict:
        """What a profile sets in case `index` of a study seeded `seed`: nothing when its amplitude is 0."""
        if self.width == 0.0:
            return {}
        stream = np.random.SeedSequence(seed, spawn_key=(index, PROFILE_STREAM))
        profile_seed = int(stream.generate_state(1)[0]) % (FIELDS[PROFILE_SEED_FIELD].metadata["hi"] + 1)
        return {self.field: self.width, PROFILE_LENGTH_FIELD: self.length_m, PROFILE_SEED_FIELD: profile_seed}

    def draw(self, base_value: float, rng: np.random.Generator) -> float:
        unit = rng.uniform(-1.0, 1.0) if self.distribution == "uniform" else rng.standard_normal()
        return self.at(base_value, unit)

    def quantile(self, base_value: float, probability: float) -> float:
        """The value below which `probability` of the draws fall (the inverse CDF: a uniform [0, 1] sample
        mapped through it has the distribution of `draw`)."""
        unit = 2.0 * probability - 1.0 if self.distribution == "uniform" else NormalDist().inv_cdf(probability)
        return self.at(base_value, unit)

    def at(self, base_value: float, unit: float) -> float:
        """The value at `unit`: z ~ N(0, 1) for normal and lognormal, u ~ U(-1, 1) for uniform."""
        if self.distribution == "lognormal":
            return float(base_value * math.exp(self.width * unit))
        value = float(base_value * (1.0 + self.width * unit) if self.relative else base_value + self.width * unit)
        return wrap_deg(value) if _is_angle(self.field) else value  # 180.3 deg is -179.7 deg, not a bad draw

    def to_dict(self) -> dict:
        width_key = next(k for k, rel in _WIDTH_KEYS[self.distribution].items() if rel == self.relative)
        extra = {} if self.scalar else {PROFILE_LENGTH_KEY: self.length_m}
        return {"field": self.field, "distribution": self.distribution, width_key: self.width, **extra}


def _is_angle(name: str) -> bool:
    """A field that is an angle in (-180, 180] deg (alpha0), whose draws wrap around."""
    meta = FIELDS[name].metadata
    return bool(meta) and meta["unit"] == "deg" and meta["lo"] == -180 and meta["hi"] == 180


def parse_dispersion(name: str, entry) -> Dispersion:
    """One `[field]` table of a dispersion file, checked: every mistake names the field and what is allowed."""
    if name == PROFILE_FIELD and isinstance(entry, dict) and entry.get("distribution") == "profile":
        return _parse_profile(name, entry)
    _check_numeric_field(name, floats_only=True)
    if not isinstance(entry, dict):
        raise ParameterError(name, f'expected a table such as [{name}] distribution = "normal", sigma = 0.1')
    kind = entry.get("distribution")
    if kind not in DISTRIBUTIONS:
        raise ParameterError(f"{name}.distribution", f"{reprlib.repr(kind)} is not one of {', '.join(DISTRIBUTIONS)}")
    if kind == "profile":
        raise ParameterError(f"{name}.distribution", f'"profile" disperses only {PROFILE_FIELD}')
    width_keys = _WIDTH_KEYS[kind]
    unknown = [k for k in entry if k != "distribution" and k not in width_keys]
    given = [k for k in entry if k in width_keys]
    allowed = " or ".join(width_keys)
    if unknown:
        raise ParameterError(f"{name}.{unknown[0]}", f"not a parameter of a {kind} distribution; allowed: {allowed}")
    if len(given) != 1:
        raise ParameterError(name, f"a {kind} distribution needs exactly one of {allowed}")
    width_key = given[0]
    return Dispersion(name, kind, _checked_width(name, kind, width_key, entry[width_key]), width_keys[width_key])


def _parse_profile(name: str, entry: dict) -> Dispersion:
    """A `[density_perturbation]` table: distribution = "profile", amplitude and correlation_length_m."""
    keys = ("amplitude", PROFILE_LENGTH_KEY)
    unknown = [k for k in entry if k != "distribution" and k not in keys]
    if unknown:
        raise ParameterError(f"{name}.{unknown[0]}", f"not a parameter of a profile; allowed: {', '.join(keys)}")
    missing = [k for k in keys if k not in entry]
    if missing:
        raise ParameterError(f"{name}.{missing[0]}", f"a profile needs both {' and '.join(keys)}")
    amplitude = _checked_width(name, "profile", "amplitude", entry["amplitude"])
    length = entry[PROFILE_LENGTH_KEY]
    meta = FIELDS[PROFILE_LENGTH_FIELD].metadata
    if isinstance(length, bool) or not isinstance(length, (int, float)) or not meta["lo"] <= length <= meta["hi"]:
        raise ParameterError(
            f"{name}.{PROFILE_LENGTH_KEY}",
            f"{reprlib.repr(length)} is outside the allowed range [{meta['lo']:g}, {meta['hi']:g}] m",
        )
    return Dispersion(name, "profile", amplitude, False, float(length))


def _widest(name: str, kind: str, width_key: str) -> float:
    if kind == "lognormal":
        return MAX_SIGMA_LOG
    if _WIDTH_KEYS[kind][width_key]:
        return MAX_RELATIVE_WIDTH
    meta = FIELDS[name].metadata
    return float(meta["hi"] - meta["lo"]) if meta else math.inf


def _checked_width(name: str, kind: str, width_key: str, width) -> float:
    """The width as a float, or ParameterError naming the field and the allowed range."""
    widest = _widest(name, kind, width_key)
    allowed = f"expected a number from 0 to {widest:g}" if math.isfinite(widest) else "expected a finite number >= 0"
    shown = reprlib.repr(width)  # a 400-digit integer or a long text, shortened
    if isinstance(width, bool) or not isinstance(width, (int, float)):
        raise ParameterError(f"{name}.{width_key}", f"{allowed}, got {shown}")
    try:
        value = float(width)
    except OverflowError:  # an integer too large for a float
        value = math.inf
    if not (math.isfinite(value) and 0 <= value <= widest):
        raise ParameterError(f"{name}.{width_key}", f"{shown} is outside the allowed range: {allowed}")
    return value


def load_dispersions(path: str | Path | None = None) -> tuple[Dispersion, ...]:
    """Read a dispersion file (TOML, one `[field]` table each); None reads the shipped default."""
    path = Path(path) if path is not None else DEFAULT_DISPERSIONS
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ParameterError("dispersions", f"no such file {str(path)!r}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError("dispersions", f"{path} is not valid TOML: {exc}") from None
    except RecursionError:  # arrays or tables nested thousands deep
        raise ParameterError("dispersions", f"{path} nests too deeply; expected [field] tables of numbers") from None
    if not data:
        raise ParameterError("dispersions", f"{path} defines no dispersion; expected [field] tables")
    return tuple(parse_dispersion(name, entry) for name, entry in data.items())


@dataclass(frozen=True)
class StudySpec:
    """A base maneuver and how each case departs from it. Make one with `grid`, `random` or `points`."""

    base: Maneuver
    kind: str  # "sweep", "montecarlo" or "points"
    axes: tuple[Axis, ...] = ()
    dispersions: tuple[Dispersion, ...] = ()
    count: int = 0  # Monte Carlo cases
    seed: int = 0
    points: tuple[tuple[tuple[str, float], ...], ...] = ()
    trim: bool = False  # each case trimmed (alpha0 so that e_f = e_t) before it is reported
    size: bool = False  # each case sized (F_max = sigma_u A / safety_factor) before it is reported
    input_keys: tuple[str, ...] = field(default=(), compare=False)

    def __post_init__(self):
        if self.kind == "sweep":
            keys = tuple(a.key for a in self.axes)
        elif self.kind == "montecarlo":
            keys = tuple(d.field for d in self.dispersions if d.scalar)
            keys += tuple(k for d in self.dispersions if not d.scalar for k in d.profile_inputs(self.seed, 0))
        else:
            keys = tuple(dict.fromkeys(k for point in self.points for k, _ in point))
        object.__setattr__(self, "input_keys", keys)

    @classmethod
    def grid(cls, base: Maneuver, axes, trim: bool = False, size: bool = False) -> StudySpec:
        """Every combination of the axes' values (the first axis varies slowest)."""
        axes = tuple(axes)
        if not axes:
            raise ParameterError("--vary", "a sweep needs at least one KEY=START:STOP:COUNT")
        if len({a.key for a in axes}) != len(axes):
            raise ParameterError("--vary", "each key may be varied once")
        for axis in axes:
            axis.check(base)
        return cls(base, "sweep", axes=axes, trim=trim, size=size)

    @classmethod
    def random(cls, base: Maneuver, dispersions, count: int, seed: int) -> StudySpec:
        """`count` cases, each drawn from its own stream seeded by (seed, case index)."""
        dispersions = tuple(sorted(dispersions, key=lambda d: d.field))  # draw order fixed by name, not file order
        if len({d.field for d in dispersions}) != len(dispersions):
            raise ParameterError("dispersions", "each field may be dispersed once")
        if count < 1:
            raise ParameterError("cases", f"expected at least 1 case, got {count}")
        if not isinstance(seed, int) or seed < 0:
            raise ParameterError("seed", f"expected a whole number >= 0, got {seed!r}")
        return cls(base, "montecarlo", dispersions=dispersions, count=int(count), seed=seed)

    @classmethod
    def explicit(cls, base: Maneuver, points) -> StudySpec:
        """One case per mapping of field -> value."""
        return cls(base, "points", points=tuple(tuple(sorted(p.items())) for p in points))

    @property
    def cases(self) -> int:
        if self.kind == "sweep":
            return math.prod(a.count for a in self.axes)
        return self.count if self.kind == "montecarlo" else len(self.points)

    def case_inputs(self, index: int) -> dict:
        """The varied inputs of case `index` (what it changes in the base maneuver)."""
        if self.kind == "sweep":
            counts = [a.count for a in self.axes]
            positions = np.unravel_index(index, counts)
            return {a.key: a.values()[int(i)] for a, i in zip(self.axes, positions, strict=True)}
        if self.kind == "montecarlo":
            rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(index,)))  # = spawn()[index]
            inputs = {d.field: d.draw(getattr(self.base, d.field), rng) for d in self.dispersions if d.scalar}
            for profile in (d for d in self.dispersions if not d.scalar):
                inputs.update(profile.profile_inputs(self.seed, index))
            return inputs
        return dict(self.points[index])

    def all_inputs(self) -> list[dict]:
        if self.kind == "sweep":
            keys = [a.key for a in self.axes]
            grid = itertools.product(*(a.values() for a in self.axes))
            return [dict(zip(keys, combo, strict=True)) for combo in grid]
        return [self.case_inputs(i) for i in range(self.cases)]

    def to_dict(self) -> dict:
        """Everything but the base maneuver (written beside it as TOML)."""
        return {
            "kind": self.kind,
            "cases": self.cases,
            "seed": self.seed,
            "trim": self.trim,
            "size": self.size,
            "axes": [a.to_dict() for a in self.axes],
            "dispersions": [d.to_dict() for d in self.dispersions],
            "points": [dict(p) for p in self.points],
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict())

    @classmethod
    def from_saved(cls, base_toml: str, spec_json: str) -> StudySpec:
        """The spec as written into a study file's metadata."""
        base = from_dict(tomllib.loads(base_toml))
        data = json.loads(spec_json)
        return cls(
            base,
            data["kind"],
            axes=tuple(Axis(**a) for a in data["axes"]),
            dispersions=tuple(parse_dispersion(d.pop("field"), d) for d in data["dispersions"]),
            count=data["cases"] if data["kind"] == "montecarlo" else 0,
            seed=data["seed"],
            points=tuple(tuple(sorted(p.items())) for p in data["points"]),
            trim=data["trim"],
            size=data["size"],
        )

    def base_toml(self) -> str:
        return to_toml(self.base)
