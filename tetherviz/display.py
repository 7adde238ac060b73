"""How a maneuver is drawn, in the browser explorer and in rerun recordings alike.

One definition of each picture idea: the colours and what they mean, the tension colour map,
the local-vertical frame, the atmosphere shells, the force arrows and their scales, and the
plotted quantities. Nothing here computes physics: everything is read from a `ManeuverResult`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# Colours (RGB, 0-255); each means one thing wherever it appears.
ORBITER_COLOUR = (255, 200, 40)
PROBE_COLOUR = (255, 110, 60)
CENTRE_OF_MASS_COLOUR = (200, 200, 200)
PLANET_COLOUR = (190, 120, 80)
TRAJECTORY_AHEAD = (120, 190, 120)  # the centre of mass's path still to fly
TRAJECTORY_DONE = (200, 255, 170)  # and the part already flown
JOINT_COLOUR = (230, 230, 230)  # hinges between rods
SPRING_COLOUR = (200, 200, 200)  # the attachment spring at the orbiter
CHORD_COLOUR = (255, 255, 255)
BREAKING_LOAD_COLOUR = (255, 48, 48)
ARROW_COLOURS = {"tension": (255, 255, 255), "normal": (200, 80, 255), "drag": (255, 60, 60)}
SERIES_PALETTE = (  # rods and hinges, where more lines than the two end masses are plotted
    (79, 195, 247),
    (129, 199, 132),
    (186, 104, 200),
    (229, 115, 115),
    (144, 164, 174),
    (255, 213, 79),
    (77, 182, 172),
    (240, 98, 146),
)

# Tension colour map: fraction of the breaking load -> colour.
TENSION_STOPS = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
TENSION_COLOURS = np.array([[40, 80, 255], [0, 200, 230], [60, 210, 90], [250, 210, 0], [240, 30, 30]], float)
OVERLOAD_COLOUR = (255, 0, 255)
COMPRESSION_COLOUR = (150, 150, 150)
TENSION_MEANING = "blue at no load, red at the breaking load, magenta above it, grey in compression"

# Atmosphere shells r_ref + k H: the density falls by e from one to the next.
TOP_SHELL = 12  # up to r_ref + 12 H, where the density is 6e-6 of the reference
MAX_SHELLS = 24

# Force arrows: tension and drag share a scale; normal forces, far smaller, get one of their own.
ARROW_SCALE_GROUP = {"tension": "tension and drag", "drag": "tension and drag", "normal": "normal"}
LONGEST_ARROW = {"tension and drag": 1 / 3, "normal": 1 / 6}  # of the tether length


def hex_colour(rgb) -> str:
    return "#{:02x}{:02x}{:02x}".format(*(int(c) for c in rgb))


def tension_colours(tension_N: np.ndarray, breaking_load_N: float) -> np.ndarray:
    """RGB (uint8) for each tension, by the map of TENSION_MEANING."""
    frac = np.asarray(tension_N, float) / breaking_load_N
    rgb = np.stack([np.interp(frac, TENSION_STOPS, TENSION_COLOURS[:, c]) for c in range(3)], axis=-1)
    rgb[frac > 1.0] = OVERLOAD_COLOUR
    rgb[frac < 0.0] = COMPRESSION_COLOUR
    return rgb.astype(np.uint8)


def series_colours(count: int) -> list[tuple[int, int, int]]:
    """One colour per rod or hinge, probe end first."""
    return [SERIES_PALETTE[i % len(SERIES_PALETTE)] for i in range(count)]


def local_vertical_basis(points_m: np.ndarray) -> np.ndarray:
    """(..., 2, 2): rows are the direction of flight and the local vertical (up) at each point.

    The orbit runs counter-clockwise, so the flight direction is z x r: with the local vertical
    up, flight runs to the right and the tether angle alpha reads directly.
    """
    up = np.asarray(points_m, float) / np.linalg.norm(points_m, axis=-1, keepdims=True)
    flight = np.stack([-up[..., 1], up[..., 0]], axis=-1)
    return np.stack([flight, up], axis=-2)


def atmosphere_shells(atmosphere, body_radius_m: float, lowest: int | None = None) -> list[tuple[float, int]]:
    """(radius, k) of the shells r_ref + k H, from the surface (or shell `lowest`) up to TOP_SHELL."""
    k_lo = math.ceil((body_radius_m - atmosphere.radius_ref_m) / atmosphere.scale_height_m)
    ks = list(range(k_lo if lowest is None else max(lowest, k_lo), TOP_SHELL + 1))
    if len(ks) > MAX_SHELLS:  # thin out evenly, keep the reference shell
        step = math.ceil(len(ks) / MAX_SHELLS)
        ks = [k for k in ks if k % step == 0]
    return [(atmosphere.radius_ref_m + k * atmosphere.scale_height_m, k) for k in ks]


def shell_colour(k: int) -> tuple[int, int, int]:
    """Denser shells (lower k, below the reference radius) are brighter blue."""
    t = float(np.clip((k + 8) / (TOP_SHELL + 8), 0.0, 1.0))
    return (int(110 - 70 * t), int(170 - 100 * t), int(255 - 105 * t))


def split_along(force: np.ndarray, direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Planar forces (..., 2) split into their parts along and across `direction` (tension, normal)."""
    unit = direction / np.linalg.norm(direction, axis=-1, keepdims=True)
    along = np.sum(force * unit, axis=-1, keepdims=True) * unit
    return along, force - along


def end_forces(history, frames=slice(None)) -> dict[str, tuple[str, np.ndarray]]:
    """Force vectors (N, world frame) on the end masses by name, with the end mass each acts on."""
    joints = history.joint_positions_m[frames]
    tension_on_orbiter, normal_on_orbiter = split_along(
        history.force_on_orbiter_N[frames], joints[..., -1, :] - joints[..., -2, :]
    )
    tension_on_probe, normal_on_probe = split_along(
        history.force_on_probe_N[frames], joints[..., 1, :] - joints[..., 0, :]
    )
    return {
        "tension_on_orbiter": ("orbiter", tension_on_orbiter),
        "normal_on_orbiter": ("orbiter", normal_on_orbiter),
        "tension_on_probe": ("probe", tension_on_probe),
        "normal_on_probe": ("probe", normal_on_probe),
        "drag_on_probe": ("probe", history.drag_on_probe_N[frames]),
        "drag_on_orbiter": ("orbiter", history.drag_on_orbiter_N[frames]),
    }


def arrow_kind(name: str) -> str:
    """ "tension", "normal" or "drag" for a name of `end_forces`."""
    return name.split("_", 1)[0]


def arrow_scales_m_per_N(history, tether_length_m: float) -> dict[str, float]:
    """Metres of arrow per newton for each scale group.

    The largest tension or drag gets the longest arrow of its group; normal forces are drawn at
    that scale magnified by a round power of ten (`normal_gain`), so the two stay comparable.
    `history` may be the part of a run streamed in so far.
    """
    largest = dict.fromkeys(LONGEST_ARROW, 0.0)
    for name, (_, force) in end_forces(history).items():
        if len(force):
            group = ARROW_SCALE_GROUP[arrow_kind(name)]
            largest[group] = max(largest[group], float(np.max(np.linalg.norm(force, axis=-1))))
    main = (
        LONGEST_ARROW["tension and drag"] * tether_length_m / largest["tension and drag"]
        if largest["tension and drag"] > 0
        else 0.0
    )
    return {"tension and drag": main, "normal": main * normal_gain(largest["tension and drag"], largest["normal"])}


def normal_gain(largest_tension_N: float, largest_normal_N: float) -> float:
    """The round power of ten by which normal forces are drawn larger than tension."""
    ratio = (
        LONGEST_ARROW["normal"] / LONGEST_ARROW["tension and drag"] * largest_tension_N / max(largest_normal_N, 1e-9)
    )
    return float(10 ** max(0, math.floor(math.log10(ratio)))) if ratio > 1 else 1.0


@dataclass(frozen=True)
class Series:
    key: str  # short name, the leaf of the recording's entity path
    label: str
    field: str  # a History attribute
    colour: tuple[int, int, int] | None  # None: one colour per column (rods, hinges) from series_colours


@dataclass(frozen=True)
class PlotGroup:
    key: str
    tab: str
    title: str  # with the unit shown
    unit_scale: float  # history SI value times this is the plotted value
    series: tuple[Series, ...]


PLOTS = (
    PlotGroup(
        "tension",
        "Tension",
        "Tension (kN)",
        1e-3,
        (
            Series("orbiter", "orbiter", "tension_at_orbiter_N", ORBITER_COLOUR),
            Series("probe", "probe", "tension_at_probe_N", PROBE_COLOUR),
            Series("hinges", "hinge", "hinge_tension_N", None),
        ),
    ),
    PlotGroup(
        "normal",
        "Normal force",
        "Normal force (N)",
        1.0,
        (
            Series("orbiter", "orbiter", "normal_at_orbiter_N", ORBITER_COLOUR),
            Series("probe", "probe", "normal_at_probe_N", PROBE_COLOUR),
            Series("hinges", "hinge", "hinge_normal_N", None),
        ),
    ),
    PlotGroup(
        "angles",
        "Rod angles",
        "Rod angles alpha (deg)",
        1.0,
        (
            Series("tether", "chord", "tether_angle_deg", CHORD_COLOUR),
            Series("rods", "rod", "rod_angles_deg", None),
        ),
    ),
    PlotGroup(
        "altitude",
        "Altitude",
        "Altitude (km)",
        1e-3,
        (
            Series("orbiter", "orbiter", "altitude_orbiter_m", ORBITER_COLOUR),
            Series("probe", "probe", "altitude_probe_m", PROBE_COLOUR),
            Series("centre_of_mass", "CM", "altitude_cm_m", CENTRE_OF_MASS_COLOUR),
        ),
    ),
    PlotGroup(
        "density",
        "Density",
        "Density at the probe (kg/m^3)",
        1.0,
        (Series("probe", "probe", "density_at_probe_kg_m3", PROBE_COLOUR),),
    ),
)
