"""Minimum-mass optimisation of a maneuver (docs/model.md, optimisation).

Method:

1. The equality e_f = e_t is eliminated: every evaluation at (spin, R_p, l) solves jointly
   for alpha0 and the diameter (e_f = e_t and the sizing fixed point A = F_max / sigma_u)
   by Broyden's method, warm-started (alpha0, d and Jacobian) from the nearest point
   already solved on the same root branch: 2-5 simulations per point instead of a
   24-point trim scan plus a separate sizing loop.
2. The tether mass is minimised over the scaled variables [spin / spin_0, (R_p - R_p0) / H,
   l / l_0] (H the scale height) by COBYLA (scipy), with the inequalities
   clearance >= target and T_min >= 0 as constraints, restarted from its best point while a
   restart still gains 0.2 % of mass (COBYLA's trust region shrinks early in the curved
   valley of trimmed maneuvers). Points where the inner solve fails (no alpha0 root near
   the branch, sizing diverges, surface impact) are returned to COBYLA as strongly infeasible.
3. Robustness: when no alpha0 reaches e_t at the start, R_p is first lowered (or raised)
   in quarter scale-height steps until a full trim scan finds roots, and roots are
   collected over up to two more scale heights, until a level has an acceptable root
   ("restoration"). One COBYLA run is started from
   each of the most nearly feasible roots, the best inclined and the best vertical-dumbbell
   root first, and the lightest feasible optimum wins.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq, minimize

from ..core.errors import ParameterError, SimulationError, TetherVizError
from ..core.maneuver import simulate
from ..core.params import Maneuver, wrap_deg
from ..core.result import ManeuverResult, rods_text
from .acceptance import CLEARANCE_SLACK_M, acceptable, shortfalls
from .model import with_model
from .sizing import sized_diameter
from .trim import TrimError, trim_alpha0

METHOD = (
    "COBYLA (scipy) on trimmed and sized maneuvers (alpha0 and diameter by Broyden root tracking), "
    "multi-start over alpha0 roots"
)
E_TOLERANCE = 1e-9  # inner solve: |e_f - e_t|
DIAMETER_RTOL = 1e-9  # inner solve: relative change of the diameter
MAX_ALPHA_STEP_DEG = 8.0  # largest Newton step: beyond it the tracked root is probably another branch
INNER_ITERATIONS = 14
NESTED_ATTEMPTS = 5  # points per start that may fall back to the nested solve before one is solved
BRACKET_STEPS_DEG = (0.5, 1.0, 2.0, 4.0, 8.0, 16.0)  # nested solve: brackets tried around the warm root
RESTORATION_STEPS = 40  # quarter scale heights: R_p may move 10 H to make e_t reachable
MAX_STARTS = 3
RESTART_GAIN = 2e-3  # COBYLA stops early in the curved valley: restart while it gains 0.2 % of mass
RESTORATION_LEVELS = 8  # quarter scale heights searched for roots beyond the first level with any


class OptimizationInterrupted(TetherVizError):
    """cancel() said stop: unwinds COBYLA from inside the objective; reaches the caller only
    when no point had been trimmed and sized yet."""


@dataclass
class Progress:
    """What `progress(info)` receives after every evaluation."""

    evaluations: int
    simulations: int
    best_mass_kg: float | None  # lightest feasible so far
    violations: dict  # of the current point: clearance_m shortfall, compression_N, e_miss, impact; or failed
    elapsed_s: float
    start: int  # which multi-start run (1-based)
    starts: int


@dataclass
class Evaluation:
    """One trimmed and sized maneuver at (spin, R_p, l), or why it could not be made."""

    point: tuple
    maneuver: Maneuver | None
    result: ManeuverResult | None
    jacobian: np.ndarray  # d (e_f - e_t, ln d_sized - ln d) / d (alpha0 deg, ln d), for warm starts
    error: str = ""

    @property
    def ok(self) -> bool:
        return self.result is not None

    @property
    def mass_kg(self) -> float:
        return self.maneuver.tether_mass_kg if self.ok else math.inf

    def violations(self) -> dict:
        return shortfalls(self.result) if self.ok else {"failed": self.error}

    @property
    def feasible(self) -> bool:
        return self.ok and acceptable(self.result, trimmed=True)


@dataclass
class StartRun:
    """One local optimisation from one alpha0 root."""

    alpha0_deg: float
    alpha_min_deg: float
    kind: str
    best: Evaluation | None
    evaluations: int
    message: str


@dataclass
class OptimizationResult:
    maneuver: Maneuver  # the optimum: a valid preset, trimmed and sized
    result: ManeuverResult  # it, flown
    converged: bool
    message: str
    evaluations: int  # trimmed-and-sized points evaluated
    simulations: int  # maneuvers flown in all
    start: Maneuver  # where the optimisation started (as given, before restoration)
    elapsed_s: float
    method: str = METHOD
    model: str = "rigid"
    runs: list[StartRun] = field(default_factory=list)
    timings_s: dict = field(default_factory=dict)  # simulate / restoration (trim) / optimiser overhead

    @property
    def kind(self) -> str:
        return maneuver_kind(self.result.summary.alpha_min_deg)


def maneuver_kind(alpha_min_deg: float) -> str:
    """Inclined (the tether leans well off vertical at closest approach) or vertical dumbbell."""
    return "vertical dumbbell" if abs(alpha_min_deg) < 20.0 else "inclined"


class _Problem:
    """The start's maneuver in scaled variables: flies, trims and sizes it, and counts the flights."""

    def __init__(self, base: Maneuver, simulate_fn, cancel):
        self.base = base
        self.simulate_fn = simulate_fn
        self.cancel = cancel
        self.spin0 = base.spin_rate_rad_s
        self.length0 = base.tether_length_m
        self.rp0 = base.periapsis_radius_m
        self.scale_height = base.atmosphere.scale_height_m
        self.simulations = 0
        self.simulate_s = 0.0

    def fly(self, maneuver: Maneuver) -> ManeuverResult:
        if self.cancel is not None and self.cancel():
            raise OptimizationInterrupted
        started = time.perf_counter()
        try:
            return self.simulate_fn(maneuver)
        finally:
            self.simulations += 1
            self.simulate_s += time.perf_counter() - started

    def point_of(self, maneuver: Maneuver) -> tuple:
        return (
            maneuver.spin_rate_rad_s / self.spin0,
            (maneuver.periapsis_radius_m - self.rp0) / self.scale_height,
            maneuver.tether_length_m / self.length0,
        )

    def maneuver_at(self, point, alpha0_deg: float, diameter_m: float) -> Maneuver:
        spin, rp, length = point
        return self.base.replace(
            spin_rate_rad_s=float(spin * self.spin0),
            periapsis_radius_m=float(self.rp0 + rp * self.scale_height),
            tether_length_m=float(length * self.length0),
            alpha0_deg=wrap_deg(float(alpha0_deg)),
            tether_diameter_m=float(diameter_m),
        )

    @staticmethod
    def sized_diameter(result: ManeuverResult) -> float:
        return sized_diameter(result.maneuver, result.summary.max_tension_N)

    def residual(self, result: ManeuverResult) -> np.ndarray:
        """(e_f - e_t, ln d_sized - ln d): both zero at a trimmed and sized maneuver."""
        s = result.summary
        return np.array(
            [
                s.e_final - self.base.target_eccentricity,
                math.log(self.sized_diameter(result) / result.maneuver.tether_diameter_m),
            ]
        )

    def jacobian(self, maneuver: Maneuver, result: ManeuverResult) -> np.ndarray:
        """d residual / d (alpha0 deg, ln d) by forward differences (2 extra maneuvers)."""
        base = self.residual(result)
        by_alpha = self.residual(self.fly(maneuver.replace(alpha0_deg=wrap_deg(maneuver.alpha0_deg + 1e-3))))
        by_diameter = self.residual(self.fly(maneuver.replace(tether_diameter_m=maneuver.tether_diameter_m * 1.001)))
        return np.column_stack([(by_alpha - base) / 1e-3, (by_diameter - base) / math.log(1.001)])

    def solve(self, point: tuple, warm: Evaluation) -> Evaluation:
        """Trim and size at `point` together: Broyden's method on (alpha0, ln d), warm-started."""
        x = np.array([warm.maneuver.alpha0_deg, math.log(warm.maneuver.tether_diameter_m)])
        jac = warm.jacobian.copy()
        previous = None
        try:
            for _ in range(INNER_ITERATIONS):
                maneuver = self.maneuver_at(point, x[0], math.exp(x[1]))
                result = self.fly(maneuver)
                if result.summary.outcome == "surface impact":
                    return Evaluation(point, None, None, jac, "surface impact")
                r = self.residual(result)
                if abs(r[0]) < E_TOLERANCE and abs(r[1]) < DIAMETER_RTOL:
                    return Evaluation(point, maneuver, result, jac)
                if previous is not None:  # Broyden's rank-one update from the last step
                    dx, dr = x - previous[0], r - previous[1]
                    jac += np.outer(dr - jac @ dx, dx) / (dx @ dx)
                step = np.linalg.solve(jac, -r)
                if abs(step[0]) > MAX_ALPHA_STEP_DEG or abs(step[1]) > 1.0:
                    return Evaluation(point, None, None, jac, "no alpha0 root on this branch (e_t out of reach)")
                previous = (x, r)
                x = x + step
        except (ParameterError, SimulationError, np.linalg.LinAlgError) as exc:
            return Evaluation(point, None, None, jac, str(exc) or "singular trim Jacobian")
        return Evaluation(point, None, None, jac, "trim and sizing did not converge")

    def solve_nested(self, point: tuple, warm: Evaluation) -> Evaluation:
        """Slower, sturdier: trim alpha0 at a fixed diameter in a bracket grown around the warm
        root, then resize, until the diameter settles. For a start whose sizing moves far."""
        alpha, diameter = warm.maneuver.alpha0_deg, warm.maneuver.tether_diameter_m
        try:
            for _ in range(INNER_ITERATIONS):
                result = self.trim_near(point, alpha, diameter)
                if result is None:
                    return Evaluation(point, None, None, warm.jacobian, "no alpha0 root near the start root")
                if result.summary.outcome == "surface impact":
                    return Evaluation(point, None, None, warm.jacobian, "surface impact")
                alpha, new_diameter = result.maneuver.alpha0_deg, self.sized_diameter(result)
                if abs(new_diameter - diameter) < DIAMETER_RTOL * diameter:
                    return Evaluation(point, result.maneuver, result, self.jacobian(result.maneuver, result))
                diameter = new_diameter
        except (ParameterError, SimulationError) as exc:
            return Evaluation(point, None, None, warm.jacobian, str(exc))
        return Evaluation(point, None, None, warm.jacobian, "trim and sizing did not converge")

    def trim_near(self, point: tuple, alpha: float, diameter: float) -> ManeuverResult | None:
        """The e_f = e_t root nearest `alpha` within the widest of BRACKET_STEPS_DEG, flown."""
        flown: dict[float, ManeuverResult] = {}

        def miss(a: float) -> float:
            if a not in flown:
                flown[a] = self.fly(self.maneuver_at(point, a, diameter))
            return flown[a].summary.e_final - self.base.target_eccentricity

        here = miss(alpha)
        bracket = next(
            (
                (min(alpha, a), max(alpha, a))
                for step in BRACKET_STEPS_DEG
                for a in (alpha - step, alpha + step)
                if miss(a) * here <= 0
            ),
            None,
        )
        if bracket is None:
            return None
        root = brentq(miss, *bracket, xtol=1e-8, rtol=1e-13)
        return flown.get(root) or self.fly(self.maneuver_at(point, root, diameter))


class _Branch:
    """One start's COBYLA run on one alpha0 root branch: points cached, each warm-started from
    the nearest point already solved on the branch; `record(ev)` sees every new point."""

    def __init__(self, problem: _Problem, seed: Evaluation, budget: int, record: Callable[[Evaluation], None]):
        self.problem, self.seed, self.budget, self.record = problem, seed, budget, record
        self.points: list[Evaluation] = []
        self.cache: dict[tuple, Evaluation] = {}
        self.mass_scale = seed.maneuver.tether_mass_kg
        self.tension_scale = max(seed.result.summary.max_tension_N, 1.0)
        self.clearance_target = problem.base.clearance_target_m
        self.clearance_scale = max(self.clearance_target, 1e3)

    def evaluate(self, x) -> Evaluation:
        key = tuple(np.round(np.asarray(x, dtype=float), 12))
        if key in self.cache:
            return self.cache[key]
        if len(self.points) >= self.budget:
            raise _StartBudgetExhausted
        solved = [e for e in self.points if e.ok] or [self.seed]
        warm = min(solved, key=lambda e: sum((a - b) ** 2 for a, b in zip(e.point, key, strict=True)))
        ev = self.problem.solve(key, warm)
        if not ev.ok and len(self.points) < NESTED_ATTEMPTS and not any(e.ok for e in self.points):
            # nothing solved on this branch yet (sizing moved the start far): try the sturdier solve
            ev = self.problem.solve_nested(key, warm)
        self.cache[key] = ev
        self.points.append(ev)
        self.record(ev)
        return ev

    def objective(self, x) -> float:
        ev = self.evaluate(x)
        return ev.mass_kg / self.mass_scale if ev.ok else 10.0

    def clearance(self, x) -> float:
        ev = self.evaluate(x)
        return (ev.result.summary.clearance_m - self.clearance_target) / self.clearance_scale if ev.ok else -1.0

    def tension(self, x) -> float:
        ev = self.evaluate(x)
        return ev.result.summary.min_tension_N / self.tension_scale if ev.ok else -1.0

    def best(self) -> Evaluation | None:
        return min((e for e in self.points if e.feasible), key=lambda e: e.mass_kg, default=None)

    def minimise(self) -> str:
        """Run COBYLA, restarted from its best point while a restart still pays; say how it ended.
        Budget and interrupt exceptions propagate."""
        self.seed.jacobian = self.problem.jacobian(self.seed.maneuver, self.seed.result)
        x0, previous_mass = np.array(self.seed.point), math.inf
        while True:
            solution = minimize(
                self.objective,
                x0,
                method="COBYLA",
                constraints=[{"type": "ineq", "fun": self.clearance}, {"type": "ineq", "fun": self.tension}],
                bounds=[(0.2, 5.0), (-15.0, 15.0), (0.2, 5.0)],
                # scipy raises a smaller maxiter to 5 itself, with a warning: the budget bounds the run anyway
                options={"rhobeg": 0.05, "tol": 2e-5, "maxiter": max(self.budget + 1, 5)},
            )
            if not solution.success:  # status 2 is COBYLA's own iteration limit, i.e. the budget
                return "budget exhausted" if solution.status == 2 else f"not converged ({_plain(solution.message)})"
            best = self.best()
            if best is None or best.mass_kg > previous_mass * (1 - RESTART_GAIN):
                return "converged"
            x0, previous_mass = np.array(best.point), best.mass_kg


def _restore(maneuver: Maneuver, problem: _Problem) -> list:
    """Trim roots near the start: move R_p until some alpha0 reaches e_t, then keep stepping
    for `RESTORATION_LEVELS` more levels, since the first roots found (at the fold where
    e_t just becomes reachable) are often extreme ones; stop early at a level with an
    acceptable root (captured, no compression, clearance met)."""
    step = 0.25 * problem.scale_height
    current = maneuver
    direction = 0.0
    roots: list = []
    levels_with_roots = 0
    for _ in range(RESTORATION_STEPS):
        try:
            level_roots = trim_alpha0(current, simulate_fn=problem.fly).roots
            roots += level_roots
            levels_with_roots += 1
            if any(acceptable(r.result) for r in level_roots):
                break
        except TrimError:
            if levels_with_roots:
                levels_with_roots += 1  # a gap between levels with roots still counts as a level
        if levels_with_roots > RESTORATION_LEVELS:
            break
        if direction == 0.0:  # e_f too high everywhere: too little drag, go deeper (and vice versa)
            e_any = problem.fly(current).summary.e_final
            direction = -1.0 if e_any > current.target_eccentricity or roots else 1.0
        try:
            current = current.replace(periapsis_radius_m=current.periapsis_radius_m + direction * step)
        except ParameterError:
            break
    if not roots:
        raise TrimError("periapsis_radius_m: no alpha0 reaches e_t within 10 scale heights of the start")
    return roots


def _start_roots(roots: list, max_starts: int) -> list:
    """Roots to start from: the most nearly feasible first, the best of each maneuver kind
    before a second of the same kind, at most `max_starts`."""

    def badness(root):
        s, m = root.result.summary, root.result.maneuver
        return (
            s.outcome == "surface impact",
            s.min_tension_N < 0,
            max(0.0, m.clearance_target_m - s.clearance_m) / m.clearance_target_m,
            s.max_tension_N,
        )

    ranked = sorted(roots, key=badness)
    ranked = [r for r in ranked if r.result.summary.outcome != "surface impact"]
    kinds_seen: set = set()
    firsts, others = [], []
    for root in ranked:
        kind = maneuver_kind(root.result.summary.alpha_min_deg)
        (others if kind in kinds_seen else firsts).append(root)
        kinds_seen.add(kind)
    return (firsts + others)[:max_starts]


class _Log:
    """Every evaluation of one optimize() call, the progress reports and the time budget."""

    def __init__(self, problem: _Problem, progress, time_budget_s: float | None):
        self.problem, self.progress, self.time_budget_s = problem, progress, time_budget_s
        self.started = time.perf_counter()
        self.evaluations: list[Evaluation] = []

    def elapsed_s(self) -> float:
        return time.perf_counter() - self.started

    def best(self) -> Evaluation | None:
        """The lightest feasible point, or when none is feasible the least violating one."""
        feasible = [e for e in self.evaluations if e.feasible]
        if feasible:
            return min(feasible, key=lambda e: e.mass_kg)
        return min((e for e in self.evaluations if e.ok), key=_violation_score, default=None)

    def record(self, ev: Evaluation, start: int, starts: int):
        self.evaluations.append(ev)
        if self.progress is not None:
            best = self.best()
            self.progress(
                Progress(
                    len(self.evaluations),
                    self.problem.simulations,
                    best.mass_kg if best is not None and best.feasible else None,
                    ev.violations(),
                    self.elapsed_s(),
                    start,
                    starts,
                )
            )
        if self.time_budget_s is not None and self.elapsed_s() > self.time_budget_s:
            raise _TimeBudgetExhausted


def _run_starts(problem: _Problem, starts: list, max_evaluations: int, log: _Log) -> tuple[list[StartRun], str]:
    """One COBYLA run per start root; returns the runs and why the whole call stopped early ("" if it did not)."""
    runs: list[StartRun] = []
    for index, root in enumerate(starts, 1):
        seed = Evaluation(problem.point_of(root.result.maneuver), root.result.maneuver, root.result, np.eye(2))
        branch = _Branch(problem, seed, max_evaluations, functools.partial(log.record, start=index, starts=len(starts)))
        message, stop_reason = "budget exhausted", ""
        try:
            message = branch.minimise()
        except _StartBudgetExhausted:
            pass  # this start's run ends as "budget exhausted"; the next start runs
        except _TimeBudgetExhausted:
            stop_reason = "budget exhausted (time)"
        except (KeyboardInterrupt, OptimizationInterrupted):
            message = stop_reason = "interrupted"
        s = root.result.summary
        runs.append(
            StartRun(
                root.alpha0_deg,
                s.alpha_min_deg,
                maneuver_kind(s.alpha_min_deg),
                branch.best(),
                len(branch.points),
                message,
            )
        )
        if stop_reason:
            return runs, stop_reason
    return runs, ""


def _conclusion(best: Evaluation, runs: list[StartRun], stop_reason: str) -> str:
    if stop_reason:
        return stop_reason + ("" if best.feasible else "; no feasible point yet")
    if not best.feasible:
        return "infeasible: " + _why_infeasible(best)
    winner = next((r for r in runs if r.best is best), None)
    return winner.message if winner else "converged"


def _as_preset(best: Evaluation, base: Maneuver, start: Maneuver) -> Maneuver:
    """The optimum named and described as a preset that says where it came from."""
    model_label = f"flexible, {rods_text(base.rods)}" if base.model == "flexible" else "rigid"
    return best.maneuver.replace(
        name=f"{base.name.split(' (optimised')[0]} (optimised, {model_label})",
        description=f"Minimum-mass maneuver found by tetherviz optimize: {METHOD}. Started from: {start.name}.",
    )


def optimize(
    maneuver: Maneuver,
    model: str = "rigid",
    rods: int = 3,
    progress: Callable[[Progress], None] | None = None,
    cancel: Callable[[], bool] | None = None,
    max_evaluations: int = 200,
    max_starts: int = MAX_STARTS,
    time_budget_s: float | None = None,
    simulate_fn=simulate,
) -> OptimizationResult:
    """Minimise tether mass over [alpha0, spin, R_p, l]; see the module docstring.

    `max_evaluations` bounds each start's COBYLA run, `max_starts` the number of starts,
    `time_budget_s` the whole call.
    Returns the lightest feasible point found, or when none is feasible the least violating
    one, with `message` saying why it stopped: "converged", "infeasible: ...",
    "not converged", "budget exhausted" or "interrupted" (cancel() or Ctrl-C). Raises
    OptimizationInterrupted when stopped before any point was trimmed and sized, and
    TrimError when no start point reaches e_t.
    """
    base = with_model(maneuver, model, rods).replace(auto_size=False)
    problem = _Problem(base, simulate_fn, cancel)
    log = _Log(problem, progress, time_budget_s)
    try:
        roots = _restore(base, problem)
    except KeyboardInterrupt:
        raise OptimizationInterrupted("interrupted while looking for a start point") from None
    restoration_s = log.elapsed_s()
    starts = _start_roots(roots, max_starts)
    if not starts:
        raise TrimError("alpha0_deg: every alpha0 root at the start hits the surface")
    runs, stop_reason = _run_starts(problem, starts, max_evaluations, log)
    best = log.best()
    if best is None and stop_reason == "interrupted":
        raise OptimizationInterrupted("interrupted before any point was trimmed and sized")
    if best is None:
        reasons = "; ".join(sorted({e.error for e in log.evaluations if e.error}))
        raise TrimError(
            "no point could be trimmed and sized: "
            + (reasons or f"{len(log.evaluations)} points tried, none reached e_t with its load sized")
        )
    message = _conclusion(best, runs, stop_reason)
    elapsed = log.elapsed_s()
    return OptimizationResult(
        maneuver=_as_preset(best, base, maneuver),
        result=best.result,
        converged=message == "converged",
        message=message,
        evaluations=len(log.evaluations),
        simulations=problem.simulations,
        start=maneuver,
        elapsed_s=elapsed,
        model=base.model,
        runs=runs,
        timings_s={
            "simulate": problem.simulate_s,
            "restoration_and_trim_scan": restoration_s,
            "optimiser_and_bookkeeping": elapsed - problem.simulate_s,
        },
    )


class _StartBudgetExhausted(Exception):
    """One start's evaluation budget ran out."""


class _TimeBudgetExhausted(Exception):
    """The time budget of the whole call ran out."""


def _plain(message: str) -> str:
    """scipy's stop message without its pointers into the result object ("See `maxcv` for ...")."""
    head = message.split(" See ")[0].rstrip(".")
    return head[:1].lower() + head[1:]


def _violation_score(ev: Evaluation) -> float:
    v = ev.violations()
    return (
        v["clearance_m"] / max(ev.maneuver.clearance_target_m, 1.0)
        + v["compression_N"] / max(ev.result.summary.max_tension_N, 1.0)
        + (1.0 if v["impact"] else 0.0)
    )


def _why_infeasible(ev: Evaluation) -> str:
    v = ev.violations()
    reasons = []
    if v["clearance_m"] > CLEARANCE_SLACK_M:
        reasons.append(f"clearance {v['clearance_m']:.0f} m short of the target")
    if v["compression_N"] > 0:
        reasons.append(f"tether in compression (T_min = {-v['compression_N']:.1f} N)")
    if v["impact"]:
        reasons.append("surface impact")
    return ", ".join(reasons) or "constraints not met"
