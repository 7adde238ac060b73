"""Writing: the Markdown report of a `Reproduction`, formatting only (the facts come from `_numbers`)."""

from __future__ import annotations

from ...core.params import Maneuver
from ...core.result import Summary
from ...core.summary import TRANSIENT_TIME_CONSTANTS
from ...design.optimize import METHOD, maneuver_kind
from .._measures import PASS_FRACTION, bending
from ..published import (
    PUBLISHED_FLEXIBLE_FLIGHT,
    PUBLISHED_FLEXIBLE_OPTIMUM,
    PUBLISHED_FORCE_RISE_PCT,
    PUBLISHED_RIGID,
    TITLE,
)
from ._compute import (
    CORRIDORS,
    DESIGN_MAP_POINTS,
    DESIGN_MAP_SPAN,
    DESIGN_MAPS,
    FLEXIBLE_OPTIMISATION,
    FLEXIBLE_STUDY,
    FLEXIBLE_VARIANTS,
    JUPITER_MATCHED,
    JUPITER_UNMATCHED,
    MARS,
    MARS_MATCHED,
    MARS_UNMATCHED,
    RIGID_FLIGHTS,
    RIGID_OPTIMISATION,
    RODS_COMPARED,
    SETTINGS,
    Reproduction,
    design_map_figure_name,
)
from ._numbers import (
    ACTIVE_SLACK_FRACTION,
    FlexibleStudy,
    by_rods,
    calibration_spread,
    corridor_numbers,
    design_map_numbers,
    flexible_optimum_numbers,
    flexible_study_numbers,
    largest_rods_gap,
    lighter_than_published,
    mars_unresolved,
    rigid_flight_numbers,
    rigid_optimum_numbers,
    rods_gap_points,
    slack_at_closest_approach,
)
from ._verdicts import (
    MASS_RESOLUTION_PCT,
    Verdict,
    design_map_verdicts,
    flexible_flight_verdicts,
    flexible_optimum_verdicts,
    rigid_flight_verdicts,
    rigid_optimum_verdicts,
)

SETTINGS_HEADER = [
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
]
RIGID_CHECK_HEADER = [
    "case",
    "m_t (kg)",
    "F_max / (sigma_u A)",
    "alpha_min (deg)",
    "e_f",
    "clearance (km)",
    "T_min (N)",
    "dV (km/s)",
    "m_prop (kg)",
]
RIGID_OPTIMUM_HEADER = [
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
FLEXIBLE_OPTIMUM_HEADER = [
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
]
CORRIDOR_HEADER = ["case", "design", "design R_p (km)", "corridor R_p (km)", "width (m)", "below / above"]
DESIGN_MAP_HEADER = ["case", "optimum (kg)", "lightest of the scan (kg)", "feasible points", "map"]


def _table(header: list[str], rows: list[list]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def verdict_table(verdicts: dict[str, Verdict]) -> list[str]:
    return _table(
        ["statement", "criterion", "measured", "verdict"],
        [[v.statement, v.criterion, v.measured, f"**{v.word}**"] for v in verdicts.values()],
    )


# --- model settings -------------------------------------------------------------------------------------------------


def _body_row(name: str, m: Maneuver) -> list[str]:
    atm = m.body.atmosphere
    return [
        name,
        m.planet,
        f"{m.body.radius_m / 1e3:,.1f}",
        f"{m.body.mu_m3_s2 / 1e9:,.2f}",
        f"{atm.scale_height_m / 1e3:.1f}",
        f"{atm.density_ref_kg_m3:.3g}",
        f"{atm.radius_ref_m / 1e3:,.1f}",
        f"{m.effective_v_inf_m_s / 1e3:.3f}",
        f"{m.probe_area_m2:g}",
        f"{m.clearance_target_m / 1e3:.1f}",
    ]


def _tether_and_masses(m: Maneuver) -> str:
    """The tether's material (from the material data) and the end masses."""
    material = m.material_data
    masses = (
        f"m_o = m_p = {m.orbiter_mass_kg:g} kg"
        if m.orbiter_mass_kg == m.probe_mass_kg
        else f"m_o = {m.orbiter_mass_kg:g} kg, m_p = {m.probe_mass_kg:g} kg"
    )
    return (
        f"{material.name} tether: sigma_u {material.ultimate_strength_Pa / 1e9:g} GPa, "
        f"{material.density_kg_m3:g} kg/m^3, E {material.tensile_modulus_Pa / 1e9:g} GPa; {masses}"
    )


def _settings(r: Reproduction) -> list[str]:
    mars, flexible = r.published[MARS_MATCHED], r.flexible_settings
    return [
        "Constants of the planets and their atmospheres (atmospheres calibrated to the published rigid optima):",
        "",
        *_table(SETTINGS_HEADER, [_body_row(name, m) for name, m in r.published.items()]),
        "",
        f"- {_tether_and_masses(mars)}; C_D = {mars.drag_coefficient:g}; e_t = {mars.target_eccentricity}; start "
        f"{mars.start_before_periapsis_s:g} s before periapsis; non-rotating atmosphere.",
        f"- integrator tolerance {mars.tolerance:g}, output step "
        f"{mars.output_step_s:g} s, {flexible.quadrature_points} Gauss-Legendre points per rod.",
        "- rigid model: 1 rod, spring locked. Flexible model: N hinged rods, axial spring-damper at the orbiter "
        "(K_s = EA/l, critical damping of the end masses); spring start **unstretched** (as published) unless a "
        f"row says prestretched; T_min ignores the first {TRANSIENT_TIME_CONSTANTS:g} sqrt(m_red/K_s) = "
        f"{flexible.min_tension_ignores_first_s:.2f} s (the spring's start-up transient, `docs/model.md`).",
        f"- optimiser: {METHOD}. Every point is trimmed (e_f = e_t to 1e-9) and sized (F_max = sigma_u A to 1e-9).",
    ]


# --- parts 1 and 2: the rigid optima --------------------------------------------------------------------------------


def _rigid_check_row(name: str, s: Summary) -> list[str]:
    p = PUBLISHED_RIGID[name]
    return [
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


def _rigid_check(r: Reproduction) -> list[str]:
    numbers = rigid_flight_numbers(r)
    broken = [name for name, row in numbers.items() if row["broke"]]
    return [
        "The published rigid optima flown with the rigid model, alpha0 trimmed (presets under `presets/`). "
        "Cells are *published / reproduced* (clearance: target / reproduced).",
        "",
        *_table(RIGID_CHECK_HEADER, [_rigid_check_row(name, r.rigid_flights[name].summary) for name in r.published]),
        "",
        *verdict_table(rigid_flight_verdicts(numbers)),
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


def _rigid_optimum_row(name: str, opt) -> list[str]:
    p = PUBLISHED_RIGID[name]
    s, o = opt.result.summary, opt.maneuver
    return [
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


def _rigid_optimisation(r: Reproduction) -> list[str]:
    numbers = rigid_optimum_numbers(r)
    lighter, slack = lighter_than_published(numbers), slack_at_closest_approach(numbers)
    return [
        "Started away from each published optimum (length -15 %, spin +15 %, periapsis +5 km, alpha0 by trim), and "
        "once more from the published optimum itself (compared in the last verdict). Cells are *published / "
        "reproduced*, the reproduced optimum being the one from the perturbed start.",
        "",
        *_table(RIGID_OPTIMUM_HEADER, [_rigid_optimum_row(name, opt) for name, opt in r.rigid_optima.items()]),
        "",
        *verdict_table(rigid_optimum_verdicts(numbers)),
        "",
        f"Lighter than published: {', '.join(lighter) or 'none'}. The calibrated atmosphere reproduces the published "
        f"F_max only to within {100 * calibration_spread(rigid_flight_numbers(r)):.1f} % (part 1), and the optimum, "
        "sized to F_max, moves with it. "
        + (
            f"T_min >= 0 is the active constraint at {', '.join(slack)} (T_min below "
            f"{ACTIVE_SLACK_FRACTION:.0%} of F_max: the tether just avoids going slack at closest approach)."
            if slack
            else "T_min >= 0 is active nowhere."
        ),
    ]


# --- part 3: the flexible study -------------------------------------------------------------------------------------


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


def _percentages(values: dict[str, float]) -> str:
    return ", ".join(f"{name} {100 * v:+.0f} %" for name, v in values.items())


def _flexible_study(r: Reproduction) -> list[str]:
    study = flexible_study_numbers(r)
    flights = {name: study.study(name) for name in r.published}
    judged = flexible_flight_verdicts(flights, study.rigid_spin_change, r.alpha0_equivalent_deg)
    rows = [[name, *_fmt_flight(study.study(name)), PUBLISHED_FLEXIBLE_FLIGHT[name]] for name in r.published]
    variant_rows = [
        [name, rods, spring, *_fmt_flight(study.variants[name, rods, spring])]
        for name in r.published
        for rods, spring in FLEXIBLE_VARIANTS
    ]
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
        _spin_statement(study),
        _mars_flight_statement(r, study, judged),
        *_jupiter_flight_statements(r, study, judged),
        _rods_statement(study),
    ]


def _spin_statement(study: FlexibleStudy) -> str:
    return (
        f"- **Spin tension** change after/before: rigid {_percentages(study.rigid_spin_change)}; flexible 3 rods "
        f"{_percentages(study.flexible_spin_change)}. "
        + (
            f"The flexible tether, designed with the rigid model, leaves the pass with a larger change (up to "
            f"{100 * study.largest_flexible_spin_change:.0f} % against {100 * study.largest_rigid_spin_change:.0f} %)."
            if study.flexible_spin_larger
            else "The flexible tether leaves the pass with no larger change than the rigid one."
        )
    )


def _mars_flight_statement(r: Reproduction, study: FlexibleStudy, judged: dict[str, Verdict]) -> str:
    matched, unmatched = study.study(MARS_MATCHED), study.study(MARS_UNMATCHED)
    e_target = r.published[MARS_MATCHED].target_eccentricity
    unstretched = (
        "both Mars cases end with e_f > 1"
        if study.mars_unstretched_escapes
        else f"they end at {matched['e_flexible']:.5f} and {unmatched['e_flexible']:.5f}"
    )
    return (
        f"- **Mars**: flown flexibly, the rigid-designed tethers end "
        f"{', '.join(f'{name} {_outcome(study.study(name))}' for name in MARS)}. e_f shifts by up to "
        f"{study.mars_shift:.1e}, large against e_t = {e_target} ({1 - e_target:.0e} below parabolic): unstretched, "
        f"{unstretched}, prestretched they end at {study.prestretched(MARS_MATCHED)['e_flexible']:.5f} and "
        f"{study.prestretched(MARS_UNMATCHED)['e_flexible']:.5f}. "
        + ("The sign of the shift follows the spring start, so the " if study.sign_follows_spring else "The ")
        + "flexible tether must be re-trimmed (part 4 does)."
        + (
            " The matched probe has the tether's ballistic coefficient, so drag decelerates every part of the "
            "tether alike and does not bend it."
            if judged["mars matched bending"].holds
            else ""
        )
    )


def _jupiter_flight_statements(r: Reproduction, study: FlexibleStudy, judged: dict[str, Verdict]) -> list[str]:
    normal_forces = (
        f"- **Jupiter matched normal forces**: {judged['jupiter matched normal forces'].word}. In this model "
        "(`docs/model.md`) the only lateral load on the orbiter comes through the massless spring attachment along "
        "rod N, which carries little across the rod; the published authors could not explain their forces "
        "themselves, so they need not appear."
    )
    rise = study.study(JUPITER_UNMATCHED)["f_max_change_pct"]
    return [
        *([] if judged["jupiter matched normal forces"].holds else [normal_forces]),
        f"- **Jupiter unmatched**: F_max {rise:+.0f} %, {rise / PUBLISHED_FORCE_RISE_PCT:.2f} of the published lower "
        "bound of the rise"
        + (
            f"; here the matched case {'bends and rises' if study.jupiter_matched_rises_more else 'bends'} more "
            "than the unmatched"
            if study.jupiter_matched_bends_more
            else ""
        )
        + ". The size of the rise depends on how close the rigid solution comes to going slack at closest "
        f"approach (the rigid T_min of the published rows is "
        f"{r.rigid_flights[JUPITER_MATCHED].summary.min_tension_N:.0f} N for the matched and "
        f"{r.rigid_flights[JUPITER_UNMATCHED].summary.min_tension_N:.0f} N for the unmatched probe, with our "
        "calibrated atmosphere) and on the spring start: prestretched, F_max rises "
        f"{study.prestretched(JUPITER_MATCHED)['f_max_change_pct']:+.0f} % (matched) and "
        f"{study.prestretched(JUPITER_UNMATCHED)['f_max_change_pct']:+.0f} % (unmatched). Neither the atmosphere "
        "constants nor the start state were published; we report what the model gives and do not tune it.",
    ]


def _rods_statement(study: FlexibleStudy) -> str:
    def trend(name: str, key: str) -> str:
        return " -> ".join(f"{value:.3g}" for value in by_rods(study.variants, name, key))

    return (
        f"- **Number of rods** (N = {' -> '.join(map(str, RODS_COMPARED))}). F_max change, Mars unmatched: "
        f"{trend(MARS_UNMATCHED, 'f_max_change_pct')} %, Jupiter matched: {trend(JUPITER_MATCHED, 'f_max_change_pct')}"
        f" %, Jupiter unmatched: {trend(JUPITER_UNMATCHED, 'f_max_change_pct')} %; bending during the pass, Mars "
        f"unmatched: {trend(MARS_UNMATCHED, 'bending_during_deg')} deg, Jupiter unmatched: "
        f"{trend(JUPITER_UNMATCHED, 'bending_during_deg')} deg. 3 rods get the tension rise to within "
        f"{study.rods_gap_points:.1f} percentage points of 20 rods and e_f to within {study.rods_e_gap:.0e}"
        + (
            "; the rod-angle spread grows with N because finer rods resolve the curved shape"
            if study.bending_grows_with_rods
            else ""
        )
        + (
            "; the end normal forces fall with N because the end rods get shorter and lighter"
            if study.normals_fall_with_rods
            else ""
        )
        + "."
    )


# --- part 4: the flexible optimisation ------------------------------------------------------------------------------


def _flexible_optimum_row(r: Reproduction, name: str, rods: int) -> list[str]:
    opt, rigid = r.flexible_optima[name, rods], r.rigid_optima[name]
    s, o, rigid_mass = opt.result.summary, opt.maneuver, rigid.result.summary.tether_mass_kg
    bend = bending(opt.result)
    spin_change = 100 * (o.spin_rate_rad_s / rigid.maneuver.spin_rate_rad_s - 1)
    return [
        name,
        "3" if rods == 3 else f"{rods} (from the 3-rod optimum)",
        f"**{s.tether_mass_kg:.1f}**",
        f"{100 * (s.tether_mass_kg / rigid_mass - 1):+.1f} % / "
        f"{100 * (s.tether_mass_kg / PUBLISHED_RIGID[name].mass_kg - 1):+.1f} %",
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


def _flexible_optimum_rows(r: Reproduction) -> list[list[str]]:
    rows = []
    for name in r.published:
        if name in r.failures:
            rows.append([name, "3 / 10", f"failed: {r.failures[name]}"] + [""] * 10)
        else:
            rows += [_flexible_optimum_row(r, name, rods) for rods in (3, 10)]
    return rows


def _flexible_optimisation_report(r: Reproduction) -> list[str]:
    lines = [
        "Flexible optimisation (spring unstretched, T_min leaving out the spring's start-up transient as "
        "`docs/model.md` says), started "
        "from our rigid optimum of part 2; the 10-rod run starts from the 3-rod optimum (one start) to show whether "
        "3 rods are enough. Increase: over our rigid optimum / over the published rigid mass. Spin change: over our "
        "rigid optimum.",
        "",
        *_table(FLEXIBLE_OPTIMUM_HEADER, _flexible_optimum_rows(r)),
        "",
        "### Beside the published statements",
        "",
    ]
    if r.failures:
        return lines + ["- Some optimisations failed (see the table); no comparison for them."]
    numbers = flexible_optimum_numbers(r)
    judged = flexible_optimum_verdicts(numbers)
    return lines + [*verdict_table(judged), "", *_flexible_optimum_statements(numbers, judged)]


def _flexible_optimum_statements(numbers: dict[str, dict], judged: dict[str, Verdict]) -> list[str]:
    matched, unmatched = numbers[JUPITER_MATCHED], numbers[JUPITER_UNMATCHED]
    worst = largest_rods_gap(numbers)
    return [
        f"- **Mars**: increase {numbers[MARS_MATCHED]['increase_pct']:+.1f} % (matched) and "
        f"{numbers[MARS_UNMATCHED]['increase_pct']:+.1f} % (unmatched)"
        + (
            f", both within the mass resolution ({MASS_RESOLUTION_PCT:g} %), so their sign and ordering are not "
            "resolved here: in this model the flexible Mars tether costs essentially nothing."
            if mars_unresolved(numbers)
            else "."
        ),
        *(
            []
            if judged["jupiter matched spin"].holds
            else [
                f"- **Jupiter matched spin**: {matched['spin_change_pct']:+.1f} % at 3 rods, where the optimum instead "
                f"tilts the dumbbell to alpha_min {matched['alpha_min_deg']:.1f} deg; at 10 rods the spin is "
                f"{matched['spin_change_10_rods_pct']:+.1f} %."
            ]
        ),
        f"- **Jupiter unmatched**: alpha_min {unmatched['alpha_min_deg']:.2f} deg, a "
        f"{maneuver_kind(unmatched['alpha_min_deg'])} by this report's kinds (inclined from 20 deg)"
        + (
            "; the flexible flight of the published rigid design already had orbiter normal forces of only "
            f"{unmatched['flown_normal_orbiter_N']:.0f} N (part 3), so there was little left to reduce."
            if not judged["jupiter unmatched reduced"].holds
            else "."
        ),
        "- **3 rods enough?** Mass increase over the rigid optimum at 3 -> 10 rods: "
        + "; ".join(
            f"{n} {row['increase_pct']:+.1f} % -> {row['increase_10_rods_pct']:+.1f} %" for n, row in numbers.items()
        )
        + f". The largest difference, {abs(rods_gap_points(numbers[worst])):.1f} points, is at {worst}, where the "
        "10-rod optimiser (starting from the 3-rod optimum) ends with a spin "
        f"{numbers[worst]['spin_change_10_rods_pct']:+.1f} % over the rigid optimum.",
    ]


# --- parts 5 and 6: corridors and design maps -----------------------------------------------------------------------


def _corridor_row(name: str, design: str, c) -> list[str]:
    here = f"{c.maneuver.periapsis_radius_m / 1e3:,.3f}"
    causes = f"{c.lower_cause} / {c.upper_cause}"
    if c.lower_edge_m is None:
        return [name, design, here, "none", "", causes]
    edges = f"{c.lower_edge_m / 1e3:,.3f} to {c.upper_edge_m / 1e3:,.3f}"
    return [name, design, here, edges, f"{c.width_m:,.0f}", causes]


def _corridor_report(r: Reproduction) -> list[str]:
    found = corridor_numbers(r)
    none = found.none_published
    return [
        "The band of periapsis radii in which each design captures with no break, compression or surface impact "
        "(`tetherviz corridor`: everything but the periapsis radius flown as designed, alpha0 not re-trimmed; "
        f"edges found to {found.tolerance_m:g} m by a scan, then bisection). Causes: what happens just below the "
        "lower edge / just above the upper one.",
        "",
        *_table(CORRIDOR_HEADER, [_corridor_row(name, design, c) for (name, design), c in r.corridors.items()]),
        "",
        f"- The optimised designs (sized to F_max = sigma_u A with no safety factor, trimmed to e_t): the widest "
        f"corridor is {found.widest_m:,.0f} m; {found.broken_below} of {found.optimised} break just below their "
        f"lower edge and {found.escape_above} of {found.optimised} escape just above their upper edge"
        + (
            ": a minimum-mass tether has no strength margin, so a deeper pass breaks it and a shallower one escapes."
            if found.no_strength_margin
            else "."
        ),
        f"- Published diameters flown as tabulated: {', '.join(none)} {'have' if len(none) != 1 else 'has'} no "
        "corridor at all"
        + (" (over the breaking load wherever they capture, part 1)." if found.none_broken_throughout else ".")
        if none
        else "- Every published design flown as tabulated has a corridor.",
    ]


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
        *_table(DESIGN_MAP_HEADER, rows),
        "",
        *verdict_table(design_map_verdicts(numbers)),
    ]


SECTIONS = {
    SETTINGS: _settings,
    RIGID_FLIGHTS: _rigid_check,
    RIGID_OPTIMISATION: _rigid_optimisation,
    FLEXIBLE_STUDY: _flexible_study,
    FLEXIBLE_OPTIMISATION: _flexible_optimisation_report,
    CORRIDORS: _corridor_report,
    DESIGN_MAPS: _design_map_report,
}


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
    for title, section in SECTIONS.items():
        lines += [f"## {title}", "", f"*Computed in {r.part_times_s.get(title, 0.0):.1f} s.*", ""] + section(r) + [""]
    return "\n".join(lines)
