"""The readouts panel: the summary of the maneuver on screen, as Markdown, in the words of the CLI,
led by one plain sentence of what happened, with the words it uses explained (`GLOSSARY`)."""

from __future__ import annotations

import html

from ..core.result import model_label, summary_notes, summary_rows
from ..display import outcome_sentence

# The words of the readouts, the compare table and the outcome, each in plain words: shown in the
# "What the words mean" folder and as the hover text of the readouts' labels.
GLOSSARY = {
    "e_f": "the final eccentricity, the shape of the orbit after the pass: below 1 the planet holds the pair "
    "in an ellipse (captured), 1 or more and it flies away; the design aims for the target e_t",
    "F_max": "the hardest pull (tension) in the tether during the pass; it must stay under the breaking load, "
    "the pull at which the tether snaps",
    "T_min": "the weakest pull in the tether during the pass; below zero the tether is pushed, not pulled",
    "compression": "a tether can only pull, like a rope; where the numbers say it is pushed (negative tension) "
    "a real tether would go slack and tangle: compression in a tether is a failure",
    "clearance": "how far the orbiter is above the probe when the probe is deepest in the air; "
    "the design keeps at least the target, so the orbiter stays out of the air",
    "alpha_min": "α at closest approach: how far the tether leans from straight up when the probe is deepest in the air",
    "alpha0": "α at the start of the flythrough; Trim finds the alpha0 that ends in the target orbit",
    "breaking load": "the pull at which the tether snaps: its strength times its cross-section",
    "normal force": "the sideways push of the tether on an end mass, across the tether",
}
TERM_OF_LABEL = {
    "final e_f": "e_f",
    "F_max": "F_max",
    "T_min": "T_min",
    "clearance": "clearance",
    "alpha_min": "alpha_min",
}


def glossary_markdown() -> str:
    """Every word of GLOSSARY, one line each."""
    return "\n".join(f"- **{term}**: {meaning}." for term, meaning in GLOSSARY.items())


def _explained(label: str) -> str:
    """A readouts label with its plain meaning as hover text, when it has one."""
    term = TERM_OF_LABEL.get(label)
    if term is None:
        return label
    return f'<span title="{html.escape(GLOSSARY[term])}" style="border-bottom: 1px dotted">{label}</span>'


def _escape(text: str) -> str:
    return text.replace("|", "\\|")


def readouts_markdown(result) -> str:
    """The outcome in one plain sentence, then `summary_rows` (the CLI's and the recording's wording) as a
    table, then the notes, each its own line."""
    m = result.maneuver
    (_, outcome), *rows = summary_rows(result)
    lines = [outcome_sentence(result), "", f"Outcome: {outcome} (model: {model_label(result.summary)})", ""]
    lines += ["| | |", "|---|---|"]
    lines += [f"| {_explained(label)} | {_escape(value)} |" for label, value in rows]
    lines.append(f"| diameter | {m.tether_diameter_m * 1e3:.4f} mm |")
    lines += ["", *[f"- _Note: {note}._" for note in summary_notes(result)]]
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


def difference_text(difference: float, decimals: int) -> str:
    """A signed difference as written: "+0.120", "-3.0", and "0" when it rounds to nothing (never "-0.000")."""
    if round(difference, decimals) == 0.0:
        return "0"
    return f"{difference:+.{decimals}f}"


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
        lines.append(
            f"| {_explained(label)} | {a:.{decimals}f} {unit} | {b:.{decimals}f} {unit} | "
            f"{difference_text(a - b, decimals)} {unit} |"
        )
    return "\n".join(lines)
