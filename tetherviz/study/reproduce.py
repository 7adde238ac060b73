"""`tetherviz reproduce`: the published study rerun end to end, and its Markdown report.

`reproduce()` computes everything into a `Reproduction`: the published rigid optima flown as
given; rigid optimisations started away from them; the flexible study (3 rods; spring start;
N = 3, 10, 20); flexible optimisations (3 and 10 rods). `report_markdown()` formats it without
flying anything, published values (`tetherviz.study.published`) beside reproduced ones, and
judges every statement by a stated criterion applied to that run's numbers (`Verdict`): it says
"reproduced" only where the criterion holds. Nothing here tunes the model.
"""

from __future__ import annotations

import hashlib
import math
import platform
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from .._version import __version__
from ..core.dynamics import build_system
from ..core.maneuver import simulate
from ..core.params import Maneuver, with_model
from ..core.presets import load_preset
from ..core.result import COMPRESSION_TOLERANCE, ManeuverResult, in_compression
from ..design.acceptance import CLEARANCE_SLACK_M, ECCENTRICITY_TOLERANCE
from ..design.optimize import METHOD, OptimizationResult, maneuver_kind, optimize
from ..design.trim import TrimError
from ._corridor import CorridorResult, corridor
from ._design_map import DesignMap, design_map, plot_design_map
from ._engine import open_engine, require_whole
from .published import (
    CASES,
    PUBLISHED_FLEXIBLE_FLIGHT,
    PUBLISHED_FLEXIBLE_OPTIMUM,
    PUBLISHED_FORCE_RISE_PCT,
    PUBLISHED_RIGID,
    PUBLISHED_SPIN_MATCHING,
    TITLE,
)

PASS_FRACTION = 0.01  # "during the pass": dynamic pressure at the probe above 1 % of its peak
FLEXIBLE_VARIANTS = ((3, "unstretched"), (3, "prestretched"), (10, "unstretched"), (20, "unstretched"))
PARTS = (
    "Model settings",
    "1. Published rigid optima, flown",
    "2. Rigid minimum-mass optimisation",
    "3. Flexible study: the rigid optima flown with hinged rods",
    "4. Flexible minimum-mass optimisation",
    "5. Capture corridors of the published designs",
    "6. Design maps: a coarse global scan around the rigid optima",
)
DESIGN_MAP_SPAN = 0.2  # spin and length each scanned over the optimum's times 1 +- this
DESIGN_MAP_POINTS = 5  # per axis


def away_from_optimum(m: Maneuver) -> Maneuver:
    """Issue 3's start: length -15 %, spin +15 %, periapsis +5 km (alpha0 is trimmed by optimize)."""
    return m.replace(
        tether_length_m=0.85 * m.tether_length_m,
        spin_rate_rad_s=1.15 * m.spin_rate_rad_s,
        periapsis_radius_m=m.periapsis_radius_m + 5e3,
    )


def bending(result: ManeuverResult) -> dict:
    """Largest spread of the rod angles (deg) during the pass and after it, and the pass window."""
    h = result.history
    spread = h.rod_angle_spread_deg()
    q = h.dynamic_pressure_at_probe_Pa
    in_pass = np.flatnonzero(q >= PASS_FRACTION * q.max())
    first, last = in_pass[0], in_pass[-1]
    after = spread[last + 1 :]
    return {
        "during_deg": float(spread[first : last + 1].max()),
        "after_deg": float(after.max()) if after.size else 0.0,
        "pass_s": (float(h.time_s[first]), float(h.time_s[last])),
    }


def flight_row(rigid: ManeuverResult, flexible: ManeuverResult) -> dict:
    """A flexible flight against the rigid flight of the same maneuver."""
    r, f = rigid.summary, flexible.summary
    bend = bending(flexible)
    return {
        "f_max_change_pct": 100.0 * (f.max_tension_N / r.max_tension_N - 1.0),
        "e_rigid": r.e_final,
        "e_flexible": f.e_final,
        "bending_during_deg": bend["during_deg"],
        "bending_after_deg": bend["after_deg"],
        "normal_orbiter_N": f.max_normal_at_orbiter_N,
        "normal_probe_N": f.max_normal_at_probe_N,
        "t_min_N": f.min_tension_N,
        "spin_before_N": f.spin_tension_before_N,
        "spin_after_N": f.spin_tension_after_N,
        "outcome": f.outcome,
        "captured": f.captured,
    }


def _flexible(m: Maneuver, rods: int, spring: str = "unstretched") -> Maneuver:
    return with_model(m.replace(spring=spring), "flexible", rods)


def _alpha0_equivalent_deg(m: Maneuver, e_shift: float) -> float:
    """The change of alpha0 that shifts the rigid e_f by as much (d e_f / d alpha0 by +-0.01 deg)."""
    up = simulate(m.replace(alpha0_deg=m.alpha0_deg + 0.01)).summary.e_final
    down = simulate(m.replace(alpha0_deg=m.alpha0_deg - 0.01)).summary.e_final
    return abs(e_shift) / abs((up - down) / 0.02)


# --- computing ---------------------------------------------------------------------------------------------------


@dataclass
class Reproduction:
    """Everything `reproduce()` computes; `report_markdown()` formats it without flying anything."""

    published: dict[str, Maneuver]  # the published rigid optima as presets (alpha0 trimmed), by case
    gauss_points_per_rod: int  # of a flexible run (Mars matched, 3 rods)
    spring_time_constant_s: float  # sqrt(m_red / K_s) of that run
    rigid_flights: dict[str, ManeuverResult]  # part 1: the published rigid optima flown as given
    rigid_optima: dict[str, OptimizationResult]  # part 2: rigid optimisation from away_from_optimum
    rigid_optima_from_published: dict[str, OptimizationResult]  # part 2: the same from the published optimum
    flexible_flights: dict[tuple[str, int, str], ManeuverResult]  # part 3: by (case, rods, spring start)
    alpha0_equivalent_deg: float  # part 3: alpha0 change giving the rigid Mars matched tether its flexible e_f shift
    flexible_optima: dict[tuple[str, int], OptimizationResult]  # part 4: by (case, rods 3 or 10)
    corridors: dict[tuple[str, str], CorridorResult] = field(default_factory=dict)  # part 5: by (case, design)
    design_maps: dict[str, DesignMap] = field(default_factory=dict)  # part 6: around each rigid optimum of part 2
    failures: dict[str, str] = field(default_factory=dict)  # part 4: case -> why its flexible optimisation failed
    part_times_s: dict[str, float] = field(default_factory=dict)  # by part title (PARTS)
    elapsed_s: float = 0.0
    version: str = __version__
    code_fingerprint: str = field(default_factory=lambda: code_fingerprint())
    python_version: str = field(default_factory=platform.python_version)
    generated_utc: datetime = field(default_factory=lambda: datetime.now(UTC))

    def flight(self, case: str, rods: int = 3, spring: str = "unstretched") -> dict:
        """`flight_row` of a part-3 flight against the rigid flight of the same case."""
        return flight_row(self.rigid_flights[case], self.flexible_flights[case, rods, spring])


def _optimize(maneuver: Maneuver, **options) -> OptimizationResult:
    """optimize(), except that Ctrl-C, which one optimisation takes as "stop with the best point",
    stops the whole reproduction."""
    found = optimize(maneuver, **options)
    if found.message.startswith("interrupted"):
        raise KeyboardInterrupt
    return found


def _flexible_optimisation(published: dict[str, Maneuver], rigid_optima: dict) -> tuple[dict, dict]:
    found, failures = {}, {}
    for name in published:
        try:
            found[name, 3] = _optimize(rigid_optima[name].maneuver, model="flexible", rods=3)
            found[name, 10] = _optimize(found[name, 3].maneuver, model="flexible", rods=10, max_starts=1)
        except TrimError as exc:
            failures[name] = str(exc)
            found.pop((name, 3), None)
    return found, failures


# What decides the report's numbers: a change to any of these makes the committed report stale.
FINGERPRINTED = ("core/*.py", "design/*.py", "study/*.py", "data/*.toml", "presets/*.toml")


def code_fingerprint() -> str:
    """A short hash of the code and data the report is computed from (`FINGERPRINTED`)."""
    package = Path(__file__).resolve().parent.parent
    digest = hashlib.sha256()
    for path in sorted(p for pattern in FINGERPRINTED for p in package.glob(pattern)):
        digest.update(path.relative_to(package).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


CORRIDOR_DESIGNS = ("published rigid optimum", "rigid optimum (part 2)", "3-rod flexible optimum (part 4)")


def _corridors(published: dict[str, Maneuver], rigid_optima: dict, flexible_optima: dict) -> dict:
    """The corridor of every design of the study, all flown on one embedded Dask cluster."""
    designs = {}
    for name, m in published.items():
        designs[name, CORRIDOR_DESIGNS[0]] = m
        designs[name, CORRIDOR_DESIGNS[1]] = rigid_optima[name].maneuver
        if (name, 3) in flexible_optima:
            designs[name, CORRIDOR_DESIGNS[2]] = flexible_optima[name, 3].maneuver
    with open_engine() as engine:
        found = {}
        for key, m in designs.items():
            found[key] = corridor(m, engine=engine)
            require_whole(f"the corridor of {key[0]}, {key[1]}", found[key].complete, found[key].table.stopped)
        return found


def _design_maps(rigid_optima: dict) -> dict[str, DesignMap]:
    """The lightest trimmed, sized design on the clearance target at every spin x length around each optimum."""
    found = {}
    with open_engine() as engine:
        for name, opt in rigid_optima.items():
            found[name] = design_map(opt.maneuver, span=DESIGN_MAP_SPAN, points=DESIGN_MAP_POINTS, engine=engine)
            require_whole(f"the design map of {name}", found[name].complete, found[name].stopped)
    return found


def design_map_figure_name(case: str) -> str:
    """The file (beside the report, under figures/) of a case's design map."""
    return f"figures/design-map-{case}.png"


def write_design_map_figures(r: Reproduction, folder: str | Path) -> list[Path]:
    """Each case's design map as a PNG under `folder` (the report's own folder)."""
    (Path(folder) / design_map_figure_name("x")).parent.mkdir(exist_ok=True)
    return [
        plot_design_map(
            found, Path(folder) / design_map_figure_name(name), r.rigid_optima[name].result.summary.tether_mass_kg
        )
        for name, found in r.design_maps.items()
    ]


def reproduce(log: Callable[[str], None] | None = None) -> Reproduction:
    """Rerun the published study (about 5 min on 2 cores); `log` gets one line as each part starts and ends."""
    log = log or (lambda text: None)
    times: dict[str, float] = {}

    def part(title: str, fn):
        log(f"reproduce: {title} ...")
        started = time.perf_counter()
        value = fn()
        times[title] = elapsed = time.perf_counter() - started
        log(f"reproduce: {title} done in {elapsed:.1f} s")
        return value

    published = {name: load_preset(name) for name in CASES}
    started = time.perf_counter()
    system = part(PARTS[0], lambda: build_system(_flexible(published["mars-matched"], 3)))  # settings, no flight
    rigid = part(PARTS[1], lambda: {name: simulate(m) for name, m in published.items()})
    optima, from_published = part(
        PARTS[2],
        lambda: (
            {name: _optimize(away_from_optimum(m), model="rigid") for name, m in published.items()},
            {name: _optimize(m, model="rigid") for name, m in published.items()},
        ),
    )

    def flexible_study():
        flights = {
            (name, rods, spring): simulate(_flexible(m, rods, spring))
            for name, m in published.items()
            for rods, spring in FLEXIBLE_VARIANTS
        }
        mm = flight_row(rigid["mars-matched"], flights["mars-matched", 3, "unstretched"])
        return flights, _alpha0_equivalent_deg(published["mars-matched"], mm["e_flexible"] - mm["e_rigid"])

    flights, alpha0_equivalent = part(PARTS[3], flexible_study)
    found, failures = part(PARTS[4], lambda: _flexible_optimisation(published, optima))
    corridors = part(PARTS[5], lambda: _corridors(published, optima, found))
    maps = part(PARTS[6], lambda: _design_maps(optima))
    return Reproduction(
        published=published,
        gauss_points_per_rod=len(system.nodes),
        spring_time_constant_s=system.spring_time_constant_s,
        rigid_flights=rigid,
        rigid_optima=optima,
        rigid_optima_from_published=from_published,
        flexible_flights=flights,
        alpha0_equivalent_deg=alpha0_equivalent,
        flexible_optima=found,
        corridors=corridors,
        design_maps=maps,
        failures=failures,
        part_times_s=times,
        elapsed_s=time.perf_counter() - started,
    )


# --- judging -----------------------------------------------------------------------------------------------------
# Every verdict of the report is a stated criterion applied to plain numbers of one run: the `*_numbers`
# functions read those numbers from a `Reproduction`, the `*_verdicts` functions judge them (and fly nothing).

CALIBRATION_TOLERANCE = 0.08  # a published optimum's F_max within this fraction of the breaking load sigma_u A
ALPHA_MIN_TOLERANCE_DEG = 3.0  # alpha_min at closest approach within this of the tabulated one
PROPULSION_TOLERANCE = 0.05  # dV and capture propellant within this fraction of the tabulated ones
MASS_TOLERANCE = 0.10  # a rigid optimum's mass within this fraction of the published one
SPIN_MATCH_TOLERANCE = 0.10  # "about equal": spin tension after the pass within this fraction of before it
SLIGHT_RISE_PCT = 10.0  # "rises slightly": F_max up, by at most this
SLIGHT_SHIFT_ALPHA0_DEG = 5.0  # "shifts slightly": the rigid tether gets the e_f shift from an alpha0 change this small
NO_BENDING_DEG = 1.0  # "no bending": rod-angle spread during the pass below this
VISIBLE_BENDING_DEG = 2.0  # "visible bending": rod-angle spread during the pass at least this
GONE_AFTER_FACTOR = 5.0  # "gone afterwards": spread during the pass at least this many times the spread after it
LARGER_RISE_FACTOR = 3.0  # "larger tension" at Jupiter: F_max rise at least this many times the largest Mars rise
NORMAL_FORCE_FACTOR = 2.0  # "large at the orbiter, much smaller at the probe": orbiter at least this many times probe
OSCILLATIONS_LEFT_DEG = 1.0  # "oscillations left": rod-angle spread after the pass at least this ...
OSCILLATIONS_LEFT_FRACTION = 0.25  # ... and at least this fraction of the spread during it
LARGE_BENDING_DEG = 5.0  # "large bending": rod-angle spread during the pass at least this
E_MISSED = 1e-5  # "e_t missed": e_f off the rigid (trimmed) e_f by at least this, a tenth of e_t's gap to 1
MASS_RESOLUTION_PCT = 0.5  # mass differences below this are not resolved: the optimiser's starts must agree to it
SMALL_INCREASE_PCT = 5.0  # "close to the rigid optimum, small mass increase": within this of the rigid mass
HIGHER_SPIN_PCT = 0.5  # "higher spin": spin up by at least this over the rigid optimum
INCLINED_LIKE_DEG = 1.0  # "alpha_min > 0": alpha_min at least this
AT_CLOSEST_APPROACH_S = 20.0  # "peak tension at closest approach": the peak within this of closest approach
MUCH_REDUCED_FACTOR = 0.5  # "much reduced": at most this fraction of the flexible flight of the rigid design
LIGHTER_FACTOR = 2.0  # "much lighter than the propellant": capture propellant at least this many times the tether
RODS_AGREE_POINTS = 1.0  # 3 rods suffice: mass increase at 3 and 10 rods within this many percentage points


@dataclass(frozen=True)
class Verdict:
    """One statement judged by a stated criterion applied to the numbers of one run."""

    statement: str  # what is judged, in the words of the published study (or of this report, when `published` is off)
    criterion: str  # the test applied to the numbers, thresholds included
    measured: str  # the numbers it was applied to; a case that fails the test is marked "(fails)"
    holds: bool
    published: bool = True

    @property
    def word(self) -> str:
        if self.published:
            return "reproduced" if self.holds else "not reproduced"
        return "holds" if self.holds else "does not hold"


def _per_case(
    statement: str,
    criterion: str,
    values: dict[str, float],
    passes: Callable[[str, float], bool],
    show: Callable[[float], str],
    published: bool = True,
) -> Verdict:
    """A verdict that holds when every case passes; the measured text lists every case."""
    failing = {name for name, value in values.items() if not passes(name, value)}
    measured = ", ".join(f"{name} {show(v)}" + (" (fails)" if name in failing else "") for name, v in values.items())
    return Verdict(statement, criterion, measured, not failing, published)


def _pct(value: float) -> str:
    return f"{value:+.1f} %"


def peak_tension_after_closest_approach_s(result: ManeuverResult) -> float:
    """When the tension peaks anywhere along the tether, in seconds after closest approach (negative: before)."""
    h = result.history
    peak = int(np.argmax(h.tension_profile_N.max(axis=1)))
    return float(h.time_s[peak] - result.summary.time_of_closest_approach_s)


def rigid_flight_numbers(r: Reproduction) -> dict[str, dict]:
    """Part 1's numbers: each published rigid optimum flown, against its tabulated row."""
    numbers = {}
    for name, flight in r.rigid_flights.items():
        s, p = flight.summary, PUBLISHED_RIGID[name]
        numbers[name] = {
            "f_max_over_breaking": s.max_tension_N / s.breaking_load_N,
            "alpha_min_change_deg": s.alpha_min_deg - p.alpha_min_deg,
            "clearance_over_target_m": s.clearance_m - p.clearance_target_m,
            "delta_v_change": s.delta_v_m_s / (1e3 * p.delta_v_km_s) - 1.0,
            "propellant_change": s.propellant_mass_kg / p.propellant_kg - 1.0,
        }
    return numbers


def rigid_flight_verdicts(flown: dict[str, dict]) -> dict[str, Verdict]:
    def column(key: str) -> dict[str, float]:
        return {name: row[key] for name, row in flown.items()}

    return {
        "calibration": _per_case(
            "each optimum is sized to its load (F_max = sigma_u A)",
            f"F_max / (sigma_u A) of the tabulated diameter within {CALIBRATION_TOLERANCE:.0%} of 1",
            column("f_max_over_breaking"),
            lambda name, ratio: abs(ratio - 1.0) <= CALIBRATION_TOLERANCE,
            lambda ratio: f"{ratio:.3f}",
        ),
        "alpha_min": _per_case(
            "alpha_min as tabulated",
            f"alpha_min within {ALPHA_MIN_TOLERANCE_DEG:g} deg of the tabulated value",
            column("alpha_min_change_deg"),
            lambda name, change: abs(change) <= ALPHA_MIN_TOLERANCE_DEG,
            lambda change: f"{change:+.2f} deg",
        ),
        "clearance": _per_case(
            "each optimum meets its clearance target",
            f"clearance at least Delta_h_t - {CLEARANCE_SLACK_M:g} m",
            column("clearance_over_target_m"),
            lambda name, over: over >= -CLEARANCE_SLACK_M,
            lambda over: f"{over:+.0f} m",
        ),
        "delta_v": _per_case(
            "dV of the capture burn as tabulated",
            f"dV within {PROPULSION_TOLERANCE:.0%} of the tabulated value",
            {name: 100 * change for name, change in column("delta_v_change").items()},
            lambda name, change: abs(change) <= 100 * PROPULSION_TOLERANCE,
            _pct,
        ),
        "propellant": _per_case(
            "capture propellant as tabulated",
            f"m_prop within {PROPULSION_TOLERANCE:.0%} of the tabulated value",
            {name: 100 * change for name, change in column("propellant_change").items()},
            lambda name, change: abs(change) <= 100 * PROPULSION_TOLERANCE,
            _pct,
        ),
    }


def start_spread_pct(*optima: OptimizationResult) -> float:
    """How far apart (per cent of mass) optimisations of one case from different starts ended."""
    masses = [opt.result.summary.tether_mass_kg for opt in optima]
    return 100 * (max(masses) / min(masses) - 1)


def rigid_optimum_numbers(r: Reproduction) -> dict[str, dict]:
    """Part 2's numbers: each rigid optimum found from away from the published one."""
    numbers = {}
    for name, opt in r.rigid_optima.items():
        s, o = opt.result.summary, opt.maneuver
        numbers[name] = {
            "mass_kg": s.tether_mass_kg,
            "alpha_min_deg": s.alpha_min_deg,
            "e_miss": abs(s.e_final - o.target_eccentricity),
            "clearance_over_target_m": s.clearance_m - o.clearance_target_m,
            "t_min_N": s.min_tension_N,
            "breaking_load_N": s.breaking_load_N,
            "start_spread_pct": start_spread_pct(opt, r.rigid_optima_from_published[name]),
        }
    return numbers


def rigid_optimum_verdicts(optima: dict[str, dict]) -> dict[str, Verdict]:
    def met(row: dict) -> bool:
        return (
            row["e_miss"] <= ECCENTRICITY_TOLERANCE
            and row["clearance_over_target_m"] >= -CLEARANCE_SLACK_M
            and not in_compression(row["t_min_N"], row["breaking_load_N"])
        )

    constraints = ", ".join(
        f"{name} e miss {row['e_miss']:.0e}, clearance {row['clearance_over_target_m']:+.0f} m, "
        f"T_min {row['t_min_N']:.1f} N" + ("" if met(row) else " (fails)")
        for name, row in optima.items()
    )
    return {
        "kind": _per_case(
            "the published kind of maneuver (Mars inclined, Jupiter vertical dumbbell)",
            "the kind of the optimum (vertical dumbbell when abs(alpha_min) < 20 deg) is the published row's",
            {name: row["alpha_min_deg"] for name, row in optima.items()},
            lambda name, alpha: maneuver_kind(alpha) == maneuver_kind(PUBLISHED_RIGID[name].alpha_min_deg),
            lambda alpha: f"{alpha:.2f} deg ({maneuver_kind(alpha)})",
        ),
        "mass": _per_case(
            "the published minimum mass",
            f"m_t within {MASS_TOLERANCE:.0%} of the published m_t",
            {name: 100 * (row["mass_kg"] / PUBLISHED_RIGID[name].mass_kg - 1) for name, row in optima.items()},
            lambda name, change: abs(change) <= 100 * MASS_TOLERANCE,
            _pct,
        ),
        "constraints": Verdict(
            "the constraints met at the optimum",
            f"abs(e_f - e_t) <= {ECCENTRICITY_TOLERANCE:g}, clearance at least Delta_h_t - {CLEARANCE_SLACK_M:g} m, "
            f"T_min >= -{COMPRESSION_TOLERANCE:g} sigma_u A",
            constraints,
            all(met(row) for row in optima.values()),
        ),
        "starts agree": _per_case(
            "the optimiser's starts end at one minimum",
            f"the optima from the perturbed start and from the published optimum within {MASS_RESOLUTION_PCT:g} % "
            "of mass of each other",
            {name: row["start_spread_pct"] for name, row in optima.items()},
            lambda name, spread: spread <= MASS_RESOLUTION_PCT,
            lambda spread: f"{spread:.2f} %",
            published=False,
        ),
    }


def flexible_flight_verdicts(
    flights: dict[str, dict], rigid_spin_change: dict[str, float], alpha0_equivalent_deg: float
) -> dict[str, Verdict]:
    """Part 3: `flights` are `flight_row`s (3 rods, spring unstretched) by case; `rigid_spin_change` is the
    rigid flight's spin tension after / before - 1; `alpha0_equivalent_deg` the alpha0 change that gives the
    rigid Mars matched tether the flexible one's e_f shift."""
    mm, mu, jm, ju = (flights[name] for name in CASES)
    mars = {"mars-matched": mm, "mars-unmatched": mu}
    mars_rise = max(row["f_max_change_pct"] for row in mars.values())
    e_shift = mm["e_flexible"] - mm["e_rigid"]
    ju_miss = abs(ju["e_flexible"] - ju["e_rigid"])
    mu_during, mu_after = mu["bending_during_deg"], mu["bending_after_deg"]
    jm_during, jm_after = jm["bending_during_deg"], jm["bending_after_deg"]
    return {
        "spin matching": _per_case(
            f"rigid optima: {PUBLISHED_SPIN_MATCHING}",
            f"spin tension after the pass within {SPIN_MATCH_TOLERANCE:.0%} of before it",
            {name: 100 * change for name, change in rigid_spin_change.items()},
            lambda name, change: abs(change) <= 100 * SPIN_MATCH_TOLERANCE,
            lambda change: f"{change:+.0f} %",
        ),
        "mars rise": _per_case(
            "Mars: tension rises slightly",
            f"F_max rises, by at most {SLIGHT_RISE_PCT:g} %",
            {name: row["f_max_change_pct"] for name, row in mars.items()},
            lambda name, rise: 0.0 < rise <= SLIGHT_RISE_PCT,
            _pct,
        ),
        "mars shift": Verdict(
            "Mars: e_f shifts slightly",
            f"the rigid tether gets Mars matched's e_f shift from an alpha0 change of at most "
            f"{SLIGHT_SHIFT_ALPHA0_DEG:g} deg",
            f"shift {e_shift:+.1e}, as from {alpha0_equivalent_deg:.2f} deg of alpha0",
            alpha0_equivalent_deg <= SLIGHT_SHIFT_ALPHA0_DEG,
        ),
        "mars matched bending": Verdict(
            "Mars matched: rod angles indistinguishable (no bending)",
            f"rod-angle spread during the pass below {NO_BENDING_DEG:g} deg",
            f"{mm['bending_during_deg']:.2f} deg",
            mm["bending_during_deg"] < NO_BENDING_DEG,
        ),
        "mars unmatched bending": Verdict(
            "Mars unmatched: visible bending during the pass, gone afterwards",
            f"spread during the pass at least {VISIBLE_BENDING_DEG:g} deg and at least {GONE_AFTER_FACTOR:g} x "
            "the spread after it",
            f"{mu_during:.2f} deg during, {mu_after:.2f} deg after",
            mu_during >= VISIBLE_BENDING_DEG and mu_during >= GONE_AFTER_FACTOR * mu_after,
        ),
        "jupiter matched rise": Verdict(
            "Jupiter matched: larger tension",
            f"F_max rise at least {LARGER_RISE_FACTOR:g} x the largest Mars rise",
            f"{jm['f_max_change_pct']:+.1f} % vs Mars {mars_rise:+.1f} %",
            jm["f_max_change_pct"] >= LARGER_RISE_FACTOR * mars_rise,
        ),
        "jupiter matched normal forces": Verdict(
            "Jupiter matched: large normal forces at the orbiter, much smaller at the probe",
            f"largest normal force at the orbiter at least {NORMAL_FORCE_FACTOR:g} x that at the probe",
            f"orbiter {jm['normal_orbiter_N']:.1f} N, probe {jm['normal_probe_N']:.1f} N",
            jm["normal_orbiter_N"] >= NORMAL_FORCE_FACTOR * jm["normal_probe_N"],
        ),
        "jupiter matched oscillations": Verdict(
            "Jupiter matched: small oscillations left after the pass",
            f"rod-angle spread after the pass at least {OSCILLATIONS_LEFT_DEG:g} deg and at least "
            f"{OSCILLATIONS_LEFT_FRACTION:.0%} of the spread during it",
            f"{jm_during:.2f} deg during, {jm_after:.2f} deg after",
            jm_after >= OSCILLATIONS_LEFT_DEG and jm_after >= OSCILLATIONS_LEFT_FRACTION * jm_during,
        ),
        "jupiter unmatched bending": Verdict(
            "Jupiter unmatched: large bending (matched: small bending)",
            f"spread during the pass at least {LARGE_BENDING_DEG:g} deg and larger than Jupiter matched's",
            f"unmatched {ju['bending_during_deg']:.2f} deg, matched {jm_during:.2f} deg",
            ju["bending_during_deg"] >= LARGE_BENDING_DEG and ju["bending_during_deg"] > jm_during,
        ),
        "jupiter unmatched rise": Verdict(
            f"Jupiter unmatched: tether forces up by more than {PUBLISHED_FORCE_RISE_PCT:g} %",
            f"F_max rise above {PUBLISHED_FORCE_RISE_PCT:g} %",
            f"{ju['f_max_change_pct']:+.1f} %",
            ju["f_max_change_pct"] > PUBLISHED_FORCE_RISE_PCT,
        ),
        "jupiter unmatched e_t": Verdict(
            "Jupiter unmatched: target eccentricity missed",
            f"e_f off the rigid flight's (trimmed to e_t) by at least {E_MISSED:g}",
            f"{ju['e_flexible']:.6f} vs {ju['e_rigid']:.6f} (off by {ju_miss:.1e})",
            ju_miss >= E_MISSED,
        ),
    }


def flexible_optimum_numbers(r: Reproduction) -> dict[str, dict]:
    """Part 4's numbers: each flexible optimum (3 and 10 rods) against the rigid optimum it started from and
    against the flexible flight of the published rigid design (part 3)."""
    numbers = {}
    for name in r.published:
        rigid, flown = r.rigid_optima[name], r.flight(name)
        three, ten = r.flexible_optima[name, 3], r.flexible_optima[name, 10]
        s = three.result.summary
        numbers[name] = {
            "increase_pct": 100 * (s.tether_mass_kg / rigid.result.summary.tether_mass_kg - 1),
            "increase_10_rods_pct": 100 * (ten.result.summary.tether_mass_kg / rigid.result.summary.tether_mass_kg - 1),
            "spin_change_pct": 100 * (three.maneuver.spin_rate_rad_s / rigid.maneuver.spin_rate_rad_s - 1),
            "alpha_min_deg": s.alpha_min_deg,
            "rigid_alpha_min_deg": rigid.result.summary.alpha_min_deg,
            "peak_tension_after_closest_approach_s": peak_tension_after_closest_approach_s(three.result),
            "bending_during_deg": bending(three.result)["during_deg"],
            "normal_orbiter_N": s.max_normal_at_orbiter_N,
            "flown_bending_during_deg": flown["bending_during_deg"],
            "flown_normal_orbiter_N": flown["normal_orbiter_N"],
            "tether_kg": s.tether_mass_kg,
            "propellant_kg": s.propellant_mass_kg,
        }
    return numbers


def flexible_optimum_verdicts(optima: dict[str, dict]) -> dict[str, Verdict]:
    """Part 4: `optima` from `flexible_optimum_numbers`."""
    mm, mu, jm, ju = (optima[name] for name in CASES)
    mars = {"mars-matched": mm, "mars-unmatched": mu}
    mars_increase = max(row["increase_pct"] for row in mars.values())
    ju_peak = ju["peak_tension_after_closest_approach_s"]
    return {
        "mars increase": _per_case(
            "Mars: close to the rigid optimum, small mass increase",
            f"mass within {SMALL_INCREASE_PCT:g} % of the rigid optimum, still inclined",
            {name: row["increase_pct"] for name, row in mars.items()},
            lambda name, change: (
                abs(change) <= SMALL_INCREASE_PCT and maneuver_kind(optima[name]["alpha_min_deg"]) == "inclined"
            ),
            _pct,
        ),
        "mars ordering": Verdict(
            "Mars: mass increase larger for the unmatched probe than for the matched",
            f"unmatched increase above matched by more than the mass resolution, {MASS_RESOLUTION_PCT:g} %",
            f"unmatched {mu['increase_pct']:+.1f} %, matched {mm['increase_pct']:+.1f} %",
            mu["increase_pct"] - mm["increase_pct"] > MASS_RESOLUTION_PCT,
        ),
        "jupiter matched increase": Verdict(
            "Jupiter matched: noticeably larger mass increase",
            f"increase above every Mars increase by more than the mass resolution, {MASS_RESOLUTION_PCT:g} %",
            f"{jm['increase_pct']:+.1f} % vs Mars up to {mars_increase:+.1f} %",
            jm["increase_pct"] - mars_increase > MASS_RESOLUTION_PCT,
        ),
        "jupiter matched spin": Verdict(
            "Jupiter matched: higher spin",
            f"spin above the rigid optimum's by at least {HIGHER_SPIN_PCT:g} % (3 rods)",
            f"{jm['spin_change_pct']:+.1f} %",
            jm["spin_change_pct"] >= HIGHER_SPIN_PCT,
        ),
        "jupiter unmatched alpha_min": Verdict(
            "Jupiter unmatched: turns inclined-like, alpha_min > 0",
            f"alpha_min at least {INCLINED_LIKE_DEG:g} deg",
            f"{ju['alpha_min_deg']:.2f} deg (rigid optimum {ju['rigid_alpha_min_deg']:.2f} deg)",
            ju["alpha_min_deg"] >= INCLINED_LIKE_DEG,
        ),
        "jupiter unmatched peak": Verdict(
            "Jupiter unmatched: peak tension at closest approach",
            f"tension peaks within {AT_CLOSEST_APPROACH_S:g} s of closest approach",
            f"{ju_peak:+.0f} s",
            abs(ju_peak) <= AT_CLOSEST_APPROACH_S,
        ),
        "jupiter unmatched reduced": Verdict(
            "Jupiter unmatched: bending and orbiter normal forces much reduced",
            f"spread during the pass and largest orbiter normal force each at most {MUCH_REDUCED_FACTOR:g} x those "
            "of the published rigid optimum flown flexibly (part 3)",
            f"bending {ju['bending_during_deg']:.1f} vs {ju['flown_bending_during_deg']:.1f} deg, normal force "
            f"{ju['normal_orbiter_N']:.1f} vs {ju['flown_normal_orbiter_N']:.1f} N",
            ju["bending_during_deg"] <= MUCH_REDUCED_FACTOR * ju["flown_bending_during_deg"]
            and ju["normal_orbiter_N"] <= MUCH_REDUCED_FACTOR * ju["flown_normal_orbiter_N"],
        ),
        "propellant": _per_case(
            "the tether much lighter than the capture propellant it replaces",
            f"capture propellant at least {LIGHTER_FACTOR:g} x the flexible tether's mass",
            {name: row["propellant_kg"] / row["tether_kg"] for name, row in optima.items()},
            lambda name, ratio: ratio >= LIGHTER_FACTOR,
            lambda ratio: f"{ratio:.1f} x",
        ),
        "rods": _per_case(
            "3 rods suffice for the flexible optimum",
            f"mass increase at 3 and at 10 rods within {RODS_AGREE_POINTS:g} percentage point",
            {name: row["increase_10_rods_pct"] - row["increase_pct"] for name, row in optima.items()},
            lambda name, gap: abs(gap) <= RODS_AGREE_POINTS,
            lambda gap: f"{gap:+.2f} points",
            published=False,
        ),
    }


def verdict_table(verdicts: dict[str, Verdict]) -> list[str]:
    return _table(
        ["statement", "criterion", "measured", "verdict"],
        [[v.statement, v.criterion, v.measured, f"**{v.word}**"] for v in verdicts.values()],
    )


# --- writing -----------------------------------------------------------------------------------------------------


def _table(header: list[str], rows: list[list]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def _settings(r: Reproduction) -> list[str]:
    rows = []
    for name, m in r.published.items():
        atm = m.body.atmosphere
        rows.append(
            [
                name,
                m.planet,
                f"{m.body.radius_m / 1e3:,.1f}",
                f"{m.body.mu_m3_s2 / 1e9:,.2f}",
                f"{atm.scale_height_m / 1e3:.1f}",
                f"{atm.density_ref_kg_m3:.3g}",
                f"{atm.radius_ref_m / 1e3:,.1f}",
                f"{m.v_inf / 1e3:.3f}",
                f"{m.probe_area_m2:g}",
                f"{m.clearance_target_m / 1e3:.1f}",
            ]
        )
    mars = r.published["mars-matched"]
    return [
        "Constants of the planets and their atmospheres (atmospheres calibrated to the published rigid optima):",
        "",
        *_table(
            [
                "case",
                "body",
                "R (km)",
                "mu (km^3/s^2)",
                "H (km)",
                "rho_ref (kg/m^3)",
                "r_ref (km)",
                "v_inf (km/s)",
                "probe area (m^2)",
                "clearance target (km)",
            ],
            rows,
        ),
        "",
        f"- graphite tether: sigma_u 3.6 GPa, 1800 kg/m^3, E 240 GPa; m_o = m_p = 1000 kg; C_D = 2; "
        f"e_t = {mars.target_eccentricity}; start {mars.start_before_periapsis_s:g} s "
        "before periapsis; non-rotating atmosphere.",
        f"- integrator tolerance {mars.tolerance:g}, output step "
        f"{mars.output_step_s:g} s, {r.gauss_points_per_rod} Gauss-Legendre points per rod.",
        "- rigid model: 1 rod, spring locked. Flexible model: N hinged rods, axial spring-damper at the orbiter "
        "(K_s = EA/l, critical damping of the end masses); spring start **unstretched** (as published) unless a "
        f"row says prestretched; T_min ignores the first 5 sqrt(m_red/K_s) = {5.0 * r.spring_time_constant_s:.2f} s "
        "(the spring's start-up transient, `docs/model.md`).",
        f"- optimiser: {METHOD}. Every point is trimmed (e_f = e_t to 1e-9) and sized (F_max = sigma_u A to 1e-9).",
    ]


def _rigid_check(r: Reproduction) -> list[str]:
    rows = []
    for name in r.published:
        p = PUBLISHED_RIGID[name]
        s = r.rigid_flights[name].summary
        rows.append(
            [
                name,
                f"{p.mass_kg:g} / {s.tether_mass_kg:.1f}",
                f"{s.max_tension_N / s.breaking_load_N:.3f}",
                f"{p.alpha_min_deg:g} / {s.alpha_min_deg:.2f}",
                f"{s.e_final:.7f}",
                f"{p.clearance_target_km:g} / {s.clearance_m / 1e3:.2f}",
                f"{s.min_tension_N:.0f}",
                f"{p.delta_v_km_s:g} / {s.delta_v_m_s / 1e3:.2f}",
                f"{p.propellant_kg:g} / {s.propellant_mass_kg:.0f}",
            ]
        )
    broken = [name for name, flight in r.rigid_flights.items() if flight.summary.outcome == "break"]
    return [
        "The published rigid optima flown with the rigid model, alpha0 trimmed (presets under `presets/`). "
        "Cells are *published / reproduced* (clearance: target / reproduced).",
        "",
        *_table(
            [
                "case",
                "m_t (kg)",
                "F_max / (sigma_u A)",
                "alpha_min (deg)",
                "e_f",
                "clearance (km)",
                "T_min (N)",
                "dV (km/s)",
                "m_prop (kg)",
            ],
            rows,
        ),
        "",
        *verdict_table(rigid_flight_verdicts(rigid_flight_numbers(r))),
        "",
        "The atmospheres are calibrated to the published rigid optima, so the first row checks that calibration. "
        + (
            f"The tabulated diameters are rounded: flown as tabulated, {', '.join(broken)} "
            f"{'exceeds its' if len(broken) == 1 else 'exceed their'} breaking load (outcome break); "
            "the optimiser of part 2 sizes every tether to its load."
            if broken
            else "Flown as tabulated, no published tether exceeds its breaking load."
        ),
    ]


ACTIVE_SLACK_FRACTION = 0.01  # T_min >= 0 counts as the active constraint when T_min is below this fraction of F_max


def _rigid_optimisation(r: Reproduction) -> list[str]:
    rows = []
    for name, opt in r.rigid_optima.items():
        p = PUBLISHED_RIGID[name]
        s, o = opt.result.summary, opt.maneuver
        rows.append(
            [
                name,
                f"{p.mass_kg:g} / **{s.tether_mass_kg:.1f}** ({100 * (s.tether_mass_kg / p.mass_kg - 1):+.1f} %)",
                f"{p.length_km:g} / {o.tether_length_m / 1e3:.2f}",
                f"{p.diameter_mm:g} / {o.tether_diameter_m * 1e3:.3f}",
                f"{p.spin_rad_s:.3g} / {o.spin_rate_rad_s:.3g}",
                f"{p.periapsis_km:,} / {o.periapsis_radius_m / 1e3:,.2f}",
                f"{p.alpha_min_deg:g} / {s.alpha_min_deg:.2f}",
                opt.kind,
                f"{abs(s.e_final - o.target_eccentricity):.0e}",
                f"{s.clearance_m / 1e3:.3f}",
                f"{s.min_tension_N:.1f}",
                f"{opt.message}; {opt.evaluations} points, {opt.simulations} flights, {opt.elapsed_s:.1f} s",
            ]
        )
    lighter = [
        name
        for name, opt in r.rigid_optima.items()
        if opt.result.summary.tether_mass_kg < PUBLISHED_RIGID[name].mass_kg
    ]
    calibration = max(abs(row["f_max_over_breaking"] - 1.0) for row in rigid_flight_numbers(r).values())
    slack = [
        name
        for name, opt in r.rigid_optima.items()
        if opt.result.summary.min_tension_N < ACTIVE_SLACK_FRACTION * opt.result.summary.max_tension_N
    ]
    return [
        "Started away from each published optimum (length -15 %, spin +15 %, periapsis +5 km, alpha0 by trim), and "
        "once more from the published optimum itself (compared in the last verdict). Cells are *published / "
        "reproduced*, the reproduced optimum being the one from the perturbed start.",
        "",
        *_table(
            [
                "case",
                "m_t (kg)",
                "l (km)",
                "d (mm)",
                "spin (rad/s)",
                "R_p (km)",
                "alpha_min (deg)",
                "kind",
                "abs(e_f - e_t)",
                "clearance (km)",
                "T_min (N)",
                "run",
            ],
            rows,
        ),
        "",
        *verdict_table(rigid_optimum_verdicts(rigid_optimum_numbers(r))),
        "",
        f"Lighter than published: {', '.join(lighter) or 'none'}. The calibrated atmosphere reproduces the published F_max only to within "
        f"{100 * calibration:.1f} % (part 1), and the optimum, sized to F_max, moves with it. "
        + (
            f"T_min >= 0 is the active constraint at {', '.join(slack)} (T_min below "
            f"{ACTIVE_SLACK_FRACTION:.0%} of F_max: the tether just avoids going slack at closest approach)."
            if slack
            else "T_min >= 0 is active nowhere."
        ),
    ]


def _outcome(row: dict) -> str:
    """The outcome; for a broken or compressed tether also whether the orbit is captured."""
    if row["outcome"] in ("break", "compression"):
        return f"{row['outcome']} ({'captured' if row['captured'] else 'escape'})"
    return row["outcome"]


def _fmt_flight(row: dict) -> list:
    return [
        f"{row['f_max_change_pct']:+.1f} %",
        f"{row['e_flexible']:.6f} ({row['e_flexible'] - row['e_rigid']:+.1e})",
        f"{row['bending_during_deg']:.2f} / {row['bending_after_deg']:.2f}",
        f"{row['normal_orbiter_N']:.0f} / {row['normal_probe_N']:.0f}",
        f"{row['t_min_N']:.0f}",
        f"{row['spin_before_N']:.0f} / {row['spin_after_N']:.0f}",
        _outcome(row),
    ]


FLIGHT_HEADER = [
    "F_max change",
    "e_f (shift)",
    "bending during / after (deg)",
    "max normal orbiter / probe (N)",
    "T_min (N)",
    "spin tension before / after (N)",
    "outcome",
]


def rigid_spin_change(r: Reproduction) -> dict[str, float]:
    """Spin tension after the pass / before it - 1, of each published rigid optimum flown."""
    return {
        name: flight.summary.spin_tension_after_N / flight.summary.spin_tension_before_N - 1.0
        for name, flight in r.rigid_flights.items()
    }


def _flexible_study(r: Reproduction) -> list[str]:
    published = r.published
    flights = {key: r.flight(*key) for key in r.flexible_flights}
    rows, variant_rows = [], []
    for name in published:
        for rods, spring in FLEXIBLE_VARIANTS:
            variant_rows.append([name, rods, spring, *_fmt_flight(flights[name, rods, spring])])
        rows.append([name, *_fmt_flight(flights[name, 3, "unstretched"]), PUBLISHED_FLEXIBLE_FLIGHT[name]])
    f = {name: flights[name, 3, "unstretched"] for name in published}
    mm, mu, jm, ju = (f[n] for n in CASES)
    rigid_spin = rigid_spin_change(r)
    judged = flexible_flight_verdicts(f, rigid_spin, r.alpha0_equivalent_deg)
    flex_spin = {n: row["spin_after_N"] / row["spin_before_N"] - 1.0 for n, row in f.items()}
    pre = {n: flights[n, 3, "prestretched"] for n in published}
    mars = {"mars-matched": mm, "mars-unmatched": mu}
    mars_shift = max(abs(row["e_flexible"] - row["e_rigid"]) for row in mars.values())
    e_target = published["mars-matched"].target_eccentricity
    mars_outcomes = ", ".join(f"{n} {_outcome(row)}" for n, row in mars.items())
    mars_unstretched = (
        "both Mars cases end with e_f > 1"
        if mm["e_flexible"] > 1 and mu["e_flexible"] > 1
        else f"they end at {mm['e_flexible']:.5f} and {mu['e_flexible']:.5f}"
    )
    sign_follows_spring = all(
        (f[n]["e_flexible"] - f[n]["e_rigid"]) * (pre[n]["e_flexible"] - pre[n]["e_rigid"]) < 0 for n in mars
    )

    def pct(values: dict) -> str:
        return ", ".join(f"{n} {100 * v:+.0f} %" for n, v in values.items())

    rods_gap = max(abs(flights[n, 20, "unstretched"]["f_max_change_pct"] - f[n]["f_max_change_pct"]) for n in published)
    e_gap = max(abs(flights[n, 20, "unstretched"]["e_flexible"] - f[n]["e_flexible"]) for n in published)

    def by_rods(name: str, key: str) -> str:
        return " -> ".join(f"{flights[name, n, 'unstretched'][key]:.3g}" for n in (3, 10, 20))

    def grows_with_rods(key: str) -> bool:
        return all(
            flights[n, 3, "unstretched"][key] < flights[n, 10, "unstretched"][key] < flights[n, 20, "unstretched"][key]
            for n in published
        )

    def falls_with_rods(key: str) -> bool:
        return all(
            flights[n, 3, "unstretched"][key] > flights[n, 10, "unstretched"][key] > flights[n, 20, "unstretched"][key]
            for n in published
        )

    largest_rigid, largest_flexible = max(map(abs, rigid_spin.values())), max(map(abs, flex_spin.values()))
    jupiter_matched_bends_more = jm["bending_during_deg"] > ju["bending_during_deg"]
    jupiter_matched_rises_more = jm["f_max_change_pct"] > ju["f_max_change_pct"]
    normals_fall = falls_with_rods("normal_orbiter_N") and falls_with_rods("normal_probe_N")
    return [
        "Each published rigid optimum (the presets, sized for the rigid model) flown with the flexible tether, "
        f"3 rods, spring unstretched. Bending = largest spread of the rod angles, during the pass (probe dynamic "
        f"pressure above {100 * PASS_FRACTION:g} % of its peak) and after it. Normal forces exclude the spring "
        "start-up transient.",
        "",
        *_table(["case", *FLIGHT_HEADER, "published"], rows),
        "",
        "### Spring start and number of rods",
        "",
        *_table(["case", "N", "spring start", *FLIGHT_HEADER], variant_rows),
        "",
        "### Beside the published statements",
        "",
        *verdict_table(judged),
        "",
        f"- **Spin tension** change after/before: rigid {pct(rigid_spin)}; flexible 3 rods {pct(flex_spin)}. "
        + (
            f"The flexible tether, designed with the rigid model, leaves the pass with a larger change (up to "
            f"{100 * largest_flexible:.0f} % against {100 * largest_rigid:.0f} %)."
            if largest_flexible > largest_rigid
            else "The flexible tether leaves the pass with no larger change than the rigid one."
        ),
        f"- **Mars**: flown flexibly, the rigid-designed tethers end {mars_outcomes}. e_f shifts by up to "
        f"{mars_shift:.1e}, large against e_t = {e_target} ({1 - e_target:.0e} below parabolic): unstretched, "
        f"{mars_unstretched}, prestretched they end at {pre['mars-matched']['e_flexible']:.5f} and "
        f"{pre['mars-unmatched']['e_flexible']:.5f}. "
        + (
            "The sign of the shift follows the spring start, so the flexible tether must be re-trimmed (part 4 does)."
            if sign_follows_spring
            else "The flexible tether must be re-trimmed (part 4 does)."
        )
        + (
            " The matched probe has the tether's ballistic coefficient, so drag decelerates every part of the "
            "tether alike and does not bend it."
            if judged["mars matched bending"].holds
            else ""
        ),
        *(
            [
                f"- **Jupiter matched normal forces**: {judged['jupiter matched normal forces'].word}. In this model "
                "(`docs/model.md`) the only "
                "lateral load on the orbiter comes through the massless spring attachment along rod N, which "
                "carries little across the rod; the published authors could not explain their forces themselves, "
                "so they need not appear."
            ]
            if not judged["jupiter matched normal forces"].holds
            else []
        ),
        f"- **Jupiter unmatched**: F_max {ju['f_max_change_pct']:+.0f} %, "
        f"{ju['f_max_change_pct'] / PUBLISHED_FORCE_RISE_PCT:.2f} of the published lower bound of the rise"
        + (
            f"; here the matched case {'bends and rises' if jupiter_matched_rises_more else 'bends'} more than the "
            "unmatched"
            if jupiter_matched_bends_more
            else ""
        )
        + ". The size of the rise depends on how close the rigid solution comes to going slack at closest "
        f"approach (the rigid T_min of the published rows is {r.rigid_flights['jupiter-matched'].summary.min_tension_N:.0f}"
        f" N for the matched and {r.rigid_flights['jupiter-unmatched'].summary.min_tension_N:.0f} N for the unmatched "
        f"probe, with our calibrated atmosphere) and on the spring start: prestretched, F_max rises "
        f"{pre['jupiter-matched']['f_max_change_pct']:+.0f} % (matched) and "
        f"{pre['jupiter-unmatched']['f_max_change_pct']:+.0f} % (unmatched). Neither the atmosphere constants "
        "nor the start state were published; we report what the model gives and do not tune it.",
        "- **Number of rods** (N = 3 -> 10 -> 20). F_max change, Mars unmatched: "
        f"{by_rods('mars-unmatched', 'f_max_change_pct')} %, "
        f"Jupiter matched: {by_rods('jupiter-matched', 'f_max_change_pct')} %, Jupiter unmatched: "
        f"{by_rods('jupiter-unmatched', 'f_max_change_pct')} %; bending during the pass, Mars unmatched: "
        f"{by_rods('mars-unmatched', 'bending_during_deg')} deg, Jupiter unmatched: "
        f"{by_rods('jupiter-unmatched', 'bending_during_deg')} deg. 3 rods get the tension rise to within "
        f"{rods_gap:.1f} percentage points of 20 rods and e_f to within {e_gap:.0e}"
        + (
            "; the rod-angle spread grows with N because finer rods resolve the curved shape"
            if grows_with_rods("bending_during_deg")
            else ""
        )
        + ("; the end normal forces fall with N because the end rods get shorter and lighter" if normals_fall else "")
        + ".",
    ]


def _flexible_optimisation_report(r: Reproduction) -> list[str]:
    published, optima, found = r.published, r.rigid_optima, r.flexible_optima
    rows = []
    for name in published:
        if name in r.failures:
            rows.append([name, "3 / 10", f"failed: {r.failures[name]}"] + [""] * 10)
            continue
        rigid = optima[name].result.summary.tether_mass_kg
        published_rigid = PUBLISHED_RIGID[name].mass_kg
        for rods, label in ((3, "3"), (10, "10 (from the 3-rod optimum)")):
            opt = found[name, rods]
            s, o = opt.result.summary, opt.maneuver
            bend = bending(opt.result)
            spin_change = 100 * (o.spin_rate_rad_s / optima[name].maneuver.spin_rate_rad_s - 1)
            rows.append(
                [
                    name,
                    label,
                    f"**{s.tether_mass_kg:.1f}**",
                    f"{100 * (s.tether_mass_kg / rigid - 1):+.1f} % / "
                    f"{100 * (s.tether_mass_kg / published_rigid - 1):+.1f} %",
                    f"{o.spin_rate_rad_s:.4g} ({spin_change:+.0f} %)",
                    f"{o.periapsis_radius_m / 1e3:,.2f}",
                    f"{o.tether_length_m / 1e3:.2f}",
                    f"{s.alpha_min_deg:.2f} ({maneuver_kind(s.alpha_min_deg)})",
                    f"{bend['during_deg']:.1f} / {bend['after_deg']:.1f}",
                    f"{s.max_normal_at_orbiter_N:.0f}",
                    f"{s.tether_mass_kg:.0f} vs {s.propellant_mass_kg:.0f}",
                    f"{opt.message}; {opt.evaluations} points, {opt.elapsed_s:.0f} s",
                    PUBLISHED_FLEXIBLE_OPTIMUM[name] if rods == 3 else "",
                ]
            )
    lines = [
        "Flexible optimisation (spring unstretched, T_min leaving out the spring's start-up transient as "
        "`docs/model.md` says), started "
        "from our rigid optimum of part 2; the 10-rod run starts from the 3-rod optimum (one start) to show whether "
        "3 rods are enough. Increase: over our rigid optimum / over the published rigid mass. Spin change: over our "
        "rigid optimum.",
        "",
        *_table(
            [
                "case",
                "N",
                "m_t (kg)",
                "increase",
                "spin (rad/s)",
                "R_p (km)",
                "l (km)",
                "alpha_min (deg)",
                "bending during / after (deg)",
                "max normal orbiter (N)",
                "tether vs propellant (kg)",
                "run",
                "published",
            ],
            rows,
        ),
        "",
        "### Beside the published statements",
        "",
    ]
    if r.failures:
        return lines + ["- Some optimisations failed (see the table); no comparison for them."]
    numbers = flexible_optimum_numbers(r)
    judged = flexible_optimum_verdicts(numbers)
    mars = [numbers[n] for n in ("mars-matched", "mars-unmatched")]
    jm, ju = numbers["jupiter-matched"], numbers["jupiter-unmatched"]
    gaps = {n: row["increase_10_rods_pct"] - row["increase_pct"] for n, row in numbers.items()}
    worst = max(gaps, key=lambda n: abs(gaps[n]))
    worst_spin = 100 * (found[worst, 10].maneuver.spin_rate_rad_s / optima[worst].maneuver.spin_rate_rad_s - 1)
    mars_unresolved = all(abs(row["increase_pct"]) <= MASS_RESOLUTION_PCT for row in mars)
    return lines + [
        *verdict_table(judged),
        "",
        f"- **Mars**: increase {mars[0]['increase_pct']:+.1f} % (matched) and {mars[1]['increase_pct']:+.1f} % "
        "(unmatched)"
        + (
            f", both within the mass resolution ({MASS_RESOLUTION_PCT:g} %), so their sign and ordering are not "
            "resolved here: in this model the flexible Mars tether costs essentially nothing."
            if mars_unresolved
            else "."
        ),
        *(
            []
            if judged["jupiter matched spin"].holds
            else [
                f"- **Jupiter matched spin**: {jm['spin_change_pct']:+.1f} % at 3 rods, where the optimum instead "
                f"tilts the dumbbell to alpha_min {jm['alpha_min_deg']:.1f} deg; at 10 rods the spin is "
                f"{100 * (found['jupiter-matched', 10].maneuver.spin_rate_rad_s / optima['jupiter-matched'].maneuver.spin_rate_rad_s - 1):+.1f} %."
            ]
        ),
        f"- **Jupiter unmatched**: alpha_min {ju['alpha_min_deg']:.2f} deg, a {maneuver_kind(ju['alpha_min_deg'])} "
        f"by this report's kinds (inclined from 20 deg)"
        + (
            "; the flexible flight of the published rigid design already had orbiter normal forces of only "
            f"{ju['flown_normal_orbiter_N']:.0f} N (part 3), so there was little left to reduce."
            if not judged["jupiter unmatched reduced"].holds
            else "."
        ),
        "- **3 rods enough?** Mass increase over the rigid optimum at 3 -> 10 rods: "
        + "; ".join(
            f"{n} {row['increase_pct']:+.1f} % -> {row['increase_10_rods_pct']:+.1f} %" for n, row in numbers.items()
        )
        + f". The largest difference, {abs(gaps[worst]):.1f} points, is at {worst}, where the 10-rod optimiser "
        f"(starting from the 3-rod optimum) ends with a spin {worst_spin:+.1f} % over the rigid optimum.",
    ]


def _corridor_report(r: Reproduction) -> list[str]:
    rows = []
    for (name, design), c in r.corridors.items():
        here = c.maneuver.periapsis_radius_m
        if c.lower_edge_m is None:
            rows.append([name, design, f"{here / 1e3:,.3f}", "none", "", f"{c.lower_cause} / {c.upper_cause}"])
            continue
        rows.append(
            [
                name,
                design,
                f"{here / 1e3:,.3f}",
                f"{c.lower_edge_m / 1e3:,.3f} to {c.upper_edge_m / 1e3:,.3f}",
                f"{c.width_m:,.0f}",
                f"{c.lower_cause} / {c.upper_cause}",
            ]
        )
    optimised = [c for (_, design), c in r.corridors.items() if design != CORRIDOR_DESIGNS[0]]
    widest = max((c.width_m for c in optimised), default=0.0)
    broken_below = sum(c.lower_cause == "break" for c in optimised)
    escape_above = sum(c.upper_cause == "escape" for c in optimised)
    tolerance = max((c.tolerance_m for c in r.corridors.values()), default=10.0)
    none_published = [
        name for (name, design), c in r.corridors.items() if design == CORRIDOR_DESIGNS[0] and c.lower_edge_m is None
    ]
    broken_throughout = all(
        c.lower_cause == c.upper_cause == "break"
        for (name, design), c in r.corridors.items()
        if design == CORRIDOR_DESIGNS[0] and name in none_published
    )
    return [
        "The band of periapsis radii in which each design captures with no break, compression or surface impact "
        "(`tetherviz corridor`: everything but the periapsis radius flown as designed, alpha0 not re-trimmed; "
        f"edges found to {tolerance:g} m by a scan, then bisection). Causes: what happens just below the lower "
        "edge / just above the upper one.",
        "",
        *_table(["case", "design", "design R_p (km)", "corridor R_p (km)", "width (m)", "below / above"], rows),
        "",
        f"- The optimised designs (sized to F_max = sigma_u A with no safety factor, trimmed to e_t): the widest "
        f"corridor is {widest:,.0f} m; {broken_below} of {len(optimised)} break just below their lower edge and "
        f"{escape_above} of {len(optimised)} escape just above their upper edge"
        + (
            ": a minimum-mass tether has no strength margin, so a deeper pass breaks it and a shallower one escapes."
            if optimised and broken_below == escape_above == len(optimised)
            else "."
        ),
        f"- Published diameters flown as tabulated: {', '.join(none_published) or 'none'} "
        f"{'have' if len(none_published) != 1 else 'has'} no corridor at all"
        + (" (over the breaking load wherever they capture, part 1)." if broken_throughout else ".")
        if none_published
        else "- Every published design flown as tabulated has a corridor.",
    ]


def design_map_numbers(r: Reproduction) -> dict[str, dict]:
    """Per case: the optimum's mass and the lightest feasible point of its map."""
    out = {}
    for name, found in r.design_maps.items():
        lightest = found.lightest_feasible()
        out[name] = {
            "optimum_kg": r.rigid_optima[name].result.summary.tether_mass_kg,
            "lightest_kg": lightest.mass_kg if lightest is not None else math.inf,
            "feasible": sum(p.feasible for p in found.points),
            "points": len(found.points),
        }
    return out


def design_map_verdicts(maps: dict[str, dict]) -> dict[str, Verdict]:
    return {
        "none lighter": _per_case(
            "the optimiser's answer is the minimum of its problem",
            f"no feasible point of the scan lighter than the optimum by more than {MASS_RESOLUTION_PCT} %",
            {name: 100 * (row["lightest_kg"] / row["optimum_kg"] - 1) for name, row in maps.items()},
            lambda name, pct: pct >= -MASS_RESOLUTION_PCT,
            lambda pct: f"lightest of the scan {pct:+.2f} %",
            published=False,
        )
    }


def _design_map_report(r: Reproduction) -> list[str]:
    numbers = design_map_numbers(r)
    rows = [
        [
            name,
            f"{row['optimum_kg']:.2f}",
            f"{row['lightest_kg']:.2f}",
            f"{row['feasible']} of {row['points']}",
            f"![design map of {name}]({design_map_figure_name(name)})",
        ]
        for name, row in numbers.items()
    ]
    return [
        f"Around each rigid optimum of part 2, spin and length over ±{DESIGN_MAP_SPAN:.0%} on a "
        f"{DESIGN_MAP_POINTS} × {DESIGN_MAP_POINTS} grid; at every point alpha0, the diameter and the periapsis are "
        "solved together so that the design is trimmed to e_t, sized to F_max = sigma_u A and on the clearance target "
        "(`tetherviz.study.design_map`), and the lightest such design is kept.",
        "",
        *_table(["case", "optimum (kg)", "lightest of the scan (kg)", "feasible points", "map"], rows),
        "",
        *verdict_table(design_map_verdicts(numbers)),
    ]


_SECTIONS = dict(
    zip(
        PARTS,
        (
            _settings,
            _rigid_check,
            _rigid_optimisation,
            _flexible_study,
            _flexible_optimisation_report,
            _corridor_report,
            _design_map_report,
        ),
        strict=True,
    )
)


def report_markdown(reproduction: Reproduction, output: str | None = None) -> str:
    """The Markdown report of a `Reproduction` (docs/reproduction.md); formatting only. `output`
    is the file it is written to, named in its header."""
    r = reproduction
    command = f"tetherviz reproduce -o {output}" if output else "tetherviz reproduce"
    lines = [
        f"# tetherviz: reproduction of *{TITLE}*",
        "",
        f"Generated by `{command}` (tetherviz {r.version}, code fingerprint `{r.code_fingerprint}`, Python "
        f"{r.python_version}, {r.generated_utc:%Y-%m-%d %H:%M} UTC) in {r.elapsed_s:.0f} s.",
        f"Published values are those of *{TITLE}* (stored in `tetherviz/study/published.py`); every reproduced "
        "value is computed by this run, with no model parameter tuned to a published number.",
        "",
        "| part | time (s) |",
        "|---|---|",
        *[f"| {k} | {v:.1f} |" for k, v in r.part_times_s.items()],
        "",
    ]
    for title, section in _SECTIONS.items():
        lines += [f"## {title}", "", f"*Computed in {r.part_times_s.get(title, 0.0):.1f} s.*", ""] + section(r) + [""]
    return "\n".join(lines)


if __name__ == "__main__":
    import sys

    print(report_markdown(reproduce(log=lambda text: print(text, file=sys.stderr, flush=True))))
