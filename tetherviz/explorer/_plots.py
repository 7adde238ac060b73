"""Time plots (viser's uPlot) with a vertical cursor at the playback time, one tab each.

One chart on screen at a time: software-rendered browsers pay about 50 ms a frame for every
chart drawn, and a chart in a hidden tab is not drawn.
"""

from __future__ import annotations

import numpy as np

MAX_POINTS = 400  # plot samples per series: enough for the eye, light on the websocket
MAX_ROD_SERIES = 10
CURSOR = {"label": "now", "stroke": "#ff4040", "width": 1.5, "scale": "cursor", "points": {"show": False}}
PALETTE = ("#f2c12e", "#ff6e3c", "#4fc3f7", "#81c784", "#ba68c8", "#e57373", "#90a4ae", "#ffd54f", "#4db6ac", "#f06292")


def _series(label, colour, dash=None):
    entry = {"label": label, "stroke": colour, "width": 2}
    if dash:
        entry["dash"] = dash
    return entry


def plot_definitions(history, breaking_load_N: float):
    """(tab, title with the y unit, [(series label, colour, values, dash)]) for every plot."""
    rods = history.rod_angles_deg.shape[1]
    shown = np.unique(np.linspace(0, rods - 1, min(rods, MAX_ROD_SERIES)).round().astype(int))
    angle_series = [("chord", "#ffffff", history.tether_angle_deg, [4, 4])]
    angle_series += [(f"rod {i + 1}", PALETTE[n % len(PALETTE)], history.rod_angles_deg[:, i], None) for n, i in enumerate(shown)]
    return [
        ("Tension", "Tension (kN)", [
            ("orbiter", PALETTE[0], history.tension_at_orbiter_N / 1e3, None),
            ("probe", PALETTE[1], history.tension_at_probe_N / 1e3, None),
            ("breaking load", "#ff3030", np.full(history.frames, breaking_load_N / 1e3), [6, 4]),
        ]),
        ("Normal force", "Normal force (N)", [
            ("orbiter", PALETTE[0], history.normal_at_orbiter_N, None),
            ("probe", PALETTE[1], history.normal_at_probe_N, None),
        ]),
        ("Rod angles", "Rod angles alpha (deg)", angle_series),
        ("Altitude", "Altitude (km)", [
            ("orbiter", PALETTE[0], history.altitude_orbiter_m / 1e3, None),
            ("probe", PALETTE[1], history.altitude_probe_m / 1e3, None),
            ("CM", "#cccccc", history.altitude_cm_m / 1e3, [4, 4]),
        ]),
    ]


def with_cursor(time_s: np.ndarray, columns: list[np.ndarray], index: int) -> tuple[np.ndarray, ...]:
    """The data with a time cursor: a series on its own 0..1 scale that rises to 1 at `index`.

    The sample at `index` is repeated twice so the cursor goes 0 -> 1 -> 0 at one x (a
    vertical line) while every other series just repeats its value there. uPlot's typed
    arrays cannot hold gaps (NaN would break its autoscale), hence the 0 baseline.
    """
    index = int(np.clip(index, 0, len(time_s) - 1))
    repeat = [index, index]
    x = np.insert(time_s, repeat, time_s[index])
    ys = [np.insert(c, repeat, c[index]) for c in columns]
    cursor = np.zeros(len(x))
    cursor[index + 1] = 1.0
    return (x, *ys, cursor)


class Plots:
    """Four uPlot charts in tabs, redrawn when the maneuver or the cursor moves."""

    def __init__(self, gui):
        """Build inside the GUI container the plots belong in; later charts are added to it."""
        self._gui = gui
        gui.add_markdown("**Time plots** (red line: now)")
        self._tab_group = gui.add_tab_group()
        self._tabs = {}
        self._handles = []
        self._signature = None
        self._history = None
        self._stride = 1
        self._columns = []

    def set_history(self, history, breaking_load_N: float, cursor_frame: int) -> None:
        self._history = history
        self._stride = max(1, int(np.ceil(history.frames / MAX_POINTS)))
        definitions = plot_definitions(history, breaking_load_N)
        signature = tuple((title, tuple(s[0] for s in series)) for _, title, series in definitions)
        self._columns = [[np.asarray(s[2], float)[:: self._stride] for s in series] for _, _, series in definitions]
        if signature != self._signature:
            for handle in self._handles:
                handle.remove()
            self._handles = []
            self._signature = signature
            self._add_charts(definitions)
        self.set_cursor(cursor_frame)

    def _add_charts(self, definitions) -> None:
        for (tab, title, series), columns in zip(definitions, self._columns):
            if tab not in self._tabs:
                self._tabs[tab] = self._tab_group.add_tab(tab)
            config = [{"label": "t (s)"}] + [_series(label, colour, dash) for label, colour, _, dash in series] + [CURSOR]
            with self._tabs[tab]:
                self._handles.append(self._gui.add_uplot(
                    data=with_cursor(self._time(), columns, 0), series=tuple(config), title=title,
                    scales={"x": {"time": False}, "cursor": {"range": [0.0, 1.0]}}, aspect=1.5,
                ))

    def _time(self) -> np.ndarray:
        return np.asarray(self._history.time_s, float)[:: self._stride]

    def set_cursor(self, frame: int) -> None:
        if self._history is None:
            return
        index = frame // self._stride
        time_s = self._time()
        for handle, columns in zip(self._handles, self._columns):
            handle.data = with_cursor(time_s, columns, index)
