"""The readouts panel: the summary of the maneuver on screen, as Markdown, in the words of the CLI."""

from __future__ import annotations

from ..core.result import model_label, summary_notes, summary_rows


def _escape(text: str) -> str:
    return text.replace("|", "\\|")


def readouts_markdown(result) -> str:
    """`summary_rows` (the CLI's and the recording's wording): the outcome first, then a table, then the notes."""
    m = result.maneuver
    (_, outcome), *rows = summary_rows(result)
    lines = [f"**Outcome**: {outcome} (model: {model_label(result.summary)})", "", "| | |", "|---|---|"]
    lines += [f"| {label} | {_escape(value)} |" for label, value in rows]
    lines.append(f"| diameter | {m.tether_diameter_m * 1e3:.4f} mm |")
    lines += ["", *[f"_Note: {note}._" for note in summary_notes(result)]]
    return "\n".join(lines)


# What a comparison shows, side by side: (label, summary field, unit, scale, decimals).
COMPARED = (
    ("F_max", "max_tension_N", "kN", 1e-3, 3),
    ("T_min", "min_tension_N", "kN", 1e-3, 3),
    ("normal force at the orbiter", "max_normal_at_orbiter_N", "N", 1.0, 1),
    ("normal force at the probe", "max_normal_at_probe_N", "N", 1.0, 1),
    ("bending (rod spread)", "max_rod_angle_spread_deg", "deg", 1.0, 2),
    ("alpha_min", "alpha_min_deg", "deg", 1.0, 2),
    ("clearance", "clearance_m", "km", 1e-3, 3),
    ("final e_f", "e_final", "", 1.0, 7),
    ("tether mass", "tether_mass_kg", "kg", 1.0, 2),
)


def comparison_markdown(result, reference) -> str:
    """The maneuver on screen against the pinned reference: both values and the difference."""
    now, ref = result.summary, reference.summary
    lines = [
        f"**Compared with the reference** (pale and thin, in the scene and the plots): *{reference.maneuver.name}*, "
        f"{model_label(ref)}, {ref.outcome}",
        "",
        "| | now | reference | now − reference |",
        "|---|---|---|---|",
    ]
    for label, field, unit, scale, decimals in COMPARED:
        a, b = getattr(now, field) * scale, getattr(ref, field) * scale
        lines.append(f"| {label} | {a:.{decimals}f} {unit} | {b:.{decimals}f} {unit} | {a - b:+.{decimals}f} {unit} |")
    return "\n".join(lines)
