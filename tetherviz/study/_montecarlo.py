"""Monte Carlo dispersions: the odds of each outcome for one design, with 95 % Wilson intervals."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.params import Maneuver
from ._corridor import fixed_design
from ._engine import run_study
from ._spec import Dispersion, StudySpec, load_dispersions
from ._table import STUDY_OUTCOMES, StudyTable

Z95 = 1.959963984540054  # two-sided 95 % quantile of the standard normal
PERCENTILES = (1, 5, 50, 95, 99)
PERCENTILE_COLUMNS = ("e_final", "apoapsis_radius_m", "max_tension_over_breaking_load", "clearance_m")


def wilson_interval(count: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a proportion count/n (the 95 % interval by default); (0, 1) when n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = count / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    # at count 0 (or n) the bound is 0 (or 1) exactly; the formula leaves rounding dust there
    return (0.0 if count == 0 else centre - half), (1.0 if count == n else centre + half)


@dataclass(frozen=True)
class OutcomeShare:
    count: int
    p: float
    ci95: tuple[float, float]

    def to_dict(self) -> dict:
        return {"count": self.count, "p": self.p, "ci95": list(self.ci95)}


@dataclass
class MonteCarloResult:
    """The table of a Monte Carlo study and what it says: outcome shares and percentiles."""

    table: StudyTable
    outcomes: dict[str, OutcomeShare]  # every outcome name (and "error"), in order of precedence
    success: OutcomeShare  # captured intact into an orbit the planet holds (core.result.is_success)
    percentiles: dict[str, dict[str, float | None]]  # column -> {"p1": ..., "p50": ..., "p99": ...}

    @property
    def cases(self) -> int:
        return len(self.table)

    @property
    def complete(self) -> bool:
        return self.table.complete

    def to_dict(self) -> dict:
        return {
            "cases": self.cases,
            "cases_requested": self.table.cases_total,
            "seed": self.table.spec.seed,
            "complete": self.complete,
            "stopped": self.table.stopped,
            "dispersions": [d.to_dict() for d in self.table.spec.dispersions],
            "outcomes": {name: share.to_dict() for name, share in self.outcomes.items()},
            "success": self.success.to_dict(),
            "percentiles": self.percentiles,
        }


def share_of(count: int, n: int) -> OutcomeShare:
    """`count` of `n` cases, with its 95 % Wilson interval."""
    return OutcomeShare(count, count / n if n else 0.0, wilson_interval(count, n))


def summarise(table: StudyTable) -> MonteCarloResult:
    n = len(table)
    counts = table.outcome_counts()
    outcomes = {name: share_of(counts[name], n) for name in STUDY_OUTCOMES}
    percentiles = {}
    for column in PERCENTILE_COLUMNS:
        values = table.column(column)
        values = values[np.isfinite(values)]  # apoapsis only where captured; nothing from failed cases
        percentiles[column] = {f"p{q}": (float(np.percentile(values, q)) if len(values) else None) for q in PERCENTILES}
    return MonteCarloResult(table, outcomes, share_of(table.successes, n), percentiles)


def monte_carlo(
    maneuver: Maneuver,
    cases: int,
    seed: int,
    dispersions: str | Path | tuple[Dispersion, ...] | None = None,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    chunk_size: int | None = None,
    progress=None,
    cancel=None,
    engine=None,
) -> MonteCarloResult:
    """Fly `cases` dispersed copies of one design and report the odds of each outcome.

    The design is fixed first: a preset with auto_size is sized once, nominally, and every case
    flies that tether (alpha0 is not re-trimmed). Case i draws from its own stream,
    SeedSequence(seed, spawn_key=(i,)): the same seed gives the same table on any cluster.

    Parameters
    ----------
    maneuver : Maneuver
        The nominal design.
    cases : int
        Dispersed copies to fly, at least 1.
    seed : int
        Seed of every case's random stream, a whole number >= 0.
    dispersions : tuple of Dispersion, str or Path, optional
        The fields to disperse and their distributions, or a TOML file of them; default the shipped
        presets/dispersions/default.toml.
    scheduler, workers
        Where to fly (see `open_engine`): a Dask scheduler's address, or the embedded cluster's
        worker processes (0: serially in this process).
    chunk_size : int, optional
        Cases per task; default: 8 tasks per worker, at most 50 cases each.
    progress : callable, optional
        ``progress(StudyProgress)`` after every chunk.
    cancel : callable, optional
        ``cancel()`` returning True (or Ctrl-C) stops the study; the cases flown come back, marked incomplete.
    engine : optional
        An engine from `open_engine` to run on, instead of one opened for this call.

    Returns
    -------
    MonteCarloResult
        The table (one row per case; a case that failed is an "error" row), each outcome's share and
        the share of successes (captured intact, apoapsis within the limit) with its 95 % Wilson interval,
        and percentiles of e_f, apoapsis, F_max / breaking load and clearance.

    Raises
    ------
    ParameterError
        `cases` < 1, `seed` not a whole number >= 0, a field dispersed twice, or a dispersion file
        that is missing, not TOML or names a field or distribution it cannot disperse.
    SizingError, SimulationError
        Sizing the nominal design (auto_size) failed.
    EngineError
        The cluster cannot be started or reached, or has no workers.
    """
    if dispersions is None or isinstance(dispersions, (str, Path)):
        dispersions = load_dispersions(dispersions)
    spec = StudySpec.random(fixed_design(maneuver), dispersions, cases, seed)
    table = run_study(
        spec,
        scheduler=scheduler,
        workers=workers,
        chunk_size=chunk_size,
        progress=progress,
        cancel=cancel,
        engine=engine,
    )
    return summarise(table)
