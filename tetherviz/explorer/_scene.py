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

import math
from dataclasses import dataclass

import numpy as np

from ..display import (
    ARROW_COLOURS,
    ARROW_SCALE_GROUP,
    COMPRESSION_COLOUR,
    ORBITER_COLOUR,
    OVERLOAD_COLOUR,
    PLANET_COLOUR,
    PROBE_COLOUR,
    TENSION_COLOURS,
    TENSION_STOPS,
    TRAJECTORY_AHEAD,
    TRAJECTORY_DONE,
    arrow_kind,
    arrow_scales_m_per_N,
    atmosphere_shells,
    end_forces,
    local_vertical_basis,
    shell_colour,
    tension_colours,
)

VIEWS = ("follow", "orbit")
TETHER_UNITS = 10.0  # the tether's length in scene units in the follow view
ORBIT_UNITS = 10.0  # the flythrough's half-extent in scene units in the orbit view
FOLLOW_HALF_WIDTH = 40.0  # how far, in scene units, the limb and shells are drawn either side
TETHER_SAMPLES = 96  # points along the drawn tether (tension colours, bending)
ARC_STEP_RAD = math.radians(0.5)  # chord angle: the sagitta stays below 1e-5 of the radius
ARC_MAX_SAMPLES = 181  # a whole circle in 2-degree chords (orbit view: sagitta 1.5e-4 of the radius)
TRAJECTORY_CAPACITY = 256  # segments of the drawn trajectory, always: a re-created node costs the browser a frame
MAX_SHELLS = 24
TOP_SHELL = 12  # shells drawn up to r_ref + 12 H, where the density is 6e-6 of the reference
LABEL_X = 4.0  # scene x of the shells' altitude labels: inside any reasonable window

# z layers keep coplanar things apart (no z-fighting): planet < shells < trajectory < tether < arrows
Z_PLANET, Z_SHELL, Z_TRAJECTORY, Z_TETHER, Z_ARROW = -0.06, -0.04, -0.02, 0.0, 0.03

SHELL_STYLE = {"thickness": 1.5, "thickness_units": "screen"}
TRAJECTORY_STYLE = {"thickness": 2.0, "thickness_units": "screen"}
TETHER_STYLE = {"thickness": 5.0, "thickness_units": "screen"}
ARROW_STYLE = {"shaft_radius": 0.04, "head_radius": 0.12, "head_length": 0.3}


def legend_html(breaking_load_N: float, normal_gain: float, exaggeration: float) -> str:
    stops = ", ".join(
        f"rgb({r:.0f},{g:.0f},{b:.0f}) {100 * f:.0f}%"
        for f, (r, g, b) in zip(TENSION_STOPS, TENSION_COLOURS, strict=False)
    )

    def swatch(rgb):
        r, g, b = (int(c) for c in rgb)
        return f"<span style='display:inline-block;width:10px;height:10px;background:rgb({r},{g},{b});margin:0 4px'></span>"

    return (
        "<div style='font-size:0.8em;line-height:1.5'>"
        "<b>Tether tension</b> (fraction of the breaking load)"
        f"<div style='height:12px;border-radius:3px;background:linear-gradient(to right, {stops})'></div>"
        "<div style='display:flex;justify-content:space-between'>"
        f"<span>0</span><span>{breaking_load_N / 2e3:.2f} kN</span><span>{breaking_load_N / 1e3:.2f} kN</span></div>"
        f"{swatch(OVERLOAD_COLOUR)}above breaking load"
        f"{swatch(COMPRESSION_COLOUR)}compression<br>"
        f"<b>Arrows</b>: {swatch(ARROW_COLOURS['tension'])}tension "
        f"{swatch(ARROW_COLOURS['normal'])}normal (drawn &times;{normal_gain:g}) "
        f"{swatch(ARROW_COLOURS['drag'])}drag on probe<br>"
        f"{swatch(ORBITER_COLOUR)}orbiter {swatch(PROBE_COLOUR)}probe; "
        "atmosphere shells one scale height apart"
        + (f"; bending drawn &times;{exaggeration:g}" if exaggeration != 1 else "")
        + "</div>"
    )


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
        label_at = arc[np.argmin(np.abs(arc[:, 0] - LABEL_X))]
        labels.append((f"{(radius - body.radius_m) / 1e3:.0f} km", np.array([label_at[0], label_at[1], Z_SHELL])))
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
        self._backdrop_key = None
        self._labels = []
        self._arrow_m_per_N = {"tension and drag": 0.0, "normal": 0.0}
        self._orbit_frame = None
        self.normal_gain = 1.0
        scene.set_up_direction("+y")
        scene.configure_default_lights(cast_shadow=False)  # a flat, top-down scene needs no shadows
        self._backdrop = scene.add_frame("/backdrop", show_axes=False)
        self._planet = None
        self._nodes = {}
        self._orbiter = scene.add_icosphere("/orbiter", radius=0.25, color=ORBITER_COLOUR, subdivisions=3)
        self._probe = scene.add_icosphere("/probe", radius=0.25, color=PROBE_COLOUR, subdivisions=3)

    def _set_segments(self, name: str, points: np.ndarray, colours: np.ndarray, arrows: bool = False, **style) -> None:
        """Update a line-segments or arrows node in place; re-create it when the number of
        segments changes, so that points and colours never disagree in length."""
        points = np.asarray(points, np.float32)
        colours = np.asarray(colours, np.uint8)
        node = self._nodes.get(name)
        if node is not None and node.points.shape == points.shape:
            node.points = points
            node.colors = colours
            return
        if node is not None:
            node.remove()
        add = self._scene.add_arrows if arrows else self._scene.add_line_segments
        self._nodes[name] = add(name, points, colours, **style)

    # Per maneuver ------------------------------------------------------------------
    def set_result(self, maneuver, history, provisional: bool = False) -> None:
        """Scales that stay fixed through one maneuver (arrow lengths, colour range). A
        `provisional` history is the part of a run streamed in so far: its arrow scales only grow,
        so arrows do not shrink and jump while the rest streams in."""
        self._maneuver = maneuver
        self._breaking_load_N = maneuver.breaking_load_N
        scales = arrow_scales_m_per_N(history, maneuver.tether_length_m)
        if provisional and self._arrow_m_per_N["tension and drag"] > 0:
            scales = {k: min(v, self._arrow_m_per_N[k]) if v > 0 else self._arrow_m_per_N[k] for k, v in scales.items()}
        self._arrow_m_per_N = scales
        main = self._arrow_m_per_N["tension and drag"]
        self.normal_gain = self._arrow_m_per_N["normal"] / main if main > 0 else 1.0
        self._orbit_frame = None

    def _frame_for(self, history, frame: int) -> ViewFrame:
        length_m = self._maneuver.tether_length_m
        if self.view == "follow":
            return ViewFrame.local_vertical(history.cm_position_m[frame], TETHER_UNITS / length_m)
        if self._orbit_frame is None:  # fixed for the whole maneuver: not recomputed every playback frame
            self._orbit_frame = orbit_frame(history.cm_position_m, length_m)
        return self._orbit_frame

    def _update_backdrop(self, frame: ViewFrame) -> None:
        body = self._maneuver.body
        origin_radius = float(np.hypot(*frame.origin))
        half_width = FOLLOW_HALF_WIDTH if self.view == "follow" else 2.5 * ORBIT_UNITS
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
            for label in self._labels:
                label.remove()
            self._labels = (
                []
                if self.view != "follow"
                else [  # orbit view: shells too close to label
                    self._scene.add_label(
                        f"/backdrop/labels/{i}",
                        text,
                        position=tuple(float(c) for c in pos),
                        font_screen_scale=0.7,
                        anchor="bottom-left",
                    )
                    for i, (text, pos) in enumerate(backdrop.labels)
                ]
            )
        self._backdrop.position = (0.0, (body.radius_m - origin_radius) * frame.scale, 0.0)

    # Per frame ---------------------------------------------------------------------
    def show(self, history, frame: int) -> None:
        if history is None or history.frames == 0:
            return
        frame = int(np.clip(frame, 0, history.frames - 1))
        view = self._frame_for(history, frame)
        self._update_backdrop(view)
        self._show_trajectory(history, frame, view)
        self._show_tether(history, frame, view)

    def _show_trajectory(self, history, frame: int, view: ViewFrame) -> None:
        points = view.to_scene(history.cm_position_m, Z_TRAJECTORY)
        window = 2.0 * FOLLOW_HALF_WIDTH if self.view == "follow" else None
        self._set_segments("/trajectory", *trajectory_segments(points, frame, window), **TRAJECTORY_STYLE)

    def _show_tether(self, history, frame: int, view: ViewFrame) -> None:
        points_m, tension = tether_polyline(history, frame)
        probe_m = history.probe_position_m[frame]
        orbiter_m = history.orbiter_position_m[frame]
        factor = self.exaggeration
        points_m = exaggerate_bending(points_m, probe_m, orbiter_m, factor)
        orbiter_drawn = exaggerate_bending(orbiter_m[None], probe_m, orbiter_m, factor)[0]
        line = view.to_scene(np.concatenate([points_m, orbiter_drawn[None]]), Z_TETHER)
        segment_tension = np.append(0.5 * (tension[1:] + tension[:-1]), tension[-1])
        colours = tension_colours(segment_tension, self._breaking_load_N)
        self._set_segments(
            "/tether", polyline_segments(line), np.repeat(colours[:, None, :], 2, axis=1), **TETHER_STYLE
        )
        probe_scene, orbiter_scene = line[0], line[-1]
        self._probe.position = tuple(float(c) for c in probe_scene)
        self._orbiter.position = tuple(float(c) for c in orbiter_scene)
        self._show_forces(history, frame, view, probe_scene, orbiter_scene)

    def _show_forces(self, history, frame, view, probe_scene, orbiter_scene) -> None:
        """One arrow node per force, hidden rather than removed: the browser keeps its shaders."""
        shown = self.show_forces and self.view == "follow"
        at = {"orbiter": orbiter_scene, "probe": probe_scene}
        forces = [
            (name, at[end], force, kind)
            for name, (end, force) in end_forces(history, frame).items()
            if (kind := arrow_kind(name)) != "drag" or end == "probe"
        ]
        for name, at_scene, force_N, kind in forces:
            vec = view.vectors_to_scene(force_N) * self._arrow_m_per_N[ARROW_SCALE_GROUP[kind]] * view.scale
            colour = ARROW_COLOURS[kind]
            visible = shown and bool(np.hypot(*vec) >= 1e-3)
            path = f"/forces/{name}"
            if visible:  # viser skips assignments that change nothing
                points = np.array(
                    [[[at_scene[0], at_scene[1], Z_ARROW], [at_scene[0] + vec[0], at_scene[1] + vec[1], Z_ARROW]]]
                )
                self._set_segments(path, points, np.array([colour]), arrows=True, **ARROW_STYLE)
            if path in self._nodes:
                self._nodes[path].visible = visible
