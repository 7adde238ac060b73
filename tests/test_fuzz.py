"""Hostile input: random parameter sets through the public API are rejected, flown, or stopped by a budget.

Every field is drawn in and out of its allowed range (and as non-numbers). Anything but a
`TetherVizError` fails the test, and so does a run that outlasts its budget.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from tetherviz import Budget, ParameterError, SimulationError, TetherVizError, load_preset, simulate
from tetherviz.core.environment import bodies, get_body, materials
from tetherviz.core.params import FIELDS, SPRING_STATES, from_dict

CASES = 400
SEED = 20261215
BUDGET = Budget(wall_s=0.25, steps=300_000, judge_after_s=0.1)  # tight: a few of the heaviest draws are stopped
SLACK_S = 3.0  # the final recovery and summary come after the last budget check
PUBLISHED = ("mars-matched", "mars-unmatched", "jupiter-matched", "jupiter-unmatched")
CHOICES = {
    "planet": (*bodies(), "Pluto"),
    "material": (*materials(), "unobtainium"),
    "spring": (*SPRING_STATES, "floppy"),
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
