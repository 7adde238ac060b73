"""How a maneuver is drawn, in the browser explorer and in rerun recordings alike.

One definition of each picture idea: the colours and what they mean, the tension colour map,
the local-vertical frame, the atmosphere shells, the force arrows and their scales, and the
plotted quantities. Nothing here computes physics: everything is read from a `ManeuverResult`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .core.params import wrap_deg

# Colours (RGB, 0-255); each means one thing wherever it appears. End masses, arrows, plot series and
# study outcomes come from the Okabe-Ito palette, which stays distinguishable under every common
# colour-vision deficiency.
OKABE_ITO = {
    "orange": (230, 159, 0),
    "sky blue": (86, 180, 233),
    "bluish green": (0, 158, 115),
    "yellow": (240, 228, 66),
    "blue": (0, 114, 178),
    "vermillion": (213, 94, 0),
    "reddish purple": (204, 121, 167),
    "black": (0, 0, 0),
}
ORBITER_COLOUR = OKABE_ITO["sky blue"]
PROBE_COLOUR = OKABE_ITO["orange"]
CENTRE_OF_MASS_COLOUR = (200, 200, 200)
PLANET_COLOUR = (150, 105, 80)
TRAJECTORY_AHEAD = (110, 150, 110)  # the centre of mass's path still to fly
TRAJECTORY_DONE = (200, 230, 180)  # and the part already flown
JOINT_COLOUR = (230, 230, 230)  # hinges between rods
SPRING_COLOUR = (200, 200, 200)  # the attachment spring at the orbiter
CHORD_COLOUR = (255, 255, 255)
BREAKING_LOAD_COLOUR = OKABE_ITO["vermillion"]  # always drawn dashed
# The breaking load in the dark plots: dashed white, lighter than every series, so that under every common
# colour-vision deficiency it stays apart from the probe's orange (vermillion does not, under deuteranopia).
BREAKING_LOAD_LINE_COLOUR = (255, 255, 255)
LOCAL_VERTICAL_COLOUR = (96, 96, 96)  # darker than compression's grey and any pale reference: a guide, not a tether
# Force arrows: apart from each other also under deuteranopia (light pink, violet, red), none white (overload)
# nor grey (compression, guides); every arrow is drawn on a dark band, so it reads over any line.
ARROW_COLOURS = {"tension": (255, 140, 220), "normal": (160, 90, 255), "drag": (220, 40, 40)}
ARROW_MEANING = {
    "tension": "tension: the tether pulling on the end mass",
    "normal": "normal: the sideways push of the tether on the end mass",
    "drag": "drag: the air pushing back on the probe",
}
SERIES_PALETTE = (  # rods and hinges, where more lines than the two end masses are plotted
    *(OKABE_ITO[name] for name in OKABE_ITO if name != "black"),  # black would not show on the dark scene
    (180, 180, 180),
    (255, 170, 187),
    (170, 170, 0),
)
SERIES_DASH_FROM = 5  # series beyond the first five are also dashed, so ten rods stay ten lines

# Tension colour map: fraction of the breaking load -> colour. viridis (perceptually uniform and
# colour-blind safe) from its 15 % point, so that no load still shows on the dark scene.
TENSION_STOPS = np.array([0.0, 0.15, 0.35, 0.5, 0.65, 0.85, 1.0])
TENSION_COLOURS = np.array(
    [[70, 52, 128], [59, 82, 139], [44, 114, 142], [33, 145, 140], [39, 173, 129], [121, 209, 81], [253, 231, 37]],
    float,
)
OVERLOAD_COLOUR = (255, 255, 255)  # lighter than any tension, and drawn thick
COMPRESSION_COLOUR = (150, 150, 150)  # mid grey, and drawn dashed
OVERLOAD_WIDTH = 2.4  # line width of an overloaded stretch, relative to the tether's
COMPRESSION_WIDTH = 0.6  # and of a stretch in compression
TENSION_MEANING = (
    "dark purple at no load through green to yellow at the breaking load; "
    "thick white above it; dashed grey in compression"
)

# Tether temperature colour map (with heating on): the fraction of the way from the start temperature to the
# material's service limit -> colour, inferno (perceptually uniform) from its 20 % point; white above the limit.
TEMPERATURE_STOPS = np.array([0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
TEMPERATURE_COLOURS = np.array(
    [[66, 10, 104], [120, 28, 109], [177, 50, 90], [225, 86, 49], [249, 142, 9], [252, 255, 164]], float
)
TEMPERATURE_MEANING = (
    "dark purple at the start temperature through red and orange to pale yellow at the material's service "
    "limit; white above it"
)

# Atmosphere shells r_ref + k H: the density falls by e from one to the next.
TOP_SHELL = 12  # up to r_ref + 12 H, where the density is 6e-6 of the reference
MAX_SHELLS = 24

# Force arrows: one scale per maneuver, set by its breaking load, so that a tether at its
# breaking load pulls with an arrow a third of its length and paired presets draw alike.
ARROW_SCALE_GROUP = {"tension": "tension and drag", "drag": "tension and drag", "normal": "normal"}
BREAKING_LOAD_ARROW = 1 / 3  # of the tether length
NORMAL_GAIN = 100.0  # normal forces, far smaller, are always drawn this many times larger
LONGEST_ARROW = 1.0  # of the tether length: a longer arrow is cut there (and the legend says so)


def hex_colour(rgb) -> str:
    return "#{:02x}{:02x}{:02x}".format(*(int(c) for c in rgb))


def tension_colours(tension_N: np.ndarray, breaking_load_N: float) -> np.ndarray:
    """RGB (uint8) for each tension, by the map of TENSION_MEANING."""
    frac = np.asarray(tension_N, float) / breaking_load_N
    rgb = np.stack([np.interp(frac, TENSION_STOPS, TENSION_COLOURS[:, c]) for c in range(3)], axis=-1)
    rgb[frac > 1.0] = OVERLOAD_COLOUR
    rgb[frac < 0.0] = COMPRESSION_COLOUR
    return rgb.astype(np.uint8)


def tension_widths(tension_N: np.ndarray, breaking_load_N: float) -> np.ndarray:
    """Line width of each stretch relative to the tether's: overload and compression are told by width too."""
    frac = np.asarray(tension_N, float) / breaking_load_N
    return np.where(frac > 1.0, OVERLOAD_WIDTH, np.where(frac < 0.0, COMPRESSION_WIDTH, 1.0))


def temperature_colours(temperature_K: np.ndarray, start_K: float, limit_K: float) -> np.ndarray:
    """RGB (uint8) for each temperature, by the map of TEMPERATURE_MEANING."""
    frac = (np.asarray(temperature_K, float) - start_K) / max(limit_K - start_K, 1e-9)
    rgb = np.stack([np.interp(frac, TEMPERATURE_STOPS, TEMPERATURE_COLOURS[:, c]) for c in range(3)], axis=-1)
    rgb[frac > 1.0] = OVERLOAD_COLOUR
    return rgb.astype(np.uint8)


def series_colours(count: int) -> list[tuple[int, int, int]]:
    """One colour per rod or hinge, probe end first."""
    return [SERIES_PALETTE[i % len(SERIES_PALETTE)] for i in range(count)]


def series_dashed(index: int) -> bool:
    return index >= SERIES_DASH_FROM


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


def arrow_scales_m_per_N(breaking_load_N: float, tether_length_m: float) -> dict[str, float]:
    """Metres of arrow per newton for each scale group: the breaking load is a third of the tether."""
    main = BREAKING_LOAD_ARROW * tether_length_m / breaking_load_N
    return {"tension and drag": main, "normal": main * NORMAL_GAIN}


def arrow_vectors_m(force_N: np.ndarray, metres_per_N: float, tether_length_m: float) -> np.ndarray:
    """Arrow vectors (metres) for forces (..., 2), cut at LONGEST_ARROW tether lengths."""
    vectors = np.asarray(force_N, float) * metres_per_N
    length = np.linalg.norm(vectors, axis=-1, keepdims=True)
    longest = LONGEST_ARROW * tether_length_m
    return np.where(length > longest, vectors * longest / np.maximum(length, 1e-300), vectors)


def newtons_per_tether_length(breaking_load_N: float) -> float:
    """The stated arrow scale: the force drawn one tether length long."""
    return breaking_load_N / BREAKING_LOAD_ARROW


@dataclass(frozen=True)
class Series:
    key: str  # short name, the leaf of the recording's entity path
    label: str
    field: str  # a History attribute
    colour: tuple[int, int, int] | None  # None: one colour per column (rods, hinges) from series_colours
    angle: bool = False  # degrees, shown as every alpha is (`shown_angle_deg`)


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
            Series("tether", "chord", "tether_angle_deg", CHORD_COLOUR, angle=True),
            Series("rods", "rod", "rod_angles_deg", None, angle=True),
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
    PlotGroup(  # no lines with heating off
        "temperature",
        "Temperature",
        "Tether temperature, hottest point of each rod (K)",
        1.0,
        (Series("rods", "rod", "rod_temperature_K", None),),
    ),
)


def plotted_values(history, group: PlotGroup, series: Series) -> np.ndarray:
    """The values of one series as plotted, in the group's unit (angles as every alpha is shown)."""
    values = np.asarray(getattr(history, series.field), float)
    return (shown_angle_deg(values) if series.angle else values) * group.unit_scale


# The one convention of every angle alpha on screen (scene, plots, controls, readouts, recordings).
ALPHA_CONVENTION = (
    "α: the tether's angle from the local vertical (up), from −180° to 180°, "
    "positive leaning toward the direction of flight"
)


def shown_angle_deg(angle_deg):
    """An angle as it is shown: in degrees within (-180, 180], signed as ALPHA_CONVENTION says (the core's alpha)."""
    return wrap_deg(angle_deg)


# A pinned reference maneuver is drawn in its own colours made pale (mixed toward white) and thin:
# in the explorer's scene (its tether and end masses) and in its plots (its curves).
BACKGROUND_COLOUR = (20, 20, 20)
REFERENCE_WHITENESS = 0.5


def pale(rgb, whiteness: float = REFERENCE_WHITENESS) -> np.ndarray:
    """`rgb` (any shape ending in 3) mixed toward white: light on the dark background whatever its hue."""
    return np.round((1.0 - whiteness) * np.asarray(rgb, float) + whiteness * 255.0)


# The outcome in words: one plain sentence, the same in the explorer's readouts and in recordings.


def ground_hit_by(history) -> str:
    """Which end reached the ground at the end of a surface impact: "orbiter", "probe" or "both ends"."""
    orbiter, probe = float(history.altitude_orbiter_m[-1]), float(history.altitude_probe_m[-1])
    if orbiter <= 0.0 and probe <= 0.0:
        return "both ends"
    return "orbiter" if orbiter < probe else "probe"


def outcome_sentence(result) -> str:
    """What happened, in one plain sentence a class can read: why a design fails, up front."""
    s, m = result.summary, result.maneuver
    load = 100.0 * s.max_tension_N / s.breaking_load_N
    planet = m.body.name
    sentences = {
        "captured": f"**Captured**: the air slowed the pair enough for {planet}'s gravity to hold it in orbit, "
        f"and the tether never pulled harder than {load:.0f} % of what it can carry.",
        "break": f"**Breaks**: at its hardest pull the tether carries {load:.1f} % of its breaking load, "
        "so a real tether this thin would snap (a thicker one would hold).",
        "compression": "**Goes slack**: for a moment the tether is pushed instead of pulled, "
        "so a real tether would go limp and tangle.",
        "escape": f"**Escapes**: the air did not slow the pair enough, so it flies on past {planet} "
        "instead of staying in orbit.",
        "overheat": "**Overheats**: the air heats the tether above what its material can stand, so a real "
        "tether would weaken and fail.",
        "surface impact": f"**Hits the ground**: the {ground_hit_by(result.history)} reached {planet}'s surface, "
        "so the flight ended there.",
    }
    sentence = sentences.get(s.outcome, f"**{s.outcome}**")
    if s.outcome == "captured" and s.apoapsis_within_limit is False:  # said, so the e_f row's "not a success" is clear
        sentence += (
            f" Its orbit is so long, though, that its far end lies beyond {planet}'s sphere of influence, "
            "where the Sun's pull takes over: not yet a success."
        )
    return sentence
