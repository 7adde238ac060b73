"""The readouts panel: the summary of the maneuver on screen, as Markdown, in the words of the CLI."""

from __future__ import annotations

from ..core.result import summary_notes, summary_rows, summary_title


def _escape(text: str) -> str:
    return text.replace("|", "\\|")


def readouts_markdown(result) -> str:
    """`summary_rows` (the CLI's and the recording's wording) as a table, with the notes below it."""
    m = result.maneuver
    lines = [f"**{_escape(summary_title(result))}**", "", "| | |", "|---|---|"]
    lines += [f"| {label} | {_escape(value)} |" for label, value in summary_rows(result)]
    lines.append(f"| diameter | {m.tether_diameter_m * 1e3:.4f} mm |")
    lines += ["", *[f"_Note: {note}._" for note in summary_notes(result)]]
    return "\n".join(lines)
