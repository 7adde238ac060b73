"""A recording read back by rerun's own reader holds the maneuver: entities, frames, values, layout."""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest
from rerun.chunk import RrdReader
from rrd_contents import read_rrd, static, temporal

from tetherviz import __version__, display
from tetherviz.core.params import from_dict

FLOAT32_EPS = float(np.finfo(np.float32).eps)

TEMPORAL_ENTITIES = {
    "/world/tether_frame": "Transform3D:translation",
    "/world/tether_frame/tether": "LineStrips3D:strips",
    "/world/tether_frame/joints": "Points3D:positions",
    "/world/tether_frame/spring": "LineStrips3D:strips",
    "/world/tether_frame/orbiter": "Points3D:positions",
    "/world/tether_frame/probe": "Points3D:positions",
    "/world/tether_frame/forces/tension_on_orbiter": "Arrows3D:vectors",
    "/world/tether_frame/forces/normal_on_orbiter": "Arrows3D:vectors",
    "/world/tether_frame/forces/tension_on_probe": "Arrows3D:vectors",
    "/world/tether_frame/forces/normal_on_probe": "Arrows3D:vectors",
    "/world/tether_frame/forces/drag_on_probe": "Arrows3D:vectors",
    "/plots/tension/orbiter": "Scalars:scalars",
    "/plots/tension/probe": "Scalars:scalars",
    "/plots/tension/hinges": "Scalars:scalars",
    "/plots/normal/orbiter": "Scalars:scalars",
    "/plots/normal/probe": "Scalars:scalars",
    "/plots/normal/hinges": "Scalars:scalars",
    "/plots/angles/rods": "Scalars:scalars",
    "/plots/angles/tether": "Scalars:scalars",
    "/history/rod_angles_deg": "Scalars:scalars",
    "/history/tether_angle_deg": "Scalars:scalars",
    "/plots/altitude/orbiter": "Scalars:scalars",
    "/plots/altitude/probe": "Scalars:scalars",
    "/plots/density/probe": "Scalars:scalars",
}
STATIC_ENTITIES = (
    "/world/planet",
    "/world/atmosphere",
    "/world/cm_trajectory",
    "/info/overview",
    "/info/parameters",
    "/info/result",
)


@pytest.fixture(scope="module")
def entities(flexible_recording):
    return read_rrd(flexible_recording)


def _rotate(quaternion_xyzw: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Rotate (F, K, 3) vectors by (F, 4) unit quaternions."""
    q = quaternion_xyzw[:, None, :3]
    w = quaternion_xyzw[:, None, 3:]
    t = 2.0 * np.cross(q, vectors)
    return vectors + w * t + np.cross(q, t)


def _to_world_km(entities, local_km: np.ndarray) -> np.ndarray:
    """Local tether-frame points (F, K, 3) -> world km, through the recorded frame transforms."""
    _, translations = temporal(entities["/world/tether_frame"], "Transform3D:translation")
    _, quaternions = temporal(entities["/world/tether_frame"], "Transform3D:quaternion")
    translation = np.array([t[0] for t in translations])
    quaternion = np.array([q[0] for q in quaternions])
    return translation[:, None] + _rotate(quaternion, local_km)


def _assert_float32_close(actual, expected):
    scale = float(np.max(np.abs(expected)))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=8 * FLOAT32_EPS * scale)


def test_every_entity_is_there(entities):
    missing = [e for e in (*TEMPORAL_ENTITIES, *STATIC_ENTITIES) if e not in entities]
    assert not missing
    assert "/world/tether_frame/forces/drag_on_orbiter" not in entities  # zero orbiter area: no arrow


def test_every_time_series_has_every_frame_on_the_simulation_timeline(entities, flexible_result):
    times_s = flexible_result.history.time_s
    for entity, component in TEMPORAL_ENTITIES.items():
        seconds, values = temporal(entities[entity], component)
        assert len(values) == flexible_result.history.frames, entity
        np.testing.assert_allclose(seconds, times_s, rtol=0, atol=1e-9, err_msg=entity)


@pytest.mark.parametrize(
    "entity, field",
    [
        ("/plots/tension/orbiter", "tension_at_orbiter_N"),
        ("/plots/tension/probe", "tension_at_probe_N"),
        ("/plots/normal/orbiter", "normal_at_orbiter_N"),
        ("/plots/normal/probe", "normal_at_probe_N"),
        ("/plots/tension/hinges", "hinge_tension_N"),
        ("/plots/normal/hinges", "hinge_normal_N"),
        ("/history/rod_angles_deg", "rod_angles_deg"),
        ("/history/tether_angle_deg", "tether_angle_deg"),
        ("/plots/altitude/orbiter", "altitude_orbiter_m"),
        ("/plots/altitude/probe", "altitude_probe_m"),
        ("/plots/density/probe", "density_at_probe_kg_m3"),
        ("/history/spring_stretch_m", "spring_stretch_m"),
        ("/history/states", "states"),
    ],
)
def test_time_series_equal_the_result(entities, flexible_result, entity, field):
    _, values = temporal(entities[entity], "Scalars:scalars")
    expected = getattr(flexible_result.history, field).reshape(flexible_result.history.frames, -1)
    np.testing.assert_allclose(np.array(values), expected, rtol=FLOAT32_EPS)


@pytest.mark.parametrize(
    "entity, field", [("/plots/angles/rods", "rod_angles_deg"), ("/plots/angles/tether", "tether_angle_deg")]
)
def test_angles_are_plotted_in_the_explorers_convention(entities, flexible_result, entity, field):
    """This maneuver turns the tether past -180 deg: plotted, the angle stays within (-180, 180] as everywhere."""
    history = flexible_result.history
    assert np.max(np.abs(np.diff(getattr(history, field), axis=0))) > 180.0  # the raw angle does wrap
    _, values = temporal(entities[entity], "Scalars:scalars")
    plotted = np.array(values)
    assert np.all((plotted > -180.0 - 1e-3) & (plotted <= 180.0 + 1e-3))
    group = next(g for g in display.PLOTS if g.key == "angles")
    series = next(s for s in group.series if s.field == field)
    expected = display.plotted_values(history, group, series).reshape(history.frames, -1)
    np.testing.assert_allclose(plotted, expected, rtol=FLOAT32_EPS)


def test_tether_polyline_runs_through_every_joint(entities, flexible_result):
    _, strips = temporal(entities["/world/tether_frame/tether"], "LineStrips3D:strips")
    rods = flexible_result.maneuver.rods
    segments = np.array(strips)  # (F, rods, 2 points, 3)
    assert segments.shape[1:] == (rods, 2, 3)
    np.testing.assert_array_equal(segments[:, 1:, 0], segments[:, :-1, 1])  # consecutive rods share a joint
    polyline = np.concatenate([segments[:, :, 0], segments[:, -1:, 1]], axis=1)
    expected_km = flexible_result.history.joint_positions_m * 1e-3
    _assert_float32_close(_to_world_km(entities, polyline)[..., :2], expected_km)


@pytest.mark.parametrize("entity, field", [("orbiter", "orbiter_position_m"), ("probe", "probe_position_m")])
def test_end_masses_are_where_the_result_puts_them(entities, flexible_result, entity, field):
    _, positions = temporal(entities[f"/world/tether_frame/{entity}"], "Points3D:positions")
    world = _to_world_km(entities, np.array(positions))[:, 0, :2]
    _assert_float32_close(world, getattr(flexible_result.history, field) * 1e-3)


def test_spring_joins_the_last_joint_to_the_orbiter(entities, flexible_result):
    _, strips = temporal(entities["/world/tether_frame/spring"], "LineStrips3D:strips")
    ends = np.array(strips)[:, 0]  # (F, 2 points, 3)
    world = _to_world_km(entities, ends)[..., :2]
    history = flexible_result.history
    _assert_float32_close(world[:, 0], history.joint_positions_m[:, -1] * 1e-3)
    _assert_float32_close(world[:, 1], history.orbiter_position_m * 1e-3)


def test_tension_arrow_on_the_probe_points_up_the_tether_in_proportion(entities, flexible_result):
    from tetherviz.display import arrow_scales_m_per_N

    _, vectors = temporal(entities["/world/tether_frame/forces/tension_on_probe"], "Arrows3D:vectors")
    _, origins = temporal(entities["/world/tether_frame/forces/tension_on_probe"], "Arrows3D:origins")
    _, probe = temporal(entities["/world/tether_frame/probe"], "Points3D:positions")
    np.testing.assert_array_equal(np.array(origins), np.array(probe))
    length_N = (
        np.linalg.norm(np.array(vectors)[:, 0], axis=1)
        * 1e3
        / arrow_scales_m_per_N(flexible_result.maneuver.breaking_load_N, flexible_result.maneuver.tether_length_m)[
            "tension and drag"
        ]
    )
    np.testing.assert_allclose(length_N, np.abs(flexible_result.history.tension_at_probe_N), rtol=1e-5, atol=1e-3)


def test_planet_and_atmosphere_shells_are_static(entities, flexible_result):
    body = flexible_result.maneuver.body
    (half_size,) = static(entities["/world/planet"], "Ellipsoids3D:half_sizes")
    np.testing.assert_allclose(half_size, [body.radius_m * 1e-3] * 3, rtol=FLOAT32_EPS)
    shells = static(entities["/world/atmosphere"], "LineStrips3D:strips")
    radii_km = sorted(float(np.hypot(*np.array(shell)[0, :2])) for shell in shells)
    atmosphere = body.atmosphere
    assert len(shells) == 6
    np.testing.assert_allclose(np.diff(radii_km), atmosphere.scale_height_m * 1e-3, rtol=1e-4)


def test_documents_hold_parameters_outcome_and_version(entities, flexible_result):
    (overview,) = static(entities["/info/overview"], "TextDocument:text")
    (media_type,) = static(entities["/info/overview"], "TextDocument:media_type")
    assert media_type == "text/markdown"
    assert flexible_result.maneuver.name in overview and f"tetherviz {__version__}" in overview
    assert f"Outcome: {flexible_result.summary.outcome}" in overview
    (parameters,) = static(entities["/info/parameters"], "TextDocument:text")
    assert from_dict(tomllib.loads(parameters)) == flexible_result.maneuver
    (document,) = static(entities["/info/result"], "TextDocument:text")
    data = json.loads(document)
    assert data["format"] == "tetherviz-recording" and data["software_version"] == __version__
    assert data["summary"]["max_tension_N"] == flexible_result.summary.max_tension_N


def test_layout_opens_with_the_3d_view_beside_force_and_angle_plots(flexible_recording):
    reader = RrdReader(str(flexible_recording))
    (blueprint,) = reader.blueprints()
    views = {}
    for chunk in reader.stream(store=blueprint):
        batch = chunk.to_record_batch()
        if "ViewBlueprint:display_name" in batch.schema.names:
            name = batch.column("ViewBlueprint:display_name").to_pylist()[0][0]
            views[name] = batch.column("ViewBlueprint:class_identifier").to_pylist()[0][0]
    assert views["Tether (km, local vertical up)"] == "3D"
    assert views["Planet and trajectory (km)"] == "3D"
    assert views["Normal force (N)"] == "TimeSeries"
    assert views["Rod angles α from the local vertical (deg)"] == "TimeSeries"
    assert any(name.startswith("Tension (N)") and kind == "TimeSeries" for name, kind in views.items())
