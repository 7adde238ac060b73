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

import numpy as np
from numba import njit

# Layout of the parameter vector `par`.
MU, RHO_REF, R_REF, SCALE_HEIGHT, M_ORBITER, M_PROBE, M_ROD, L_ROD, LINEAR_DENSITY = range(9)
DRAG_ORBITER, DRAG_PROBE, DRAG_PER_LENGTH, K_SPRING, C_SPRING, R_PLANET = range(9, 15)
N_PAR = 15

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

# Dormand-Prince 5(4) tableau (the stage times are implicit: the equations are autonomous).
_A = np.array(
    [
        [0, 0, 0, 0, 0, 0],
        [1 / 5, 0, 0, 0, 0, 0],
        [3 / 40, 9 / 40, 0, 0, 0, 0],
        [44 / 45, -56 / 15, 32 / 9, 0, 0, 0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0, 0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0],
        [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
    ]
)
_B = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0])
_E = _B - np.array([5179 / 57600, 0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40])

# Status codes of an integration chunk.
RUNNING, EXITED, IMPACT, TIME_LIMIT, STEP_FAILURE = 0, 1, 2, 3, 4


@njit(cache=True)
def point_load(x, y, vx, vy, mass, drag_factor, par):
    """Gravity plus drag on a point (or, per unit length, on a rod element)."""
    r2 = x * x + y * y
    r = math.sqrt(r2)
    g = -par[MU] * mass / (r2 * r)
    rho = par[RHO_REF] * math.exp(-(r - par[R_REF]) / par[SCALE_HEIGHT])
    speed = math.sqrt(vx * vx + vy * vy)
    d = -drag_factor * rho * speed
    return g * x + d * vx, g * y + d * vy


@njit(cache=True)
def n_dof(n_rods, spring_free):
    return n_rods + 2 + spring_free


@njit(cache=True, inline="always")
def along_rod(bx, by, bvx, bvy, c, s, thd, length):
    """Position and velocity of the point `length` along a rod from (bx, by), (bvx, bvy)."""
    return bx + length * c, by + length * s, bvx - length * thd * s, bvy + length * thd * c


@njit(cache=True, inline="always")
def along_spring(y, n, bx, by, bvx, bvy, c, s, thd):
    """Orbiter position and velocity from the end of rod N: stretch s along rod N."""
    st = y[n - 1]
    sd = y[2 * n - 1]
    px, py, pvx, pvy = along_rod(bx, by, bvx, bvy, c, s, thd, st)
    return px, py, pvx + sd * c, pvy + sd * s


@njit(cache=True)
def rod_loads(y, par, n_rods, spring_free, nodes, weights, force, moment, orbiter_load, probe_load):
    """Total external force on every rod and its first moment about the rod's probe end,
    and the external loads on both end masses."""
    n = n_dof(n_rods, spring_free)
    L = par[L_ROD]
    lam = par[LINEAR_DENSITY]
    cdl = par[DRAG_PER_LENGTH]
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
        fxs = fys = mxs = mys = 0.0
        for k in range(nodes.shape[0]):
            sig = nodes[k] * L
            w = weights[k] * L
            fx, fy = point_load(bx + sig * c, by + sig * s, bvx - sig * thd * s, bvy + sig * thd * c, lam, cdl, par)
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


@njit(cache=True)
def cholesky_solve(M, b, n):
    """Solve M x = b in place (M symmetric positive definite); b becomes x."""
    for j in range(n):
        d = M[j, j]
        for k in range(j):
            d -= M[j, k] * M[j, k]
        d = math.sqrt(d)
        M[j, j] = d
        for i in range(j + 1, n):
            v = M[i, j]
            for k in range(j):
                v -= M[i, k] * M[j, k]
            M[i, j] = v / d
    for i in range(n):
        v = b[i]
        for k in range(i):
            v -= M[i, k] * b[k]
        b[i] = v / M[i, i]
    for i in range(n - 1, -1, -1):
        v = b[i]
        for k in range(i + 1, n):
            v -= M[k, i] * b[k]
        b[i] = v / M[i, i]


@njit(cache=True)
def accelerations(y, par, n_rods, spring_free, nodes, weights, work, qdd, force, moment, orbiter_load, probe_load):
    """Generalised accelerations q'' (into `qdd`) at state y; also leaves the external loads."""
    n = n_dof(n_rods, spring_free)
    N = n_rods
    L = par[L_ROD]
    mo = par[M_ORBITER]
    mr = par[M_ROD]
    M = work
    rod_loads(y, par, N, spring_free, nodes, weights, force, moment, orbiter_load, probe_load)
    stretch = y[n - 1] if spring_free else 0.0
    stretch_rate = y[2 * n - 1] if spring_free else 0.0
    cos_t = np.empty(N)
    sin_t = np.empty(N)
    rate2 = np.empty(N)
    lever = np.empty(N)  # orbiter's lever arm for each rod angle
    for j in range(N):
        cos_t[j] = math.cos(y[2 + j])
        sin_t[j] = math.sin(y[2 + j])
        rate2[j] = y[n + 2 + j] ** 2
        lever[j] = L
    lever[N - 1] = L + stretch
    thd_last = y[n + 2 + N - 1]
    m_total = par[M_PROBE] + N * mr + mo

    for i in range(n):
        for j in range(n):
            M[i, j] = 0.0
    M[0, 0] = m_total
    M[1, 1] = m_total

    # Generalised forces Q minus velocity-product terms h; start with the translation rows.
    fx = orbiter_load[0] + probe_load[0]
    fy = orbiter_load[1] + probe_load[1]
    for i in range(N):
        fx += force[i, 0]
        fy += force[i, 1]
    rhs0 = fx - 2.0 * mo * stretch_rate * thd_last * (-sin_t[N - 1])
    rhs1 = fy - 2.0 * mo * stretch_rate * thd_last * cos_t[N - 1]

    beyond_x = orbiter_load[0]
    beyond_y = orbiter_load[1]
    for j in range(N - 1, -1, -1):
        rods_beyond = N - 1 - j
        b = mr * L * (rods_beyond + 0.5) + mo * lever[j]
        M[0, 2 + j] = -b * sin_t[j]
        M[1, 2 + j] = b * cos_t[j]
        rhs0 += b * rate2[j] * cos_t[j]
        rhs1 += b * rate2[j] * sin_t[j]
        # Q_theta_j = n_j . [L * (loads beyond rod j) + first moment of rod j + extra lever on orbiter]
        qx = L * (beyond_x - orbiter_load[0]) + moment[j, 0] + lever[j] * orbiter_load[0]
        qy = L * (beyond_y - orbiter_load[1]) + moment[j, 1] + lever[j] * orbiter_load[1]
        q = -sin_t[j] * qx + cos_t[j] * qy
        beyond_x += force[j, 0]
        beyond_y += force[j, 1]
        for k in range(j, N):
            if k == j:
                p = mr * L * L * (N - 1 - k + 1.0 / 3.0) + mo * lever[k] * lever[k]
            else:
                p = mr * L * L * (N - 1 - k + 0.5) + mo * L * lever[k]
            cjk = cos_t[j] * cos_t[k] + sin_t[j] * sin_t[k]
            M[2 + j, 2 + k] = p * cjk
            M[2 + k, 2 + j] = p * cjk
            # n_j . e_k = sin(theta_k - theta_j), n_k . e_j = -that
            skj = sin_t[k] * cos_t[j] - cos_t[k] * sin_t[j]
            q += p * rate2[k] * skj
            if k != j:
                qdd[2 + k] -= p * rate2[j] * skj
        qdd[2 + j] += q
    # qdd[2 + j] was used as an accumulator; add the Coriolis term of the spring.
    for j in range(N):
        cjn = cos_t[j] * cos_t[N - 1] + sin_t[j] * sin_t[N - 1]
        qdd[2 + j] -= 2.0 * mo * lever[j] * stretch_rate * thd_last * cjn
    qdd[0] = rhs0
    qdd[1] = rhs1
    if spring_free:
        s_idx = n - 1
        M[0, s_idx] = mo * cos_t[N - 1]
        M[1, s_idx] = mo * sin_t[N - 1]
        M[s_idx, 0] = M[0, s_idx]
        M[s_idx, 1] = M[1, s_idx]
        M[s_idx, s_idx] = mo
        q = orbiter_load[0] * cos_t[N - 1] + orbiter_load[1] * sin_t[N - 1]
        q -= par[K_SPRING] * stretch + par[C_SPRING] * stretch_rate
        for j in range(N):
            snj = sin_t[N - 1] * cos_t[j] - cos_t[N - 1] * sin_t[j]
            cjn = cos_t[j] * cos_t[N - 1] + sin_t[j] * sin_t[N - 1]
            M[2 + j, s_idx] = mo * lever[j] * snj
            M[s_idx, 2 + j] = M[2 + j, s_idx]
            q += mo * lever[j] * rate2[j] * cjn
        qdd[s_idx] = q
    for j in range(2, n):
        M[j, 0] = M[0, j]
        M[j, 1] = M[1, j]
    cholesky_solve(M, qdd, n)


@njit(cache=True)
def derivative(y, par, n_rods, spring_free, nodes, weights, work, force, moment, orbiter_load, probe_load, dydt):
    n = n_dof(n_rods, spring_free)
    qdd = dydt[n:]
    for i in range(n):
        dydt[i] = y[n + i]
        qdd[i] = 0.0
    accelerations(y, par, n_rods, spring_free, nodes, weights, work, qdd, force, moment, orbiter_load, probe_load)


@njit(cache=True)
def centre_of_mass(y, par, n_rods, spring_free):
    """Centre-of-mass position and velocity of the whole system."""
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
        th = y[2 + i]
        thd = y[n + 2 + i]
        c = math.cos(th)
        s = math.sin(th)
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


@njit(cache=True)
def lowest_radius(y, par, n_rods, spring_free):
    """Smallest distance from the planet centre of the probe, every joint and the orbiter."""
    n = n_dof(n_rods, spring_free)
    L = par[L_ROD]
    bx, by = y[0], y[1]
    low = math.hypot(bx, by)
    c = 1.0
    s = 0.0
    for i in range(n_rods):
        c = math.cos(y[2 + i])
        s = math.sin(y[2 + i])
        bx += L * c
        by += L * s
        low = min(low, math.hypot(bx, by))
    if spring_free:
        low = min(low, math.hypot(bx + y[n - 1] * c, by + y[n - 1] * s))
    return low


@njit(cache=True)
def _dp_step(y, h, k, ytmp, par, n_rods, spring_free, nodes, weights, work, force, moment, ol, pl, ynew, err):
    """One Dormand-Prince step from y (k[0] holds f(y)); fills ynew, err and k[6] = f(ynew)."""
    m = y.shape[0]
    for stage in range(1, 7):
        for i in range(m):
            acc = y[i]
            for j in range(stage):
                acc += h * _A[stage, j] * k[j, i]
            ytmp[i] = acc
        derivative(ytmp, par, n_rods, spring_free, nodes, weights, work, force, moment, ol, pl, k[stage])
    for i in range(m):
        ynew[i] = ytmp[i]  # stage 7 is evaluated at the 5th-order solution (FSAL)
        e = 0.0
        for j in range(7):
            e += _E[j] * k[j, i]
        err[i] = h * e


@njit(cache=True)
def integrate(
    t,
    y,
    h,
    t_stop,
    out_times,
    out_states,
    n_out_done,
    par,
    n_rods,
    spring_free,
    nodes,
    weights,
    tol,
    scale,
    exit_radius,
    t_min_exit,
    max_steps,
):
    """Adaptive Dormand-Prince 5(4) from (t, y) up to t_stop, landing exactly on every output time.

    Stops early when the centre of mass climbs back through `exit_radius` (located to 1e-6 s
    and stored as the last output), on surface impact, or on step-size collapse. Returns
    (status, t, h, number of outputs written); y is updated in place.
    """
    m = y.shape[0]
    n = n_dof(n_rods, spring_free)
    work = np.empty((n, n))
    force = np.empty((n_rods, 2))
    moment = np.empty((n_rods, 2))
    ol = np.empty(2)
    pl = np.empty(2)
    k = np.empty((7, m))
    ytmp = np.empty(m)
    ynew = np.empty(m)
    err = np.empty(m)
    ysave = np.empty(m)
    derivative(y, par, n_rods, spring_free, nodes, weights, work, force, moment, ol, pl, k[0])
    n_out = out_times.shape[0]
    i_out = n_out_done
    steps = 0
    while i_out < n_out and t < t_stop:
        target = min(out_times[i_out], t_stop)
        h_try = min(h, target - t)
        landing = h_try >= target - t - 1e-12 * max(1.0, abs(t))
        if landing:
            h_try = target - t
        _dp_step(y, h_try, k, ytmp, par, n_rods, spring_free, nodes, weights, work, force, moment, ol, pl, ynew, err)
        norm = 0.0
        for i in range(m):
            sc = tol * max(abs(y[i]), abs(ynew[i]), scale[i])
            norm += (err[i] / sc) ** 2
        norm = math.sqrt(norm / m)
        steps += 1
        if steps > max_steps or math.isnan(norm):
            return STEP_FAILURE, t, h, i_out
        if norm > 1.0:
            h = h_try * max(0.2, 0.9 * norm**-0.2)
            if h < 1e-9:
                return STEP_FAILURE, t, h, i_out
            continue
        # Accepted step.
        x0, y0, _, _ = centre_of_mass(y, par, n_rods, spring_free)
        x1, y1, vx1, vy1 = centre_of_mass(ynew, par, n_rods, spring_free)
        r0 = math.hypot(x0, y0)
        r1 = math.hypot(x1, y1)
        if t + h_try > t_min_exit and r1 >= exit_radius and r0 < exit_radius and x1 * vx1 + y1 * vy1 > 0:
            # Locate the exit by secant iteration on the step size (Illinois variant).
            ysave[:] = y
            ha, ga = 0.0, r0 - exit_radius
            hb, gb = h_try, r1 - exit_radius
            hs = h_try
            for _ in range(60):
                hs = hb - gb * (hb - ha) / (gb - ga)
                _dp_step(
                    ysave, hs, k, ytmp, par, n_rods, spring_free, nodes, weights, work, force, moment, ol, pl, ynew, err
                )
                xs, ys, _, _ = centre_of_mass(ynew, par, n_rods, spring_free)
                gs = math.hypot(xs, ys) - exit_radius
                if abs(gs) < 1e-6:
                    break
                if gs * gb < 0:
                    ha, ga = hb, gb
                else:
                    ga *= 0.5
                hb, gb = hs, gs
            y[:] = ynew
            t += hs
            out_times[i_out] = t
            out_states[i_out, :] = y
            return EXITED, t, h, i_out + 1
        y[:] = ynew
        k[0, :] = k[6]
        t = target if landing else t + h_try
        h_next = h_try * min(5.0, max(0.2, 0.9 * max(norm, 1e-10) ** -0.2))
        h = max(h_next, h) if landing else h_next
        stored = landing and t >= out_times[i_out] - 1e-12 * max(1.0, abs(t))
        if stored:
            out_states[i_out, :] = y
            i_out += 1
        if lowest_radius(y, par, n_rods, spring_free) <= par[R_PLANET]:
            if not stored:
                out_times[i_out] = t
                out_states[i_out, :] = y
                i_out += 1
            return IMPACT, t, h, i_out
    return RUNNING, t, h, i_out


@njit(cache=True)
def recover_frame(
    y,
    par,
    n_rods,
    spring_free,
    nodes,
    weights,
    sub_nodes,
    sub_weights,
    subdivisions,
    joints,
    ends,
    tension_profile,
    hinge_force,
    qdd_out,
):
    """Kinematics and internal forces at one instant.

    Fills joints (N+1, 2) [probe end of rod 1 .. orbiter end of rod N], ends (N_ENDS, 2) (rows
    named END_*: end-mass kinematics, the tether's force on each end mass, drag, centre of mass),
    the tension along the tether at N*subdivisions+1 stations, the internal force vector at every
    hinge (N-1, 2), and q''.
    """
    n = n_dof(n_rods, spring_free)
    N = n_rods
    L = par[L_ROD]
    lam = par[LINEAR_DENSITY]
    work = np.empty((n, n))
    force = np.empty((N, 2))
    moment = np.empty((N, 2))
    ol = np.empty(2)
    pl = np.empty(2)
    for i in range(n):
        qdd_out[i] = 0.0
    accelerations(y, par, N, spring_free, nodes, weights, work, qdd_out, force, moment, ol, pl)

    # Probe: force of the tether = m a - external.
    ax, ay = qdd_out[0], qdd_out[1]
    nx = par[M_PROBE] * ax - pl[0]
    ny = par[M_PROBE] * ay - pl[1]
    ends[END_FORCE_ON_PROBE, 0] = nx
    ends[END_FORCE_ON_PROBE, 1] = ny
    bx, by, bvx, bvy = y[0], y[1], y[n], y[n + 1]
    speed = math.hypot(bvx, bvy)
    rho = par[RHO_REF] * math.exp(-(math.hypot(bx, by) - par[R_REF]) / par[SCALE_HEIGHT])
    ends[END_DRAG_ON_PROBE, 0] = -par[DRAG_PROBE] * rho * speed * bvx
    ends[END_DRAG_ON_PROBE, 1] = -par[DRAG_PROBE] * rho * speed * bvy
    ends[END_PROBE_VELOCITY, 0] = bvx
    ends[END_PROBE_VELOCITY, 1] = bvy
    joints[0, 0] = bx
    joints[0, 1] = by
    station = 0
    c = 1.0
    s = 0.0
    thd = 0.0
    thdd = 0.0
    seg = L / subdivisions
    for i in range(N):
        th = y[2 + i]
        thd = y[n + 2 + i]
        thdd = qdd_out[2 + i]
        c = math.cos(th)
        s = math.sin(th)
        # Point acceleration along the rod: a0 + sigma * (thdd n - thd^2 e).
        ux = -thdd * s - thd * thd * c
        uy = thdd * c - thd * thd * s
        if i == 0:
            tension_profile[0] = nx * c + ny * s
        for kseg in range(subdivisions):
            s0 = kseg * seg
            s1 = s0 + seg
            # inertia of the segment minus the external loads on it
            ix = lam * (seg * ax + 0.5 * (s1 * s1 - s0 * s0) * ux)
            iy = lam * (seg * ay + 0.5 * (s1 * s1 - s0 * s0) * uy)
            for kk in range(sub_nodes.shape[0]):
                sig = s0 + sub_nodes[kk] * seg
                w = sub_weights[kk] * seg
                fx, fy = point_load(
                    bx + sig * c, by + sig * s, bvx - sig * thd * s, bvy + sig * thd * c, lam, par[DRAG_PER_LENGTH], par
                )
                ix -= w * fx
                iy -= w * fy
            nx += ix
            ny += iy
            station += 1
            if kseg == subdivisions - 1 and i < N - 1:
                # hinge: project on the bisector of the two rods
                c2 = math.cos(y[3 + i])
                s2 = math.sin(y[3 + i])
                bxn = c + c2
                byn = s + s2
                norm = math.hypot(bxn, byn)
                tension_profile[station] = (nx * bxn + ny * byn) / norm
                hinge_force[i, 0] = nx
                hinge_force[i, 1] = ny
            else:
                tension_profile[station] = nx * c + ny * s
        ax += L * ux
        ay += L * uy
        bx, by, bvx, bvy = along_rod(bx, by, bvx, bvy, c, s, thd, L)
        joints[i + 1, 0] = bx
        joints[i + 1, 1] = by
    # Orbiter kinematics.
    if spring_free:
        st = y[n - 1]
        sd = y[2 * n - 1]
        sdd = qdd_out[n - 1]
        ox, oy, ovx, ovy = along_spring(y, n, bx, by, bvx, bvy, c, s, thd)
        aox = ax + sdd * c + 2.0 * sd * thd * (-s) + st * (-thdd * s - thd * thd * c)
        aoy = ay + sdd * s + 2.0 * sd * thd * c + st * (thdd * c - thd * thd * s)
    else:
        ox, oy, ovx, ovy, aox, aoy = bx, by, bvx, bvy, ax, ay
    ends[END_ORBITER_POSITION, 0] = ox
    ends[END_ORBITER_POSITION, 1] = oy
    ends[END_ORBITER_VELOCITY, 0] = ovx
    ends[END_ORBITER_VELOCITY, 1] = ovy
    ends[END_FORCE_ON_ORBITER, 0] = par[M_ORBITER] * aox - ol[0]
    ends[END_FORCE_ON_ORBITER, 1] = par[M_ORBITER] * aoy - ol[1]
    speed = math.hypot(ovx, ovy)
    rho = par[RHO_REF] * math.exp(-(math.hypot(ox, oy) - par[R_REF]) / par[SCALE_HEIGHT])
    ends[END_DRAG_ON_ORBITER, 0] = -par[DRAG_ORBITER] * rho * speed * ovx
    ends[END_DRAG_ON_ORBITER, 1] = -par[DRAG_ORBITER] * rho * speed * ovy
    ends[END_CM_POSITION, 0], ends[END_CM_POSITION, 1], ends[END_CM_VELOCITY, 0], ends[END_CM_VELOCITY, 1] = (
        centre_of_mass(y, par, N, spring_free)
    )


@njit(cache=True)
def recover_frames(
    states,
    par,
    n_rods,
    spring_free,
    nodes,
    weights,
    sub_nodes,
    sub_weights,
    subdivisions,
    joints,
    ends,
    tension_profile,
    hinge_force,
    qdd,
):
    """`recover_frame` for every row of `states`."""
    for f in range(states.shape[0]):
        recover_frame(
            states[f],
            par,
            n_rods,
            spring_free,
            nodes,
            weights,
            sub_nodes,
            sub_weights,
            subdivisions,
            joints[f],
            ends[f],
            tension_profile[f],
            hinge_force[f],
            qdd[f],
        )
