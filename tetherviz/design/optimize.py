"""Minimum-mass optimisation of a maneuver (docs/model.md, optimisation).

Method:

1. The mass is minimised over the scaled design [spin / spin_0, (R_p - R_p0) / H, l / l_0,
   ln (d / d_0)] (H the scale height) with the diameter a variable of its own: the sized mass,
   rho l pi d^2 / 4 with d sized to F_max, has a ridge wherever the tension peaks before and
   after closest approach are equal, and the lightest designs lie on that ridge, where a local
   optimiser stalls. With d free the objective is smooth (rho l pi d^2 / 4, exact) and strength
   is two smooth constraints, sigma_u A >= each peak (`sizing.peak_tensions`), beside
   clearance >= target and T_min >= 0.
2. The equality e_f = e_t is eliminated: every point is trimmed, alpha0 by Newton's method
   warm-started from the nearest point already trimmed on the same root branch (2-3 flights).
   The constraints' gradients come from forward differences of the five inputs at the trimmed
   point, alpha0 eliminated by the implicit function theorem (5 flights).
3. SLSQP (scipy) runs on that smooth problem inside a box around its start (a trust region: far
   steps would leave the alpha0 root's branch), the box moved and grown while SLSQP's answers
   improve, shrunk when they do not. A converged answer is trimmed and sized exactly (alpha0 and
   d together by Broyden's method), so the optimum flies at F_max = sigma_u A, and SLSQP is
   started again from it while that still gains. Points where the trim fails (no alpha0 root near
   the branch, surface impact) are strongly infeasible to SLSQP.
4. Robustness: when no alpha0 reaches e_t at the start, R_p is first lowered (or raised)
   in quarter scale-height steps until a full trim scan finds roots, and roots are collected
   over two more levels, until a level has an acceptable root ("restoration"). One SLSQP run is
   started from each of the most nearly feasible roots, the best inclined and the best
   vertical-dumbbell root first; a later start stops when it reaches an earlier start's
   optimum, or when it neither nears feasibility nor gets lighter, and the lightest feasible
   optimum wins.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..core.errors import ParameterError, SimulationError, TetherVizError
from ..core.maneuver import simulate
from ..core.params import Maneuver, with_model, wrap_deg
from ..core.result import ManeuverResult, describe_model
from .acceptance import CLEARANCE_SLACK_M, acceptable, shortfalls
from .sizing import peak_tensions, sized_diameter
from .trim import TrimError, TrimRoot, trim_alpha0

METHOD = (
    "SLSQP (scipy) on trimmed maneuvers over spin, R_p, l and the diameter, strength as one constraint per "
    "tension peak (alpha0 by Newton root tracking, gradients through the trim), multi-start over alpha0 roots"
)
E_TOLERANCE = 1e-9  # trim: |e_f - e_t|
CLEARANCE_RTOL = 1e-7  # designs on the clearance target: |clearance - target| / max(target, 1 km)
DIAMETER_RTOL = 1e-9  # final sizing: relative change of the diameter
MAX_ALPHA_STEP_DEG = 8.0  # largest Newton step: beyond it the tracked root is probably another branch
TRIM_ITERATIONS = 10
SIZING_ITERATIONS = 14
MASS_RTOL = 1e-6  # SLSQP stops when the mass changes by less than this fraction
SIZED_RTOL = 1e-6  # a feasible point's F_max may exceed its breaking load by this fraction (a sized one's rounding)
STEP = 1e-5  # forward-difference step in the scaled design (flights are smooth to ~1e-10 relative)
ALPHA_STEP_DEG = 1e-4
OBJECTIVE_WEIGHT = 0.02  # SLSQP's first step is -gradient: weighted so that it changes the design by a few %
BOUNDS = [(0.2, 5.0), (-15.0, 15.0), (0.2, 5.0), (-3.0, 3.0)]
RESTORATION_STEPS = 40  # quarter scale heights: R_p may move 10 H to make e_t reachable
MAX_STARTS = 3
RESTORATION_LEVELS = 2  # quarter scale heights searched for roots beyond the first level with any
FAILED_CONSTRAINT = -1.0  # what SLSQP sees of every constraint at a point that could not be trimmed
TRUST_RADIUS = 0.1  # half-width of SLSQP's first box in the scaled design: 10 % of spin and length
MIN_TRUST_RADIUS = 1e-3
MAX_TRUST_RADIUS = 0.8
BOX_ITERATIONS = 12
SLSQP_ITERATION_LIMIT = 9  # scipy's SLSQP exit status when it used its `maxiter`
STALLED_MASS_RTOL = 10 * MASS_RTOL  # an answer this close in mass to its box's centre, out of iterations, has stalled
FEASIBILITY_TOLERANCE = 1e-6  # summed constraint shortfall below which a point counts as feasible for the box
STALL_EVALUATIONS = 20  # a start with no feasible point nor 1 % less violation in this many points is given up
LATER_START_EVALUATIONS = 40
JOIN_DISTANCE = 0.01  # a start this near (scaled design) an earlier start's optimum, on its alpha0 branch, joins it
JOIN_ALPHA_DEG = 2.0


class OptimizationInterrupted(TetherVizError):
    """cancel() said stop: unwinds the optimiser from inside a flight; reaches the caller only
    when no point had been trimmed yet."""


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
    best_result: ManeuverResult | None = None  # the lightest feasible design's flight so far


@dataclass
class Evaluation:
    """One trimmed maneuver at a design point, or why it could not be trimmed.

    `slope` (d e_f / d alpha0, per degree) and `alpha_gradient` (d alpha0 / d point along the
    trimmed branch) warm-start the trims of nearby points."""

    point: tuple
    maneuver: Maneuver | None
    result: ManeuverResult | None
    slope: float = 0.0
    alpha_gradient: np.ndarray | None = None
    error: str = ""

    @property
    def ok(self) -> bool:
        return self.result is not None

    @property
    def trimmed_maneuver(self) -> Maneuver:
        """The trimmed maneuver of an evaluation that is `ok`."""
        if self.maneuver is None:
            raise ValueError(f"no trimmed maneuver at {self.point}: {self.error}")
        return self.maneuver

    @property
    def flight(self) -> ManeuverResult:
        """The trimmed maneuver's flight, of an evaluation that is `ok`."""
        if self.result is None:
            raise ValueError(f"no flight at {self.point}: {self.error}")
        return self.result

    @property
    def mass_kg(self) -> float:
        return self.trimmed_maneuver.tether_mass_kg if self.ok else math.inf

    def violations(self) -> dict:
        return shortfalls(self.flight) if self.ok else {"failed": self.error}

    @property
    def feasible(self) -> bool:
        """Trimmed, acceptable and strong enough (a tether thicker than its load needs is feasible)."""
        if not (self.ok and acceptable(self.flight, trimmed=True)):
            return False
        s = self.flight.summary
        return s.max_tension_N <= s.breaking_load_N * (1.0 + SIZED_RTOL)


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
    evaluations: int  # trimmed points evaluated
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
    """The start's maneuver in scaled variables: flies and trims it, and counts the flights."""

    def __init__(self, base: Maneuver, simulate_fn, cancel):
        self.base = base
        self.simulate_fn = simulate_fn
        self.cancel = cancel
        self.spin0 = base.spin_rate_rad_s
        self.length0 = base.tether_length_m
        self.rp0 = base.periapsis_radius_m
        self.diameter0 = base.tether_diameter_m
        self.scale_height = base.atmosphere.scale_height_m
        self.clearance_scale = max(base.clearance_target_m, 1e3)
        self.tension_scale = 1.0  # set from the first start's F_max: T_min constraints of order 1
        self.heated = base.heating == "on"  # then the tether's peak temperature is constrained too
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
            math.log(maneuver.tether_diameter_m / self.diameter0),
        )

    def maneuver_at(self, point, alpha0_deg: float) -> Maneuver:
        spin, rp, length, log_diameter = point
        return self.base.replace(
            spin_rate_rad_s=float(spin * self.spin0),
            periapsis_radius_m=float(self.rp0 + rp * self.scale_height),
            tether_length_m=float(length * self.length0),
            tether_diameter_m=float(self.diameter0 * math.exp(log_diameter)),
            alpha0_deg=wrap_deg(float(alpha0_deg)),
        )

    def mass_at(self, point) -> float:
        """rho l pi d^2 / 4, without a flight."""
        return self.base.tether_mass_kg * point[2] * math.exp(2.0 * point[3])

    @property
    def constraint_count(self) -> int:
        return 5 if self.heated else 4

    def outputs(self, result: ManeuverResult) -> np.ndarray:
        """(e_f - e_t, then the constraints, each >= 0 when met): strength against the peak before
        and after closest approach, clearance, T_min, and with heating on the service temperature
        against the tether's peak."""
        s = result.summary
        before, after = peak_tensions(result)
        load = s.breaking_load_N
        outputs = [
            s.e_final - self.base.target_eccentricity,
            math.log(load / max(before, 1e-9)),
            math.log(load / max(after, 1e-9)),
            (s.clearance_m - self.base.clearance_target_m) / self.clearance_scale,
            s.min_tension_N / self.tension_scale,
        ]
        if self.heated and s.peak_tether_temperature_K is not None and s.tether_service_temperature_K is not None:
            outputs.append(math.log(s.tether_service_temperature_K / s.peak_tether_temperature_K))
        return np.array(outputs)

    def trim(self, point: tuple, warm: Evaluation) -> Evaluation:
        """alpha0 with e_f = e_t at `point`: Newton's method from the warm point's branch, secant-updated."""
        offset = np.asarray(point) - np.asarray(warm.point)
        alpha = warm.trimmed_maneuver.alpha0_deg + (
            float(warm.alpha_gradient @ offset) if warm.alpha_gradient is not None else 0.0
        )
        slope, previous = warm.slope, None
        try:
            for _ in range(TRIM_ITERATIONS):
                maneuver = self.maneuver_at(point, alpha)
                result = self.fly(maneuver)
                if result.summary.outcome == "surface impact":
                    return Evaluation(point, None, None, slope, warm.alpha_gradient, "surface impact")
                miss = result.summary.e_final - self.base.target_eccentricity
                if abs(miss) < E_TOLERANCE:
                    return Evaluation(point, maneuver, result, slope, warm.alpha_gradient)
                if previous is not None and alpha != previous[0]:
                    slope = (miss - previous[1]) / (alpha - previous[0])
                step = -miss / slope if slope else math.inf
                if not abs(step) <= MAX_ALPHA_STEP_DEG:
                    return Evaluation(point, None, None, slope, warm.alpha_gradient, "no alpha0 root on this branch")
                previous, alpha = (alpha, miss), alpha + step
        except (ParameterError, SimulationError) as exc:
            return Evaluation(point, None, None, slope, warm.alpha_gradient, str(exc))
        return Evaluation(point, None, None, slope, warm.alpha_gradient, "trim did not converge")

    def gradients(self, ev: Evaluation) -> np.ndarray:
        """d constraints / d point along the trimmed branch (forward differences, alpha0 eliminated);
        also refreshes the evaluation's slope and alpha gradient."""
        base = self.outputs(ev.flight)
        by_alpha = (
            self.outputs(
                self.fly(
                    ev.trimmed_maneuver.replace(alpha0_deg=wrap_deg(ev.trimmed_maneuver.alpha0_deg + ALPHA_STEP_DEG))
                )
            )
            - base
        ) / ALPHA_STEP_DEG
        columns = []
        for axis in range(4):
            moved = np.array(ev.point)
            moved[axis] += STEP
            columns.append(
                (self.outputs(self.fly(self.maneuver_at(moved, ev.trimmed_maneuver.alpha0_deg))) - base) / STEP
            )
        by_point = np.column_stack(columns)
        ev.slope = float(by_alpha[0])
        ev.alpha_gradient = -by_point[0] / ev.slope
        return by_point[1:] + np.outer(by_alpha[1:], ev.alpha_gradient)

    def sized(self, ev: Evaluation) -> Evaluation:
        """The point trimmed and sized exactly (F_max = sigma_u A by the summary's F_max): Broyden's
        method on (alpha0, ln d) from the trimmed point, spin, R_p and l kept."""
        x = np.array([ev.trimmed_maneuver.alpha0_deg, ev.point[3]])
        jac = np.array([[ev.slope, 0.0], [0.0, -1.0]])  # the load depends little on the diameter: d ln d_sized ~ 0
        previous = None
        try:
            for _ in range(SIZING_ITERATIONS):
                point = (*ev.point[:3], x[1])
                maneuver = self.maneuver_at(point, x[0])
                result = self.fly(maneuver)
                if result.summary.outcome == "surface impact":
                    return Evaluation(point, None, None, ev.slope, ev.alpha_gradient, "surface impact")
                s = result.summary
                sized = sized_diameter(maneuver, s.max_tension_N)
                residual = np.array(
                    [s.e_final - self.base.target_eccentricity, math.log(sized / maneuver.tether_diameter_m)]
                )
                if abs(residual[0]) < E_TOLERANCE and abs(residual[1]) < DIAMETER_RTOL:
                    return Evaluation(point, maneuver, result, ev.slope, ev.alpha_gradient)
                if previous is not None:  # Broyden's rank-one update from the last step
                    dx, dr = x - previous[0], residual - previous[1]
                    jac += np.outer(dr - jac @ dx, dx) / (dx @ dx)
                step = np.linalg.solve(jac, -residual)
                if abs(step[0]) > MAX_ALPHA_STEP_DEG or abs(step[1]) > 1.0:
                    return Evaluation(point, None, None, ev.slope, ev.alpha_gradient, "sizing left the branch")
                previous, x = (x, residual), x + step
        except (ParameterError, SimulationError, np.linalg.LinAlgError) as exc:
            return Evaluation(ev.point, None, None, ev.slope, ev.alpha_gradient, str(exc) or "singular Jacobian")
        return Evaluation(ev.point, None, None, ev.slope, ev.alpha_gradient, "trim and sizing did not converge")

    def on_clearance(self, start: ManeuverResult) -> ManeuverResult | None:
        """From a trim root, alpha0, d and R_p together such that e_f = e_t, F_max = sigma_u A and the
        clearance is on its target, spin and length kept (MINPACK's hybrid Powell method: a trust
        region, so a root near a fold of e_f(alpha0) does not throw it off). None when it fails."""
        from scipy.optimize import (
            root as solve_roots,
        )  # scipy.optimize loads with the first optimisation, not with the CLI

        m = start.maneuver
        flights: dict[tuple, ManeuverResult] = {}

        def residual(x) -> np.ndarray:
            maneuver = m.replace(
                alpha0_deg=wrap_deg(float(x[0])),
                tether_diameter_m=float(m.tether_diameter_m * math.exp(x[1])),
                periapsis_radius_m=float(m.periapsis_radius_m + x[2] * self.scale_height),
            )
            result = flights[tuple(x)] = self.fly(maneuver)
            s = result.summary
            if s.outcome == "surface impact":
                return np.array([1.0, 1.0, 1.0])  # far from a root: the trust region shrinks away from it
            return np.array(
                [
                    s.e_final - self.base.target_eccentricity,
                    math.log(sized_diameter(maneuver, s.max_tension_N) / maneuver.tether_diameter_m),
                    (s.clearance_m - self.base.clearance_target_m) / self.clearance_scale,
                ]
            )

        try:
            solution = solve_roots(residual, np.array([m.alpha0_deg, 0.0, 0.0]), method="hybr", options={"xtol": 1e-12})
        except (ParameterError, SimulationError):
            return None
        found = flights.get(tuple(solution.x))
        if found is None or not np.all(np.abs(residual(solution.x)) < [E_TOLERANCE, DIAMETER_RTOL, CLEARANCE_RTOL]):
            return None
        return flights[tuple(solution.x)]


def designs_on_clearance(maneuver: Maneuver, simulate_fn=simulate) -> list[ManeuverResult]:
    """Every design at `maneuver`'s spin and length that is trimmed, sized and flies with its clearance on
    the target (R_p, alpha0 and d solved together), one per alpha0 root branch found near its R_p, lightest
    first. Feasible or not: `acceptable(result, trimmed=True)` says which."""
    base = maneuver.replace(auto_size=False)
    problem = _Problem(base, simulate_fn, None)
    try:
        roots = _restore(base, problem)
    except TrimError:
        return []
    found: list[ManeuverResult] = []
    for root in roots:
        design = problem.on_clearance(root.result)
        if design is not None and not any(
            abs(wrap_deg(design.maneuver.alpha0_deg - other.maneuver.alpha0_deg)) < JOIN_ALPHA_DEG
            and abs(design.maneuver.periapsis_radius_m - other.maneuver.periapsis_radius_m) < 1.0
            for other in found
        ):
            found.append(design)
    return sorted(found, key=lambda r: r.maneuver.tether_mass_kg)


class _Branch:
    """One start's SLSQP run on one alpha0 root branch: points cached, each trimmed from the
    nearest point already trimmed on the branch; `record(ev)` sees every new point."""

    def __init__(
        self,
        problem: _Problem,
        seed: Evaluation,
        budget: int,
        record: Callable[[Evaluation], None],
        known_optima: list[Evaluation],
    ):
        self.problem, self.seed, self.budget, self.record = problem, seed, budget, record
        self.known_optima = known_optima  # of the starts before: a start that reaches one need not go on
        self.points: list[Evaluation] = []
        self.optima: list[Evaluation] = []  # each SLSQP answer, trimmed and sized
        self.cache: dict[tuple, Evaluation] = {}
        self.jacobians: dict[tuple, np.ndarray] = {}
        self.mass_scale = seed.mass_kg
        self.least_violation, self.lightest, self.since_less = math.inf, math.inf, 0

    @staticmethod
    def key(x) -> tuple:
        return tuple(np.round(np.asarray(x, dtype=float), 10))  # SLSQP's clipping to bounds moves a point by ~1e-15

    def evaluate(self, x) -> Evaluation:
        key = self.key(x)
        if key in self.cache:
            return self.cache[key]
        if len(self.points) >= self.budget:
            raise _StartBudgetExhausted
        solved = [e for e in self.points if e.ok] or [self.seed]
        warm = min(solved, key=lambda e: sum((a - b) ** 2 for a, b in zip(e.point, key, strict=True)))
        return self._keep(self.problem.trim(key, warm))

    def _keep(self, ev: Evaluation) -> Evaluation:
        self.cache[self.key(ev.point)] = ev
        self.points.append(ev)
        self.record(ev)
        self._check_progress(ev)
        return ev

    def _check_progress(self, ev: Evaluation) -> None:
        """Give up a start that reaches an earlier start's optimum, or that finds no feasible point and no
        longer nears one (e.g. a branch in compression)."""
        if ev.ok and any(
            np.abs(np.subtract(ev.point, known.point)).max() < JOIN_DISTANCE
            and abs(wrap_deg(ev.trimmed_maneuver.alpha0_deg - known.trimmed_maneuver.alpha0_deg)) < JOIN_ALPHA_DEG
            for known in self.known_optima
        ):
            raise _StartJoined
        best = min((e.mass_kg for e in self.points if e.feasible), default=None)
        if best is None:  # not feasible yet: is it nearing feasibility?
            violation = self.violation(ev)
            improved = violation < 0.99 * self.least_violation
            self.least_violation = min(self.least_violation, violation)
        else:  # feasible, but heavier than an earlier optimum: is it still getting lighter?
            lightest_known = min((e.mass_kg for e in self.known_optima), default=math.inf)
            improved = best < 0.999 * self.lightest or best < 1.01 * lightest_known
            self.lightest = min(self.lightest, best)
        self.since_less = 0 if improved else self.since_less + 1
        if self.since_less >= STALL_EVALUATIONS:
            raise _StartStalled

    def objective(self, x) -> float:
        return OBJECTIVE_WEIGHT * self.problem.mass_at(x) / self.mass_scale

    def objective_gradient(self, x) -> np.ndarray:
        return self.objective(x) * np.array([0.0, 0.0, 1.0 / x[2], 2.0])

    def constraints(self, x) -> np.ndarray:
        ev = self.evaluate(x)
        return (
            self.problem.outputs(ev.flight)[1:] if ev.ok else np.full(self.problem.constraint_count, FAILED_CONSTRAINT)
        )

    def constraint_jacobian(self, x) -> np.ndarray:
        ev = self.evaluate(x)
        key = self.key(x)
        if key not in self.jacobians:
            if not ev.ok:  # SLSQP seldom asks here; the last gradients known are the best guess
                return next(reversed(self.jacobians.values()), np.zeros((self.problem.constraint_count, 4)))
            try:
                self.jacobians[key] = self.problem.gradients(ev)
            except (ParameterError, SimulationError):  # a difference step left the allowed range or failed
                return next(reversed(self.jacobians.values()), np.zeros((self.problem.constraint_count, 4)))
        return self.jacobians[key]

    def best(self) -> Evaluation | None:
        """The lightest sized optimum, else the lightest feasible point."""
        return min((e for e in self.optima if e.feasible), key=lambda e: e.mass_kg, default=None) or min(
            (e for e in self.points if e.feasible), key=lambda e: e.mass_kg, default=None
        )

    def violation(self, ev: Evaluation) -> float:
        return -np.minimum(self.problem.outputs(ev.flight)[1:], 0.0).sum() if ev.ok else math.inf

    def centre(self) -> Evaluation:
        """Where a box is centred after a run that failed: the lightest feasible point, else the least violating."""
        feasible = [e for e in self.points if e.feasible]
        if feasible:
            return min(feasible, key=lambda e: e.mass_kg)
        return min(self.points, key=self.violation, default=self.seed)

    def _slsqp(self, centre: np.ndarray, radius: float):
        from scipy.optimize import minimize  # scipy.optimize loads with the first optimisation, not with the CLI

        box = [(max(lo, c - radius), min(hi, c + radius)) for c, (lo, hi) in zip(centre, BOUNDS, strict=True)]
        solution = minimize(
            self.objective,
            centre,
            jac=self.objective_gradient,
            method="SLSQP",
            bounds=box,
            constraints=[{"type": "ineq", "fun": self.constraints, "jac": self.constraint_jacobian}],
            options={"ftol": OBJECTIVE_WEIGHT * MASS_RTOL, "maxiter": BOX_ITERATIONS},
        )
        on_edge = any(
            min(abs(x - lo), abs(x - hi)) < 1e-9 and not (lo == b_lo or hi == b_hi) and abs(x - c) > radius / 2
            for x, c, (lo, hi), (b_lo, b_hi) in zip(solution.x, centre, box, BOUNDS, strict=True)
        )
        return solution, on_edge

    @staticmethod
    def _stalled(solution, answer: Evaluation, centre: Evaluation) -> bool:
        """SLSQP ran out of iterations where its answer's mass is its centre's to STALLED_MASS_RTOL: the flights'
        rounding (1e-10) keeps it from certifying `ftol`, not a slope it still follows; taken as its answer."""
        return solution.status == SLSQP_ITERATION_LIMIT and (
            abs(answer.mass_kg - centre.mass_kg) <= STALLED_MASS_RTOL * centre.mass_kg
        )

    def merit(self, ev: Evaluation) -> tuple:
        """Less violation first, then less mass: how a box's answer is judged against its centre."""
        violation = self.violation(ev)
        return (violation if violation > FEASIBILITY_TOLERANCE else 0.0, ev.mass_kg)

    def minimise(self) -> str:
        """SLSQP in a box (a trust region) around the sized seed: the box follows its answer while
        the answer improves (grown when it lies on the box's edge), shrinks around the best point
        when it does not; a converged answer inside its box is sized, and SLSQP is started again
        from it while that still gains. Says how it ended. Budget and interrupt exceptions propagate."""
        try:
            self.problem.gradients(self.seed)
        except (ParameterError, SimulationError) as exc:
            return f"not converged (the start root could not be differenced: {exc})"
        sized_seed = self.problem.sized(self.seed)
        if sized_seed.ok:  # strength met from the start: SLSQP's first boxes need not find the diameter
            self.seed = self._keep(sized_seed)
        centre, radius, previous_mass = self.seed, TRUST_RADIUS, math.inf
        while True:
            solution, on_edge = self._slsqp(np.array(centre.point), radius)
            answer = self.evaluate(solution.x)
            if (solution.success or self._stalled(solution, answer, centre)) and answer.ok and not on_edge:
                self.constraint_jacobian(solution.x)  # the answer's slope and alpha gradient, for its sizing
                sized = self.problem.sized(answer)
                self._keep(sized)
                if sized.ok:
                    self.optima.append(sized)
                best = self.best()
                if best is None or best.mass_kg > previous_mass * (1 - 10 * MASS_RTOL):
                    return "converged"
                centre, radius, previous_mass = best, TRUST_RADIUS / 4.0, best.mass_kg
            elif answer.ok and self.merit(answer) < self.merit(centre):  # progress: follow it
                centre, radius = answer, min(2.0 * radius, MAX_TRUST_RADIUS) if on_edge else radius
            elif self.optima:  # the check from a converged, sized answer found nothing better: it stands
                return "converged"
            else:
                radius /= 4.0
                if radius < MIN_TRUST_RADIUS:
                    return _slsqp_message(solution)
                centre = self.centre()


def _slsqp_message(solution) -> str:
    return f"not converged ({_plain(solution.message)})"


def _restore(maneuver: Maneuver, problem: _Problem) -> list:
    """Trim roots near the start: move R_p until some alpha0 reaches e_t, then keep stepping
    for `RESTORATION_LEVELS` more levels, since the first roots found (at the fold where
    e_t just becomes reachable) are often extreme ones; stop early at a level with an
    acceptable root (captured, no compression, clearance met)."""
    step = 0.25 * problem.scale_height
    current = maneuver
    direction = 0.0
    roots: list[TrimRoot] = []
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


def _starts(base: Maneuver, problem: _Problem, max_starts: int) -> list[TrimRoot]:
    """The roots to start from, found by restoration; at least one, or TrimError."""
    try:
        roots = _restore(base, problem)
    except KeyboardInterrupt:
        raise OptimizationInterrupted("interrupted while looking for a start point") from None
    starts = _start_roots(roots, max_starts)
    if not starts:
        raise TrimError("alpha0_deg: every alpha0 root at the start hits the surface")
    return starts


def _start_roots(roots: list[TrimRoot], max_starts: int) -> list[TrimRoot]:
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
    firsts: list[TrimRoot] = []
    others: list[TrimRoot] = []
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
                    best.result if best is not None and best.feasible else None,
                )
            )
        if self.time_budget_s is not None and self.elapsed_s() > self.time_budget_s:
            raise _TimeBudgetExhausted


def _run_starts(problem: _Problem, starts: list, max_evaluations: int, log: _Log) -> tuple[list[StartRun], str]:
    """One SLSQP run per start root; returns the runs and why the whole call stopped early ("" if it did not)."""
    runs: list[StartRun] = []
    for index, root in enumerate(starts, 1):
        seed = Evaluation(problem.point_of(root.result.maneuver), root.result.maneuver, root.result)
        record = functools.partial(log.record, start=index, starts=len(starts))
        converged = [r.evaluations for r in runs if r.message == "converged"]
        # a later start is a check for another local optimum: a few times what the first optimum took
        budget = min(max_evaluations, max(LATER_START_EVALUATIONS, 3 * converged[0])) if converged else max_evaluations
        branch = _Branch(problem, seed, budget, record, [r.best for r in runs if r.best is not None])
        message, stop_reason = "budget exhausted", ""
        try:
            message = branch.minimise()
        except _StartBudgetExhausted:
            pass  # this start's run ends as "budget exhausted"; the next start runs
        except _StartStalled:
            message = "stalled: neither nearer feasible nor lighter"
        except _StartJoined:
            message = "joined the optimum of an earlier start"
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


def _best(runs: list[StartRun], log: _Log, stop_reason: str) -> Evaluation:
    """The answer: the lightest of the runs' answers, else the log's best point; raises when there is none."""
    # the runs' answers are sized; the log's lightest feasible point is only as good when no run has one
    best = min((r.best for r in runs if r.best is not None), key=lambda e: e.mass_kg, default=None) or log.best()
    if best is None and stop_reason == "interrupted":
        raise OptimizationInterrupted("interrupted before any point was trimmed")
    if best is None:
        reasons = "; ".join(sorted({e.error for e in log.evaluations if e.error}))
        raise TrimError(
            "no point could be trimmed and sized: "
            + (reasons or f"{len(log.evaluations)} points tried, none reached e_t with its load sized")
        )
    return best


def _conclusion(best: Evaluation, runs: list[StartRun], stop_reason: str) -> str:
    if stop_reason:
        return stop_reason + ("" if best.feasible else "; no feasible point yet")
    if not best.feasible:
        return "infeasible: " + _why_infeasible(best)
    winner = next((r for r in runs if r.best is best), None)
    return winner.message if winner else "converged"


def _as_preset(best: Evaluation, base: Maneuver, start: Maneuver) -> Maneuver:
    """The optimum named and described as a preset that says where it came from."""
    return best.trimmed_maneuver.replace(
        name=f"{base.name.split(' (optimised')[0]} (optimised, {describe_model(base.model, base.rods, base.spring)})",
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
    """The lightest tether over spin, R_p and length, alpha0 trimmed to e_t, d sized (see the module docstring).

    Parameters
    ----------
    maneuver : Maneuver
        The start; its `auto_size` is ignored (the optimiser sizes).
    model : str
        One of MODELS; `rods` rods for the flexible model and the pinned chain (see `with_model`).
    rods : int
    progress : callable, optional
        ``progress(Progress)`` after every trimmed point.
    cancel : callable, optional
        ``cancel()`` returning True stops the search before its next flight.
    max_evaluations : int
        Trimmed points each start may take.
    max_starts : int
        Starts, one per alpha0 root near the start (the most nearly feasible first).
    time_budget_s : float, optional
        Wall seconds for the whole call, checked after every trimmed point.
    simulate_fn : callable
        ``simulate_fn(maneuver) -> ManeuverResult``; default `simulate`.

    Returns
    -------
    OptimizationResult
        The lightest feasible point found (else the least violating one), trimmed, sized and named as
        a preset, with `message` saying why it stopped: "converged", "infeasible: ...", "not
        converged (...)", "budget exhausted", "budget exhausted (time)" or "interrupted" (cancel()
        or Ctrl-C).

    Raises
    ------
    ParameterError
        `model` or `rods` is not allowed.
    OptimizationInterrupted
        Stopped (cancel() or Ctrl-C) before any point was trimmed.
    TrimError
        No alpha0 reaches e_t within 10 scale heights of the start's R_p, every start root hits
        the surface, or no point could be trimmed and sized.
    SimulationError, SimulationBudgetError
        A flight of the first trim scan failed (later failed flights are infeasible points).
    """
    base = with_model(maneuver, model, rods).replace(auto_size=False)
    problem = _Problem(base, simulate_fn, cancel)
    log = _Log(problem, progress, time_budget_s)
    starts = _starts(base, problem, max_starts)
    restoration_s = log.elapsed_s()
    problem.tension_scale = max(starts[0].result.summary.max_tension_N, 1.0)
    runs, stop_reason = _run_starts(problem, starts, max_evaluations, log)
    best = _best(runs, log, stop_reason)
    message = _conclusion(best, runs, stop_reason)
    elapsed = log.elapsed_s()
    return OptimizationResult(
        maneuver=_as_preset(best, base, maneuver),
        result=best.flight,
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


class _StartStalled(Exception):
    """One start found no feasible point and stopped nearing one."""


class _StartJoined(Exception):
    """One start reached the optimum of an earlier one."""


class _TimeBudgetExhausted(Exception):
    """The time budget of the whole call ran out."""


def _plain(message: str) -> str:
    """scipy's stop message without its pointers into the result object ("See `maxcv` for ...")."""
    head = message.split(" See ")[0].rstrip(".")
    return head[:1].lower() + head[1:]


def _violation_score(ev: Evaluation) -> float:
    v = ev.violations()
    return (
        v["clearance_m"] / max(ev.trimmed_maneuver.clearance_target_m, 1.0)
        + v["compression_N"] / max(ev.flight.summary.max_tension_N, 1.0)
        + (1.0 if v["impact"] else 0.0)
        + v["overheat_K"] / max(ev.flight.summary.tether_service_temperature_K or 1.0, 1.0)
    )


def _why_infeasible(ev: Evaluation) -> str:
    v = ev.violations()
    reasons = []
    if v["clearance_m"] > CLEARANCE_SLACK_M:
        reasons.append(f"clearance {v['clearance_m']:.0f} m short of the target")
    if ev.flight.summary.compressed:
        reasons.append(f"tether in compression (T_min = {-v['compression_N']:.1f} N)")
    if v["impact"]:
        reasons.append("surface impact")
    if v["overheat_K"] > 0:
        reasons.append(f"tether {v['overheat_K']:.0f} K above its service temperature")
    return ", ".join(reasons) or "constraints not met"
