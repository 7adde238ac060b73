"""The model switch: rigid, or flexible with N rods. One definition for the CLI, optimiser and explorer."""

from __future__ import annotations

from ..core.errors import ParameterError
from ..core.params import Maneuver

MODELS = ("rigid", "flexible")


def with_model(maneuver: Maneuver, model: str, rods: int = 3) -> Maneuver:
    """The maneuver set up for the rigid model (1 rod, spring locked) or the flexible one with
    `rods` rods (its spring start kept, "unstretched" when it was locked)."""
    if model == "rigid":
        return maneuver.replace(rods=1, spring="locked")
    if model != "flexible":
        raise ParameterError("model", f"{model!r} is not one of {', '.join(MODELS)}")
    spring = maneuver.spring if maneuver.spring != "locked" else "unstretched"
    return maneuver.replace(rods=rods, spring=spring)


def with_rods(maneuver: Maneuver, rods: int) -> Maneuver:
    """`rods` rods: more than one means the flexible model; one keeps the spring as it is."""
    return with_model(maneuver, "flexible", rods) if rods > 1 else maneuver.replace(rods=rods)
