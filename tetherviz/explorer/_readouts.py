"""The readouts panel: the summary of the maneuver on screen, as Markdown."""

from __future__ import annotations

OUTCOME_BADGES = {
    "captured": "captured",
    "escape": "**ESCAPE** (not captured)",
    "surface impact": "**SURFACE IMPACT**",
    "compression": "**COMPRESSION** (the tether went slack)",
}


def _km(metres) -> str:
    return f"{metres / 1e3:,.1f} km"


def readouts_markdown(result) -> str:
    s, m = result.summary, result.maneuver
    load_pct = 100.0 * s.max_tension_N / s.breaking_load_N
    strength = "holds" if s.max_tension_N <= s.breaking_load_N * (1 + 1e-3) else "**BREAKS**"
    slack = " **SLACK: the tether goes into compression**" if s.min_tension_N < 0 else ""
    model = "rigid" if s.model == "rigid" else f"flexible, {s.rods} rods, spring {s.spring_start}"
    apoapsis = f"{s.apoapsis_radius_m / 1e3:.3g} km" if s.apoapsis_radius_m else "none (not captured)"
    clearance_ok = "" if s.clearance_m >= m.clearance_target_m else "**below target**"
    lines = [
        f"**Outcome**: {OUTCOME_BADGES.get(s.outcome, s.outcome)} ({model})",
        "",
        "| | |",
        "|---|---|",
        f"| e_f | {s.e_final:.6f} (target {m.target_eccentricity}) |",
        f"| apoapsis | {apoapsis} |",
        f"| clearance | {_km(s.clearance_m)} {clearance_ok} (target {_km(m.clearance_target_m)}) |",
        f"| F_max | {s.max_tension_N / 1e3:.3f} kN vs breaking {s.breaking_load_N / 1e3:.3f} kN ({load_pct:.0f} %) {strength} |",
        f"| T_min | {s.min_tension_N / 1e3:.3f} kN{slack} |",
        f"| tether mass | {s.tether_mass_kg:.1f} kg vs propellant {s.propellant_mass_kg:.0f} kg (ΔV {s.delta_v_m_s / 1e3:.2f} km/s) |",
        f"| alpha_min | {s.alpha_min_deg:.2f}° at closest approach |",
        f"| diameter | {s.diameter_m * 1e3:.4f} mm{' (auto-sized)' if m.auto_size else ''} |",
    ]
    if s.message:
        lines += ["", f"_{s.message}_"]
    if not m.body.atmosphere.calibrated:
        lines += ["", f"_The {m.planet} atmosphere is an illustrative fit, not calibrated._"]
    return "\n".join(lines)
