"""What drives failure: Sobol' first-order and total indices of success, F_max / breaking load and e_f
to each dispersed input (SALib), from a quasi-random sample of the dispersions flown on the study engine.

Each dispersed input is a uniform [0, 1] variable of the Sobol' sample, mapped through its dispersion's
inverse CDF (`Dispersion.quantile`), so the inputs have the distributions a Monte Carlo study draws from.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.errors import ParameterError
from ..core.params import Maneuver
from ._corridor import fixed_design
from ._engine import run_study
from ._montecarlo import OutcomeShare, share_of
from ._spec import Dispersion, StudySpec, load_dispersions
from ._table import StudyTable

# What the indices explain, each a column of the study table (success as 0 or 1).
OUTPUT_LABELS = {"success": "success", "max_tension_over_breaking_load": "F_max / breaking load", "e_final": "e_f"}
OUTPUTS = tuple(OUTPUT_LABELS)
DEFAULT_SAMPLES = 256  # base samples N: N (D + 2) flights for D dispersed inputs
MIN_SAMPLES = 8
BOOTSTRAP_RESAMPLES = 200  # for the 95 % confidence half-widths of the indices


def _problem(dispersions: tuple[Dispersion, ...]) -> dict:
    """SALib's problem: each input a uniform [0, 1] probability, mapped later through its dispersion."""
    return {
        "num_vars": len(dispersions),
        "names": [d.field for d in dispersions],
        "bounds": [[0.0, 1.0]] * len(dispersions),
    }


def check_samples(samples: int) -> None:
    """The Sobol' sequence is balanced only for a power of 2 base samples; ParameterError otherwise."""
    if not isinstance(samples, int) or samples < MIN_SAMPLES or samples & (samples - 1):
        raise ParameterError(
            "samples", f"expected a power of 2, at least {MIN_SAMPLES} (e.g. 64, 256), got {samples!r}"
        )


def sobol_points(base: Maneuver, dispersions: tuple[Dispersion, ...], samples: int, seed: int) -> list[dict]:
    """The inputs of every flight: SALib's Sobol' sample (A, B and each A with one column of B; no second
    order), each probability mapped through its dispersion around the base value."""
    from SALib.sample import sobol  # SALib takes a second to import: only when a sensitivity study runs

    probabilities = sobol.sample(_problem(dispersions), samples, calc_second_order=False, seed=seed)
    return [
        {d.field: d.quantile(getattr(base, d.field), float(p)) for d, p in zip(dispersions, row, strict=True)}
        for row in probabilities
    ]


@dataclass(frozen=True)
class SobolIndices:
    """One input's share of one output's variance: alone (first order) and with all its interactions
    (total), each with the half-width of its 95 % bootstrap interval."""

    first_order: float
    first_order_ci95: float
    total: float
    total_ci95: float

    def to_dict(self) -> dict:
        return {"S1": self.first_order, "S1_ci95": self.first_order_ci95, "ST": self.total, "ST_ci95": self.total_ci95}


@dataclass
class SensitivityResult:
    """The flights of a sensitivity study and the Sobol' indices of each output to each input."""

    table: StudyTable
    dispersions: tuple[Dispersion, ...]
    samples: int
    seed: int
    indices: dict[str, dict[str, SobolIndices]]  # output -> input -> indices; an output without them is absent
    missing: dict[str, str]  # output -> why it has no indices
    success: OutcomeShare

    @property
    def inputs(self) -> tuple[str, ...]:
        return tuple(d.field for d in self.dispersions)

    @property
    def complete(self) -> bool:
        return self.table.complete

    def to_dict(self) -> dict:
        return {
            "cases": len(self.table),
            "cases_requested": self.table.cases_total,
            "samples": self.samples,
            "seed": self.seed,
            "complete": self.complete,
            "stopped": self.table.stopped,
            "dispersions": [d.to_dict() for d in self.dispersions],
            "success": self.success.to_dict(),
            "indices": {
                output: {name: index.to_dict() for name, index in by_input.items()}
                for output, by_input in self.indices.items()
            },
            "missing": self.missing,
        }


def _why_missing(table: StudyTable, values: np.ndarray) -> str:
    """Why an output's indices cannot be computed, or "" when they can."""
    if not table.complete:
        return f"the study is incomplete ({len(table)} of {table.cases_total} flights): Sobol' indices need them all"
    failed = int((~np.isfinite(values)).sum())
    if failed:
        return f"{failed} flights have no value (cases that failed: see the table's error column)"
    if np.ptp(values) == 0:
        return f"every flight gives {values[0]:g}: no variance to attribute"
    return ""


def analyse(table: StudyTable, dispersions: tuple[Dispersion, ...], samples: int, seed: int) -> SensitivityResult:
    """The Sobol' indices of each output of a sensitivity study's table (rows in the sample's order)."""
    from SALib.analyze import sobol

    indices, missing = {}, {}
    for output in OUTPUTS:
        values = table.column(output).astype(float)
        why = _why_missing(table, values)
        if why:
            missing[output] = why
            continue
        with warnings.catch_warnings():  # SALib warns of its own bootstrap on small samples; the intervals say it
            warnings.simplefilter("ignore")
            found = sobol.analyze(
                _problem(dispersions),
                values,
                calc_second_order=False,
                num_resamples=BOOTSTRAP_RESAMPLES,
                conf_level=0.95,
                seed=seed,
            )
        indices[output] = {
            d.field: SobolIndices(
                float(found["S1"][i]), float(found["S1_conf"][i]), float(found["ST"][i]), float(found["ST_conf"][i])
            )
            for i, d in enumerate(dispersions)
        }
    return SensitivityResult(table, dispersions, samples, seed, indices, missing, share_of(table.successes, len(table)))


def sensitivity(
    maneuver: Maneuver,
    samples: int = DEFAULT_SAMPLES,
    seed: int = 0,
    dispersions: str | Path | tuple[Dispersion, ...] | None = None,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    chunk_size: int | None = None,
    progress=None,
    cancel=None,
    engine=None,
) -> SensitivityResult:
    """Which dispersed input drives success, F_max / breaking load and e_f: variance-based (Sobol') indices.

    The design is fixed first, as in `monte_carlo` (auto_size sizes it once, nominally). The flights are
    SALib's Sobol' sample of the dispersions: `samples` (D + 2) of them for D dispersed inputs.

    Parameters
    ----------
    maneuver : Maneuver
        The nominal design.
    samples : int
        Base samples N of the Sobol' sequence, a power of 2 >= 8.
    seed : int
        Seed of the sequence's scrambling and of the bootstrap, a whole number >= 0.
    dispersions : tuple of Dispersion, str or Path, optional
        What to disperse and how, or a TOML file of it; default presets/dispersions/default.toml.
    scheduler, workers, chunk_size, progress, cancel, engine
        As for `monte_carlo`.

    Returns
    -------
    SensitivityResult
        The table of flights, the share of successes, and per output the first-order and total index of
        each input with their 95 % bootstrap half-widths (an output without them says why, e.g. every
        flight succeeded, or the study was stopped).

    Raises
    ------
    ParameterError
        `samples` not a power of 2 >= 8, `seed` not a whole number >= 0, a field dispersed twice, or a bad
        dispersion file.
    SizingError, SimulationError
        Sizing the nominal design (auto_size) failed.
    EngineError
        The cluster cannot be started or reached, or has no workers.
    """
    check_samples(samples)
    if dispersions is None or isinstance(dispersions, (str, Path)):
        dispersions = load_dispersions(dispersions)
    dispersions = StudySpec.random(maneuver, dispersions, 1, seed).dispersions  # checked, in the order of their names
    dispersions = tuple(d for d in dispersions if d.scalar)  # a random profile is no one input with an index
    design = fixed_design(maneuver)
    spec = StudySpec.explicit(design, sobol_points(design, dispersions, samples, seed))
    table = run_study(
        spec,
        scheduler=scheduler,
        workers=workers,
        chunk_size=chunk_size,
        progress=progress,
        cancel=cancel,
        engine=engine,
    )
    return analyse(table, dispersions, samples, seed)
