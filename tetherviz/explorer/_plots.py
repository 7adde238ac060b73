"""Time plots (viser's uPlot) with a vertical cursor at the playback time, one tab each.

One chart on screen at a time: software-rendered browsers pay about 50 ms a frame for every
chart drawn, and a chart in a hidden tab is not drawn.
"""

from __future__ import annotations

import math

import numpy as np

from ..display import (
    ALPHA_CONVENTION,
    BREAKING_LOAD_LINE_COLOUR,
    PLOTS,
    hex_colour,
    pale,
    plotted_values,
    series_colours,
    series_dashed,
)

MAX_POINTS = 400  # plot samples per series: enough for the eye, light on the websocket
MAX_ROD_SERIES = 10
REFERENCE_LABEL = "reference: "  # a pinned maneuver's series: pale, and thinner than the current ones
CURSOR = {"label": "now", "stroke": "#d0d0d0", "width": 1.5, "scale": "cursor", "points": {"show": False}}
CURSOR_RANGE = [0.0, 1.0]  # the cursor's own scale, fixed: it spans the plot's height
CURSOR_BASELINE = -1.0  # below CURSOR_RANGE, so uPlot's clip to the plot area hides it
# of display.PLOTS; hinges are left to recordings; the temperature has lines only with heating on
EXPLORER_GROUPS = ("tension", "normal", "angles", "altitude", "temperature")
AXIS_FONT = "15px sans-serif"  # readable on a projector
TIME_LABEL = "time since the start (s)"
AXES = (
    {"font": AXIS_FONT, "stroke": "#c8c8c8", "size": 36, "label": TIME_LABEL, "labelFont": AXIS_FONT, "labelSize": 22},
    {"font": AXIS_FONT, "stroke": "#c8c8c8", "size": 56},
)
# Angles are shown within -180..180 deg, so a turning tether jumps from one edge to the other: drawn as
# dots, which break there, rather than as a line, which would cross the whole chart at every jump.
DOTTED_TABS = frozenset(group.tab for group in PLOTS if any(series.angle for series in group.series))
DOT_SIZE = 3.5
LINE_WIDTH, REFERENCE_WIDTH = 2.0, 1.25
UNDERLAY_WIDTH = 5.0  # the orbiter's curve, drawn first: a wide band the probe's thin line, on top, does not hide


TICKS = 5  # about this many y intervals per chart
MOST_TICKS = 7  # a finer step may give up to this many, when it ends the axis closer to the data
TICK_STEPS = (1.0, 2.0, 2.5, 5.0, 10.0)  # times a power of ten
TOP_HEADROOM = 0.35  # of a tick step above the top tick: viser gives charts no top padding, which cut its label in half


def y_axis(low: float, high: float) -> tuple[list[float], float]:
    """A chart's y range and its one tick step of 1, 2, 2.5 or 5 x 10^k: of the steps giving TICKS to
    MOST_TICKS intervals, the one whose ticks end closest above the data, ticks at multiples of the step,
    the range from the tick below `low` to TOP_HEADROOM above the tick over `high`. Both are sent to
    uPlot (a range and a single increment), so the ticks are known here, not guessed."""
    if not (math.isfinite(low) and math.isfinite(high)):
        low, high = 0.0, 1.0
    span = high - low if high > low else max(abs(high), 1.0)
    power = 10.0 ** math.floor(math.log10(span / TICKS))
    coarsest = next(m * power for m in TICK_STEPS if m * power >= span / TICKS * (1 - 1e-9))

    def ends(step: float) -> tuple[float, float]:
        bottom = math.floor(low / step + 1e-9) * step
        return bottom, max(math.ceil(high / step - 1e-9) * step, bottom + step)

    def intervals(step: float) -> float:
        bottom, top = ends(step)
        return (top - bottom) / step

    steps = [m * power for m in TICK_STEPS if m * power <= coarsest * (1 + 1e-9)]
    steps = [step for step in steps if intervals(step) <= MOST_TICKS + 1e-9] or [coarsest]
    step = min(reversed(steps), key=lambda step: step * (intervals(step) + TOP_HEADROOM))  # the shortest axis
    bottom, top = ends(step)
    return [bottom, top + TOP_HEADROOM * step], step


def _scales(y_range: list[float]) -> dict:
    return {"x": {"time": False}, "y": {"range": y_range}, "cursor": {"range": CURSOR_RANGE}}


def _axes(step: float) -> tuple[dict, dict]:
    return AXES[0], {**AXES[1], "incrs": [step]}  # one increment: uPlot puts the ticks where y_axis says


def _series(label, colour, dash=None, dotted=False):
    """uPlot's series: the orbiter's wide under the probe's, a reference's thin, angles dotted."""
    width = (
        REFERENCE_WIDTH if label.startswith(REFERENCE_LABEL) else UNDERLAY_WIDTH if label == "orbiter" else LINE_WIDTH
    )
    if dotted:
        return {
            "label": label,
            "stroke": colour,
            "width": 0,
            "points": {"show": True, "size": DOT_SIZE, "fill": colour},
        }
    entry = {"label": label, "stroke": colour, "width": width}
    if dash:
        entry["dash"] = dash
    return entry


def plot_definitions(history, breaking_load_N: float, colour=hex_colour):
    """(tab, title with the y unit, [(series label, colour, values, dash)]) for every plot; `colour`
    turns a series' RGB into what is sent (by default its hex code)."""
    definitions = []
    for group in PLOTS:
        if group.key not in EXPLORER_GROUPS:
            continue
        series = []
        for s in group.series:
            values = plotted_values(history, group, s)
            if s.colour is not None:
                series.append((s.label, colour(s.colour), values, [4, 4] if s.field == "altitude_cm_m" else None))
            elif s.field in ("rod_angles_deg", "rod_temperature_K"):  # a spread of at most MAX_ROD_SERIES rods
                rods = values.shape[1]
                if rods == 0:
                    continue  # no temperatures: heating off
                shown = np.unique(np.linspace(0, rods - 1, min(rods, MAX_ROD_SERIES)).round().astype(int))
                colours = series_colours(len(shown))
                series += [
                    (f"{s.label} {i + 1}", colour(c), values[:, i], [8, 4] if series_dashed(n) else None)
                    for n, (i, c) in enumerate(zip(shown, colours, strict=False))
                ]
        if group.key == "tension":
            series.append(
                (
                    "breaking load",
                    colour(BREAKING_LOAD_LINE_COLOUR),
                    np.full(history.frames, breaking_load_N * group.unit_scale),
                    [6, 4],
                )
            )
        if series:
            definitions.append((group.tab, group.title, series))
    return definitions


def reference_series(reference) -> tuple[np.ndarray, dict]:
    """A reference's time axis and, by tab, its series (label, colour, values, dash) as plotted
    beside the current ones: labelled as the reference's and pale. Its breaking load is left out: one per chart."""
    by_tab = {
        tab: [
            (REFERENCE_LABEL + label, colour, np.asarray(values, float), dash)
            for label, colour, values, dash in series
            if label != "breaking load"
        ]
        for tab, _, series in plot_definitions(reference, 0.0, colour=lambda rgb: hex_colour(pale(rgb)))
    }
    return np.asarray(reference.time_s, float), by_tab


def with_reference(definitions, time_s: np.ndarray, reference) -> list:
    """Each chart's series followed by the reference's (from `reference_series`) at the times
    `time_s` of the current ones (a reference that ends sooner holds its last value)."""
    reference_time_s, by_tab = reference
    return [
        (
            tab,
            title,
            series
            + [
                (label, colour, np.interp(time_s, reference_time_s, values), dash)
                for label, colour, values, dash in by_tab.get(tab, [])
            ],
        )
        for tab, title, series in definitions
    ]


def tension_range_kN(history, breaking_load_N: float) -> list[float]:
    """The tension chart's data range: from 0 to the peak tension or the breaking load, whichever is
    higher (the line the tension must stay under is always in view); below 0 only in compression."""
    ends = np.concatenate([history.tension_at_orbiter_N, history.tension_at_probe_N])
    peak = max(breaking_load_N, float(np.max(ends, initial=0.0)))
    low = min(0.0, float(np.min(ends, initial=0.0)))
    return [low / 1e3, peak / 1e3]


def with_cursor(time_s: np.ndarray, columns: list[np.ndarray], index: int) -> tuple[np.ndarray, ...]:
    """The data with a time cursor: a series on its own fixed scale, out of sight below it but at `index`.

    The sample at `index` is repeated twice so the cursor goes baseline -> top -> baseline at one
    x (a vertical line) while every other series just repeats its value there. viser sends
    float64 arrays, which cannot hold uPlot's null gaps, hence a baseline outside the scale.
    """
    index = int(np.clip(index, 0, len(time_s) - 1))
    repeat = [index, index]
    x = np.insert(time_s, repeat, time_s[index])
    ys = [np.insert(c, repeat, c[index]) for c in columns]
    cursor = np.full(len(x), CURSOR_BASELINE)
    cursor[index + 1] = CURSOR_RANGE[1]
    return (x, *ys, cursor)


class Plots:
    """Four uPlot charts in tabs, redrawn when the maneuver or the cursor moves."""

    def __init__(self, gui):
        """Build inside the GUI container the plots belong in; later charts are added to it."""
        self._gui = gui
        gui.add_markdown("**Time plots** (grey vertical line: now)")
        self._tab_group = gui.add_tab_group()
        self._tabs = {}
        self._conventions = {}  # by tab: the text that says how its angles are counted
        self._handles = []
        self._signature = None
        self._history = None
        self._stride = 1
        self._columns = []
        self._y_axes = []  # (range, tick step) of every chart
        self._breaking_load_N = 0.0
        self._cursor_frame = 0
        self._reference = None  # a pinned maneuver's `reference_series`, drawn pale beside the current one

    def set_reference(self, history, redraw: bool = True) -> None:
        """Draw a reference maneuver's curves (pale, on the current time axis) beside the current ones
        (None: no reference). With `redraw` False they are only kept, for the next `set_history`."""
        self._reference = None if history is None else reference_series(history)
        if redraw and self._history is not None:
            self.set_history(self._history, self._breaking_load_N, self._cursor_frame)

    def series_labels(self) -> list[list[str]]:
        """The series each chart draws, by label (the cursor excluded)."""
        return [[s[0] for s in series] for _, series in self._signature] if self._signature else []

    def y_ranges(self) -> dict[str, list[float]]:
        """Every chart's y range, by title."""
        return {title: y_range for (title, _), (y_range, _) in zip(self._signature or (), self._y_axes, strict=False)}

    def set_history(self, history, breaking_load_N: float, cursor_frame: int) -> None:
        self._history = history
        self._breaking_load_N = breaking_load_N
        self._stride = max(1, int(np.ceil(history.frames / MAX_POINTS)))
        definitions = [  # only the samples sent: every stride-th
            (
                tab,
                title,
                [
                    (label, colour, np.asarray(values, float)[:: self._stride], dash)
                    for label, colour, values, dash in series
                ],
            )
            for tab, title, series in plot_definitions(history, breaking_load_N)
        ]
        tension_range = tension_range_kN(history, breaking_load_N)
        if self._reference is not None:
            definitions = with_reference(definitions, self._time(), self._reference)
        self._columns = [[s[2] for s in series] for _, _, series in definitions]
        self._y_axes = []
        for (tab, _, _), columns in zip(definitions, self._columns, strict=True):
            values = np.concatenate(columns + ([np.array(tension_range)] if tab == "Tension" else []))
            values = values[np.isfinite(values)]
            self._y_axes.append(y_axis(*(float(values.min()), float(values.max())) if values.size else (0.0, 1.0)))
        signature = tuple((title, tuple((s[0], s[1]) for s in series)) for _, title, series in definitions)
        if signature != self._signature:
            for handle in self._handles:
                handle.remove()
            self._handles = []
            self._signature = signature
            self._cursor_frame = cursor_frame
            self._add_charts(definitions)  # made with the cursor in place: their data is sent once
            return
        for handle, (y_range, step) in zip(self._handles, self._y_axes, strict=True):  # only the y axes that moved
            if handle.scales["y"]["range"] != y_range:
                handle.scales = _scales(y_range)
                handle.axes = _axes(step)
        self.set_cursor(cursor_frame)

    def _add_charts(self, definitions) -> None:
        for (tab, title, series), columns, (y_range, step) in zip(
            definitions, self._columns, self._y_axes, strict=False
        ):
            if tab not in self._tabs:
                self._tabs[tab] = self._tab_group.add_tab(tab)
            dotted = tab in DOTTED_TABS
            config = (
                [{"label": "t (s)"}]
                + [_series(label, colour, dash, dotted) for label, colour, _, dash in series]
                + [CURSOR]
            )
            with self._tabs[tab]:
                if dotted and tab not in self._conventions:  # said once, where the angles are read
                    self._conventions[tab] = self._gui.add_markdown(f"*{ALPHA_CONVENTION}.*")
                self._handles.append(
                    self._gui.add_uplot(
                        data=with_cursor(self._time(), columns, self._cursor_frame // self._stride),
                        series=tuple(config),
                        title=title,
                        scales=_scales(y_range),
                        axes=_axes(step),
                        legend={"live": False},  # names only: values on hover read "--" off the lines
                        aspect=1.5,
                    )
                )

    def _time(self) -> np.ndarray:
        return np.asarray(self._history.time_s, float)[:: self._stride]

    def set_cursor(self, frame: int) -> None:
        self._cursor_frame = frame
        if self._history is None:
            return
        index = frame // self._stride
        time_s = self._time()
        for handle, columns in zip(self._handles, self._columns, strict=False):
            handle.data = with_cursor(time_s, columns, index)
