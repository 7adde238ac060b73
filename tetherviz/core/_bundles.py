"""The argument bundles of the kernels' entry points `integrate` and `recover_frames`, defined once:
`dynamics` builds them, `_kernels` unpacks them and `_ahead_of_time` types them for its build.

Named tuples of arrays and numbers, which numba passes as structures; importable without numba.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Chain(NamedTuple):
    """The tether system as the right-hand side reads it."""

    par: np.ndarray  # N_PAR floats, indexed by the `_layout` names
    n_rods: int
    spring_free: int  # 1 when the attachment spring's stretch is a coordinate, else 0
    nodes: np.ndarray  # the Gauss-Legendre rule on [0, 1] for the loads along every rod
    weights: np.ndarray


class Profile(NamedTuple):
    """Where the tension along the tether is recovered: `subdivisions` pieces per rod, each by the rule."""

    nodes: np.ndarray
    weights: np.ndarray
    subdivisions: int


class Frames(NamedTuple):
    """What `recover_frames` fills, one leading row per frame (`recover_frame` fills one frame)."""

    joints: np.ndarray  # (N + 1, 2): the probe end of rod 1 .. the orbiter end of rod N
    ends: np.ndarray  # (N_ENDS, 2), rows END_*
    tension_profile: np.ndarray  # (N * subdivisions + 1,) stations along the tether
    hinge_force: np.ndarray  # (N - 1, 2): the internal force at every hinge
    accelerations: np.ndarray  # q''


class Control(NamedTuple):
    """How `integrate` steps, and when it stops early."""

    tolerance: float
    scale: np.ndarray  # floor of every state component's error scale
    exit_radius: float  # stop when the centre of mass climbs back through this radius...
    exit_after: float  # ...after this time
    max_steps: int  # accepted and rejected steps of one call (PAUSED beyond)


class Outputs(NamedTuple):
    """The states `integrate` stores, at the given times."""

    times: np.ndarray
    states: np.ndarray


class Samples(NamedTuple):
    """Where `integrate` samples the state every `spacing` seconds (rows of SAMPLE_* columns), and its
    STAT_* counters (int64)."""

    rows: np.ndarray
    spacing: float
    stats: np.ndarray
