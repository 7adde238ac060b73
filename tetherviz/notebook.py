"""tetherviz in a Jupyter notebook: `result.show()` plays the explorer's scene inline and
`result.plot()` draws the explorer's plots with matplotlib.

Both take everything from the result; nothing is flown again.
"""

from __future__ import annotations

import html
import tempfile

from .core.result import ManeuverResult, summary_title
from .display import BREAKING_LOAD_COLOUR, PLOTS, hex_colour, plotted_values, series_colours, series_dashed

PLOTTED_GROUPS = ("tension", "normal", "angles", "altitude")  # of display.PLOTS, as in the explorer


def show(result: ManeuverResult, height: int = 520, view: str = "follow", exaggeration: float = 1.0):
    """The maneuver's scene (tether, colours, arrows, shells, play and time scrub) inline in a
    notebook; outside one, written to a temporary HTML file whose path is returned."""
    from .explorer._offline import scene_html  # viser loads on first use

    page = scene_html(result, view=view, exaggeration=exaggeration)
    try:
        from IPython import get_ipython
        from IPython.display import HTML, display

        in_notebook = get_ipython() is not None
    except ImportError:
        in_notebook = False
    if in_notebook:
        frame = f'<iframe srcdoc="{html.escape(page, quote=True)}" width="100%" height="{height}" style="border:none"></iframe>'
        display(HTML(f"<div>{frame}</div>"))  # a bare <iframe> makes IPython warn on every call
        return None
    with tempfile.NamedTemporaryFile("w", suffix=".html", prefix="tetherviz-", delete=False) as handle:
        handle.write(page)
    return handle.name


def plot(result: ManeuverResult, groups: tuple[str, ...] = PLOTTED_GROUPS):
    """A matplotlib Figure (shown by a notebook, or `.savefig(path)`) with one panel per plot group."""
    from matplotlib.figure import Figure  # no pyplot: no global state, any backend

    history = result.history
    chosen = [group for key in groups for group in PLOTS if group.key == key]
    figure = Figure(figsize=(9.0, 2.3 * len(chosen)), layout="constrained")
    axes = figure.subplots(len(chosen), 1, sharex=True, squeeze=False)[:, 0]
    for ax, group in zip(axes, chosen, strict=True):
        for series in group.series:
            if series.key == "hinges":  # left to recordings, as in the explorer
                continue
            values = plotted_values(history, group, series)
            if values.ndim == 1:
                ax.plot(history.time_s, values, color=hex_colour(series.colour), label=series.label)
                continue
            for i, colour in enumerate(series_colours(values.shape[1])):
                style = "--" if series_dashed(i) else "-"
                ax.plot(history.time_s, values[:, i], style, color=hex_colour(colour), label=f"{series.label} {i + 1}")
        if group.key == "tension":
            breaking = result.maneuver.breaking_load_N * group.unit_scale
            ax.axhline(breaking, color=hex_colour(BREAKING_LOAD_COLOUR), linestyle=":", label="breaking load")
        ax.set_ylabel(group.title)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize="small", ncols=min(4, len(ax.get_lines())))
    axes[-1].set_xlabel("time since the start (s)")
    figure.suptitle(summary_title(result))
    return figure
