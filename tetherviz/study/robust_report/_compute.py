"""Computing: the published optima's odds, the robust designs and the sensitivity tables of the four cases.

Parts run in a fixed order (every case's Monte Carlo and sensitivity first, then each model's robust designs, rigid
first), and `on_part` gets the report after each one, so a long run can be written as it goes: a part not yet run
is absent from `RobustReport.parts_done`, never shown as done.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from ...core.errors import NotFinishedError, ParameterError
from ...core.params import Maneuver, with_model
from ...core.presets import load_preset
from ...core.result import describe_model
from .._engine import open_engine
from .._montecarlo import MonteCarloResult, monte_carlo
from .._robust import DEFAULT_MAX_CANDIDATES, RobustResult, check_request, robust
from .._sensitivity import SensitivityResult, check_samples, sensitivity
from .._spec import DEFAULT_DISPERSIONS
from ..published import CASES

RIGID = 0  # in `rods`: the rigid model
DEFAULT_RODS = (RIGID, 3)
DEFAULT_SEARCH_CASES = 1000
DEFAULT_MONTE_CARLO_CASES = 4000
DEFAULT_SAMPLES = 64  # Sobol' base samples: 64 (D + 2) flights per case for D dispersed inputs
REPORT_OUTPUT_STEP_S = 10.0  # the summary (peaks, final orbit) does not depend on the output step
ODDS_PART = "odds and sensitivity of the published optima"


@dataclass(frozen=True)
class Variant:
    """One way of designing: its label in the report and the keyword arguments it passes to `robust`."""

    label: str
    options: Mapping = field(default_factory=lambda: MappingProxyType({}))


UNGUIDED = Variant("unguided")
GUIDED = Variant("guided", MappingProxyType({"guidance": True}))  # every case flies `guidance = "jettison"`
VARIANTS = {"off": UNGUIDED, "jettison": GUIDED}  # by guidance mode (`Maneuver.guidance`)


@dataclass(frozen=True)
class RobustReportSize:
    """What one generation of the report flies: which cases and models, and how many cases each study has."""

    cases: tuple[str, ...] = CASES
    rods: tuple[int, ...] = DEFAULT_RODS  # RIGID (0) for the rigid model, else the flexible model's rod count
    variants: tuple[Variant, ...] = (UNGUIDED, GUIDED)
    probability: float = 0.99
    confidence: float = 0.95
    search_cases: int = DEFAULT_SEARCH_CASES  # common cases of every candidate of a robust search
    monte_carlo_cases: int = DEFAULT_MONTE_CARLO_CASES  # of the published optimum
    samples: int = DEFAULT_SAMPLES
    max_candidates: int = DEFAULT_MAX_CANDIDATES
    seed: int = 0
    workers: int | None = None

    def check(self) -> None:
        """ParameterError, one line naming the field and its range, before anything flies."""
        unknown = [c for c in self.cases if c not in CASES]
        if not self.cases or unknown:
            raise ParameterError("cases", f"expected some of {', '.join(CASES)}, got {', '.join(unknown) or 'none'}")
        if (
            not self.rods
            or any(r != RIGID and not 2 <= r <= 100 for r in self.rods)
            or len(set(self.rods)) < len(self.rods)
        ):
            raise ParameterError("rods", f"expected 0 (rigid) or 2 to 100 rods, each once, got {self.rods}")
        if not self.variants or len({v.label for v in self.variants}) < len(self.variants):
            raise ParameterError("guidance", f"expected some of {', '.join(VARIANTS)}, each once")
        check_request(self.probability, self.confidence, self.search_cases, self.seed)
        if self.monte_carlo_cases < 1:
            raise ParameterError("monte_carlo_cases", f"expected at least 1 case, got {self.monte_carlo_cases}")
        check_samples(self.samples)
        if self.max_candidates < 1:
            raise ParameterError("max_candidates", f"expected at least 1 candidate, got {self.max_candidates}")


def model_design(optimum: Maneuver, rods: int) -> Maneuver:
    """The published optimum flown with the model `rods` names (RIGID, or the flexible model's rod count)."""
    return optimum if rods == RIGID else with_model(optimum, "flexible", rods)


def model_label(rods: int) -> str:
    design = model_design(report_design(CASES[0]), rods)
    return describe_model(design.model, design.rods, design.spring)


def model_part(rods: int) -> str:
    return f"robust designs, {model_label(rods)}"


def report_design(case: str) -> Maneuver:
    """A published optimum as the report flies it: its preset, with the report's output step."""
    return load_preset(case).replace(output_step_s=REPORT_OUTPUT_STEP_S)


@dataclass
class CaseRobustness:
    """One published case: its optimum's odds under the dispersions, what drives its failures, its robust designs."""

    case: str
    optimum: Maneuver  # the published optimum as flown (the deterministic minimum-mass design)
    monte_carlo: MonteCarloResult
    sensitivity: SensitivityResult
    designs: dict[tuple[int, str], RobustResult] = field(default_factory=dict)  # (rods, variant label) -> search


@dataclass
class RobustReport:
    size: RobustReportSize
    cases: dict[str, CaseRobustness]
    parts_done: list[str]  # ODDS_PART and model_part(rods), in the order run
    dispersion_source: str = str(DEFAULT_DISPERSIONS)
    elapsed_s: float = 0.0

    def done(self, rods: int) -> bool:
        return model_part(rods) in self.parts_done


def robust_report(
    size: RobustReportSize,
    log: Callable[[str], None] | None = None,
    on_part: Callable[[RobustReport], None] | None = None,
) -> RobustReport:
    """Fly the report at `size` on one study engine; `log` gets a line as each study starts, `on_part` the report
    after each part. A robust search stopped by Ctrl-C raises KeyboardInterrupt (the parts before it stay written)."""
    size.check()
    log, on_part = log or (lambda text: None), on_part or (lambda report: None)
    started = time.perf_counter()
    report = RobustReport(size, {}, [])
    with open_engine(workers=size.workers) as engine:
        for case in size.cases:
            optimum = report_design(case)
            log(f"robust report: {case}: Monte Carlo of the published optimum, {size.monte_carlo_cases} cases ...")
            odds = _whole(monte_carlo(optimum, size.monte_carlo_cases, size.seed, engine=engine))
            log(f"robust report: {case}: sensitivity, {size.samples} base samples ...")
            drivers = _whole(sensitivity(optimum, size.samples, size.seed, engine=engine))
            report.cases[case] = CaseRobustness(case, optimum, odds, drivers)
        _finish_part(report, ODDS_PART, started, on_part)
        for rods in size.rods:
            for case, found in report.cases.items():
                design = model_design(found.optimum, rods)
                for variant in size.variants:
                    log(f"robust report: {case}: robust design, {model_label(rods)}, {variant.label} ...")
                    result = robust(
                        design, size.probability, size.confidence, size.search_cases, size.seed,
                        max_candidates=size.max_candidates, engine=engine, **variant.options,
                    )  # fmt: skip
                    found.designs[rods, variant.label] = _whole(result)
            _finish_part(report, model_part(rods), started, on_part)
    return report


def _whole(result):
    """The study's result if it ran to its end; Ctrl-C (KeyboardInterrupt) or a lost cluster otherwise: the
    report states only whole studies."""
    stopped = result.stopped if isinstance(result, RobustResult) else result.table.stopped
    if stopped == "interrupted":
        raise KeyboardInterrupt
    if stopped:
        raise NotFinishedError(f"a study of the robust report stopped ({stopped}): no part written with it")
    return result


def _finish_part(report: RobustReport, part: str, started: float, on_part) -> None:
    report.parts_done.append(part)
    report.elapsed_s = time.perf_counter() - started
    on_part(report)
