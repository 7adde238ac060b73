"""The O(N) chain solver of `_kernels.accelerations` against the dense Lagrange equations
M(q) q'' = Q - h of docs/model.md, built and solved here in numpy."""

from __future__ import annotations

import numpy as np
import pytest

from tetherviz import load_preset
from tetherviz.core import _kernels as core
from tetherviz.core.dynamics import build_system


def external_loads(system, y):
    n_rods = system.n_rods
    force, moment = np.empty((n_rods, 2)), np.empty((n_rods, 2))
    orbiter_load, probe_load = np.empty(2), np.empty(2)
    core.rod_loads(y, system.chain, force, moment, orbiter_load, probe_load)
    return force, moment, orbiter_load, probe_load


def dense_accelerations(system, y):
    """q'' from the full mass matrix and generalised forces (the formulas of docs/model.md)."""
    par, N, free, n = system.par, system.n_rods, system.spring_free, system.n_dof
    L, m_rod, m_orb = par[core.L_ROD], par[core.M_ROD], par[core.M_ORBITER]
    force, moment, orbiter_load, probe_load = external_loads(system, y)
    theta, rate = y[2 : 2 + N], y[n + 2 : n + 2 + N]
    stretch, stretch_rate = (y[n - 1], y[2 * n - 1]) if free else (0.0, 0.0)
    e = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    normal = np.stack([-np.sin(theta), np.cos(theta)], axis=1)
    lever = np.full(N, L)
    lever[-1] += stretch
    rods_beyond = N - 1 - np.arange(N)
    coriolis = 2.0 * m_orb * stretch_rate * rate[-1]

    M = np.zeros((n, n))
    Q = np.zeros(n)
    M[0, 0] = M[1, 1] = par[core.M_PROBE] + N * m_rod + m_orb
    b = m_rod * L * (rods_beyond + 0.5) + m_orb * lever
    M[0:2, 2 : 2 + N] = (b[:, None] * normal).T
    Q[0:2] = force.sum(axis=0) + orbiter_load + probe_load - coriolis * normal[-1] + (b * rate**2) @ e

    P = np.empty((N, N))  # P_jk = integral of lever_j lever_k dm
    for j in range(N):
        P[j, j] = m_rod * L * L * (rods_beyond[j] + 1.0 / 3.0) + m_orb * lever[j] ** 2
        for k in range(j + 1, N):
            P[j, k] = P[k, j] = m_rod * L * L * (rods_beyond[k] + 0.5) + m_orb * L * lever[k]
    difference = theta[None, :] - theta[:, None]  # theta_k - theta_j
    M[2 : 2 + N, 2 : 2 + N] = P * np.cos(difference)
    loads_beyond = np.cumsum(force[::-1], axis=0)[::-1] - force
    lever_load = L * loads_beyond + moment + lever[:, None] * orbiter_load
    Q[2 : 2 + N] = np.sum(normal * lever_load, axis=1) + (P * np.sin(difference)) @ rate**2
    Q[2 : 2 + N] -= coriolis * lever * np.cos(theta - theta[-1])
    if free:
        s = n - 1
        M[0:2, s] = M[s, 0:2] = m_orb * e[-1]
        M[s, s] = m_orb
        M[2 : 2 + N, s] = M[s, 2 : 2 + N] = m_orb * lever * np.sin(theta[-1] - theta)
        Q[s] = orbiter_load @ e[-1] - par[core.K_SPRING] * stretch - par[core.C_SPRING] * stretch_rate
        Q[s] += m_orb * np.sum(lever * rate**2 * np.cos(theta - theta[-1]))
    M[2:, 0:2] = M[0:2, 2:].T
    return np.linalg.solve(M, Q)


def kernel_accelerations(system, y):
    qdd = np.full(system.n_dof, np.nan)  # the kernel overwrites q'' whatever it held
    core.accelerations(y, system.chain, core.rhs_scratch(system.n_rods), qdd)
    return qdd


def random_state(system, rng):
    """A bent, moving chain low in the Mars atmosphere (drag on every rod), spring stretched."""
    N, n = system.n_rods, system.n_dof
    y = np.empty(2 * n)
    radius, phase = 3.45e6 + rng.uniform(0.0, 5e4), rng.uniform(0.0, 2 * np.pi)
    y[0:2] = radius * np.array([np.cos(phase), np.sin(phase)])
    y[n : n + 2] = 4.8e3 * np.array([-np.sin(phase), np.cos(phase)]) + rng.normal(0.0, 100.0, 2)
    y[2 : 2 + N] = phase + rng.uniform(-np.pi, np.pi) + rng.normal(0.0, 0.3, N)
    y[n + 2 : n + 2 + N] = rng.normal(-0.0174, 0.02, N)
    if system.spring_free:
        y[n - 1] = rng.normal(0.0, 2.0)
        y[2 * n - 1] = rng.normal(0.0, 0.5)
    return y


@pytest.mark.parametrize("spring_free", [False, True])
@pytest.mark.parametrize("rods", [1, 2, 3, 10, 50])
def test_chain_solver_matches_dense_mass_matrix(rods, spring_free):
    system = build_system(load_preset("mars-matched").replace(rods=rods), spring_free=spring_free)
    rng = np.random.default_rng(rods + 100 * spring_free)
    blocks = [slice(0, 2), slice(2, 2 + rods)] + ([slice(system.n_dof - 1, system.n_dof)] if spring_free else [])
    for _ in range(20):
        y = random_state(system, rng)
        fast, dense = kernel_accelerations(system, y), dense_accelerations(system, y)
        for block in blocks:  # translation, rotation and stretch have their own units
            assert np.abs(fast[block] - dense[block]).max() <= 1e-9 * np.abs(dense[block]).max()
