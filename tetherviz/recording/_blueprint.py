"""The layout a recording opens with: the tether in 3-D beside the force and angle plots."""

from __future__ import annotations

import rerun as rr
import rerun.blueprint as rrb

from ..core.result import ManeuverResult
from . import _schema as schema

PLAYBACK_S = 30.0
LEGEND_MAX_RODS = 4  # beyond this the per-hinge legend would hide the plot; colours run probe -> orbiter


def tether_view(result: ManeuverResult) -> rrb.Spatial3DView:
    """Close-up that follows the centre of mass, looking down the orbit normal, local vertical up."""
    distance_km = 1.6e-3 * result.maneuver.tether_length_m
    return rrb.Spatial3DView(
        name="Tether (km, local vertical up)",
        origin=schema.LOCAL_FRAME,
        contents=["$origin/**", f"/{schema.ATMOSPHERE_ENTITY}", f"/{schema.TRAJECTORY_ENTITY}"],
        eye_controls=rrb.EyeControls3D(position=[0, 0, distance_km], look_target=[0, 0, 0], eye_up=[0, 1, 0]),
        line_grid=rrb.LineGrid3D(visible=False),
        background=(12, 14, 22),
    )


def planet_view(result: ManeuverResult) -> rrb.Spatial3DView:
    radius_km = 1e-3 * result.maneuver.body.radius_m
    return rrb.Spatial3DView(
        name="Planet and trajectory (km)",
        origin=schema.WORLD,
        contents=["$origin/**", f"- /{schema.FORCES}/**"],
        overrides={  # at planet scale the two ends coincide: their labels would only cover the planet
            schema.ORBITER_ENTITY: rr.Points3D.from_fields(show_labels=False),
            schema.PROBE_ENTITY: rr.Points3D.from_fields(show_labels=False),
        },
        eye_controls=rrb.EyeControls3D(position=[0, 0, 3.2 * radius_km], look_target=[0, 0, 0], eye_up=[0, 1, 0]),
        line_grid=rrb.LineGrid3D(visible=False),
        background=(12, 14, 22),
    )


def plot(name: str, group: str, result: ManeuverResult) -> rrb.TimeSeriesView:
    """A plot of one group of series over the whole maneuver, not just around the time cursor."""
    whole_maneuver = rrb.TimeRange(start=rrb.TimeRangeBoundary.infinite(), end=rrb.TimeRangeBoundary.infinite())
    return rrb.TimeSeriesView(
        name=name,
        origin=f"{schema.PLOTS_ENTITY}/{group}",
        axis_x=rrb.TimeAxis(view_range=whole_maneuver),
        plot_legend=rrb.PlotLegend(rrb.Corner2D.RightTop, visible=result.maneuver.rods <= LEGEND_MAX_RODS),
    )


def playback_speed(result: ManeuverResult) -> float:
    """Play a whole maneuver in about half a minute."""
    return max(1.0, round(result.summary.duration_s / PLAYBACK_S))


def build_blueprint(result: ManeuverResult) -> rrb.Blueprint:
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(tether_view(result), planet_view(result), row_shares=[3, 2]),
            rrb.Vertical(
                plot("Tension (N)", "tension", result),
                plot("Normal force (N)", "normal", result),
                plot("Rod angles α from the local vertical (deg)", "angles", result),
            ),
            rrb.Tabs(
                rrb.TextDocumentView(name="Maneuver", origin=schema.OVERVIEW_ENTITY),
                plot("Altitude (m)", "altitude", result),
                plot("Density at the probe (kg/m³)", "density", result),
                *([plot("Tether temperature (K)", "temperature", result)] if result.summary.heated else []),
            ),
            column_shares=[5, 5, 3],
        ),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(
            state="collapsed",
            timeline=schema.TIMELINE,
            play_state="playing",
            loop_mode="all",
            playback_speed=playback_speed(result),
        ),
        auto_views=False,
    )
