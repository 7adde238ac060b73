"""Robust minimum-mass design: the lightest tether whose success probability, as the lower Wilson bound at a
stated confidence, is at least the asked one under dispersions.

- Common random numbers: every candidate flies the same dispersed cases. Case i draws its standard normals and
  uniforms from SeedSequence(seed, spawn_key=(i,)) in a fixed order and applies them around the candidate's own
  values (`StudySpec.random`), so candidates compare without sampling noise and the search is deterministic.
- A candidate is a geometry (tether length, spin, periapsis radius, target eccentricity e_t) and a diameter, fixed
  while its cases fly; alpha0 is trimmed (nominal flight, e_f = e_t) at that diameter.
- Its lightest diameter: a case that fails only by its strength (captured into an orbit the planet holds, no
  compression) would hold at d sqrt(F_max / breaking load) if F_max did not change with d; it changes little (it is
  the probe's drag and the spin). The diameter at which the k-th such case holds, k the fewest successes that reach
  the bound, is flown, re-trimmed, until the flown cases reach the bound: the estimate only proposes, flights decide.
- The geometry: first up to MAX_JUMPS jumps, each from the last flights: e_t moved so that the cases the bound
  needs end inside the apoapsis limit, the spin raised so that they stay taut, flown at the diameter that holds
  their F_max (a published optimum's dispersed cases escape, go slack and break, far from any robust design). Then
  a compass (pattern) search, each variable polled up and down by its step, moving to the first lighter design
  that reaches the bound, halving the steps when none does. A candidate that cannot reach it ranks by how many of
  its cases could succeed at any diameter, so the search walks toward the feasible designs.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from statistics import NormalDist

import numpy as np

from ..core.environment import G0
from ..core.errors import ParameterError
from ..core.params import Maneuver
from ..core.result import BREAK_TOLERANCE, in_compression
from ..core.summary import ISP_S, propellant_comparison
from ..design import TrimError, trim_alpha0
from . import DEFAULT_MAX_CANDIDATES
from ._engine import CASE_ERRORS, StudyProgress, open_engine
from ._montecarlo import wilson_interval
from ._spec import DEFAULT_DISPERSIONS, Dispersion, StudySpec, load_dispersions
from ._table import StudyTable

GEOMETRY = ("tether_length_m", "spin_rate_rad_s", "periapsis_radius_m", "target_eccentricity")
MIN_DEFAULT_CASES = 1000
START_ECCENTRICITY_MARGIN = 0.1  # the first e_t: this far below the eccentricity whose apoapsis is the limit
ECCENTRICITY_STEP = 0.05  # first steps of the pattern search: e_t, R_p in scale heights, l and spin as fractions
PERIAPSIS_STEP_SCALE_HEIGHTS = 0.5
RELATIVE_STEP = 0.1
MAX_JUMPS = 8  # moves toward the limit and a taut tether before the compass search (`_jump`)
SECANT_ECCENTRICITY = 0.005  # jumps this close in e_t give T_min's slope in the spin squared; a smaller move ends them
STEP_HALVINGS = 3  # the search ends when every step has been halved this often
DIAMETER_RTOL = 0.01  # a flown diameter within this of the next proposed one has converged
MAX_DIAMETER_ROUNDS = 5
SECANT_REACH = 0.2  # a secant step moves the diameter by at most this fraction
MAX_DIAMETER_M = 0.1  # the largest diameter a maneuver allows
# After capture the periapsis (in the atmosphere) is raised at apoapsis by the tether length and this many scale
# heights, where the density is e^-7 (a thousandth) of that at the capture periapsis.
RAISE_SCALE_HEIGHTS = 7.0
BUDGET_SPENT = "(--max-candidates)"  # ends the message of a search that spent its candidates
ILLUSTRATIVE = "the default dispersions are illustrative values, not published ones"


def confidence_z(confidence: float) -> float:
    """The standard normal quantile of a two-sided interval at `confidence` (1.96 at 0.95): its lower end is
    the lower bound that `monte_carlo`'s ci95 reports at 0.95."""
    return NormalDist().inv_cdf(0.5 + confidence / 2.0)


def lower_bound(successes: int, cases: int, confidence: float) -> float:
    return wilson_interval(successes, cases, confidence_z(confidence))[0]


def minimum_cases(probability: float, confidence: float) -> int:
    """The fewest cases whose lower Wilson bound can reach `probability`, every one a success: n / (n + z^2) >= p."""
    z = confidence_z(confidence)
    return math.ceil(z * z * probability / (1.0 - probability) - 1e-9)


def successes_needed(probability: float, confidence: float, cases: int) -> int:
    """The fewest successes of `cases` whose lower Wilson bound is at least `probability` (cases + 1: none)."""
    low, high = 0, cases + 1
    while low < high:
        mid = (low + high) // 2
        if mid <= cases and lower_bound(mid, cases, confidence) >= probability:
            high = mid
        else:
            low = mid + 1
    return low


def default_cases(probability: float, confidence: float) -> int:
    return max(MIN_DEFAULT_CASES, 2 * minimum_cases(probability, confidence))


def check_fraction(name: str, value) -> None:
    """A probability or confidence: ParameterError unless a number in (0, 1)."""
    if isinstance(value, bool) or not (isinstance(value, (int, float)) and 0.0 < value < 1.0):
        raise ParameterError(name, f"{value!r} is outside the allowed range: expected a number in (0, 1)")


def check_request(probability: float, confidence: float, cases: int, seed: int) -> None:
    """ParameterError, one line naming the field and its range, for anything a search cannot be asked."""
    check_fraction("probability", probability)
    check_fraction("confidence", confidence)
    least = minimum_cases(probability, confidence)
    if not isinstance(cases, int) or cases < least:
        raise ParameterError(
            "cases",
            f"{cases!r} cannot reach a lower Wilson bound of {probability:g} at {confidence:g} confidence even if "
            f"every case succeeds; expected at least {least} (n / (n + z^2) >= p, z = {confidence_z(confidence):.4g})",
        )
    if not isinstance(seed, int) or seed < 0:
        raise ParameterError("seed", f"expected a whole number >= 0, got {seed!r}")


def limit_eccentricity(maneuver: Maneuver) -> float:
    """The eccentricity whose apoapsis, from this periapsis, is the apoapsis limit of a success."""
    limit, rp = maneuver.effective_apoapsis_limit_m, maneuver.periapsis_radius_m
    return (limit - rp) / (limit + rp)


def periapsis_raise(maneuver: Maneuver) -> tuple[float, float, float]:
    """The burn at apoapsis that lifts the captured orbit's periapsis out of the atmosphere (RAISE_SCALE_HEIGHTS
    and the tether length higher): (new periapsis radius m, delta-v m/s, the orbiter's propellant kg)."""
    mu, rp, e = maneuver.body.mu_m3_s2, maneuver.periapsis_radius_m, maneuver.target_eccentricity
    raised = rp + maneuver.tether_length_m + RAISE_SCALE_HEIGHTS * maneuver.atmosphere.scale_height_m
    ra = rp * (1.0 + e) / (1.0 - e)

    def speed_at_apoapsis(periapsis: float) -> float:
        return math.sqrt(2.0 * mu * periapsis / (ra * (ra + periapsis)))

    delta_v = speed_at_apoapsis(raised) - speed_at_apoapsis(rp)
    return raised, delta_v, maneuver.orbiter_mass_kg * (math.exp(delta_v / (G0 * ISP_S)) - 1.0)


@dataclass(frozen=True)
class Candidate:
    """One geometry flown at one diameter on the common cases, and what its flights say."""

    geometry: tuple[float, ...]  # the values of GEOMETRY
    diameter_m: float
    tether_mass_kg: float
    alpha0_deg: float | None  # trimmed; None when no alpha0 reaches e_t
    successes: int
    cases: int
    lower_bound: float
    possible: int  # cases that would succeed at some diameter (the others escape, leave, compress or hit)
    needed_diameter_m: float  # where enough cases would hold, from these flights (inf: never)
    meets: bool
    note: str = ""
    maneuver: Maneuver | None = field(default=None, compare=False, repr=False)
    table: StudyTable | None = field(default=None, compare=False, repr=False)

    def rank(self) -> tuple:
        """Smaller is better: designs that reach the bound by mass, the others by how many cases could succeed."""
        if self.meets:
            return (0, self.tether_mass_kg)
        return (1 if self.alpha0_deg is not None else 2, -self.possible, self.tether_mass_kg)

    def to_dict(self) -> dict:
        return {
            **dict(zip(GEOMETRY, self.geometry, strict=True)),
            "tether_diameter_m": self.diameter_m,
            "tether_mass_kg": self.tether_mass_kg,
            "alpha0_deg": self.alpha0_deg,
            "successes": self.successes,
            "cases": self.cases,
            "lower_bound": self.lower_bound,
            "possible": self.possible,
            "meets": self.meets,
            "note": self.note,
        }


@dataclass(frozen=True)
class RobustProgress:
    """What a progress callback receives: after every chunk of cases, and when a candidate is done."""

    candidates: int  # geometries done
    max_candidates: int
    flights: int  # Monte Carlo cases flown so far, every candidate
    best_mass_kg: float | None  # the lightest design so far that reaches the bound
    study: StudyProgress | None  # the Monte Carlo in flight
    elapsed_s: float
    best: Candidate | None = None  # the best flown so far, what a stop keeps (it may not reach the bound)


class _Stopped(Exception):
    """A Monte Carlo that did not fly every case: Ctrl-C, cancel, or the cluster lost."""

    def __init__(self, stopped: str):
        super().__init__(stopped)
        self.stopped = stopped


@dataclass
class RobustResult:
    """The lightest design found that reaches the bound (or the best so far, `final` False), and its search."""

    maneuver: Maneuver | None  # the design as a preset (diameter fixed, alpha0 trimmed); None if none reached it
    best: Candidate | None  # its flights on the common cases
    probability: float
    confidence: float
    cases: int
    seed: int
    dispersions: tuple[Dispersion, ...]
    dispersion_source: str
    candidates: list[Candidate]  # every geometry and diameter flown, in order
    start: dict  # the first geometry (GEOMETRY) and diameter
    final: bool  # the search ran to its end (steps halved STEP_HALVINGS times, or its candidates spent)
    stopped: str  # "" when final; "interrupted", "cancelled", "engine lost: ..." otherwise
    message: str
    flights: int
    elapsed_s: float

    @property
    def found(self) -> bool:
        return self.best is not None and self.best.meets

    @property
    def spent(self) -> bool:
        """The search spent its candidates (`max_candidates`) before it converged."""
        return self.final and self.message.endswith(BUDGET_SPENT)

    @property
    def propellant(self) -> tuple[float, float]:
        """Delta-v (m/s) and the orbiter's propellant (kg) of a propulsive capture into the design's target orbit."""
        return propellant_comparison(self.maneuver) if self.maneuver is not None else (math.nan, math.nan)

    @property
    def raise_burn(self) -> tuple[float, float, float]:
        """The later periapsis-raise burn of the design's orbit (see `periapsis_raise`)."""
        return periapsis_raise(self.maneuver) if self.maneuver is not None else (math.nan, math.nan, math.nan)

    def to_dict(self) -> dict:
        delta_v, propellant = self.propellant
        raised, raise_dv, raise_propellant = self.raise_burn
        return {
            "found": self.found,
            "final": self.final,
            "stopped": self.stopped,
            "message": self.message,
            "probability": self.probability,
            "confidence": self.confidence,
            "cases": self.cases,
            "seed": self.seed,
            "dispersions": [d.to_dict() for d in self.dispersions],
            "dispersion_file": self.dispersion_source,
            "dispersions_note": ILLUSTRATIVE if self.dispersion_source == str(DEFAULT_DISPERSIONS) else "",
            "design": self.best.to_dict() if self.best is not None else None,
            "capture_delta_v_m_s": delta_v,
            "propellant_mass_kg": propellant,
            "raised_periapsis_radius_m": raised,
            "periapsis_raise_delta_v_m_s": raise_dv,
            "periapsis_raise_propellant_kg": raise_propellant,
            "start": self.start,
            "candidates": [c.to_dict() for c in self.candidates],
            "flights": self.flights,
            "elapsed_s": self.elapsed_s,
        }


class _Search:
    """The flights of one search (or of several probabilities, which share them): the common cases, the engine,
    and every candidate flown, by geometry and diameter."""

    def __init__(self, base: Maneuver, dispersions, cases: int, seed: int, engine, chunk_size, progress, cancel):
        self.base = base.replace(auto_size=False)  # the diameter is a design variable, never re-sized per case
        self.dispersions, self.cases, self.seed = dispersions, cases, seed
        self.engine, self.chunk_size, self.progress, self.cancel = engine, chunk_size, progress, cancel
        self.flown: dict[tuple, Candidate] = {}  # every flight of the search, by geometry and diameter
        self.seen: list[Candidate] = []  # the candidates of the current probability, judged against it
        self.polled: set[tuple] = set()  # the geometries the compass search polled (`same_point`)
        self.flights, self.geometries, self.max_candidates = 0, 0, 0
        self.best_mass: float | None = None
        self.started = time.perf_counter()

    def report(self, study: StudyProgress | None = None) -> None:
        if self.progress is not None:
            elapsed = time.perf_counter() - self.started
            done = self.flights + (study.done if study else 0)
            best = min(self.seen, key=Candidate.rank, default=None)
            self.progress(
                RobustProgress(self.geometries, self.max_candidates, done, self.best_mass, study, elapsed, best)
            )

    def note_best(self, best: Candidate) -> None:
        self.best_mass = best.tether_mass_kg if best.meets else None
        self.report()

    def fly(self, geometry: tuple, diameter: float, probability: float, confidence: float) -> Candidate:
        """The geometry at this diameter: trimmed, its common cases flown (cached: a candidate flies once)."""
        key = same_point((*geometry, diameter))
        if key not in self.flown:
            self.flown[key] = self._fly(geometry, diameter)
        judged = self._judged(self.flown[key], probability, confidence)
        self.seen.append(judged)
        return judged

    def _fly(self, geometry: tuple, diameter: float) -> Candidate:
        design = self.base.replace(**dict(zip(GEOMETRY, geometry, strict=True)), tether_diameter_m=diameter)
        mass = design.tether_mass_kg
        if self.cancel is not None and self.cancel():
            raise _Stopped("cancelled")
        try:
            trimmed = trimmed_design(design)
        except (TrimError, *CASE_ERRORS) as exc:
            note = f"no trim: {str(exc).splitlines()[0]}"
            return Candidate(geometry, diameter, mass, None, 0, self.cases, 0.0, 0, math.inf, False, note)
        spec = StudySpec.random(trimmed, self.dispersions, self.cases, self.seed)
        table = self.engine.run(spec, chunk_size=self.chunk_size, progress=self.report, cancel=self.cancel)
        if not table.complete:
            raise _Stopped(table.stopped)
        self.flights += len(table)
        needed = needed_diameters(table, diameter)
        return Candidate(
            geometry, diameter, mass, trimmed.alpha0_deg, table.successes, len(table), 0.0,
            int(np.isfinite(needed).sum()), math.inf, False, maneuver=trimmed, table=table,
        )  # fmt: skip

    def _judged(self, flown: Candidate, probability: float, confidence: float) -> Candidate:
        """The flown candidate against one asked probability: its bound, and the diameter that would reach it."""
        if flown.table is None:
            return flown
        k = successes_needed(probability, confidence, self.cases)
        needed = np.sort(needed_diameters(flown.table, flown.diameter_m))
        next_diameter = float(needed[k - 1]) if k <= len(needed) else math.inf
        bound = lower_bound(flown.successes, flown.cases, confidence)
        meets = bound >= probability
        note = "" if math.isfinite(next_diameter) else (
            f"only {flown.possible} of {flown.cases} cases can succeed at any diameter; {k} are needed"
        )  # fmt: skip
        return replace(flown, lower_bound=bound, needed_diameter_m=next_diameter, meets=meets, note=note)


def same_point(values: tuple) -> tuple:
    """The values rounded to 12 significant digits: a step and its reverse land on the point they left."""
    return tuple(float(f"{v:.12g}") for v in values)


def trimmed_design(design: Maneuver) -> Maneuver:
    """The design with alpha0 trimmed: of the roots of e_f = e_t that fly through taut (captured or broken, not
    compressed, no impact), the one with the smallest F_max. Not trim's default rule: the clearance target is a
    deterministic design's constraint, not part of a success."""
    roots = [r for r in trim_alpha0(trimmed_as(design)).roots if r.result.summary.outcome in ("captured", "break")]
    if not roots:
        raise TrimError(f"alpha0_deg: every alpha0 with e_f = {design.target_eccentricity:g} compresses or hits")
    return design.replace(
        alpha0_deg=min(roots, key=lambda r: r.result.summary.max_tension_N).result.maneuver.alpha0_deg
    )


def trimmed_as(design: Maneuver) -> Maneuver:
    """The flight a design is trimmed on: itself; a guided design unguided, with the geometric mean of its probe
    areas before and after the jettison, so that its nominal flight jettisons mid-pass and the guidance's
    authority (a factor 1 / (1 - fraction) in drag) is centred in log density, as the dispersions are."""
    if design.guidance == "off":
        return design
    mean_area = design.probe_area_m2 * math.sqrt(1.0 - design.jettison_area_fraction)
    return design.replace(guidance="off", probe_area_m2=mean_area)


def needed_diameters(table: StudyTable, diameter: float) -> np.ndarray:
    """Per case, the diameter at which it would hold (F_max taken as independent of the diameter), or inf for a
    case no diameter saves: an error, an impact, an escape, an apoapsis beyond the limit, or compression."""
    outcome = table.column("outcome")
    apoapsis = table.column("apoapsis_radius_m")
    limit = table.spec.base.effective_apoapsis_limit_m
    ratio = table.column("max_tension_over_breaking_load")
    t_min, load = table.column("min_tension_N"), table.column("breaking_load_N")
    saved = np.array(
        [
            o in ("captured", "break") and np.isfinite(a) and a <= limit and not in_compression(t, b)
            for o, a, t, b in zip(outcome, apoapsis, t_min, load, strict=True)
        ],
        dtype=bool,
    )
    with np.errstate(invalid="ignore"):
        return np.where(saved, diameter * np.sqrt(np.maximum(ratio, 0.0) / (1.0 + BREAK_TOLERANCE)), math.inf)


def _lightest(search: _Search, geometry: tuple, diameter: float, probability: float, confidence: float, incumbent):
    """The geometry's lightest flown diameter that reaches the bound, from a first flight at `diameter`; a geometry
    whose first flight predicts no lighter design than the incumbent is not flown further (the first flight's
    candidate comes back). Without one that reaches the bound, the last flight."""
    flown = search.fly(geometry, diameter, probability, confidence)
    if incumbent is not None and incumbent.meets and not _may_beat(flown, incumbent):
        return flown
    best, previous = (flown if flown.meets else None), None
    for _ in range(MAX_DIAMETER_ROUNDS):
        proposed = _next_diameter(flown, previous)
        if flown.meets and proposed >= flown.diameter_m * (1.0 - DIAMETER_RTOL):
            break  # reaches the bound, and no thinner diameter would
        if not proposed <= MAX_DIAMETER_M:
            break
        previous, flown = flown, search.fly(geometry, proposed, probability, confidence)
        if flown.meets and (best is None or flown.tether_mass_kg < best.tether_mass_kg):
            best = flown
    return best or flown


def _next_diameter(flown: Candidate, previous: Candidate | None) -> float:
    """The diameter to fly next: where the diameter these flights propose equals the flown one (F_max grows a
    little with the tether's mass), by the secant through the last two flights, or the proposal itself; below
    the bound, always thicker than the flown one."""
    proposed = flown.needed_diameter_m
    if previous is not None and math.isfinite(proposed) and math.isfinite(previous.needed_diameter_m):
        miss, last_miss = proposed - flown.diameter_m, previous.needed_diameter_m - previous.diameter_m
        if miss != last_miss:
            secant = flown.diameter_m - miss * (flown.diameter_m - previous.diameter_m) / (miss - last_miss)
            # within a fifth of the flown diameter: the trim's root may change on the way, and the secant with it
            proposed = min(
                max(secant, (1.0 - SECANT_REACH) * flown.diameter_m), (1.0 + SECANT_REACH) * flown.diameter_m
            )
    if not flown.meets:
        proposed = max(proposed, flown.diameter_m * (1.0 + DIAMETER_RTOL))
    return proposed


def _may_beat(flown: Candidate, incumbent: Candidate) -> bool:
    """Whether the diameter these flights propose would be lighter than the incumbent."""
    predicted = flown.tether_mass_kg * (flown.needed_diameter_m / flown.diameter_m) ** 2
    return predicted < incumbent.tether_mass_kg


def drag_periapsis_slope(base: Maneuver) -> float:
    """dR_p / de_t (m) that keeps the drag's share of the capture: a lower e_t needs dv = de / (de/dv) more, and
    the drag delta-v (about the capture's) grows by dR_p / H as the periapsis drops (de/dv = 2 v_p r_p / mu)."""
    mu, rp, e = base.body.mu_m3_s2, base.periapsis_radius_m, base.target_eccentricity
    de_dv = 2.0 * math.sqrt(mu * (1.0 + e) / rp) * rp / mu
    return base.atmosphere.scale_height_m / (de_dv * propellant_comparison(base)[0])


def _directions(base: Maneuver) -> list[tuple[float, ...]]:
    """The first steps of the pattern search, one per variable (polled + and -, e_t first): e_t with the periapsis
    that keeps the drag (the feasible designs lie along it), R_p alone, the spin and the length."""
    slope = drag_periapsis_slope(base)
    return [
        (0.0, 0.0, slope * ECCENTRICITY_STEP, ECCENTRICITY_STEP),
        (0.0, 0.0, PERIAPSIS_STEP_SCALE_HEIGHTS * base.atmosphere.scale_height_m, 0.0),
        (0.0, RELATIVE_STEP * abs(base.spin_rate_rad_s), 0.0, 0.0),
        (RELATIVE_STEP * base.tether_length_m, 0.0, 0.0, 0.0),
    ]


def _toward_the_limit(
    search: _Search, flown: Candidate, probability: float, confidence: float, previous: Candidate | None = None
) -> tuple | None:
    """The flights' geometry with e_t moved (and R_p along `drag_periapsis_slope`) so that as many of its cases'
    e_f as the bound needs would fall below the limit's eccentricity, if the spread of e_f stays as flown, and the
    spin raised (`_taut_spin`, with the `previous` flights) so that as many would stay taut; None when it cannot say (no flights, or too few
    cases with a final orbit), the move is not allowed, or it is too small to matter."""
    if flown.table is None:
        return None
    e_final = np.nan_to_num(flown.table.column("e_final"), nan=np.inf)
    share = min(successes_needed(probability, confidence, flown.cases) / flown.cases, 1.0)
    high = float(np.quantile(e_final, share))
    if not np.isfinite(high):
        return None
    length, spin, periapsis, eccentricity = flown.geometry
    limit = limit_eccentricity(search.base.replace(periapsis_radius_m=periapsis))
    change = limit - high - 0.5 * ECCENTRICITY_STEP  # half a step inside: the pattern search refines it
    spin = _taut_spin(flown, share, previous)
    moved = (length, spin, periapsis + drag_periapsis_slope(search.base) * change, eccentricity + change)
    small = abs(change) <= SECANT_ECCENTRICITY and abs(moved[1] - flown.geometry[1]) <= DIAMETER_RTOL * abs(spin)
    return moved if _allowed(search.base, moved) and not small else None


def _taut_spin(flown: Candidate, share: float, previous: Candidate | None) -> float:
    """The spin at which the `share` of the flights' cases with the highest T_min would have T_min >= 0, T_min
    taken as linear in the spin squared. Its slope: the secant from the `previous` flights, when they differ little
    in e_t (the drag's push changes with it); else the spin tension's, m_red l, steeper than a pass of seconds
    gives (the tether does not settle to it), so that move falls short of taut, never past it (where the trim's
    root may jump), and the next one takes the secant."""
    length, spin, _, eccentricity = flown.geometry
    low = _lowest_tension(flown, share)
    m = flown.maneuver
    if not low < 0.0 or m is None:
        return spin
    slope = m.orbiter_mass_kg * m.probe_mass_kg / (m.orbiter_mass_kg + m.probe_mass_kg) * length
    if (
        previous is not None
        and previous.table is not None
        and previous.geometry[1] != spin
        and abs(previous.geometry[3] - eccentricity) <= SECANT_ECCENTRICITY
    ):
        secant = (low - _lowest_tension(previous, share)) / (spin**2 - previous.geometry[1] ** 2)
        slope = min(secant, slope) if secant > 0.0 else slope
    return math.sqrt(spin**2 - low / slope)


def _holding_diameter(flown: Candidate, probability: float, confidence: float) -> float:
    """The diameter at which as many of the flights' cases as the bound needs would hold their F_max, whatever else
    they do (the tether's mass changes the flight: the geometry is moved at the diameter it will have)."""
    assert flown.table is not None
    share = min(successes_needed(probability, confidence, flown.cases) / flown.cases, 1.0)
    ratio = float(np.quantile(np.nan_to_num(flown.table.column("max_tension_over_breaking_load"), nan=0.0), share))
    return min(flown.diameter_m * math.sqrt(max(ratio, 0.0) / (1.0 + BREAK_TOLERANCE)), MAX_DIAMETER_M) or (
        flown.diameter_m
    )


def _lowest_tension(flown: Candidate, share: float) -> float:
    """The T_min (N) above which the `share` of the flights' cases lie (a case that failed to fly: +inf)."""
    assert flown.table is not None
    return float(np.quantile(np.nan_to_num(flown.table.column("min_tension_N"), nan=np.inf), 1.0 - share))


def _allowed(base: Maneuver, geometry: tuple) -> bool:
    """A geometry worth flying: a positive length, a periapsis above the surface, 0 < e_t below the limit's."""
    length, spin, periapsis, eccentricity = geometry
    if length <= 0 or periapsis <= base.body.radius_m or not -1 <= spin <= 1:
        return False
    return 0 < eccentricity < limit_eccentricity(base.replace(periapsis_radius_m=periapsis))


def _pattern_search(search: _Search, run: _Run) -> str:
    """Move `run.best` to the lightest design the compass search finds; why it stopped."""
    directions = _directions(search.base)
    polls = [(i, sign) for i in range(len(directions)) for sign in (-1.0, 1.0)]
    scale = 1.0
    first = _lightest(search, run.start_geometry, run.start_diameter, run.probability, run.confidence, None)
    search.geometries += 1
    run.best = _jump(search, run, first)
    search.note_best(run.best)
    for _ in range(STEP_HALVINGS + 1):
        while True:
            for index, sign in list(polls):
                if search.geometries >= search.max_candidates:
                    return f"stopped after {search.geometries} candidates {BUDGET_SPENT}"
                step = directions[index]
                geometry = tuple(g + sign * scale * d for g, d in zip(run.best.geometry, step, strict=True))
                if not _allowed(search.base, geometry):
                    continue
                search.geometries += same_point(geometry) not in search.polled  # polled before: nothing new flies
                search.polled.add(same_point(geometry))
                candidate = _lightest(search, geometry, run.best.diameter_m, run.probability, run.confidence, run.best)
                if candidate.rank() < run.best.rank():
                    run.best = candidate
                    search.note_best(candidate)
                    polls.remove((index, sign))
                    polls.insert(0, (index, sign))  # a direction that paid is tried first again
                    break
                search.report()
            else:
                break
        scale /= 2.0
    return f"converged: no lighter design one step away at {2.0 * scale:g} of the first steps"


def _jump(search: _Search, run: _Run, first: Candidate) -> Candidate:
    """Before the compass search, up to MAX_JUMPS moves `_toward_the_limit` (at the diameter that holds the cases
    flown), each from the last flown geometry, while none reaches the bound: the published optima sit far from the
    robust designs (their dispersed cases escape and go slack), farther than the compass steps walk in a budget.
    The best flown, `first` included."""
    best, last, previous = first, first, None
    for _ in range(MAX_JUMPS):
        moved = _toward_the_limit(search, last, run.probability, run.confidence, previous)
        if best.meets or moved is None or search.geometries >= search.max_candidates:
            break
        diameter = _holding_diameter(last, run.probability, run.confidence)
        previous, last = last, _lightest(search, moved, diameter, run.probability, run.confidence, None)
        search.geometries += 1
        best = min(best, last, key=Candidate.rank)
    return best


@dataclass
class _Run:
    """One asked probability's search: where it starts, and its best design so far."""

    probability: float
    confidence: float
    start_geometry: tuple
    start_diameter: float
    best: Candidate | None = None


def _source(dispersions) -> str:
    if dispersions is None:
        return str(DEFAULT_DISPERSIONS)
    return str(dispersions) if isinstance(dispersions, (str, Path)) else "given in Python (not a file)"


def start_geometry(base: Maneuver) -> tuple[float, ...]:
    """Where the search starts: the preset's length and spin; e_t START_ECCENTRICITY_MARGIN below the limit's
    eccentricity (or the preset's, if lower), the periapsis moved with it along `drag_periapsis_slope` (and, guided,
    lower by the scale heights that make up for the mean area's lesser drag)."""
    eccentricity = min(base.target_eccentricity, limit_eccentricity(base) - START_ECCENTRICITY_MARGIN)
    periapsis = base.periapsis_radius_m + drag_periapsis_slope(base) * (eccentricity - base.target_eccentricity)
    if base.guidance != "off":  # as deep as the drag of the mean area it is trimmed on (`trimmed_as`) needs
        periapsis -= 0.5 * base.atmosphere.scale_height_m * math.log(1.0 / (1.0 - base.jettison_area_fraction))
    return base.tether_length_m, base.spin_rate_rad_s, periapsis, eccentricity


def design_preset(base: Maneuver, result: RobustResult) -> Maneuver | None:
    """The best design as a preset, its name and description saying what it reaches and on which cases."""
    best = result.best
    if best is None or best.maneuver is None:
        return None
    note = f" ({ILLUSTRATIVE})" if result.dispersion_source == str(DEFAULT_DISPERSIONS) else ""
    reached = (
        f"success lower Wilson bound {best.lower_bound:.4f} at {result.confidence:g} confidence "
        f"({best.successes} of {best.cases} dispersed cases, seed {result.seed}, dispersions from "
        f"{result.dispersion_source}{note})"
    )
    if best.maneuver.guidance != "off":
        reached += f", guided: the probe jettisons {best.maneuver.jettison_area_fraction:g} of its drag area"
    if result.final and best.meets:
        name = f"{base.name} (robust: P(success) >= {result.probability:g} at {result.confidence:g} confidence)"
        text = f"Robust minimum-mass design from tetherviz robust: {reached}."
    else:
        why = result.stopped or ("no design reached the bound" if not best.meets else "not final")
        name = f"{base.name} (PARTIAL: robust search {why}, not a robust design)"
        text = f"PARTIAL, not final: the best design when tetherviz robust stopped ({why}): {reached}."
    confirm = " Confirm it with tetherviz montecarlo on seeds the search never saw."
    return best.maneuver.replace(name=name, description=f"{text}{confirm} {base.description}".strip())


def robust_curve(
    maneuver: Maneuver,
    probabilities,
    confidence: float = 0.95,
    cases: int | None = None,
    seed: int = 0,
    dispersions: str | Path | tuple[Dispersion, ...] | None = None,
    *,
    max_candidates: int = DEFAULT_MAX_CANDIDATES,
    scheduler: str | None = None,
    workers: int | None = None,
    chunk_size: int | None = None,
    progress: Callable[[RobustProgress], None] | None = None,
    cancel: Callable[[], bool] | None = None,
    engine=None,
    guidance: bool = False,
) -> list[RobustResult]:
    """`robust` for each probability (ascending), on one set of common cases: each search starts from the
    previous one's design and reuses its flights. An interrupted search is the last result (final False).
    `guidance` flies every case with the jettison guidance (`guidance = "jettison"`, the maneuver's fraction);
    a maneuver that has it already is guided anyway."""
    if not probabilities:
        raise ParameterError("probability", "expected at least one probability in (0, 1)")
    for p in probabilities:
        check_fraction("probability", p)
    check_fraction("confidence", confidence)
    probabilities = sorted(float(p) for p in probabilities)
    cases = default_cases(probabilities[-1], confidence) if cases is None else cases
    for p in probabilities:
        check_request(p, confidence, cases, seed)
    if max_candidates < 1:
        raise ParameterError("max_candidates", f"expected at least 1 candidate, got {max_candidates}")
    if guidance:
        maneuver = maneuver.replace(guidance="jettison")
    source = _source(dispersions)
    if dispersions is None or isinstance(dispersions, (str, Path)):
        dispersions = load_dispersions(dispersions)
    dispersions = StudySpec.random(maneuver, dispersions, 1, seed).dispersions  # checked, in the order of names
    if engine is None:
        with open_engine(scheduler, workers) as opened:
            return _curve(maneuver, probabilities, confidence, cases, seed, dispersions, source, max_candidates,
                          opened, chunk_size, progress, cancel)  # fmt: skip
    return _curve(maneuver, probabilities, confidence, cases, seed, dispersions, source, max_candidates,
                  engine, chunk_size, progress, cancel)  # fmt: skip


def _curve(base, probabilities, confidence, cases, seed, dispersions, source, max_candidates, engine, chunk_size,
           progress, cancel) -> list[RobustResult]:  # fmt: skip
    search = _Search(base, dispersions, cases, seed, engine, chunk_size, progress, cancel)
    geometry, diameter = start_geometry(base), base.tether_diameter_m
    results = []
    for probability in probabilities:
        run = _Run(probability, confidence, geometry, diameter)
        search.geometries, search.max_candidates, search.best_mass, search.seen = 0, max_candidates, None, []
        started = time.perf_counter()
        try:
            message, stopped = _pattern_search(search, run), ""
        except _Stopped as exc:
            message, stopped = f"stopped: {exc.stopped}", exc.stopped
        except KeyboardInterrupt:
            message, stopped = "stopped: interrupted", "interrupted"
        best = min(search.seen, key=Candidate.rank, default=None)  # the incumbent, or a lighter flight of a stopped one
        result = RobustResult(
            None, best, probability, confidence, cases, seed, dispersions, source, search.seen,
            {**dict(zip(GEOMETRY, geometry, strict=True)), "tether_diameter_m": diameter}, not stopped, stopped, message,
            search.flights, time.perf_counter() - started,
        )  # fmt: skip
        result.maneuver = design_preset(base, result)
        results.append(result)
        if stopped:
            break
        if best is not None and best.meets:  # the next probability starts from this design
            geometry, diameter = best.geometry, best.diameter_m
    return results


def robust(
    maneuver: Maneuver,
    probability: float = 0.99,
    confidence: float = 0.95,
    cases: int | None = None,
    seed: int = 0,
    dispersions: str | Path | tuple[Dispersion, ...] | None = None,
    **options,
) -> RobustResult:
    """The lightest tether whose success probability, as the lower Wilson bound at `confidence`, is at least
    `probability` under the dispersions; the search is in the module docstring.

    Parameters
    ----------
    maneuver : Maneuver
        The starting design: its length, spin and periapsis start the search, its diameter the first flight;
        e_t starts START_ECCENTRICITY_MARGIN below the eccentricity whose apoapsis is the limit of a success.
    probability, confidence : float
        In (0, 1): the asked success probability and the confidence of its lower Wilson bound.
    cases : int, optional
        Common dispersed cases every candidate flies; at least `minimum_cases` (the fewest that can reach the
        bound at all); default `default_cases`.
    seed : int
        Seed of the common cases, a whole number >= 0: the same seed gives the same search and design.
    dispersions : tuple of Dispersion, str or Path, optional
        What is dispersed and how, or a TOML file of it; default presets/dispersions/default.toml (illustrative).
    **options
        max_candidates (geometries flown at most), scheduler, workers, chunk_size, progress (a callable of
        `RobustProgress`), cancel, engine: as for `robust_curve` and `monte_carlo`; guidance (True: every case
        flies the jettison guidance, and the design carries it).

    Returns
    -------
    RobustResult
        The design as a preset (None when no candidate was flown), its flights, every candidate, and whether the
        search ended by itself (`final`) or was stopped (Ctrl-C, cancel, a lost cluster): its best so far.

    Raises
    ------
    ParameterError
        A probability or confidence outside (0, 1), too few cases, a bad seed or dispersion file.
    EngineError
        The cluster cannot be started or reached, or has no workers.
    """
    return robust_curve(maneuver, [probability], confidence, cases, seed, dispersions, **options)[0]


CURVE_COLUMNS = (
    "model", "rods", "probability", "confidence", "cases", "seed", "found", "final", "tether_mass_kg", "tether_diameter_m",
    *GEOMETRY, "alpha0_deg", "successes", "lower_bound", "propellant_mass_kg", "capture_delta_v_m_s",
    "periapsis_raise_delta_v_m_s", "periapsis_raise_propellant_kg", "dispersion_file",
)  # fmt: skip


def curve_rows(results: list[RobustResult]) -> list[dict]:
    """One row per probability of a trade curve: the design's mass and geometry against the propellant."""
    rows = []
    for r in results:
        best, data = r.best, r.to_dict()
        design = best.to_dict() if best is not None else {}
        m = r.maneuver
        rows.append(
            {
                "model": m.model if m is not None else "",
                "rods": m.rods if m is not None else 0,
                **{k: data[k] for k in ("probability", "confidence", "cases", "seed", "found", "final")},
                **{k: design.get(k) for k in ("tether_mass_kg", "tether_diameter_m", *GEOMETRY, "alpha0_deg")},
                **{k: design.get(k) for k in ("successes", "lower_bound")},
                **{k: data[k] for k in CURVE_COLUMNS[-5:-1]},
                "dispersion_file": r.dispersion_source,
            }
        )
    return rows


def write_curve(results: list[RobustResult], path) -> Path:
    """The trade curve as Parquet (whole or not at all)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from ..core.files import atomic_write

    sink = pa.BufferOutputStream()
    pq.write_table(pa.Table.from_pylist(curve_rows(results)), sink)
    return atomic_write(path, sink.getvalue().to_pybytes())


def plot_robust_curve(curves: dict[str, list[RobustResult]], path) -> Path:
    """Tether mass against the asked probability (in nines), one line per model, beside the propellant of a
    propulsive capture into each design's target orbit."""
    from matplotlib.figure import Figure

    from ._plots import _save

    fig = Figure(figsize=(8.0, 5.0))
    ax = fig.add_subplot()
    for (label, results), marker in zip(curves.items(), "os^D", strict=False):
        found = [(r, r.best) for r in results if r.found and r.best is not None]
        if not found:  # a model with no design at any probability has no line to draw
            continue
        nines = [-math.log10(1.0 - r.probability) for r, _ in found]
        masses = [best.tether_mass_kg for _, best in found]
        line = ax.plot(nines, masses, marker=marker, label=f"tether, {label}")[0]
        ax.plot(nines, [r.propellant[1] for r, _ in found], ls="--", color=line.get_color(), marker=marker,
                mfc="none", label=f"propellant of a propulsive capture, {label}")  # fmt: skip
        for x, mass, (_, best) in zip(nines, masses, found, strict=True):
            ax.annotate(f"e_t {best.geometry[3]:.3f}", (x, mass), textcoords="offset points", xytext=(4, -12),
                        fontsize=8)  # fmt: skip
    first = next(iter(curves.values()))[0]
    ticks = sorted({-math.log10(1.0 - r.probability) for results in curves.values() for r in results})
    ax.set_xticks(ticks, [f"{1.0 - 10.0**-t:g}" for t in ticks])
    ax.set_xlabel(f"asked success probability (lower Wilson bound at {first.confidence:g} confidence)")
    ax.set_ylabel("mass (kg)")
    base = first.maneuver.name.split(" (")[0] if first.maneuver is not None else ""
    ax.set_title(f"Robust minimum mass: {base}, {first.cases} common cases, seed {first.seed}", fontsize=10)
    note = f"dispersions: {Path(first.dispersion_source).name}"
    if first.dispersion_source == str(DEFAULT_DISPERSIONS):
        note += f" ({ILLUSTRATIVE})"
    fig.text(0.01, 0.01, note, fontsize=7)
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:  # a curve with no design has nothing to name
        ax.legend(fontsize=8)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return _save(fig, path)
