"""The scene's geometry at planetary scale: no float32 cancellation, bending magnified only across the chord."""

from __future__ import annotations

import numpy as np
import pytest

from tetherviz import get_body, load_preset, simulate
from tetherviz.display import (
    ARROW_COLOURS,
    BACKGROUND_COLOUR,
    COMPRESSION_COLOUR,
    LOCAL_VERTICAL_COLOUR,
    ORBITER_COLOUR,
    OVERLOAD_COLOUR,
    PROBE_COLOUR,
    TOP_SHELL,
    pale,
    shell_colour,
    tension_widths,
)
from tetherviz.explorer._scene import (
    ARC_MAX_SAMPLES,
    ORBIT_UNITS,
    TRAJECTORY_AHEAD,
    TRAJECTORY_CAPACITY,
    TRAJECTORY_DONE,
    ViewFrame,
    arc_relative_to_surface,
    arc_samples,
    bending_cap,
    drawn_tether,
    exaggerate_bending,
    orbit_frame,
    tension_colours,
    tether_polyline,
    trajectory_segments,
)


def test_view_frame_keeps_metres_at_jupiter():
    r = get_body("Jupiter").radius_m + 400e3
    cm = np.array([r * np.cos(1.234), r * np.sin(1.234)])
    frame = ViewFrame.local_vertical(cm, 10.0 / 38.3e3)
    above = cm + 1.0 * cm / np.hypot(*cm)  # one metre up the local vertical
    scene = frame.to_scene(np.stack([cm, above]))
    assert scene.dtype == np.float32
    np.testing.assert_allclose(scene[1] - scene[0], [0.0, 10.0 / 38.3e3, 0.0], atol=1e-9)


def test_limb_arc_is_exact_near_the_origin():
    radius = get_body("Jupiter").radius_m
    arc = arc_relative_to_surface(radius + 19.2e3, radius, half_angle=1e-3, samples=3)
    assert arc[1, 0] == 0.0 and abs(arc[1, 1] - 19.2e3) < 1e-6  # straight above: one scale height
    sagitta = (radius + 19.2e3) * (1 - np.cos(1e-3))  # about 36 km over 72 km of limb
    assert abs(arc[0, 1] - (19.2e3 - sagitta)) < 1e-3


def test_bending_exaggeration_moves_points_only_across_the_chord():
    start, end = np.array([0.0, 0.0]), np.array([0.0, 10.0])
    points = np.array([[0.0, 0.0], [0.1, 5.0], [0.0, 10.0]])
    out = exaggerate_bending(points, start, end, 10.0)
    np.testing.assert_allclose(out, [[0.0, 0.0], [1.0, 5.0], [0.0, 10.0]])


def test_tether_polyline_follows_joints_and_tension_profile():
    result = simulate(load_preset("mars-matched").replace(rods=3, spring="unstretched"))
    h = result.history
    points, tension = tether_polyline(h, 100)
    np.testing.assert_allclose(points[0], h.joint_positions_m[100, 0])
    np.testing.assert_allclose(points[-1], h.joint_positions_m[100, -1])
    assert tension.min() >= h.tension_profile_N[100].min() - 1e-9
    colours = tension_colours(np.array([-1.0, 0.0, 1.0, 2.0]), 1.0)
    assert colours.dtype == np.uint8 and tuple(colours[3]) == OVERLOAD_COLOUR


def test_arcs_get_few_chords_when_nearly_straight_and_stay_on_the_circle():
    radius = get_body("Mars").radius_m
    follow_half_angle = 40.0 / (1e-3 * radius)  # 40 scene units either side at 10 units per 10 km
    assert arc_samples(follow_half_angle) < 20 and arc_samples(np.pi) == ARC_MAX_SAMPLES
    arc = arc_relative_to_surface(radius, radius, follow_half_angle)
    midpoints = 0.5 * (arc[1:] + arc[:-1]) + [0.0, radius]  # back to planet-centred
    assert np.max(radius - np.hypot(*midpoints.T)) < 1e-5 * radius  # the chords' sagitta


def test_trajectory_is_always_the_same_number_of_segments():
    t = np.linspace(-200.0, 200.0, 4001)
    points = np.stack([t, 0.0 * t, 0.0 * t], axis=1).astype(np.float32)
    whole, colours = trajectory_segments(points, frame=2000)
    windowed, _ = trajectory_segments(points, frame=2000, window=80.0)
    start, _ = trajectory_segments(points[:1], frame=0, window=80.0)
    assert whole.shape == windowed.shape == start.shape == (TRAJECTORY_CAPACITY, 2, 3)
    assert whole[0, 0, 0] == -200.0 and whole[-1, 1, 0] == 200.0  # thinned, ends kept
    assert windowed[:, :, 0].min() >= -80.2 and windowed[:, :, 0].max() <= 80.2  # off-screen dropped
    lengths = np.hypot(*(windowed[:, 1, :2] - windowed[:, 0, :2]).T)
    assert lengths.min() > 0.0  # no zero-length padding: software GL rasterises it as big quads
    flown = np.all(colours == TRAJECTORY_DONE, axis=(1, 2))
    ahead = np.all(colours == TRAJECTORY_AHEAD, axis=(1, 2))
    assert np.all(flown | ahead) and flown[0] and ahead[-1]
    assert np.all(whole[flown][:, 0, 0] < 0.0) and np.all(whole[ahead][:, 0, 0] >= 0.0)


def test_orbit_view_centres_closest_approach_and_frames_the_flythrough():
    h = simulate(load_preset("mars-matched")).history
    view = orbit_frame(h.cm_position_m, 19e3)
    scene = view.to_scene(h.cm_position_m)
    closest = int(np.argmin(np.hypot(*h.cm_position_m.T)))
    np.testing.assert_allclose(scene[closest], 0.0, atol=1e-6)
    assert np.max(np.abs(scene[:, :2])) == pytest.approx(ORBIT_UNITS, rel=1e-6)


def _lightness(rgb) -> float:
    """CIELAB L* of an sRGB colour (0-255)."""
    c = np.asarray(rgb, float) / 255.0
    linear = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    y = linear @ [0.2126, 0.7152, 0.0722]
    return float(116 * np.cbrt(y) - 16 if y > 216 / 24389 else 24389 / 27 * y)


def _deuteranopia(rgb) -> np.ndarray:
    """Machado et al. (2009), severity 1, applied in linear RGB."""
    c = np.asarray(rgb, float) / 255.0
    linear = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    matrix = np.array(
        [[0.367322, 0.860646, -0.227968], [0.280085, 0.672501, 0.047413], [-0.011820, 0.042940, 0.968881]]
    )
    out = np.clip(matrix @ linear, 0, 1)
    return 255 * np.where(out <= 0.0031308, 12.92 * out, 1.055 * out ** (1 / 2.4) - 0.055)


def _lab(rgb) -> np.ndarray:
    """CIELAB (D65) of an sRGB colour (0-255)."""
    c = np.asarray(rgb, float) / 255.0
    linear = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    xyz = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]]) @ linear
    xyz = xyz / [0.95047, 1.0, 1.08883]
    f = np.where(xyz > 216 / 24389, np.cbrt(xyz), (24389 / 27 * xyz + 16) / 116)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def _apart(a, b) -> float:
    """Colour difference (CIE76 Delta E) of two colours, the smaller of normal vision and deuteranopia."""
    return min(float(np.linalg.norm(_lab(v(a)) - _lab(v(b)))) for v in (np.asarray, _deuteranopia))


MARKS_APART = 40.0  # Delta E between two kinds of arrow: told apart at a glance
NOT_ALIKE = 20.0  # Delta E between an arrow and any other mark it is drawn beside


def test_force_arrows_are_apart_from_each_other_and_from_the_tethers_marks():
    """Tension, normal and drag arrows differ from each other also under deuteranopia, none looks like
    the overload (white), compression or guide (grey) marks, an end mass or an air line, and each
    shows on the dark scene."""
    arrows = list(ARROW_COLOURS.values())
    for i, a in enumerate(arrows):
        for b in arrows[i + 1 :]:
            assert _apart(a, b) > MARKS_APART, (a, b)
    others = [OVERLOAD_COLOUR, COMPRESSION_COLOUR, LOCAL_VERTICAL_COLOUR, ORBITER_COLOUR, PROBE_COLOUR]
    others += [shell_colour(k) for k in range(-8, TOP_SHELL + 1)]
    for arrow in arrows:
        assert min(_apart(arrow, other) for other in others) > NOT_ALIKE, arrow
        assert _apart(arrow, BACKGROUND_COLOUR) > MARKS_APART, arrow


def test_a_pale_reference_is_apart_from_the_local_vertical():
    """The pinned reference (pale tension colours) does not vanish on the dashed local vertical."""
    reference = pale(tension_colours(np.linspace(-0.5, 1.5, 41), 1.0))
    assert min(_apart(c, LOCAL_VERTICAL_COLOUR) for c in reference) > NOT_ALIKE
    assert _apart(COMPRESSION_COLOUR, LOCAL_VERTICAL_COLOUR) >= NOT_ALIKE


def test_the_tension_map_reads_without_colour_vision():
    """Lightness alone tells low tension, compression, the breaking load and overload apart, also under
    deuteranopia; lightness rises steadily with tension; overload and compression also change the width."""
    fractions = np.linspace(0.0, 1.0, 21)
    ramp = tension_colours(fractions, 1.0)
    for simulate_vision in (lambda c: c, _deuteranopia):
        lightness = [_lightness(simulate_vision(c)) for c in ramp]
        assert np.all(np.diff(lightness) > 0), lightness  # monotonic: a perceptual order
        low, top = lightness[0], lightness[-1]
        overload = _lightness(simulate_vision(OVERLOAD_COLOUR))
        compression = _lightness(simulate_vision(COMPRESSION_COLOUR))
        assert overload - low > 50 and compression - low > 15 and overload - compression > 20
        assert overload > top  # overload is lighter than any tension
    assert list(tension_widths(np.array([-1.0, 0.5, 2.0]), 1.0)) == [0.6, 1.0, 2.4]
    end_masses = [_lightness(_deuteranopia(c)) for c in (ORBITER_COLOUR, PROBE_COLOUR)]
    hue_gap = np.abs(_deuteranopia(ORBITER_COLOUR) - _deuteranopia(PROBE_COLOUR)).max()
    assert hue_gap > 60, end_masses  # orbiter and probe do not both look yellow


@pytest.mark.parametrize("preset", ["teach-matched-vs-unmatched-unmatched", "teach-jupiter-bending"])
def test_bending_stays_smooth_at_the_largest_factor(preset):
    """At the largest 'Bending x' the drawn tether turns by a few degrees between segments at
    every time (no zig-zag), and stays within 0.3 tether lengths of its chord (no fold)."""
    from tetherviz.design import fly
    from tetherviz.explorer._controls import EXAGGERATIONS

    h = fly(load_preset(preset)).history
    factor = min(float(EXAGGERATIONS[-1]), bending_cap(h))
    assert factor > 5  # still a visible magnification
    for frame in range(0, h.frames, 4):
        start, end = h.probe_position_m[frame], h.orbiter_position_m[frame]
        points = drawn_tether(h.joint_positions_m[frame], start, end, factor)
        steps = np.diff(points, axis=0)
        turning = np.abs(np.diff(np.unwrap(np.arctan2(steps[:, 1], steps[:, 0]))))
        assert np.degrees(turning.max()) < 5.0, frame
        chord = (end - start) / np.hypot(*(end - start))
        across = np.abs((points - start) @ [-chord[1], chord[0]])
        assert across.max() <= 0.3 * np.hypot(*(end - start)), frame
