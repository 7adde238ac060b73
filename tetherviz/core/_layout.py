"""The layout of the numerical core's flat arrays and its status codes, shared by the kernels
(`_kernels`, numba) and the Python layers above them, which import this without importing numba.

Numba freezes these values into the kernels it compiles and caches, and its cache does not see a
change made here: touch `_kernels.py` too when changing one (the ahead-of-time build's key does see it).
"""

# Layout of the parameter vector `par`.
MU, RHO_REF, R_REF, SCALE_HEIGHT, M_ORBITER, M_PROBE, M_ROD, L_ROD, LINEAR_DENSITY = range(9)
DRAG_ORBITER, DRAG_PROBE, DRAG_PER_LENGTH, K_SPRING, C_SPRING, R_PLANET = range(9, 15)
ATMOSPHERE_RATE = 15  # the atmosphere's angular velocity about +z, rad/s (0: at rest, the paper's)
TABLE_NODES = 16  # nodes of a tabulated ln rho (0: the exponential of RHO_REF, R_REF, SCALE_HEIGHT)
N_PAR = 17  # the fixed part; a table follows it (`atmosphere.spline_par`): its node radii, then its pieces
TABLE_PIECE = 5  # floats of one piece of the table: the radius it starts at, then ln rho's cubic from there

# Rows of the `ends` array that `recover_frame` fills, each a planar vector.
(
    END_ORBITER_POSITION,
    END_ORBITER_VELOCITY,
    END_PROBE_VELOCITY,
    END_FORCE_ON_ORBITER,
    END_FORCE_ON_PROBE,
    END_DRAG_ON_ORBITER,
    END_DRAG_ON_PROBE,
    END_CM_POSITION,
    END_CM_VELOCITY,
) = range(9)
N_ENDS = 9

# Columns of the samples `integrate` takes after every accepted step: the quantities whose
# extrema the summary reports, read at the integrator's own steps so that they do not depend
# on the output grid.
(
    SAMPLE_TIME,
    SAMPLE_TENSION_MAX,  # largest tension along the tether
    SAMPLE_TENSION_MIN,
    SAMPLE_NORMAL_AT_ORBITER,
    SAMPLE_NORMAL_AT_PROBE,
    SAMPLE_DYNAMIC_PRESSURE_AT_PROBE,
    SAMPLE_ALTITUDE_PROBE,
    SAMPLE_CLEARANCE,  # orbiter altitude minus probe altitude
    SAMPLE_TETHER_ANGLE,  # chord probe -> orbiter from the local vertical through the centre of mass, rad
    SAMPLE_ACCELERATION_PROBE,  # non-gravitational, m/s^2
    SAMPLE_ACCELERATION_ORBITER,
    SAMPLE_ROD_ANGLE_SPREAD,  # largest minus smallest rod angle, rad
) = range(12)
N_SAMPLE = 12

MAX_SAMPLES_PER_STEP = 64  # room `integrate` keeps free in `samples` before taking a step

# Counters of an integration, accumulated over calls.
STAT_ACCEPTED, STAT_REJECTED, STAT_RHS = range(3)
N_STAT = 3

# Status codes of an integration chunk (PAUSED: its `max_steps` were used, call again; OVERSTRETCHED
# is the driver's: the spring stretched past the tether's length).
RUNNING, EXITED, IMPACT, TIME_LIMIT, STEP_FAILURE, PAUSED, OVERSTRETCHED = range(7)
