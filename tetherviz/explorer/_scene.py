"""The 3-D scene: planet, atmosphere shells, trajectory, tether, end masses and force arrows.

Motion is planar, so the scene is drawn in the z = 0 plane and watched from +z. Planets are
huge next to a tether (Jupiter: 71,492 km against 38 km), so nothing is ever sent in planet-
centred coordinates: every vertex is computed in float64, relative to a view origin near
the tether, scaled to about ten scene units, and only then cast to float32.

Two views:
- "follow": the local-vertical frame of the centre of mass (CM at the origin, local vertical
  up, direction of flight to the right): the tether stands upright with the limb below.
- "orbit": a fixed frame centred on the CM's closest approach, framing the whole flythrough.
"""

from __future__ import annotations

import html
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..core.heating import temperature_arclength_m
from ..display import (
    ARROW_COLOURS,
    ARROW_SCALE_GROUP,
    BACKGROUND_COLOUR,
    COMPRESSION_COLOUR,
    LOCAL_VERTICAL_COLOUR,
    NORMAL_GAIN,
    ORBITER_COLOUR,
    OVERLOAD_COLOUR,
    OVERLOAD_WIDTH,
    PLANET_COLOUR,
    PROBE_COLOUR,
    TEMPERATURE_COLOURS,
    TEMPERATURE_STOPS,
    TENSION_COLOURS,
    TENSION_STOPS,
    TRAJECTORY_AHEAD,
    TRAJECTORY_DONE,
    arrow_kind,
    arrow_scales_m_per_N,
    arrow_vectors_m,
    atmosphere_shells,
    end_forces,
    local_vertical_basis,
    newtons_per_tether_length,
    pale,
    shell_colour,
    shown_angle_deg,
    temperature_colours,
    tension_colours,
)

if TYPE_CHECKING:
    from viser import LabelHandle

VIEWS = ("follow", "orbit")
TETHER_UNITS = 10.0  # the tether's length in scene units in the follow view, when it is first drawn
# A changed length keeps the follow view's scale while the tether stays within these many TETHER_UNITS
# (so a student sees it grow or shrink); beyond, the view is scaled for the new length.
KEPT_SCALE_RANGE = (0.6, 1.4)
CAMERA = {"position": (0.0, 0.0, 1.6 * TETHER_UNITS), "look_at": (0.0, 0.0, 0.0), "up": (0.0, 1.0, 0.0)}  # top-down
ORBIT_UNITS = 6.0  # the flythrough's half-extent in scene units in the orbit view: inside the gap between the panels
FOLLOW_HALF_WIDTH = 40.0  # how far, in scene units, the limb and shells are drawn either side
TETHER_SAMPLES = 96  # points along the drawn tether (tension colours, bending)
ARC_STEP_RAD = math.radians(0.5)  # chord angle: the sagitta stays below 1e-5 of the radius
ARC_MAX_SAMPLES = 181  # a whole circle in 2-degree chords (orbit view: sagitta 1.5e-4 of the radius)
TRAJECTORY_CAPACITY = 256  # segments of the drawn trajectory, always: a re-created node costs the browser a frame
MAX_SHELLS = 24
TOP_SHELL = 12  # shells drawn up to r_ref + 12 H, where the density is 6e-6 of the reference
# One size for every label: the browser rasterizes each glyph once per size, a few per drawn frame,
# so on a slow (software-rendered) page every extra size or glyph delays the first labels.
LABEL_SCALE = 1.2
# Every character of the air lines', alpha's and the scale bar's labels, primed in a new tab. The browser draws a
# group of labels (of one size and depth test) once it has rasterized all their glyphs, a few per drawn frame: the
# ground label's words are in a group of their own (depth-tested), so that their letters hold back no other label.
LABEL_GLYPHS = "α = -0123456789° km"
TETHER_MARKER = "◀ tether (too small to see here)"
LABEL_X = -6.5  # scene x of the shells' altitude labels: the left edge of the scene, clear of the tether
LABELLED_HALF_HEIGHT = 20.0  # scene units from the CM: an air line this near the view has its label made
MAX_DEPARTURE = 0.25  # of the tether length: the largest drawn bend, so that no exaggeration folds the tether
MASS_RADIUS = {"follow": 0.25, "orbit": 0.05}  # end masses, scene units: in the orbit view below the atmosphere band
MASS_STUB = 0.06  # scene units: an end mass is a segment this long (round caps: a disc; shorter ones show a seam)
# Pixels per scene unit at the opening camera on a 720-px-high page (viser's 75 degree field of view). End masses
# are drawn this many pixels wide per scene unit: a line in scene units costs the browser two more shaders than
# the screen-unit lines every other line is, compiled in software while the first screen waits.
PIXELS_PER_UNIT = 720.0 / (2.0 * CAMERA["position"][2] * math.tan(math.radians(75.0) / 2.0))
DASH_GAP_COLOUR = BACKGROUND_COLOUR  # every other stretch in compression, for dashes
VERTICAL_HALF_LENGTH = 7.0  # scene units of the dashed local vertical either side of the CM
ALPHA_ARC_RADIUS = 2.0
ALPHA_ARC_SEGMENTS = 16
ARROW_HEAD = 0.35  # scene units, at most a third of the arrow
SCALE_BAR_KM = (0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0)  # the longest that fits in a third of the tether is drawn
SCALE_BAR_AT = (2.0, -9.0)  # scene units: below the tether, right of the vertical, clear of the shell labels

# z layers keep coplanar things apart (no z-fighting): planet < shells < trajectory < tether < reference
# tether < its masses < arrows' casings < arrows < end masses (the arrows start from under their ball)
Z_PLANET, Z_SHELL, Z_TRAJECTORY, Z_TETHER = -0.06, -0.04, -0.02, 0.0
Z_REFERENCE, Z_REFERENCE_MASS, Z_CASING, Z_ARROW, Z_MASS = 0.015, 0.02, 0.025, 0.03, 0.035

SHELL_STYLE = {"thickness": 1.5, "thickness_units": "screen"}
TRAJECTORY_STYLE = {"thickness": 2.0, "thickness_units": "screen"}
TETHER_STYLE = {"thickness": 5.0, "thickness_units": "screen"}
REFERENCE_STYLE = {"thickness": 2.5, "thickness_units": "screen"}  # half the tether's, drawn over it: a ghost
OVERLOAD_STYLE = {"thickness": 5.0 * OVERLOAD_WIDTH, "thickness_units": "screen"}
ARROW_STYLE = {"thickness": 3.0, "thickness_units": "screen"}  # flat lines: drawn in exactly the legend's colour
CASING_STYLE = {"thickness": 7.0, "thickness_units": "screen"}  # a dark band 2 px wide either side of an arrow
CASING_CAPACITY = 15  # segments: three arrows' at each end mass, drag's at the probe (3 strokes each)
GUIDE_STYLE = {"thickness": 1.5, "thickness_units": "screen"}


def prime_label_glyphs(scene) -> None:
    """A hidden label of the glyphs most labels use, for a tab before its session is built: the frames that
    follow the first maneuver are a software-rendered page's slowest, these glyphs are drawn while it sets up."""
    scene.add_label("/glyph_primer", LABEL_GLYPHS, font_screen_scale=LABEL_SCALE, visible=False)


def vertex_colours(rgb) -> np.ndarray:
    """The colours to send for line segments so that they appear as `rgb` (sRGB, 0-255).

    The browser treats per-vertex colours as linear light and encodes them to sRGB on output,
    which would pale every line (the legend's red drag arrow rendered pink): send them decoded.
    """
    c = np.asarray(rgb, float) / 255.0
    linear = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return np.round(255.0 * linear).astype(np.uint8)


def legend_html(
    breaking_load_N: float,
    exaggeration_asked: float,
    exaggeration_drawn: float,
    view: str,
    reference_name: str | None = None,
    temperature_range_K: tuple[float, float] | None = None,
) -> str:
    """The key to the scene: tension colours (or, given the start and service temperatures, temperature
    colours), arrows and their one scale, end masses, guides."""
    stops = ", ".join(
        f"rgb({r:.0f},{g:.0f},{b:.0f}) {100 * f:.0f}%"
        for f, (r, g, b) in zip(TENSION_STOPS, TENSION_COLOURS, strict=False)
    )

    def swatch(rgb, style="solid"):
        r, g, b = (int(c) for c in rgb)
        border = (
            f"border:2px dashed rgb({r},{g},{b});background:none"
            if style == "dashed"
            else f"background:rgb({r},{g},{b})"
        )
        height = 7 if style == "thick" else 4
        return (
            f"<span style='display:inline-block;width:22px;height:{height}px;{border};"
            "vertical-align:middle;margin:0 5px 0 8px'></span>"
        )

    if view == "follow":
        bending = (
            f"Bending drawn &times;{exaggeration_drawn:.3g}"
            + (
                f" (asked &times;{exaggeration_asked:g}; capped so the drawn tether does not fold)"
                if exaggeration_drawn < exaggeration_asked
                else ""
            )
            + ": the curve through the hinges, magnified sideways."
            if exaggeration_asked != 1
            else "Bending drawn true to scale."
        )
        arrows = (
            f"<b>Arrows</b> (one tether length = {newtons_per_tether_length(breaking_load_N) / 1e3:.2f} kN, "
            f"3 &times; the breaking load):<br>{swatch(ARROW_COLOURS['tension'])}tension "
            f"{swatch(ARROW_COLOURS['normal'])}sideways (normal) force, drawn &times;{NORMAL_GAIN:g}, from the "
            f"tension arrow's tip {swatch(ARROW_COLOURS['drag'])}drag on the probe (cut at one tether length)<br>"
            f"{swatch(LOCAL_VERTICAL_COLOUR, 'dashed')}local vertical; &alpha; = the tether's angle from it<br>"
            f"{bending}"
        )
    else:
        arrows = "Orbit view: the whole flythrough; the tether is far too small to see, its place is marked."
    tension_key = (
        "<b>Tether colour = tension</b>, as a fraction of the breaking load"
        f"<div style='height:14px;border-radius:3px;background:linear-gradient(to right, {stops})'></div>"
        "<div style='display:flex;justify-content:space-between'>"
        f"<span>0</span><span>{breaking_load_N / 2e3:.2f} kN</span><span>{breaking_load_N / 1e3:.2f} kN (breaks)</span>"
        "</div>"
    )
    return (
        "<div style='font-size:15px;line-height:1.6'>"
        + (tension_key if temperature_range_K is None else temperature_key_html(*temperature_range_K))
        + f"{swatch(OVERLOAD_COLOUR, 'thick')}thick white: above the breaking load"
        f"{swatch(COMPRESSION_COLOUR, 'dashed')}dashed grey: compression<br>"
        f"<span style='color:{_css(ORBITER_COLOUR)}'>&#9679;</span> orbiter "
        f"<span style='color:{_css(PROBE_COLOUR)}'>&#9679;</span> probe; "
        "blue lines: the air, each one scale height (density &divide; e) above the last<br>"
        + (
            f"<b>Pale thin tether, small balls</b>: the reference, <i>{html.escape(reference_name)}</i>, at the same time "
            "(follow view: about its own centre)<br>"
            if reference_name
            else ""
        )
        + f"{arrows}</div>"
    )


def temperature_key_html(start_K: float, limit_K: float) -> str:
    """The temperature colour map's key, from the start temperature to the material's service limit."""
    stops = ", ".join(
        f"rgb({r:.0f},{g:.0f},{b:.0f}) {100 * f:.0f}%"
        for f, (r, g, b) in zip(TEMPERATURE_STOPS, TEMPERATURE_COLOURS, strict=True)
    )
    return (
        "<b>Tether colour = temperature</b> (white: above the service limit)"
        f"<div style='height:14px;border-radius:3px;background:linear-gradient(to right, {stops})'></div>"
        "<div style='display:flex;justify-content:space-between'>"
        f"<span>{start_K:.0f} K</span><span>{limit_K:.0f} K (service limit)</span></div>"
    )


def alpha_text(angle_deg: float) -> str:
    """The scene's α label, in whole degrees: an angle just below zero reads 0, not -0."""
    return f"α = {round(angle_deg)}°"


def _css(rgb) -> str:
    return "rgb({},{},{})".format(*(int(c) for c in rgb))


@dataclass(frozen=True)
class ViewFrame:
    """scene = scale * basis @ (p - origin): a planar, float64 map from metres to scene units."""

    origin: np.ndarray  # (2,) metres, planet-centred inertial
    basis: np.ndarray  # (2, 2): rows are the scene's x (flight direction) and y (local up)
    scale: float  # scene units per metre

    @staticmethod
    def local_vertical(point_m: np.ndarray, scale: float) -> ViewFrame:
        return ViewFrame(np.asarray(point_m, float), local_vertical_basis(point_m), scale)

    def to_scene(self, points_m: np.ndarray, z: float = 0.0) -> np.ndarray:
        planar = (np.asarray(points_m, float) - self.origin) @ self.basis.T * self.scale
        out = np.empty(planar.shape[:-1] + (3,), np.float32)
        out[..., :2] = planar
        out[..., 2] = z
        return out

    def vectors_to_scene(self, vectors: np.ndarray) -> np.ndarray:
        """Directions (no origin shift), still in metres."""
        return np.asarray(vectors, float) @ self.basis.T


def exaggerate_bending(points_m: np.ndarray, start_m: np.ndarray, end_m: np.ndarray, factor: float) -> np.ndarray:
    """Magnify each point's departure from the straight chord start -> end by `factor`."""
    if factor == 1.0:
        return points_m
    chord = end_m - start_m
    length = np.hypot(*chord)
    if length == 0.0:
        return points_m
    unit = chord / length
    rel = points_m - start_m
    along = rel @ unit
    foot = start_m + along[..., None] * unit
    return foot + factor * (points_m - foot)


def bending_cap(history) -> float:
    """The largest exaggeration that keeps every hinge, at every time, within MAX_DEPARTURE tether
    lengths of the chord probe -> orbiter: one factor for the whole maneuver."""
    chord = history.orbiter_position_m - history.probe_position_m  # (F, 2)
    length = np.hypot(*chord.T)
    rel = history.joint_positions_m - history.probe_position_m[:, None, :]
    cross = np.abs(rel[..., 0] * chord[:, None, 1] - rel[..., 1] * chord[:, None, 0])
    departure = np.max(cross, axis=1) / length**2  # in tether lengths
    largest = float(np.max(departure, initial=0.0))
    return max(1.0, MAX_DEPARTURE / largest) if largest > 0 else math.inf


def catmull_rom(points: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The smooth curve through `points` (n, 2) at parameters `u` in [0, n - 1] (point i at u = i)."""
    padded = np.concatenate([2 * points[:1] - points[1:2], points, 2 * points[-1:] - points[-2:-1]])
    i = np.minimum(u.astype(int), len(points) - 2)
    t = (u - i)[:, None]
    p0, p1, p2, p3 = padded[i], padded[i + 1], padded[i + 2], padded[i + 3]
    return 0.5 * (2 * p1 + (p2 - p0) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t**2 + (3 * p1 - p0 - 3 * p2 + p3) * t**3)


def drawn_tether(
    joints_m: np.ndarray, start_m: np.ndarray, end_m: np.ndarray, factor: float, samples: int = TETHER_SAMPLES
) -> np.ndarray:
    """Points along the tether as drawn (metres, probe -> end of rod N), bending magnified by `factor`.

    At 1 the rods are drawn straight, as flown. Magnified, the hinges' departures from the chord
    are multiplied and a smooth curve is drawn through them, so the picture shows the bend, not
    kinks of rods that are straight in truth (keep `factor` within `bending_cap`).
    """
    rods = len(joints_m) - 1
    u = np.linspace(0.0, rods, max(samples, 2 * rods + 1))
    if factor == 1.0 or rods < 2:
        i = np.minimum(u.astype(int), rods - 1)
        f = (u - i)[:, None]
        return joints_m[i] * (1.0 - f) + joints_m[i + 1] * f
    return catmull_rom(exaggerate_bending(joints_m, start_m, end_m, factor), u)


def rotate(vectors: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return vectors @ np.array([[c, s], [-s, c]])


def direction_angle(vector) -> float:
    return math.atan2(float(vector[1]), float(vector[0]))


def arrow_segments(start: np.ndarray, vector: np.ndarray, z: float) -> np.ndarray:
    """(3, 2, 3): shaft and two head strokes of a flat arrow from `start` (scene units)."""
    length = float(np.hypot(*vector))
    tip = start + vector
    back = -vector / length * min(ARROW_HEAD, length / 3)
    heads = [tip + rotate(back[None], a)[0] for a in (math.radians(28), -math.radians(28))]
    segments = np.array([[start, tip], [tip, heads[0]], [tip, heads[1]]], float)
    return np.concatenate([segments, np.full((3, 2, 1), z)], axis=2)


def arc_samples(half_angle: float, minimum: int = 9) -> int:
    """Points for an arc of 2 * half_angle: few in the follow view, where arcs are nearly straight."""
    return min(ARC_MAX_SAMPLES, max(minimum, math.ceil(2.0 * half_angle / ARC_STEP_RAD) + 1))


def arc_relative_to_surface(
    radius_m: float, body_radius_m: float, half_angle: float, samples: int | None = None
) -> np.ndarray:
    """Points of a circle about the planet centre, relative to the sub-origin surface point.

    Angles are measured from the local vertical toward the direction of flight; written with
    sin^2 so that a 40 km arc of a 71,000 km circle keeps its metres (no cancellation).
    """
    phi = np.linspace(-half_angle, half_angle, samples or arc_samples(half_angle))
    x = radius_m * np.sin(phi)
    y = (radius_m - body_radius_m) - 2.0 * radius_m * np.sin(phi / 2.0) ** 2
    return np.stack([x, y], axis=-1)


def polyline_segments(points: np.ndarray) -> np.ndarray:
    return np.stack([points[:-1], points[1:]], axis=1)


def trajectory_segments(
    points: np.ndarray, frame: int, window: float | None = None, capacity: int = TRAJECTORY_CAPACITY
) -> tuple[np.ndarray, np.ndarray]:
    """Exactly `capacity` segments of the polyline `points` (scene units), coloured flown / ahead of `frame`.

    With a `window`, only segments touching the square |x|, |y| <= window are kept (software
    renderers pay for every segment, even off screen); a longer line is thinned evenly. Unused
    slots repeat the last segment (zero-length ones would make software renderers rasterise
    degenerate quads).
    """
    index = np.arange(len(points))
    if window is not None:
        inside = np.all(np.abs(points[:, :2]) <= window, axis=1)
        keep = inside[:-1] | inside[1:]
        starts = index[:-1][keep]
        index = np.unique(np.concatenate([starts, starts + 1])) if len(starts) else index[frame : frame + 1]
    stride = max(1, math.ceil((len(index) - 1) / capacity))
    index = np.unique(np.append(index[::stride], index[-1]))
    if len(index) < 2:
        index = np.repeat(index, 2)
    segments = polyline_segments(points[index])
    colours = np.empty(segments.shape, np.uint8)
    colours[:] = TRAJECTORY_AHEAD
    colours[index[:-1] < frame] = TRAJECTORY_DONE
    extra = capacity - len(segments)
    return (
        np.concatenate([segments, np.broadcast_to(segments[-1], (extra, 2, 3))]),
        np.concatenate([colours, np.broadcast_to(colours[-1], (extra, 2, 3))]),
    )


@dataclass
class Backdrop:
    """The static part of a view: limb and shells, drawn relative to the sub-origin surface point."""

    planet_vertices: np.ndarray
    planet_faces: np.ndarray
    shell_segments: np.ndarray
    shell_colours: np.ndarray
    labels: list[tuple[str, np.ndarray]]


def build_backdrop(body, atmosphere, scale: float, half_width_units: float) -> Backdrop:
    half_angle = min(math.pi, half_width_units / (scale * body.radius_m))
    samples = arc_samples(half_angle, minimum=33)
    surface = arc_relative_to_surface(body.radius_m, body.radius_m, half_angle, samples)
    depth = min(body.radius_m, 3.0 * half_width_units / scale)
    floor = arc_relative_to_surface(body.radius_m - depth, body.radius_m, half_angle, samples)
    vertices = np.concatenate([surface, floor]) * scale
    n = len(surface)
    i = np.arange(n - 1)
    faces = np.concatenate([np.stack([i, i + n, i + 1], 1), np.stack([i + 1, i + n, i + n + 1], 1)]).astype(np.uint32)
    planet_vertices = np.concatenate([vertices, np.full((2 * n, 1), Z_PLANET)], axis=1).astype(np.float32)

    segments, colours, labels = [], [], []
    for radius, k in atmosphere_shells(atmosphere, body.radius_m):
        arc = arc_relative_to_surface(radius, body.radius_m, min(math.pi, half_width_units / (scale * radius))) * scale
        arc3 = np.concatenate([arc, np.full((len(arc), 1), Z_SHELL)], axis=1)
        segments.append(polyline_segments(arc3))
        colours.append(np.broadcast_to(np.array(shell_colour(k), np.uint8), (len(arc) - 1, 2, 3)))
        label_y = np.interp(LABEL_X, arc[:, 0], arc[:, 1])  # on the line, between its few chords
        labels.append((f"{(radius - body.radius_m) / 1e3:.0f} km", np.array([LABEL_X, label_y, Z_SHELL])))
    if segments:
        shell_segments = np.concatenate(segments).astype(np.float32)
        shell_colours = np.concatenate(colours).astype(np.uint8)
    else:
        shell_segments = np.zeros((1, 2, 3), np.float32)
        shell_colours = np.zeros((1, 2, 3), np.uint8)
    return Backdrop(planet_vertices, faces, shell_segments, shell_colours, labels)


def tether_polyline(history, frame: int, samples: int = TETHER_SAMPLES) -> tuple[np.ndarray, np.ndarray]:
    """Points along the tether (probe -> orbiter end of rod N), metres, and the tension there."""
    joints = history.joint_positions_m[frame]
    rods = len(joints) - 1
    arclength = history.station_arclength_m
    length = arclength[-1] if len(arclength) and arclength[-1] > 0 else 1.0
    s = np.linspace(0.0, length, max(samples, 2 * rods + 1))
    u = s / length * rods  # rod index + fraction
    i = np.minimum(u.astype(int), rods - 1)
    f = (u - i)[:, None]
    points = joints[i] * (1.0 - f) + joints[i + 1] * f
    tension = np.interp(s, arclength, history.tension_profile_N[frame])
    return points, tension


def tether_line(
    history, frame: int, view: ViewFrame, factor: float, z: float, breaking_load_N: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The tether at `frame` as drawn, bending magnified by `factor`: its polyline in scene units
    (probe -> orbiter), and the tension and tension colour (RGB, uint8) of each of its segments."""
    _, tension = tether_polyline(history, frame)
    joints = history.joint_positions_m[frame]
    probe_m, orbiter_m = history.probe_position_m[frame], history.orbiter_position_m[frame]
    points_m = drawn_tether(joints, probe_m, orbiter_m, factor, len(tension))
    line = view.to_scene(np.concatenate([points_m, orbiter_m[None]]), z)
    segment_tension = np.append(0.5 * (tension[1:] + tension[:-1]), tension[-1])
    return line, segment_tension, tension_colours(segment_tension, breaking_load_N)


def orbit_frame(cm_position_m: np.ndarray, tether_length_m: float) -> ViewFrame:
    """The orbit view: centred on the CM's closest approach, framing the whole flythrough."""
    closest = cm_position_m[int(np.argmin(np.hypot(*cm_position_m.T)))]
    planar = ViewFrame.local_vertical(closest, 1.0).to_scene(cm_position_m)[:, :2].astype(float)
    extent = max(float(np.max(np.abs(planar))), 2.0 * tether_length_m)
    return ViewFrame.local_vertical(closest, ORBIT_UNITS / extent)


class SceneView:
    """Owns the scene nodes; `show(history, frame)` moves everything to one output time."""

    def __init__(self, scene):
        self._scene = scene
        self.view = "follow"
        self.exaggeration = 1.0
        self.show_forces = True
        self.colour_by = "tension"  # or "temperature", where the maneuver was flown with heating on
        self._temperature_arclength_m = None  # where the temperatures are known, with heating on
        self._backdrop_key = None
        self._labels: dict[int, LabelHandle] = {}  # the air lines' labels made so far, by line
        self._label_places: list[tuple[str, np.ndarray]] = []  # every air line's label and its place on the backdrop
        self._arrow_m_per_N = {"tension and drag": 0.0, "normal": 0.0}
        self._orbit_frame = None
        self._follow_length_m = 0.0  # the length the follow view is scaled for: drawn TETHER_UNITS long
        self.exaggeration_drawn = 1.0  # the factor the tether is drawn with: `exaggeration`, capped by geometry
        self._bending_cap = math.inf
        scene.set_up_direction("+y")
        scene.configure_default_lights(cast_shadow=False)  # a flat, top-down scene needs no shadows
        self._backdrop = scene.add_frame("/backdrop", show_axes=False)
        self._planet = None
        self._nodes = {}
        self._styles: dict[str, dict] = {}  # by node name: the style it was made with
        self._alpha_label = scene.add_label("/guides/alpha", "", font_screen_scale=LABEL_SCALE, anchor="bottom-left")
        self._scale_label = scene.add_label(
            "/guides/scale_label", "", font_screen_scale=LABEL_SCALE, anchor="bottom-left"
        )
        self._surface_label = scene.add_label(
            "/guides/surface", "", font_screen_scale=LABEL_SCALE, anchor="top-center", depth_test=True
        )  # a label group of its own: see LABEL_GLYPHS
        self._tether_marker = None  # the orbit view's, made when first shown: its glyphs cost the first screen time
        self.reference = None  # (maneuver, history) of a pinned maneuver, drawn pale at the same time
        self._reference_cap = math.inf  # `bending_cap` of the reference's history: it is drawn within its own

    def set_exaggeration(self, factor: float) -> None:
        self.exaggeration = factor
        self.exaggeration_drawn = min(factor, self._bending_cap)

    def _set_segments(self, name: str, points: np.ndarray, colours: np.ndarray, **style) -> None:
        """Update a line-segments node in place; re-create it when the number of segments or its
        style changes, so that points and colours never disagree in length."""
        points = np.asarray(points, np.float32)
        colours = vertex_colours(colours)
        node = self._nodes.get(name)
        if node is not None and node.points.shape == points.shape and self._styles[name] == style:
            node.points = points
            node.colors = colours
            return
        if node is not None:
            node.remove()
        self._nodes[name] = self._scene.add_line_segments(name, points, colours, **style)
        self._styles[name] = style

    def _set_masses(self, name: str, centres: np.ndarray, colours, radius: float, z: float) -> None:
        """End masses as discs in a line-segments node: updated by the same mechanism, in the same
        browser frame, as the tether whose ends they sit on (a node's pose lands a frame earlier)."""
        centres = np.asarray(centres, float)
        centres[:, 2] = z
        segments = np.stack([centres, centres + [MASS_STUB, 0.0, 0.0]], axis=1)
        colours = np.repeat(np.asarray(colours, np.uint8)[:, None, :], 2, axis=1)
        self._set_segments(name, segments, colours, thickness=2.0 * radius * PIXELS_PER_UNIT, thickness_units="screen")

    # Per maneuver ------------------------------------------------------------------
    def set_result(self, maneuver, history, provisional: bool = False) -> None:
        """Scales that stay fixed through one maneuver (arrow lengths, colour range), set by the
        maneuver alone; a `provisional` history (the part of a run streamed in so far) keeps the
        orbit view's framing of the last complete one."""
        self._maneuver = maneuver
        drawn = self._follow_length_m and maneuver.tether_length_m / self._follow_length_m
        if not drawn or not KEPT_SCALE_RANGE[0] <= drawn <= KEPT_SCALE_RANGE[1]:
            self._follow_length_m = maneuver.tether_length_m
        self._breaking_load_N = maneuver.breaking_load_N
        self._arrow_m_per_N = arrow_scales_m_per_N(maneuver.breaking_load_N, maneuver.tether_length_m)
        self._bending_cap = bending_cap(history)
        self.set_exaggeration(self.exaggeration)
        heated = history.tether_temperature_K.shape[1] > 0
        self._temperature_arclength_m = (
            temperature_arclength_m(maneuver, history.tether_temperature_K) if heated else None
        )
        if not provisional:  # the whole flythrough is known: frame it
            self._orbit_frame = None

    def _frame_for(self, history, frame: int) -> ViewFrame:
        length_m = self._maneuver.tether_length_m
        if self.view == "follow":
            return ViewFrame.local_vertical(history.cm_position_m[frame], TETHER_UNITS / self._follow_length_m)
        if self._orbit_frame is None or len(history.cm_position_m) <= 1:  # fixed for the whole maneuver
            self._orbit_frame = orbit_frame(history.cm_position_m, length_m)
        return self._orbit_frame

    def _update_backdrop(self, frame: ViewFrame) -> None:
        body = self._maneuver.body
        origin_radius = float(np.hypot(*frame.origin))
        half_width = FOLLOW_HALF_WIDTH if self.view == "follow" else 8.0 * ORBIT_UNITS  # a whole limb, not a wedge
        # Drawn relative to the sub-origin surface point, the backdrop only changes with the
        # view, planet and scale; from frame to frame it just slides vertically.
        key = (self.view, body.name, self._maneuver.atmosphere, frame.scale)
        if key != self._backdrop_key:
            self._backdrop_key = key
            backdrop = build_backdrop(body, self._maneuver.atmosphere, frame.scale, half_width)
            if self._planet is not None:
                self._planet.remove()
            self._planet = self._scene.add_mesh_simple(
                "/backdrop/planet",
                backdrop.planet_vertices,
                backdrop.planet_faces,
                color=PLANET_COLOUR,
                side="double",
                flat_shading=True,
                receive_shadow=False,
                cast_shadow=False,
            )
            self._set_segments("/backdrop/atmosphere", backdrop.shell_segments, backdrop.shell_colours, **SHELL_STYLE)
            for label in self._labels.values():
                label.remove()
            self._labels = {}
            self._label_places = backdrop.labels if self.view == "follow" else []  # orbit view: shells too close
        slide = np.array([0.0, (body.radius_m - origin_radius) * frame.scale, 0.0])
        self._backdrop.position = tuple(slide)
        self._place_labels(slide)

    def _place_labels(self, slide: np.ndarray) -> None:
        """The air lines' labels where their lines are now. Not under the sliding /backdrop: the browser places
        a label by its parent's pose as of the last frame drawn, so each is a child of the fixed root, moved to
        its absolute place. A label is made when its line first comes near the view, then kept: a first screen
        sends the few it shows, not one for each of some twenty lines (three messages each, which split its frame)."""
        for i, (text, pos) in enumerate(self._label_places):
            x, y, z = (float(c) for c in pos + slide)
            place = (x, y, z)
            if i in self._labels:
                self._labels[i].position = place
            elif abs(y) <= LABELLED_HALF_HEIGHT:
                self._labels[i] = self._scene.add_label(
                    f"/air_labels/{i}", text, font_screen_scale=LABEL_SCALE, anchor="bottom-left", position=place
                )

    def set_reference(self, maneuver=None, history=None) -> None:
        """Pin a maneuver to draw pale beside the one on screen (None: no reference)."""
        self.reference = None if maneuver is None else (maneuver, history)
        self._reference_cap = math.inf if self.reference is None else bending_cap(history)
        if self.reference is None:
            for name in ("/reference/tether", "/reference/masses"):
                if name in self._nodes:
                    self._nodes.pop(name).remove()

    # Per frame ---------------------------------------------------------------------
    def show(self, history, frame: int) -> None:
        if history is None or history.frames == 0:
            return
        frame = int(np.clip(frame, 0, history.frames - 1))
        view = self._frame_for(history, frame)
        self._update_backdrop(view)
        self._show_trajectory(history, frame, view)
        self._show_jettison(history, frame, view)
        self._show_tether(history, frame, view)
        if self.reference is not None:
            self._show_reference(float(history.time_s[frame]), view)

    def _show_reference(self, time_s: float, view: ViewFrame) -> None:
        """The reference tether at the same time: in the follow view about its own centre of mass
        (shapes side by side, one scale), in the orbit view where it is."""
        maneuver, history = self.reference
        frame = int(np.clip(np.searchsorted(history.time_s, time_s), 0, history.frames - 1))
        if self.view == "follow":
            view = ViewFrame.local_vertical(history.cm_position_m[frame], view.scale)
        factor = min(self.exaggeration, self._reference_cap) if self.view == "follow" else 1.0
        line, _, colours = tether_line(history, frame, view, factor, Z_REFERENCE, maneuver.breaking_load_N)
        colours = pale(colours)
        self._set_segments(
            "/reference/tether", polyline_segments(line), np.repeat(colours[:, None, :], 2, axis=1), **REFERENCE_STYLE
        )
        self._set_masses(
            "/reference/masses",
            line[[0, -1]],
            pale([PROBE_COLOUR, ORBITER_COLOUR]),
            0.6 * MASS_RADIUS[self.view],
            Z_REFERENCE_MASS,
        )

    def _show_trajectory(self, history, frame: int, view: ViewFrame) -> None:
        points = view.to_scene(history.cm_position_m, Z_TRAJECTORY)
        window = 2.0 * FOLLOW_HALF_WIDTH if self.view == "follow" else None
        segments, colours = trajectory_segments(points, frame, window)
        self._set_segments("/trajectory", segments, colours, **TRAJECTORY_STYLE)

    def _show_jettison(self, history, frame: int, view: ViewFrame) -> None:
        """A cross in the probe's colour on the trajectory where the guidance jettisoned, once the flight is past it."""
        dropped = np.flatnonzero(history.probe_area_m2 < history.probe_area_m2[0])
        shown = dropped.size > 0 and frame >= dropped[0]
        at = dropped[0] if shown else 0
        centre = view.to_scene(history.cm_position_m[at : at + 1], Z_TRAJECTORY)[0]
        arms = 2.0 * MASS_RADIUS[self.view] * np.array([[[-1, -1, 0], [1, 1, 0]], [[-1, 1, 0], [1, -1, 0]]])
        self._set_segments("/jettison", centre + arms, np.full((2, 2, 3), PROBE_COLOUR), **TRAJECTORY_STYLE)
        self._nodes["/jettison"].visible = bool(shown)

    @property
    def temperature_range_K(self) -> tuple[float, float] | None:
        """(start, service limit) when the tether is coloured by temperature, else None."""
        if self.colour_by != "temperature" or self._temperature_arclength_m is None:
            return None
        m = self._maneuver
        return m.tether_initial_temperature_K, m.material_data.max_service_temperature_K

    def _segment_temperature_colours(
        self, history, frame: int, segments: int, temperature_range_K: tuple[float, float]
    ) -> np.ndarray:
        """The colour of each drawn segment (probe -> orbiter) by the temperature there, interpolated between points."""
        s = np.linspace(0.0, self._maneuver.tether_length_m, segments)
        temperature = np.interp(s, self._temperature_arclength_m, history.tether_temperature_K[frame])
        midpoints = np.append(0.5 * (temperature[1:] + temperature[:-1]), temperature[-1])
        return temperature_colours(midpoints, *temperature_range_K)

    def _show_tether(self, history, frame: int, view: ViewFrame) -> None:
        factor = self.exaggeration_drawn if self.view == "follow" else 1.0
        line, segment_tension, colours = tether_line(history, frame, view, factor, Z_TETHER, self._breaking_load_N)
        temperature_range_K = self.temperature_range_K
        if temperature_range_K is not None:
            colours = self._segment_temperature_colours(history, frame, len(segment_tension), temperature_range_K)
        segments = polyline_segments(line)
        joints = history.joint_positions_m[frame]
        compressed = np.flatnonzero(segment_tension < 0)
        colours[compressed[compressed % 2 == 1]] = DASH_GAP_COLOUR  # dashes
        self._set_segments("/tether", segments, np.repeat(colours[:, None, :], 2, axis=1), **TETHER_STYLE)
        overloaded = segment_tension > self._breaking_load_N
        # always as many segments as the tether (padding repeats an overloaded one): the node is never re-created
        overlay = segments[np.where(overloaded, np.arange(len(segments)), np.argmax(overloaded))]
        self._set_segments(
            "/tether_overload", overlay + [0, 0, 0.005], np.full(overlay.shape, OVERLOAD_COLOUR), **OVERLOAD_STYLE
        )
        self._nodes["/tether_overload"].visible = bool(overloaded.any())
        probe_scene, orbiter_scene = line[0], line[-1]
        self._set_masses("/masses", line[[0, -1]], [PROBE_COLOUR, ORBITER_COLOUR], MASS_RADIUS[self.view], Z_MASS)
        self._show_guides(history, frame, line)
        drawn_turn = {
            "probe": direction_angle(line[1] - line[0]) - direction_angle(view.vectors_to_scene(joints[1] - joints[0])),
            "orbiter": direction_angle(line[-2] - line[-3])
            - direction_angle(view.vectors_to_scene(joints[-1] - joints[-2])),
        }
        self._show_forces(history, frame, view, {"probe": probe_scene, "orbiter": orbiter_scene}, drawn_turn)

    def _show_guides(self, history, frame: int, line: np.ndarray) -> None:
        """Follow view: the dashed local vertical through the CM and the angle alpha from it to the
        tether's upper half. Orbit view: a marker where the (invisible) tether is."""
        follow = self.view == "follow"
        dashes = np.linspace(-VERTICAL_HALF_LENGTH, VERTICAL_HALF_LENGTH, 29)
        vertical = np.zeros((14, 2, 3))
        vertical[:, 0, 1], vertical[:, 1, 1] = dashes[0:-1:2], dashes[1::2]
        vertical[:, :, 2] = Z_TRAJECTORY
        upper = line[-1] if line[-1][1] >= line[0][1] else line[0]
        angle = math.atan2(float(upper[0]), float(upper[1]))  # from the vertical, toward the flight direction
        phi = np.linspace(0.0, angle, ALPHA_ARC_SEGMENTS + 1)
        arc = np.stack([ALPHA_ARC_RADIUS * np.sin(phi), ALPHA_ARC_RADIUS * np.cos(phi), np.full_like(phi, Z_ARROW)], 1)
        length_km = self._follow_length_m / 1e3  # of a tether drawn TETHER_UNITS long
        bar_km = max([km for km in SCALE_BAR_KM if km <= length_km / 3] or [SCALE_BAR_KM[0]])
        bar_units = bar_km / length_km * TETHER_UNITS
        x0, y0 = SCALE_BAR_AT
        bar = np.array(
            [[[x0, y0, Z_ARROW], [x0 + bar_units, y0, Z_ARROW]]]
            + [[[x, y0 - 0.2, Z_ARROW], [x, y0 + 0.2, Z_ARROW]] for x in (x0, x0 + bar_units)]
        )
        guides = np.concatenate([vertical, polyline_segments(arc), bar])
        self._set_segments(
            "/guides/vertical", guides, np.full(guides.shape, LOCAL_VERTICAL_COLOUR, np.uint8), **GUIDE_STYLE
        )
        self._nodes["/guides/vertical"].visible = follow
        self._alpha_label.visible = self._scale_label.visible = self._surface_label.visible = follow
        if follow:
            self._scale_label.text = f"{bar_km:g} km"
            self._scale_label.position = (x0, y0 + 0.25, Z_ARROW)
            self._surface_label.text = f"▼ {history.altitude_cm_m[frame] / 1e3:,.0f} km down to the ground"
            self._surface_label.position = (0.0, -VERTICAL_HALF_LENGTH - 0.3, Z_ARROW)
            self._alpha_label.text = alpha_text(float(shown_angle_deg(history.tether_angle_deg[frame])))
            middle = arc[len(arc) // 2]
            self._alpha_label.position = (float(middle[0]) * 1.15, float(middle[1]) * 1.15, Z_ARROW)
        if not follow and self._tether_marker is None:
            self._tether_marker = self._scene.add_label(
                "/guides/tether_here", TETHER_MARKER, font_screen_scale=LABEL_SCALE, anchor="center-left"
            )
        if self._tether_marker is not None:
            self._tether_marker.visible = not follow
        if not follow:
            centre = 0.5 * (line[0] + line[-1])
            self._tether_marker.position = (float(centre[0]) + 0.15, float(centre[1]), Z_ARROW)

    def _show_forces(self, history, frame, view, at, drawn_turn) -> None:
        """One node per force, hidden rather than removed: the browser keeps its shaders. Arrows
        turn with the drawn tether's ends; a normal force starts at its tension arrow's tip."""
        shown = self.show_forces and self.view == "follow"
        length_m = self._maneuver.tether_length_m
        tips: dict[str, np.ndarray] = {}  # by end: where its tension arrow ends
        casings: list[np.ndarray] = []
        for name, (end, force_N) in sorted(end_forces(history, frame).items(), key=lambda item: "normal" in item[0]):
            kind = arrow_kind(name)
            if kind == "drag" and end != "probe":
                continue
            vector_m = arrow_vectors_m(force_N, self._arrow_m_per_N[ARROW_SCALE_GROUP[kind]], length_m)
            vec = view.vectors_to_scene(vector_m) * view.scale
            if kind != "drag":
                vec = rotate(vec[None], drawn_turn[end])[0]
            start = tips.get(end, at[end][:2]) if kind == "normal" else at[end][:2]
            if kind == "tension":
                tips[end] = at[end][:2] + vec
            visible = shown and bool(np.hypot(*vec) >= 1e-3)
            path = f"/forces/{name}"
            if visible:  # viser skips assignments that change nothing
                segments = arrow_segments(start, vec, Z_ARROW)
                if kind != "tension":  # a tension arrow lies along the tether: a band would hide the tether
                    casings.append(segments - [0.0, 0.0, Z_ARROW - Z_CASING])
                self._set_segments(path, segments, np.full(segments.shape, ARROW_COLOURS[kind]), **ARROW_STYLE)
            if path in self._nodes:
                self._nodes[path].visible = visible
        self._show_casings(casings)

    def _show_casings(self, casings: list[np.ndarray]) -> None:
        """A dark band under every arrow across the tether (normal force, drag), so that it reads over any
        line (an air line, the tether in any colour): one node, always CASING_CAPACITY segments (padding
        repeats one)."""
        if casings:
            segments = np.concatenate(casings)
            segments = segments[np.minimum(np.arange(CASING_CAPACITY), len(segments) - 1)]
            self._set_segments("/forces/casing", segments, np.full(segments.shape, BACKGROUND_COLOUR), **CASING_STYLE)
        if "/forces/casing" in self._nodes:
            self._nodes["/forces/casing"].visible = bool(casings)
