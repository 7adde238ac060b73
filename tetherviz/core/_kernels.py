"""Numerical core: equations of motion of N hinged massive rods, integrator, force recovery.

Generalised coordinates q = [x_p, y_p, theta_1 .. theta_N, (s)]: the probe position, the
inertial angle of every rod (direction probe -> orbiter) and, when the attachment spring is
free, its stretch s. Rod 1 starts at the probe; the orbiter sits at the end of rod N plus
s along rod N. With N = 1 and the spring locked this is the rigid dumbbell with a massive
bar: one code path for both models.

The equations are Lagrange's, M(q) q'' = Q(q, q') - h(q, q'), with the mass matrix and the
velocity-product terms of uniform rods in closed form, and gravity and drag integrated along
every rod by Gauss-Legendre quadrature (their generalised forces by virtual work).
Everything here is numba-compiled and works on flat float arrays; `tetherviz.core.dynamics`
is the friendly layer above it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from . import _dop853
from ._layout import (  # the kernels' array layout and status codes, shared with the Python layers
    ATMOSPHERE_RATE,
    C_SPRING,
    DRAG_ORBITER,
    DRAG_PER_LENGTH,
    DRAG_PROBE,
    END_CM_POSITION,
    END_CM_VELOCITY,
    END_DRAG_ON_ORBITER,
    END_DRAG_ON_PROBE,
    END_FORCE_ON_ORBITER,
    END_FORCE_ON_PROBE,
    END_ORBITER_POSITION,
    END_ORBITER_VELOCITY,
    END_PROBE_VELOCITY,
    EXITED,
    IMPACT,
    K_SPRING,
    L_ROD,
    LINEAR_DENSITY,
    M_ORBITER,
    M_PROBE,
    M_ROD,
    MAX_SAMPLES_PER_STEP,
    MU,
    N_ENDS,
    N_PAR,
    PAUSED,
    R_PLANET,
    R_REF,
    RHO_REF,
    RUNNING,
    SAMPLE_ACCELERATION_ORBITER,
    SAMPLE_ACCELERATION_PROBE,
    SAMPLE_ALTITUDE_PROBE,
    SAMPLE_CLEARANCE,
    SAMPLE_DYNAMIC_PRESSURE_AT_PROBE,
    SAMPLE_NORMAL_AT_ORBITER,
    SAMPLE_NORMAL_AT_PROBE,
    SAMPLE_ROD_ANGLE_SPREAD,
    SAMPLE_TENSION_MAX,
    SAMPLE_TENSION_MIN,
    SAMPLE_TETHER_ANGLE,
    SAMPLE_TIME,
    SCALE_HEIGHT,
    STAT_ACCEPTED,
    STAT_REJECTED,
    STAT_RHS,
    STEP_FAILURE,
    TABLE_NODES,
    TABLE_PIECE,
)

# Floating-point licence of every kernel: reassociation, contraction (FMA), reciprocals and no signed
# zeros, which let the compiler vectorise the sums; never "no NaNs" or "no infinities", so a state
# that blows up is still seen as NaN and reported (STEP_FAILURE).
FASTMATH = {"reassoc", "contract", "arcp", "nsz"}
# Every kernel but the few that allocate (ALLOCATING) runs without numba's reference counting: with it, every
# array a call passed on was counted in and out atomically, 38 % of a rigid flight's time (perf on this machine).
# Such a kernel may not allocate nor assign whole arrays (`copy_into`); a test checks it counts no references.
KERNEL: Any = {"cache": True, "nogil": True, "fastmath": FASTMATH, "_nrt": False}
ALLOCATING: Any = {"cache": True, "nogil": True, "fastmath": FASTMATH}

# The integrator is DOP853 (`_dop853`, 8th order, 12 stages): it is stable along the imaginary axis
# up to h |lambda| of about 6, where Dormand-Prince 5(4) (6 stages) reaches only about 1. The chain's
# fastest motions are undamped bending modes, lambda imaginary and |lambda| growing with the number
# of rods (about 0.17 N to 0.25 N rad/s on the Mars cases): with many rods they set the step.
_A, _E3, _E5, _D = _dop853.A, _dop853.E3, _dop853.E5, _dop853.D  # C-contiguous float arrays: numba freezes them
N_STAGES = _dop853.N_STAGES  # k[0] = f(y), k[1..11] the stages, k[12] = f(y_new)
N_STAGES_EXTENDED = _dop853.N_STAGES_EXTENDED  # k[13..15]: the dense output's extra stages
INTERPOLATOR_POWER = _dop853.INTERPOLATOR_POWER
SAFETY, MIN_FACTOR, MAX_FACTOR = _dop853.SAFETY, _dop853.MIN_FACTOR, _dop853.MAX_FACTOR  # the step controller
ERROR_EXPONENT, SMALLEST_NORM = _dop853.ERROR_EXPONENT, _dop853.SMALLEST_NORM
SMALLEST_STEP = 1e-9  # s: a step rejected below this is a failure (the state has blown up)
EXIT_RADIUS_TOLERANCE = 1e-6  # m: how close to the exit radius the exit is located
EXIT_ITERATIONS = 60  # at most, of the exit's location
DENSE_RHS = N_STAGES_EXTENDED - N_STAGES - 1  # right-hand sides the dense output adds to a step


@njit(**KERNEL, inline="always")
def airspeed(x, y, vx, vy, rate):
    """The velocity v - omega x r relative to an atmosphere turning at `rate` about +z (v itself when 0)."""
    return vx + rate * y, vy - rate * x


@njit(**KERNEL, inline="always")
def air_of(par):
    """What `density` reads of `par`, taken once for many points: (rho_ref, r_ref, 1 / H, the table's nodes)."""
    return par[RHO_REF], par[R_REF], 1.0 / par[SCALE_HEIGHT], int(par[TABLE_NODES])


@njit(**KERNEL, inline="always")
def density(r, par, air):
    """The atmosphere's density at radius r (`air` = `air_of(par)`): exponential in the height above the
    reference radius, or a table's (`tabulated_density`)."""
    rho_ref, r_ref, inv_h, nodes = air
    if nodes == 0:
        return rho_ref * math.exp(-(r - r_ref) * inv_h)
    return tabulated_density(r, par, nodes)


@njit(**KERNEL)
def tabulated_density(r, par, nodes):
    """A table's density at radius r (`atmosphere.spline_par`): exp of ln rho's cubic on the piece r lies on,
    found by bisection among the nodes (not inlined: the exponential's loops stay as small as they were)."""
    lo, hi = 0, nodes  # the piece is the number of nodes at or below r
    while lo < hi:
        mid = (lo + hi) >> 1
        if par[N_PAR + mid] <= r:
            lo = mid + 1
        else:
            hi = mid
    at = N_PAR + nodes + TABLE_PIECE * lo
    dr = r - par[at]
    return math.exp(par[at + 1] + dr * (par[at + 2] + dr * (par[at + 3] + dr * par[at + 4])))


@njit(**KERNEL)
def point_load(x, y, vx, vy, mass, drag_factor, par):
    """Gravity plus drag on a point (or, per unit length, on a rod element)."""
    r2 = x * x + y * y
    r = math.sqrt(r2)
    g = -par[MU] * mass / (r2 * r)
    ux, uy = airspeed(x, y, vx, vy, par[ATMOSPHERE_RATE])
    d = -drag_factor * density(r, par, air_of(par)) * math.sqrt(ux * ux + uy * uy)
    return g * x + d * ux, g * y + d * uy


SHORT_ROD_SCALE_HEIGHTS = 0.1  # rods shorter than this many scale heights take `exp_small` along them


@njit(**KERNEL, inline="always")
def exp_small(x):
    """exp(x) for |x| <= SHORT_ROD_SCALE_HEIGHTS by its Taylor series (remainder below 3e-17 relative)."""
    acc = 1.0
    for j in range(9, 0, -1):
        acc = 1.0 + x * acc * (1.0 / j)
    return acc


@njit(**KERNEL)
def n_dof(n_rods, spring_free):
    return n_rods + 2 + spring_free


@njit(**KERNEL, inline="always")
def along_rod(bx, by, bvx, bvy, c, s, thd, length):
    """Position and velocity of the point `length` along a rod from (bx, by), (bvx, bvy)."""
    return bx + length * c, by + length * s, bvx - length * thd * s, bvy + length * thd * c


@njit(**KERNEL, inline="always")
def along_spring(y, n, bx, by, bvx, bvy, c, s, thd):
    """Orbiter position and velocity from the end of rod N: stretch s along rod N."""
    st = y[n - 1]
    sd = y[2 * n - 1]
    px, py, pvx, pvy = along_rod(bx, by, bvx, bvy, c, s, thd, st)
    return px, py, pvx + sd * c, pvy + sd * s


@njit(**ALLOCATING)
def rhs_scratch(n_rods):
    """Scratch of a right-hand side: (work, force, moment, orbiter load, probe load). After one, `work`
    holds every rod's cos and sin (then the chain solver's gains), the others its external loads."""
    return np.empty(4 * n_rods), np.empty((n_rods, 2)), np.empty((n_rods, 2)), np.empty(2), np.empty(2)


@njit(**KERNEL)
def rod_loads(y, chain, force, moment, orbiter_load, probe_load, cos_t=None, sin_t=None):
    """Total external force on every rod and its first moment about the rod's probe end,
    and the external loads on both end masses; every rod's cos and sin into cos_t, sin_t if given."""
    par, n_rods, spring_free, nodes, weights = chain
    n = n_dof(n_rods, spring_free)
    L = par[L_ROD]
    lam = par[LINEAR_DENSITY]
    cdl = par[DRAG_PER_LENGTH]
    gravity = -par[MU] * lam
    rate = par[ATMOSPHERE_RATE]
    air = air_of(par)
    inv_h = air[2]
    # along a short rod in the exponential the density follows from its value at the first node by a short series
    short = air[3] == 0 and L * inv_h <= SHORT_ROD_SCALE_HEIGHTS
    bx, by, bvx, bvy = y[0], y[1], y[n], y[n + 1]
    fx, fy = point_load(bx, by, bvx, bvy, par[M_PROBE], par[DRAG_PROBE], par)
    probe_load[0] = fx
    probe_load[1] = fy
    c = 1.0
    s = 0.0
    thd = 0.0
    for i in range(n_rods):
        th = y[2 + i]
        thd = y[n + 2 + i]
        c = math.cos(th)
        s = math.sin(th)
        if cos_t is not None:
            cos_t[i] = c
            sin_t[i] = s
        fxs = fys = mxs = mys = 0.0
        r_first = rho_first = 0.0
        # the wind along a rod: its probe end's, the rod turning at thd - rate relative to the air
        wx, wy = airspeed(bx, by, bvx, bvy, rate)
        turn = thd - rate
        for k in range(nodes.shape[0]):
            sig = nodes[k] * L
            w = weights[k] * L
            # point_load, per unit length, with the density along a short rod by exp_small
            px = bx + sig * c
            py = by + sig * s
            ux = wx - sig * turn * s
            uy = wy + sig * turn * c
            r2 = px * px + py * py
            r = math.sqrt(r2)
            if k == 0 or not short:
                rho = density(r, par, air)
                r_first = r
                rho_first = rho
            else:
                rho = rho_first * exp_small(-(r - r_first) * inv_h)
            g = gravity / (r2 * r)
            d = -cdl * rho * math.sqrt(ux * ux + uy * uy)
            fx = g * px + d * ux
            fy = g * py + d * uy
            fxs += w * fx
            fys += w * fy
            mxs += w * sig * fx
            mys += w * sig * fy
        force[i, 0] = fxs
        force[i, 1] = fys
        moment[i, 0] = mxs
        moment[i, 1] = mys
        bx, by, bvx, bvy = along_rod(bx, by, bvx, bvy, c, s, thd, L)
    if spring_free:
        bx, by, bvx, bvy = along_spring(y, n, bx, by, bvx, bvy, c, s, thd)
    fx, fy = point_load(bx, by, bvx, bvy, par[M_ORBITER], par[DRAG_ORBITER], par)
    orbiter_load[0] = fx
    orbiter_load[1] = fy


@njit(**KERNEL)
def accelerations(y, chain, rhs, qdd):
    """Generalised accelerations q'' (written over `qdd`) at state y; also leaves the external loads.

    Solves M q'' = Q - h in O(N) by the articulated-body recursion. A sweep from the orbiter to
    the probe reduces everything beyond a joint to the force it exerts there, H = z - K a (K the
    2x2 articulated inertia, z the bias force, a the joint's acceleration); the probe's 2x2
    equation gives its acceleration, and a sweep back out every rod's angular acceleration.
    `rhs` is its scratch (`rhs_scratch`); its `work` may be any C-contiguous shape of at least 4 * n_rods floats.
    """
    par, N, _, _, _ = chain
    work, force, moment, orbiter_load, probe_load = rhs
    scratch = work.reshape(work.size)
    rod_loads(y, chain, force, moment, orbiter_load, probe_load, scratch[0:N], scratch[N : 2 * N])
    beyond, stretch, spring_force = orbiter_across_last_rod(y, chain, scratch, orbiter_load)
    inertia_xx, inertia_xy, inertia_yy, bias_x, bias_y = inward_sweep(y, chain, scratch, force, moment, beyond, qdd)
    # The probe: (m_p I + K) a = F_p + z.
    a_xx = par[M_PROBE] + inertia_xx
    a_yy = par[M_PROBE] + inertia_yy
    fx = probe_load[0] + bias_x
    fy = probe_load[1] + bias_y
    det = a_xx * a_yy - inertia_xy * inertia_xy
    ax = (a_yy * fx - inertia_xy * fy) / det
    ay = (a_xx * fy - inertia_xy * fx) / det
    qdd[0] = ax
    qdd[1] = ay
    outward_sweep(y, chain, scratch, orbiter_load, ax, ay, stretch, spring_force, qdd)


@njit(**KERNEL, inline="always")
def orbiter_across_last_rod(y, chain, scratch, orbiter_load):
    """What the orbiter exerts on rod N: ((K_xx, K_xy, K_yy, z_x, z_y, its lever from the probe end of
    rod N), the spring's stretch, the spring's force on the orbiter along rod N). `scratch` holds every
    rod's cos, then sin."""
    par, N, spring_free, _, _ = chain
    n = n_dof(N, spring_free)
    mo = par[M_ORBITER]
    stretch = 0.0
    spring_force = 0.0  # on the orbiter, along rod N
    if spring_free:
        c = scratch[N - 1]
        s = scratch[2 * N - 1]
        thd = y[n + 1 + N]
        stretch = y[n - 1]
        stretch_rate = y[2 * n - 1]
        spring_force = -par[K_SPRING] * stretch - par[C_SPRING] * stretch_rate
        # the slider passes on only the orbiter's inertia across rod N
        inertia_xx, inertia_xy, inertia_yy = mo * s * s, -mo * s * c, mo * c * c
        normal_load = -s * orbiter_load[0] + c * orbiter_load[1] - 2.0 * mo * stretch_rate * thd
        bias_x = -s * normal_load - c * spring_force
        bias_y = c * normal_load - s * spring_force
    else:
        inertia_xx, inertia_xy, inertia_yy = mo, 0.0, mo
        bias_x = orbiter_load[0]
        bias_y = orbiter_load[1]
    return (inertia_xx, inertia_xy, inertia_yy, bias_x, bias_y, par[L_ROD] + stretch), stretch, spring_force


@njit(**KERNEL, inline="always")
def inward_sweep(y, chain, scratch, force, moment, beyond, qdd):
    """The sweep from rod N to rod 1: from what lies beyond rod N (`beyond`: K, z and its lever), the
    articulated inertia K and bias z of the whole chain at the probe, returned as (K_xx, K_xy, K_yy, z_x,
    z_y). Leaves every rod's gains in `scratch` (after its cos and sin) and its free theta'' in qdd."""
    par, N, spring_free, _, _ = chain
    n = n_dof(N, spring_free)
    L = par[L_ROD]
    mr = par[M_ROD]
    rod_first_moment = 0.5 * mr * L
    rod_end_inertia = mr * L * L / 3.0
    inertia_xx, inertia_xy, inertia_yy, bias_x, bias_y, lever = beyond
    for i in range(N - 1, -1, -1):
        c = scratch[i]
        s = scratch[N + i]
        rate2 = y[n + 2 + i] ** 2
        inertia_n_x = -inertia_xx * s + inertia_xy * c
        inertia_n_y = -inertia_xy * s + inertia_yy * c
        inertia_e_x = inertia_xx * c + inertia_xy * s
        inertia_e_y = inertia_xy * c + inertia_yy * s
        # rod i's rotation about its probe end, with everything beyond it articulated
        rotary_inertia = rod_end_inertia + lever * lever * (-s * inertia_n_x + c * inertia_n_y)
        coupling_x = -rod_first_moment * s + lever * inertia_n_x
        coupling_y = rod_first_moment * c + lever * inertia_n_y
        torque = (
            -s * moment[i, 0]
            + c * moment[i, 1]
            + lever * (-s * bias_x + c * bias_y)
            + lever * lever * rate2 * (-s * inertia_e_x + c * inertia_e_y)
        )
        inverse_inertia = 1.0 / rotary_inertia
        gx = coupling_x * inverse_inertia
        gy = coupling_y * inverse_inertia
        free_thdd = torque * inverse_inertia  # theta_i'' if the probe end of rod i did not accelerate
        scratch[2 * N + i] = gx  # d(theta_i'') / d(acceleration of the probe end of rod i)
        scratch[3 * N + i] = gy
        qdd[2 + i] = free_thdd
        bias_x += force[i, 0] + rate2 * (lever * inertia_e_x + rod_first_moment * c) - coupling_x * free_thdd
        bias_y += force[i, 1] + rate2 * (lever * inertia_e_y + rod_first_moment * s) - coupling_y * free_thdd
        inertia_xx += mr - coupling_x * gx
        inertia_xy -= coupling_x * gy
        inertia_yy += mr - coupling_y * gy
        lever = L
    return inertia_xx, inertia_xy, inertia_yy, bias_x, bias_y


@njit(**KERNEL, inline="always")
def outward_sweep(y, chain, scratch, orbiter_load, ax, ay, stretch, spring_force, qdd):
    """The sweep from the probe, accelerating at (ax, ay), out to rod N: every rod's theta'' from its
    free value and gains (`inward_sweep`), then the spring's stretch acceleration."""
    par, N, spring_free, _, _ = chain
    n = n_dof(N, spring_free)
    L = par[L_ROD]
    c = 1.0
    s = 0.0
    thd = 0.0
    for i in range(N):
        c = scratch[i]
        s = scratch[N + i]
        thd = y[n + 2 + i]
        thdd = qdd[2 + i] - scratch[2 * N + i] * ax - scratch[3 * N + i] * ay
        qdd[2 + i] = thdd
        ax += L * (-thdd * s - thd * thd * c)
        ay += L * (thdd * c - thd * thd * s)
    if spring_free:
        # along rod N only the spring holds the orbiter; (ax, ay) is now the end of rod N
        along_load = c * orbiter_load[0] + s * orbiter_load[1]
        qdd[n - 1] = (along_load + spring_force) / par[M_ORBITER] - (c * ax + s * ay) + stretch * thd * thd


@njit(**KERNEL)
def derivative(y, chain, rhs, dydt):
    """The right-hand side y' = (q', q'') into dydt (`rhs` its scratch, see `rhs_scratch`)."""
    n = n_dof(chain.n_rods, chain.spring_free)
    for i in range(n):
        dydt[i] = y[n + i]
    accelerations(y, chain, rhs, dydt[n:])


@njit(**KERNEL)
def centre_of_mass(y, chain, cos_t, sin_t):
    """Centre-of-mass position and velocity of the whole system (every rod's cos and sin in cos_t, sin_t)."""
    par, n_rods, spring_free, _, _ = chain
    n = n_dof(n_rods, spring_free)
    L = par[L_ROD]
    mr = par[M_ROD]
    bx, by, bvx, bvy = y[0], y[1], y[n], y[n + 1]
    sx = par[M_PROBE] * bx
    sy = par[M_PROBE] * by
    svx = par[M_PROBE] * bvx
    svy = par[M_PROBE] * bvy
    c = 1.0
    s = 0.0
    thd = 0.0
    for i in range(n_rods):
        thd = y[n + 2 + i]
        c = cos_t[i]
        s = sin_t[i]
        sx += mr * (bx + 0.5 * L * c)
        sy += mr * (by + 0.5 * L * s)
        svx += mr * (bvx - 0.5 * L * thd * s)
        svy += mr * (bvy + 0.5 * L * thd * c)
        bx, by, bvx, bvy = along_rod(bx, by, bvx, bvy, c, s, thd, L)
    if spring_free:
        bx, by, bvx, bvy = along_spring(y, n, bx, by, bvx, bvy, c, s, thd)
    sx += par[M_ORBITER] * bx
    sy += par[M_ORBITER] * by
    svx += par[M_ORBITER] * bvx
    svy += par[M_ORBITER] * bvy
    m_total = par[M_PROBE] + n_rods * mr + par[M_ORBITER]
    return sx / m_total, sy / m_total, svx / m_total, svy / m_total


@njit(**KERNEL)
def lowest_radius(y, chain, cos_t, sin_t):
    """Smallest distance from the planet centre of the probe, every joint and the orbiter (every
    rod's cos and sin in cos_t, sin_t)."""
    par, n_rods, spring_free, _, _ = chain
    n = n_dof(n_rods, spring_free)
    L = par[L_ROD]
    bx, by = y[0], y[1]
    low = math.hypot(bx, by)
    c = 1.0
    s = 0.0
    for i in range(n_rods):
        c = cos_t[i]
        s = sin_t[i]
        bx += L * c
        by += L * s
        low = min(low, math.hypot(bx, by))
    if spring_free:
        low = min(low, math.hypot(bx + y[n - 1] * c, by + y[n - 1] * s))
    return low


@njit(**KERNEL, inline="always")
def copy_into(target, source):
    """target[:] = source, element by element (a kernel without reference counting has no array assignment)."""
    for i in range(source.shape[0]):
        target[i] = source[i]


@njit(**ALLOCATING)
def step_scratch(m):
    """Scratch of a DOP853 step of m state components: (k, ytmp, ynew, coefficients): the stages
    (k[0] = f(y), k[1..11], k[12] = f(ynew), k[13..15] the dense output's), a stage's state, the new
    state and the dense output's INTERPOLATOR_POWER coefficient rows."""
    return np.empty((N_STAGES_EXTENDED, m)), np.empty(m), np.empty(m), np.empty((INTERPOLATOR_POWER, m))


@njit(**KERNEL)
def _combine(y, h, k, row, out):
    """out = y + h sum_j _A[row, j] k[j] over the rows of k before `row` (those an explicit stage uses)."""
    copy_into(out, y)
    for j in range(row):
        a = h * _A[row, j]
        if a != 0.0:
            for i in range(y.shape[0]):
                out[i] += a * k[j, i]


@njit(**KERNEL)
def dop853_step(y, h, chain, rhs, step):
    """One DOP853 step from y (k[0] holds f(y)): fills k[1..11], ynew and k[12] = f(ynew). The last
    right-hand side is the one at ynew: `rhs` holds its rod directions and loads."""
    k, ytmp, ynew, _ = step
    for stage in range(1, N_STAGES):
        _combine(y, h, k, stage, ytmp)
        derivative(ytmp, chain, rhs, k[stage])
    _combine(y, h, k, N_STAGES, ynew)
    derivative(ynew, chain, rhs, k[N_STAGES])


@njit(**KERNEL)
def error_norm(y, ynew, h, k, control):
    """DOP853's error measure of the step (its 5th-order estimate, damped by the 3rd-order one where
    that is the larger), each component relative to tol * max(|y|, |ynew|, scale); accept if <= 1."""
    m = y.shape[0]
    e5 = 0.0
    e3 = 0.0
    for i in range(m):
        sc = control.tolerance * max(abs(y[i]), abs(ynew[i]), control.scale[i])
        a5 = 0.0
        a3 = 0.0
        for j in range(N_STAGES + 1):
            a5 += _E5[j] * k[j, i]
            a3 += _E3[j] * k[j, i]
        e5 += (a5 / sc) ** 2
        e3 += (a3 / sc) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * m)


@njit(**KERNEL)
def attempt_step(y, h, chain, rhs, control, step):
    """Try a step of size h from y (k[0] holds f(y)), as scipy's `rk_step`: (accepted, its error norm,
    the step to try next, from the controller's factor). The new state is left in the step's ynew."""
    dop853_step(y, h, chain, rhs, step)
    norm = error_norm(y, step[2], h, step[0], control)
    factor = min(MAX_FACTOR, max(MIN_FACTOR, SAFETY * max(norm, SMALLEST_NORM) ** ERROR_EXPONENT))
    return norm <= 1.0, norm, h * factor


@njit(**KERNEL)
def prepare_dense_output(y, h, chain, rhs, step):
    """DOP853's 7th-order dense output of the step from y to ynew (k[0..12] its stages): three more
    right-hand sides into k[13..15], then the INTERPOLATOR_POWER rows of `coefficients`."""
    k, ytmp, ynew, coefficients = step
    m = y.shape[0]
    for stage in range(N_STAGES + 1, N_STAGES_EXTENDED):
        _combine(y, h, k, stage, ytmp)
        derivative(ytmp, chain, rhs, k[stage])
    for i in range(m):
        delta = ynew[i] - y[i]
        coefficients[0, i] = delta
        coefficients[1, i] = h * k[0, i] - delta
        coefficients[2, i] = 2.0 * delta - h * (k[N_STAGES, i] + k[0, i])
    for row in range(INTERPOLATOR_POWER - 3):
        coefficients[3 + row, :] = 0.0
        for j in range(N_STAGES_EXTENDED):
            d = h * _D[row, j]
            if d != 0.0:
                for i in range(m):
                    coefficients[3 + row, i] += d * k[j, i]


@njit(**KERNEL)
def dense_output(y, coefficients, theta, out):
    """The state a fraction `theta` into the step from y whose dense output is `coefficients`."""
    for i in range(y.shape[0]):
        acc = 0.0
        for j in range(INTERPOLATOR_POWER - 1, -1, -1):
            acc += coefficients[j, i]
            acc *= theta if (INTERPOLATOR_POWER - 1 - j) % 2 == 0 else 1.0 - theta
        out[i] = y[i] + acc


@njit(**ALLOCATING)
def integrate(t, y, h, t_stop, chain, profile, control, outputs, n_out_done, samples, n_samples_done):
    """Adaptive DOP853 from (t, y) until t reaches t_stop, the states at the output times read from
    every step's dense output (the steps follow the accuracy demand alone, not the output grid;
    only the last output time is landed on exactly).

    The state is sampled into `samples` every `samples.spacing` seconds after the first sample (the
    start state, taken when `n_samples_done` is 0), whatever the steps, and at the exit or impact
    state that ends the run. Stops early when the centre of mass climbs back through
    `control.exit_radius` (`record_exit`: stored as the last output), on surface impact, on
    step-size collapse, after `control.max_steps` steps (PAUSED), or when `samples` has less than
    MAX_SAMPLES_PER_STEP rows free. Returns (status, t, h, outputs written, samples written);
    y is updated in place and `samples.stats` (STAT_*) counts steps and right-hand sides.
    """
    par, n_rods, _, _, _ = chain
    stats = samples.stats
    rhs = rhs_scratch(n_rods)
    step = step_scratch(y.shape[0])
    k, _, ynew, _ = step
    record = (outputs, samples, (chain, profile, frame_scratch(chain, profile), rhs_scratch(n_rods)))
    i_sample = n_samples_done
    if i_sample == 0:
        sample_state(t, y, record[2], samples.rows[0])
        i_sample = 1
    # the samples lie on a grid of times `samples.spacing` apart from the first: the same for any
    # step sequence, so peaks read from them are smooth functions of the maneuver
    next_sample = samples.rows[i_sample - 1, SAMPLE_TIME] + samples.spacing
    derivative(y, chain, rhs, k[0])
    stats[STAT_RHS] += 1
    cos_t, sin_t = rhs[0][0:n_rods], rhs[0][n_rods : 2 * n_rods]  # a right-hand side leaves them there
    x0, y0, _, _ = centre_of_mass(y, chain, cos_t, sin_t)
    r0 = math.hypot(x0, y0)
    n_out = outputs.times.shape[0]
    i_out, steps, t_end, exit_radius = n_out_done, 0, outputs.times[n_out - 1], control.exit_radius
    while i_out < n_out and t < t_stop and samples.rows.shape[0] - i_sample >= MAX_SAMPLES_PER_STEP:
        h_try = min(h, t_end - t, (MAX_SAMPLES_PER_STEP - 1) * samples.spacing)
        landing = h_try >= t_end - t - 1e-12 * max(1.0, abs(t))
        if landing:
            h_try = t_end - t
        accepted, norm, h_next = attempt_step(y, h_try, chain, rhs, control, step)
        stats[STAT_RHS] += N_STAGES
        if math.isnan(norm):
            return STEP_FAILURE, t, h, i_out, i_sample
        steps += 1
        if steps > control.max_steps:
            return PAUSED, t, h, i_out, i_sample
        if not accepted:
            stats[STAT_REJECTED] += 1
            h = h_next
            if h < SMALLEST_STEP:
                return STEP_FAILURE, t, h, i_out, i_sample
            continue
        stats[STAT_ACCEPTED] += 1
        # the step's last right-hand side was at ynew: its rod directions, loads and q'' are at hand
        x1, y1, vx1, vy1 = centre_of_mass(ynew, chain, cos_t, sin_t)
        r1 = math.hypot(x1, y1)
        progress = (i_out, i_sample, next_sample)
        if t + h_try > control.exit_after and r1 >= exit_radius and r0 < exit_radius and x1 * vx1 + y1 * vy1 > 0:
            t, i_out, i_sample = record_exit(t, y, h_try, r0, r1, chain, rhs, control, step, record, progress)
            return EXITED, t, h, i_out, i_sample
        impact = lowest_radius(ynew, chain, cos_t, sin_t) <= par[R_PLANET]
        t_new = t_end if landing else t + h_try
        i_out, i_sample, next_sample = record_step(t, y, h_try, t_new, chain, rhs, step, record, progress)
        y[:] = ynew
        k[0, :] = k[N_STAGES]
        r0 = r1
        t = t_new
        h = max(h_next, h) if landing else h_next
        if impact:
            i_out, i_sample = record_last(t, y, record, i_out, i_sample)
            return IMPACT, t, h, i_out, i_sample
    return RUNNING, t, h, i_out, i_sample


@njit(**KERNEL)
def record_step(t, y, h, t_new, chain, rhs, step, record, progress):
    """The outputs and samples that fall in the accepted step of size h from (t, y) to t_new (its end
    included), from the step's dense output, prepared only when one falls inside it. `record` is
    (outputs, samples, sampling), `progress` (i_out, i_sample, next_sample) before the step; returns it after."""
    _, ytmp, ynew, coefficients = step
    outputs, samples, sampling = record
    i_out, i_sample, next_sample = progress
    eps = 1e-12 * max(1.0, abs(t_new))
    if next_sample <= t_new + eps or (i_out < outputs.times.shape[0] and outputs.times[i_out] < t_new - eps):
        prepare_dense_output(y, h, chain, rhs, step)
        samples.stats[STAT_RHS] += DENSE_RHS
        i_sample, next_sample = sample_dense(t, y, h, t_new, True, step, sampling, samples, i_sample, next_sample)
    i_out = dense_outputs(t, y, h, coefficients, ynew, outputs, i_out, True)
    return i_out, i_sample, next_sample


@njit(**KERNEL)
def sample_dense(t, y, h, t_until, through, step, sampling, samples, i_sample, next_sample):
    """The samples from next_sample on before t_until (or through it, to rounding, if `through`), from
    the dense output of the step of size h from (t, y). Returns (samples written, next sample time)."""
    _, ytmp, _, coefficients = step
    eps = 1e-12 * max(1.0, abs(t_until))
    while next_sample <= t_until + eps if through else next_sample < t_until:
        theta = (next_sample - t) / h
        dense_output(y, coefficients, min(theta, 1.0) if through else theta, ytmp)
        sample_state(next_sample, ytmp, sampling, samples.rows[i_sample])
        i_sample += 1
        next_sample += samples.spacing
    return i_sample, next_sample


@njit(**KERNEL)
def record_last(t, y, record, i_out, i_sample):
    """The state y that ends the run at t as the last output and sample, unless one is there already.
    Returns (outputs written, samples written)."""
    outputs, samples, sampling = record
    if i_out == 0 or outputs.times[i_out - 1] < t:
        outputs.times[i_out] = t
        copy_into(outputs.states[i_out], y)
        i_out += 1
    if samples.rows[i_sample - 1, SAMPLE_TIME] < t:
        sample_state(t, y, sampling, samples.rows[i_sample])
        i_sample += 1
    return i_out, i_sample


@njit(**KERNEL)
def locate_exit(y, h, r0, r1, chain, rhs, control, step, stats):
    """The size of the step from y that ends where the centre of mass crosses `control.exit_radius`, its
    radius r0 at y and r1 at the end of the step of size h (either side of it): secant iteration on the
    step size (Illinois variant) to EXIT_RADIUS_TOLERANCE, every iterate a whole DOP853 step, so the exit
    state has the integrator's accuracy; that step's stages and end state are left in `step`."""
    n_rods = chain.n_rods
    cos_t = rhs[0][0:n_rods]
    sin_t = rhs[0][n_rods : 2 * n_rods]
    exit_radius = control.exit_radius
    ha, ga = 0.0, r0 - exit_radius
    hb, gb = h, r1 - exit_radius
    hs = h
    for _ in range(EXIT_ITERATIONS):
        hs = hb - gb * (hb - ha) / (gb - ga)
        dop853_step(y, hs, chain, rhs, step)
        stats[STAT_RHS] += N_STAGES
        xs, ys, _, _ = centre_of_mass(step[2], chain, cos_t, sin_t)
        gs = math.hypot(xs, ys) - exit_radius
        if abs(gs) < EXIT_RADIUS_TOLERANCE:
            break
        if gs * gb < 0:
            ha, ga = hb, gb
        else:
            ga *= 0.5
        hb, gb = hs, gs
    return hs


@njit(**KERNEL)
def record_exit(t, y, h, r0, r1, chain, rhs, control, step, record, progress):
    """End the run at the exit inside the accepted step of size h from (t, y) (`locate_exit`): the
    outputs and samples before it from the dense output of the step that reaches it, then the exit
    state, stored and sampled; y becomes it. `record` is (outputs, samples, sampling), `progress`
    (i_out, i_sample, next_sample); returns (exit time, outputs written, samples written)."""
    _, _, ynew, coefficients = step
    outputs, samples, sampling = record
    i_out, i_sample, next_sample = progress
    hs = locate_exit(y, h, r0, r1, chain, rhs, control, step, samples.stats)
    t_exit = t + hs
    if next_sample < t_exit or (i_out < outputs.times.shape[0] and outputs.times[i_out] < t_exit):
        prepare_dense_output(y, hs, chain, rhs, step)
        samples.stats[STAT_RHS] += DENSE_RHS
        i_out = dense_outputs(t, y, hs, coefficients, ynew, outputs, i_out, False)
        i_sample, _ = sample_dense(t, y, hs, t_exit, False, step, sampling, samples, i_sample, next_sample)
    copy_into(y, ynew)
    outputs.times[i_out] = t_exit
    copy_into(outputs.states[i_out], y)
    sample_state(t_exit, y, sampling, samples.rows[i_sample])
    return t_exit, i_out + 1, i_sample + 1


@njit(**KERNEL)
def dense_outputs(t, y, h, coefficients, y_end, outputs, i_out, include_end):
    """Store the states at the output times from i_out on that fall in the step of size h from
    (t, y) with dense output `coefficients` and end state y_end: up to and including t + h if
    `include_end`, else only those before it. Returns the next output index."""
    out_times, out_states = outputs
    n_out = out_times.shape[0]
    t_new = t + h
    eps = 1e-12 * max(1.0, abs(t_new))
    while i_out < n_out:
        at = out_times[i_out]
        if at >= t_new - eps:
            if not include_end or at > t_new + eps:
                break
            copy_into(out_states[i_out], y_end)
        else:
            dense_output(y, coefficients, (at - t) / h, out_states[i_out])
        i_out += 1
    return i_out


@njit(**ALLOCATING)
def frame_scratch(chain, profile):
    """One frame of what `recover_frame` fills: (joints, ends, tension profile, hinge forces, q'')."""
    n_rods = chain.n_rods
    return (
        np.empty((n_rods + 1, 2)),
        np.empty((N_ENDS, 2)),
        np.empty(n_rods * profile.subdivisions + 1),
        np.empty((max(n_rods - 1, 0), 2)),
        np.empty(n_dof(n_rods, chain.spring_free)),
    )


@njit(**KERNEL)
def sample_state(t, y, sampling, row):
    """Fill one row of SAMPLE_* columns at state y (the forces by `recover_frame`); `sampling` is
    (chain, profile, a frame of scratch from `frame_scratch`, a right-hand side's from `rhs_scratch`)."""
    chain, profile, frame, rhs = sampling
    recover_frame(y, chain, profile, frame, rhs)
    fill_sample(t, y, chain, frame, row)


@njit(**KERNEL)
def fill_sample(t, y, chain, frame, row):
    """One row of SAMPLE_* columns from a recovered frame at state y."""
    par, n_rods, spring_free, _, _ = chain
    n = n_dof(n_rods, spring_free)
    ends = frame[1]
    profile = frame[2]
    row[SAMPLE_TIME] = t
    lowest = highest = profile[0]
    for tension in profile:
        lowest = min(lowest, tension)
        highest = max(highest, tension)
    row[SAMPLE_TENSION_MAX] = highest
    row[SAMPLE_TENSION_MIN] = lowest
    c_last, s_last = math.cos(y[2 + n_rods - 1]), math.sin(y[2 + n_rods - 1])
    c_first, s_first = math.cos(y[2]), math.sin(y[2])
    fo = ends[END_FORCE_ON_ORBITER]
    fp = ends[END_FORCE_ON_PROBE]
    row[SAMPLE_NORMAL_AT_ORBITER] = -fo[0] * s_last + fo[1] * c_last
    row[SAMPLE_NORMAL_AT_PROBE] = -fp[0] * s_first + fp[1] * c_first
    r_probe = math.hypot(y[0], y[1])
    ox, oy = ends[END_ORBITER_POSITION]
    r_orbiter = math.hypot(ox, oy)
    ux, uy = airspeed(y[0], y[1], y[n], y[n + 1], par[ATMOSPHERE_RATE])
    row[SAMPLE_DYNAMIC_PRESSURE_AT_PROBE] = 0.5 * density(r_probe, par, air_of(par)) * (ux**2 + uy**2)
    row[SAMPLE_ALTITUDE_PROBE] = r_probe - par[R_PLANET]
    row[SAMPLE_CLEARANCE] = r_orbiter - r_probe
    cx, cy = ends[END_CM_POSITION]
    angle = math.atan2(oy - y[1], ox - y[0]) - math.atan2(cy, cx)
    row[SAMPLE_TETHER_ANGLE] = math.atan2(math.sin(angle), math.cos(angle))
    dp = ends[END_DRAG_ON_PROBE]
    do = ends[END_DRAG_ON_ORBITER]
    row[SAMPLE_ACCELERATION_PROBE] = math.hypot(fp[0] + dp[0], fp[1] + dp[1]) / par[M_PROBE]
    row[SAMPLE_ACCELERATION_ORBITER] = math.hypot(fo[0] + do[0], fo[1] + do[1]) / par[M_ORBITER]
    lo = hi = y[2]
    for i in range(1, n_rods):
        lo = min(lo, y[2 + i])
        hi = max(hi, y[2 + i])
    row[SAMPLE_ROD_ANGLE_SPREAD] = hi - lo


@njit(**KERNEL)
def recover_frame(y, chain, profile, frame, rhs):
    """Kinematics and internal forces at one instant, into `frame`: (joints, ends, tension_profile,
    hinge_force, q''), the arrays of `_bundles.Frames` for one frame.

    Fills joints (N+1, 2) [probe end of rod 1 .. orbiter end of rod N], ends (N_ENDS, 2) (rows
    named END_*: end-mass kinematics, the tether's force on each end mass, drag, centre of mass),
    the tension along the tether at N*subdivisions+1 stations, the internal force vector at every
    hinge (N-1, 2), and q''. `rhs` is a right-hand side's scratch (`rhs_scratch`), reused from frame to frame.
    """
    accelerations(y, chain, rhs, frame[4])
    internal_forces(y, chain, profile, rhs, frame)


@njit(**KERNEL)
def internal_forces(y, chain, profile, rhs, frame):
    """`recover_frame` once the right-hand side at y is known (`rhs`: every rod's cos and sin, the
    external force on every rod from the equations' own quadrature, the loads on the end masses;
    frame[4]: q''): the end masses (`probe_end`, `orbiter_end`), the joints, and along every rod the
    internal force (`rod_tension`)."""
    par, N, spring_free, _, _ = chain
    work, _, _, orbiter_load, probe_load = rhs
    joints, ends, tension_profile, _, qdd = frame
    cos_t = work[0:N]
    sin_t = work[N : 2 * N]
    n = n_dof(N, spring_free)
    L = par[L_ROD]
    nx, ny = probe_end(y, par, n, qdd, probe_load, ends)
    ax, ay = qdd[0], qdd[1]
    bx, by, bvx, bvy = y[0], y[1], y[n], y[n + 1]
    joints[0, 0] = bx
    joints[0, 1] = by
    c = 1.0
    s = 0.0
    thd = 0.0
    thdd = 0.0
    for i in range(N):
        thd = y[n + 2 + i]
        thdd = qdd[2 + i]
        c = cos_t[i]
        s = sin_t[i]
        # Point acceleration along the rod: a0 + sigma * (thdd n - thd^2 e).
        ux = -thdd * s - thd * thd * c
        uy = thdd * c - thd * thd * s
        if i == 0:
            tension_profile[0] = nx * c + ny * s
        nx, ny = rod_tension(i, (bx, by, bvx, bvy, c, s, thd, ax, ay, ux, uy), nx, ny, chain, profile, rhs, frame)
        ax += L * ux
        ay += L * uy
        bx, by, bvx, bvy = along_rod(bx, by, bvx, bvy, c, s, thd, L)
        joints[i + 1, 0] = bx
        joints[i + 1, 1] = by
    orbiter_end(y, chain, qdd, orbiter_load, (bx, by, bvx, bvy, ax, ay, c, s, thd, thdd), ends)
    ends[END_CM_POSITION, 0], ends[END_CM_POSITION, 1], ends[END_CM_VELOCITY, 0], ends[END_CM_VELOCITY, 1] = (
        centre_of_mass(y, chain, cos_t, sin_t)
    )


@njit(**KERNEL, inline="always")
def rod_tension(i, rod, nx, ny, chain, profile, rhs, frame):
    """The internal force along rod i from (nx, ny) at its probe end, piece by piece into the tension
    profile, and at a hinge into its force; returns the force at the rod's far end. `rod`: the probe
    end's position and velocity, the rod's cos, sin and rate, the probe end's acceleration and that
    acceleration's growth per metre along the rod. Every piece but the last is integrated by the
    profile's rule; the last takes the rest of the rod's load (`rhs`: the equations' own quadrature),
    so the hinge and end forces balance the equations of motion."""
    par, N, _, _, _ = chain
    sub_nodes, sub_weights, subdivisions = profile
    work, force, _, _, _ = rhs
    tension_profile, hinge_force = frame[2], frame[3]
    bx, by, bvx, bvy, c, s, thd, ax, ay, ux, uy = rod
    lam = par[LINEAR_DENSITY]
    seg = par[L_ROD] / subdivisions
    rest_x = force[i, 0]  # the external load on the rod not yet assigned to a piece
    rest_y = force[i, 1]
    for kseg in range(subdivisions):
        s0 = kseg * seg
        s1 = s0 + seg
        # inertia of the segment minus the external loads on it
        ix = lam * (seg * ax + 0.5 * (s1 * s1 - s0 * s0) * ux)
        iy = lam * (seg * ay + 0.5 * (s1 * s1 - s0 * s0) * uy)
        if kseg == subdivisions - 1:
            ix -= rest_x
            iy -= rest_y
        else:
            for kk in range(sub_nodes.shape[0]):
                sig = s0 + sub_nodes[kk] * seg
                w = sub_weights[kk] * seg
                px, py, pvx, pvy = bx + sig * c, by + sig * s, bvx - sig * thd * s, bvy + sig * thd * c
                fx, fy = point_load(px, py, pvx, pvy, lam, par[DRAG_PER_LENGTH], par)
                ix -= w * fx
                iy -= w * fy
                rest_x -= w * fx
                rest_y -= w * fy
        nx += ix
        ny += iy
        station = i * subdivisions + kseg + 1
        if kseg == subdivisions - 1 and i < N - 1:
            # hinge: project on the bisector of the two rods
            bxn = c + work[i + 1]
            byn = s + work[N + i + 1]
            norm = math.hypot(bxn, byn)
            tension_profile[station] = (nx * bxn + ny * byn) / norm
            hinge_force[i, 0] = nx
            hinge_force[i, 1] = ny
        else:
            tension_profile[station] = nx * c + ny * s
    return nx, ny


@njit(**KERNEL, inline="always")
def probe_end(y, par, n, qdd, probe_load, ends):
    """The tether's force on the probe (m a - external: returned too), its drag and velocity, into `ends`."""
    nx = par[M_PROBE] * qdd[0] - probe_load[0]
    ny = par[M_PROBE] * qdd[1] - probe_load[1]
    ends[END_FORCE_ON_PROBE, 0] = nx
    ends[END_FORCE_ON_PROBE, 1] = ny
    end_drag(y[0], y[1], y[n], y[n + 1], par[DRAG_PROBE], par, ends, END_DRAG_ON_PROBE)
    ends[END_PROBE_VELOCITY, 0] = y[n]
    ends[END_PROBE_VELOCITY, 1] = y[n + 1]
    return nx, ny


@njit(**KERNEL, inline="always")
def orbiter_end(y, chain, qdd, orbiter_load, tip, ends):
    """The orbiter's position and velocity, the tether's force on it and its drag, into `ends`, from
    `tip`: the position, velocity and acceleration (x, y each) of the end of rod N, then rod N's cos,
    sin, rate and angular acceleration."""
    par, _, spring_free, _, _ = chain
    bx, by, bvx, bvy, ax, ay, c, s, thd, thdd = tip
    n = qdd.shape[0]
    if spring_free:
        st = y[n - 1]
        sd = y[2 * n - 1]
        sdd = qdd[n - 1]
        ox, oy, ovx, ovy = along_spring(y, n, bx, by, bvx, bvy, c, s, thd)
        aox = ax + sdd * c + 2.0 * sd * thd * (-s) + st * (-thdd * s - thd * thd * c)
        aoy = ay + sdd * s + 2.0 * sd * thd * c + st * (thdd * c - thd * thd * s)
    else:
        ox, oy, ovx, ovy, aox, aoy = bx, by, bvx, bvy, ax, ay
    ends[END_ORBITER_POSITION, 0] = ox
    ends[END_ORBITER_POSITION, 1] = oy
    ends[END_ORBITER_VELOCITY, 0] = ovx
    ends[END_ORBITER_VELOCITY, 1] = ovy
    ends[END_FORCE_ON_ORBITER, 0] = par[M_ORBITER] * aox - orbiter_load[0]
    ends[END_FORCE_ON_ORBITER, 1] = par[M_ORBITER] * aoy - orbiter_load[1]
    end_drag(ox, oy, ovx, ovy, par[DRAG_ORBITER], par, ends, END_DRAG_ON_ORBITER)


@njit(**KERNEL, inline="always")
def end_drag(x, y, vx, vy, drag_factor, par, ends, row):
    """The drag on an end mass at (x, y) moving at (vx, vy) (on its velocity through the air), into ends[row]."""
    air_x, air_y = airspeed(x, y, vx, vy, par[ATMOSPHERE_RATE])
    speed = math.hypot(air_x, air_y)
    rho = density(math.hypot(x, y), par, air_of(par))
    ends[row, 0] = -drag_factor * rho * speed * air_x
    ends[row, 1] = -drag_factor * rho * speed * air_y


@njit(**ALLOCATING)
def recover_frames(states, chain, profile, frames):
    """`recover_frame` for every row of `states`, into the rows of `frames` (`_bundles.Frames`)."""
    joints, ends, tension_profile, hinge_force, qdd = frames
    rhs = rhs_scratch(chain.n_rods)
    for f in range(states.shape[0]):
        recover_frame(states[f], chain, profile, (joints[f], ends[f], tension_profile[f], hinge_force[f], qdd[f]), rhs)
