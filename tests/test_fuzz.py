"""Hostile input: random parameter sets through the public API are rejected, flown, or stopped by a budget;
hostile TOML in preset files and --set values is refused in one line, at once.

Every field is drawn in and out of its allowed range (and as non-numbers). Anything but a
`TetherVizError` fails the test, and so does a run that outlasts its budget. The TOML is nested
thousands deep, has whole numbers of hundreds or thousands of digits, long or looping `extends`
chains, huge strings and keys, and values of the wrong type: anything but a `ParameterError` of one
line, raised within REFUSAL_S, fails.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from tetherviz import Budget, ParameterError, SimulationError, TetherVizError, load_preset, simulate
from tetherviz.core.environment import bodies, get_body, materials
from tetherviz.core.params import ATMOSPHERE_ROTATIONS, FIELDS, SPRING_STATES, apply_overrides, from_dict
from tetherviz.core.presets import MAX_EXTENDS_DEPTH

CASES = 400
SEED = 20261215
BUDGET = Budget(wall_s=0.25, steps=300_000, judge_after_s=0.1)  # tight: a few of the heaviest draws are stopped
SLACK_S = 3.0  # the final recovery and summary come after the last budget check
PUBLISHED = ("mars-matched", "mars-unmatched", "jupiter-matched", "jupiter-unmatched")
CHOICES = {
    "planet": (*bodies(), "Pluto"),
    "material": (*materials(), "unobtainium"),
    "spring": (*SPRING_STATES, "floppy"),
    "atmosphere_rotation": (*ATMOSPHERE_ROTATIONS, "sideways"),
}


def hostile_value(rng: np.random.Generator, name: str, base: dict):
    """A value for one field: mostly plausible, sometimes outside its range or of the wrong kind."""
    field = FIELDS[name]
    if name in CHOICES:
        return str(rng.choice(CHOICES[name]))
    if field.type in ("bool", bool):
        return bool(rng.integers(2)) if rng.random() < 0.9 else "yes"
    if name == "periapsis_radius_m":
        planet = base["planet"] if base["planet"] in bodies() else "Mars"
        return float(get_body(planet).radius_m * rng.uniform(0.95, 1.2))
    meta = field.metadata
    if not meta:
        return base[name]
    lo, hi = meta["lo"], meta["hi"]
    roll = rng.random()
    if roll < 0.06:
        return [math.nan, math.inf, -math.inf, "7", None][rng.integers(5)]
    if roll < 0.2:
        return lo - abs(rng.normal(0, 1 + abs(lo))) if rng.random() < 0.5 else hi * (1 + rng.random()) + 1
    if field.type in ("int", int):
        return int(rng.integers(lo, hi + 1))
    if lo > 0 and hi / lo > 100:  # spans decades: draw the exponent
        return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
    return float(rng.uniform(lo, hi))


def hostile_case(rng: np.random.Generator) -> dict:
    base = load_preset(str(rng.choice(PUBLISHED))).to_dict()
    changed = dict(base)
    for name in FIELDS:
        if name not in ("name", "description") and rng.random() < 0.15:
            changed[name] = hostile_value(rng, name, changed)
    return changed


@pytest.mark.slow
def test_hostile_parameter_sets_are_rejected_flown_or_stopped():
    simulate(load_preset("mars-matched"))  # loads (or compiles) the kernels outside any case's time
    rng = np.random.default_rng(SEED)
    counts = {"rejected": 0, "flown": 0, "stopped": 0}
    for case in range(CASES):
        data = hostile_case(rng)
        try:
            maneuver = from_dict(data)
        except ParameterError as error:
            assert error.field in FIELDS, f"case {case}: {error}"
            counts["rejected"] += 1
            continue
        started = time.perf_counter()
        try:
            result = simulate(maneuver, budget=BUDGET)
        except ParameterError as error:  # a combination of fields found impossible before the run
            assert error.field in FIELDS, f"case {case}: {error}"
            counts["rejected"] += 1
        except SimulationError as error:
            assert "fastest motions" in str(error) or "integration failed" in str(error), f"case {case}: {error}"
            counts["stopped"] += 1
        except TetherVizError as error:
            pytest.fail(f"case {case}: {type(error).__name__} from simulate: {error}")
        else:
            counts["flown"] += 1
            assert result.summary.outcome in ("surface impact", "break", "compression", "captured", "escape")
        seconds = time.perf_counter() - started
        assert seconds < BUDGET.wall_s + SLACK_S, f"case {case} ran {seconds:.1f} s: {maneuver}"
    print(counts)
    assert min(counts.values()) > 0, counts  # the draw exercises all three paths


DISPERSION_FILES = 300
DISPERSED = ("density_factor", "alpha0_deg", "periapsis_radius_m", "probe_area_m2", "rods", "planet", "spin")
WIDTH_KEYS = ("sigma", "relative_sigma", "half_width", "relative_half_width", "sigma_log", "mu")
FITTING_KEY = {"normal": "sigma", "uniform": "relative_half_width", "lognormal": "sigma_log"}
HOSTILE_WIDTHS = ("0.1", "0.02", "-1", "300", "1e308", "nan", "inf", "9" * 400, '"wide"', "[[[1]]]", "{a = 1}", "true")


def hostile_dispersion_file(rng: np.random.Generator) -> str:
    """A dispersion file: mostly plausible tables, sometimes absurd widths, wrong keys, or nesting."""
    roll = rng.random()
    if roll < 0.05:
        return "x = " + "[" * 5000 + "]" * 5000
    if roll < 0.1:
        return rng.bytes(40).decode("latin-1")
    tables = []
    for name in rng.choice(DISPERSED, size=rng.integers(0, 4), replace=False):
        kind = str(rng.choice(("normal", "uniform", "lognormal", "gauss")))
        lines = [f"[{name}]", f'distribution = "{kind}"']
        keys = [FITTING_KEY.get(kind, "mu")] if rng.random() < 0.6 else rng.choice(WIDTH_KEYS, size=rng.integers(3))
        for key in keys:
            lines.append(f"{key} = {rng.choice(HOSTILE_WIDTHS) if rng.random() < 0.4 else rng.uniform(0, 0.5)}")
        tables.append("\n".join(lines))
    return "\n\n".join(tables) + "\n"


def test_hostile_dispersion_files_are_one_line_or_error_rows(tmp_path):
    from tetherviz.study import StudySpec, load_dispersions, run_study

    base = load_preset("mars-matched").replace(output_step_s=10.0)
    rng = np.random.default_rng(SEED)
    path = tmp_path / "d.toml"
    counts = {"refused": 0, "flown": 0}
    for case in range(DISPERSION_FILES):
        path.write_text(hostile_dispersion_file(rng), encoding="latin-1")
        try:
            dispersions = load_dispersions(path)
        except ParameterError as error:
            # one line; an unknown field's line lists every field that may be dispersed (about 30 names)
            assert "\n" not in str(error) and len(str(error)) < 800, f"file {case}: {error!r}"
            counts["refused"] += 1
            continue
        if counts["flown"] < 20:  # flying a few is enough: each case is a row, flown or with its error
            table = run_study(StudySpec.random(base, dispersions, 3, seed=case), workers=0)
            assert table.complete and len(table) == 3, f"file {case}"
            counts["flown"] += 1
    print(counts)
    assert min(counts.values()) > 0, counts


TOML_CASES = 120
REFUSAL_S = 5.0  # a hang, not a speed: a refusal takes ~2 ms, the old code took 47 s (on a 2-core machine under load: 0.5 s seen)
LONGEST_MESSAGE = 2000  # characters: one line a person reads, not the input echoed back
NUMBER_FIELDS = [name for name, f in FIELDS.items() if f.type in ("float", float, "int", int)]


def hostile_toml_value(rng: np.random.Generator) -> str:
    """A TOML value no field takes, or none in range: deep, long, huge or of the wrong type."""
    kind = rng.integers(6)
    depth = int(rng.integers(500, 6000))
    if kind == 0:
        return "[" * depth + "]" * depth
    if kind == 1:
        return "{a = " * depth + "1" + "}" * depth
    if kind == 2:
        return str(rng.choice(["", "-"])) + "9" * int(rng.integers(300, 6000))
    if kind == 3:
        return "'" + "x" * int(rng.integers(5000, 200_000)) + "'"
    if kind == 4:
        return str(rng.choice(["1979-05-27T07:32:00Z", "[1, 2]", "{a = 1}", "'fast'", "inf", "nan"]))
    return "[" * depth  # unterminated: not TOML at all


def hostile_key(rng: np.random.Generator) -> str:
    roll = rng.random()
    if roll < 0.1:
        return "k" * int(rng.integers(200, 50_000))
    if roll < 0.2:
        return str(rng.choice(["spin_rate", "rod", "tether_length", "planets"]))
    return str(rng.choice(NUMBER_FIELDS + ["planet", "material", "spring", "damper"]))  # not the free text


def extends_chains(folder) -> tuple[list, list]:
    """Preset files at the end of `extends` chains longer than allowed, and in loops of 1 to 4 files."""
    (folder / "c0.toml").write_text('extends = "mars-matched"\n')
    for i in range(1, 3 * MAX_EXTENDS_DEPTH):
        (folder / f"c{i}.toml").write_text(f'extends = "c{i - 1}.toml"\n')
    too_long = [folder / f"c{i}.toml" for i in range(MAX_EXTENDS_DEPTH - 1, 3 * MAX_EXTENDS_DEPTH)]
    loops = []
    for size in range(1, 5):
        for i in range(size):
            (folder / f"loop{size}-{i}.toml").write_text(f'extends = "loop{size}-{(i + 1) % size}.toml"\nrods = 2\n')
        loops.append(folder / f"loop{size}-0.toml")
    return too_long, loops


def assert_refused_in_one_line(case: int, load, *args) -> None:
    started = time.perf_counter()
    try:
        load(*args)
    except ParameterError as error:
        message = str(error)
        assert "\n" not in message and len(message) < LONGEST_MESSAGE, f"case {case}: {message[:300]}"
        assert message.startswith(f"{error.field}: "), f"case {case}: {message[:300]}"
    else:
        pytest.fail(f"case {case}: accepted {str(args)[:300]}")
    seconds = time.perf_counter() - started
    assert seconds < REFUSAL_S, f"case {case} took {seconds:.2f} s: {str(args)[:300]}"


def test_hostile_toml_in_presets_and_overrides_is_refused_in_one_line(tmp_path):
    rng = np.random.default_rng(SEED)
    too_long, loops = extends_chains(tmp_path)
    base = load_preset("mars-matched")
    for case in range(TOML_CASES):
        target = rng.integers(4)
        if target == 0:
            assert_refused_in_one_line(case, load_preset, too_long[rng.integers(len(too_long))])
        elif target == 1:
            assert_refused_in_one_line(case, load_preset, loops[rng.integers(len(loops))])
        else:
            key, value = hostile_key(rng), hostile_toml_value(rng)
            if target == 2:
                path = tmp_path / f"hostile{case}.toml"
                path.write_text(f'extends = "mars-matched"\n{key} = {value}\n')
                assert_refused_in_one_line(case, load_preset, path)
            else:
                assert_refused_in_one_line(case, apply_overrides, base, [f"{key}={value}"])
