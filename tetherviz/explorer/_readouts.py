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
