"""The tether system of a maneuver: mass properties, quadrature, initial state, right-hand side.

This is the only layer that talks to the compiled kernels (`_compiled`): it turns a `Maneuver`
into the flat parameter vector, chooses the Gauss-Legendre rule, builds the initial state
on the inbound hyperbola, advances it, recovers forces from it and measures it (energy,
angular momentum). The independent check of the fast path is `tetherviz.core.reference`, a
rigid model on solve_ivp.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from . import _bundles, _compiled, atmosphere
from . import _layout as layout
from .kepler import hyperbola_state
from .params import Maneuver

QUADRATURE_TOLERANCE = 1e-10
MAX_STEPS = 10_000_000  # accepted and rejected steps of one integrate call
PROFILE_STATIONS = 16  # tension is evaluated at >= this many stations along the tether
UNSAMPLED_SPACING_S = 1e30  # a sample spacing longer than any flight: only its ends are sampled


@functools.cache
def _gauss_legendre_01(points: int):
    x, w = np.polynomial.legendre.leggauss(points)
    return 0.5 * (x + 1.0), 0.5 * w


def gauss_legendre_01(points: int):
    """Gauss-Legendre nodes and weights on [0, 1] (fresh copies of a cached rule)."""
    nodes, weights = _gauss_legendre_01(points)
    return nodes.copy(), weights.copy()


class StepSamples:
    """What the integrator samples after each of its accepted steps (columns `SAMPLE_*` of the
    kernels), grown as needed, and its step and right-hand-side counters."""

    def __init__(self, capacity: int = 2048):
        self.rows = np.empty((capacity, layout.N_SAMPLE))
        self.count = 0
        self.stats = np.zeros(layout.N_STAT, dtype=np.int64)

    @property
    def table(self) -> np.ndarray:
        return self.rows[: self.count]

    def column(self, index: int) -> np.ndarray:
        return self.rows[: self.count, index]

    @property
    def steps(self) -> int:
        """Accepted and rejected steps so far."""
        return int(self.stats[layout.STAT_ACCEPTED] + self.stats[layout.STAT_REJECTED])

    def counters(self) -> dict[str, int]:
        return {
            "accepted": int(self.stats[layout.STAT_ACCEPTED]),
            "rejected": int(self.stats[layout.STAT_REJECTED]),
            "rhs": int(self.stats[layout.STAT_RHS]),
        }

    @property
    def has_room(self) -> bool:
        """Whether the integrator can take its next step without running out of rows."""
        return len(self.rows) - self.count >= layout.MAX_SAMPLES_PER_STEP

    def make_room(self):
        if not self.has_room:
            self.rows = np.concatenate([self.rows, np.empty_like(self.rows)])


def quadrature_points_for(rod_length: float, scale_height: float) -> int:
    """Fewest Gauss-Legendre points that integrate the density along one rod to 1e-10.

    Uses the classical error bound for exp(a t) on [-1, 1], a = half the rod length in scale
    heights (the density is the steepest factor of the drag integrand).
    """
    a = 0.5 * rod_length / scale_height
    for n in range(3, 33):
        bound = (
            (2 ** (2 * n + 1) * math.factorial(n) ** 4 / ((2 * n + 1) * math.factorial(2 * n) ** 3))
            * a ** (2 * n)
            * math.exp(a)
        )
        if bound < QUADRATURE_TOLERANCE:
            return n
    return 32


PROFILE_RULE = gauss_legendre_01(2)  # per piece of rod, for the tension profile (4 points: within 1e-9)


@dataclass
class TetherSystem:
    """A maneuver turned into numbers the kernels understand."""

    maneuver: Maneuver
    par: np.ndarray
    n_rods: int
    spring_free: int
    nodes: np.ndarray
    weights: np.ndarray
    spring_stiffness_N_m: float
    spring_damping_N_s_m: float
    probe_area_m2: float  # the probe's drag area as flown now: less after a jettison (`jettison`)

    @property
    def n_dof(self) -> int:
        return self.n_rods + 2 + self.spring_free

    @property
    def total_mass_kg(self) -> float:
        m = self.maneuver
        return m.orbiter_mass_kg + m.probe_mass_kg + m.tether_mass_kg

    @property
    def chain(self) -> _bundles.Chain:
        """What the kernels' right-hand side reads of this system."""
        return _bundles.Chain(self.par, self.n_rods, self.spring_free, self.nodes, self.weights)

    @property
    def profile_subdivisions(self) -> int:
        """Pieces of every rod at whose ends the tension profile is evaluated."""
        return max(1, math.ceil(PROFILE_STATIONS / self.n_rods))

    @property
    def sample_spacing_s(self) -> float:
        """Time between the samples peaks are read from: a sixtieth of the time the pass takes to
        sink one scale height below periapsis, sqrt(2 H r_p) / v_p (fine enough that the sharp
        tension peaks of a flexible tether read from them are smooth in the design to about 1e-5,
        which the optimiser's differences need); H is the local scale height at periapsis."""
        m = self.maneuver
        mu = self.par[layout.MU]
        speed = math.sqrt(m.effective_v_inf_m_s**2 + 2.0 * mu / m.periapsis_radius_m)
        scale_height = abs(float(atmosphere.local_scale_height_m(m.periapsis_radius_m, self.par)))
        return math.sqrt(2.0 * scale_height * m.periapsis_radius_m) / speed / 60.0

    @property
    def reduced_mass_kg(self) -> float:
        m = self.maneuver
        return m.orbiter_mass_kg * m.probe_mass_kg / (m.orbiter_mass_kg + m.probe_mass_kg)

    @property
    def spring_time_constant_s(self) -> float:
        """sqrt(m_red / K_s): the period scale of the attachment spring (0 when locked: no spring, no transient)."""
        if not self.spring_free:
            return 0.0
        return math.sqrt(self.reduced_mass_kg / self.spring_stiffness_N_m)

    def state_scale(self) -> np.ndarray:
        """Floor of the error scale of every state component (the integrator's absolute part).

        A rod's angle and rate floors grow with the number of rods: the same error in the angle of
        a rod N times shorter moves its joints N times less, so the joints are held to the same
        accuracy relative to the tether whatever N (1 rad and 0.01 rad/s for the whole tether).
        """
        n = self.n_dof
        length = self.maneuver.tether_length_m
        scale = np.empty(2 * n)
        scale[:n] = length
        scale[2 : 2 + self.n_rods] = 1.0 * self.n_rods
        scale[n : n + 2] = 1e3
        scale[n + 2 : n + 2 + self.n_rods] = 1e-2 * self.n_rods
        if self.spring_free:
            scale[n - 1] = 1e-2 * length
            scale[2 * n - 1] = 1e-4 * length
        return scale

    def advance(
        self,
        t: float,
        y: np.ndarray,
        h: float,
        t_stop: float,
        out_times: np.ndarray,
        out_states: np.ndarray,
        done: int,
        tolerance: float,
        samples: StepSamples,
        exit_radius_m: float = math.inf,
        exit_after_s: float = math.inf,
        max_steps: int = MAX_STEPS,
        sample_spacing_s: float | None = None,
    ) -> tuple[int, float, float, int]:
        """Integrate from (t, y) until t reaches t_stop (the steps do not land on it, except on the
        last output time), storing states at out_times[done:]; y is updated in place.

        Every accepted step is sampled into `samples`, every `sample_spacing_s` (default `self.sample_spacing_s`). Stops early when the centre of mass
        climbs back through `exit_radius_m` after `exit_after_s`, or at surface impact.
        Returns (status, t, next step size, outputs done).
        """
        sub_nodes, sub_weights = PROFILE_RULE
        chain, profile = self.chain, _bundles.Profile(sub_nodes, sub_weights, self.profile_subdivisions)
        control = _bundles.Control(
            float(tolerance), self.state_scale(), float(exit_radius_m), float(exit_after_s), max_steps
        )
        outputs = _bundles.Outputs(out_times, out_states)
        while True:
            samples.make_room()
            status, t, h, done, samples.count = _compiled.kernels().integrate(
                t,
                y,
                h,
                t_stop,
                chain,
                profile,
                control,
                outputs,
                done,
                _bundles.Samples(samples.rows, sample_spacing_s or self.sample_spacing_s, samples.stats),
                samples.count,
            )
            if status != layout.RUNNING or samples.has_room:
                return status, t, h, done

    def jettison(self, fraction: float) -> None:
        """Drop `fraction` of the probe's drag area, from now on: the kernels read it from `par` at their next call."""
        self.par[layout.DRAG_PROBE] *= 1.0 - fraction
        self.probe_area_m2 *= 1.0 - fraction

    def fly_to_end(
        self,
        t: float,
        y: np.ndarray,
        h: float,
        t_limit: float,
        tolerance: float,
        exit_radius_m: float,
        exit_after_s: float,
    ) -> tuple[int, np.ndarray]:
        """Fly a copy of (t, y) to the exit, an impact or `t_limit`, sampling only its ends (a predictor's flight,
        the cheapest this system can fly): (status, the state where it ended)."""
        y = np.array(y, dtype=float)
        times = np.array([t, t_limit])
        states = np.empty((2, len(y)))
        states[0] = y
        samples = StepSamples(capacity=2 * layout.MAX_SAMPLES_PER_STEP)
        status, _, _, _ = self.advance(
            t, y, h, t_limit, times, states, 1, tolerance, samples, exit_radius_m, exit_after_s,
            sample_spacing_s=UNSAMPLED_SPACING_S,
        )  # fmt: skip
        return status, y

    def recover(self, states: np.ndarray, subdivisions: int, sub_nodes: np.ndarray, sub_weights: np.ndarray) -> dict:
        """Kinematics and internal forces for every row of `states` (see `_kernels.recover_frame`), the
        tension profile at `subdivisions` pieces of every rod by the rule (sub_nodes, sub_weights):
        the arrays of `_bundles.Frames` by name."""
        frames = len(states)
        out = _bundles.Frames(
            joints=np.empty((frames, self.n_rods + 1, 2)),
            ends=np.empty((frames, layout.N_ENDS, 2)),
            tension_profile=np.empty((frames, self.n_rods * subdivisions + 1)),
            hinge_force=np.empty((frames, self.n_rods - 1, 2)),
            accelerations=np.empty((frames, self.n_dof)),
        )
        profile = _bundles.Profile(sub_nodes, sub_weights, subdivisions)
        _compiled.kernels().recover_frames(np.ascontiguousarray(states), self.chain, profile, out)
        return out._asdict()

    def lengthened(self, extra_m: float) -> TetherSystem:
        """The same system with every rod lengthened so the tether is `extra_m` longer, spring
        constants zero (for the spin tension of a tether held at a stretched length)."""
        par = self.par.copy()
        par[layout.L_ROD] = (self.maneuver.tether_length_m + extra_m) / self.n_rods
        return dataclasses.replace(self, par=par, spring_stiffness_N_m=0.0, spring_damping_N_s_m=0.0)

    def integrate(self, y0: np.ndarray, times: np.ndarray, tolerance: float) -> np.ndarray:
        """States at `times` (times[0] is the start), with no exit event: for physics checks."""
        y = np.array(y0, dtype=float)
        out_times = np.array(times, dtype=float)
        states = np.empty((len(out_times), len(y)))
        states[0] = y
        status, t, _, done = self.advance(
            float(out_times[0]), y, 1.0, float(out_times[-1]), out_times, states, 1, tolerance, StepSamples()
        )
        if status not in (layout.RUNNING, layout.EXITED) or done < len(out_times):
            raise RuntimeError(f"integration stopped at t = {t} s with status {status}")
        return states

    def centre_of_mass(self, y: np.ndarray):
        """Centre-of-mass position and velocity (plain numpy: no compiled kernel to load)."""
        m = self.maneuver
        half = 0.5 * self.par[layout.L_ROD]
        rods, orbiter, orbiter_v = self._chain(np.asarray(y, dtype=float))
        position = m.probe_mass_kg * rods[0][0] + m.orbiter_mass_kg * orbiter
        velocity = m.probe_mass_kg * rods[0][1] + m.orbiter_mass_kg * orbiter_v
        rod_mass = self.par[layout.M_ROD]
        for base, base_v, e, n_vec, thd in rods:
            position = position + rod_mass * (base + half * e)
            velocity = velocity + rod_mass * (base_v + half * thd * n_vec)
        total = m.probe_mass_kg + m.orbiter_mass_kg + self.n_rods * rod_mass
        return position / total, velocity / total

    def _chain(self, y: np.ndarray):
        """Every rod's start point, its velocity, direction, normal and rate; then the orbiter's
        position and velocity (plain numpy, for the conserved quantities)."""
        n = self.n_dof
        L = self.par[layout.L_ROD]
        base, base_v = np.array(y[0:2], float), np.array(y[n : n + 2], float)
        rods = []
        for i in range(self.n_rods):
            th, thd = y[2 + i], y[n + 2 + i]
            e, n_vec = np.array([math.cos(th), math.sin(th)]), np.array([-math.sin(th), math.cos(th)])
            rods.append((base, base_v, e, n_vec, thd))
            base, base_v = base + L * e, base_v + L * thd * n_vec
        if self.spring_free:
            stretch, rate = y[n - 1], y[2 * n - 1]
            base, base_v = base + stretch * e, base_v + rate * e + stretch * thd * n_vec
        return rods, base, base_v

    def energy(self, y: np.ndarray) -> float:
        """Kinetic plus potential (spring and gravity, with the quadrature of the forces)."""
        m = self.maneuver
        L = self.par[layout.L_ROD]
        lam = self.par[layout.LINEAR_DENSITY]
        mu = self.par[layout.MU]
        n = self.n_dof
        rods, orbiter, orbiter_v = self._chain(y)
        probe, probe_v = rods[0][0], rods[0][1]
        kinetic = 0.5 * (m.probe_mass_kg * probe_v @ probe_v + m.orbiter_mass_kg * orbiter_v @ orbiter_v)
        potential = -mu * (m.probe_mass_kg / np.hypot(*probe) + m.orbiter_mass_kg / np.hypot(*orbiter))
        sig, w = self.nodes * L, self.weights * L
        for base, base_v, e, n_vec, thd in rods:
            pts = base[None, :] + sig[:, None] * e[None, :]
            vel = base_v[None, :] + (sig * thd)[:, None] * n_vec[None, :]
            kinetic += 0.5 * lam * np.sum(w * np.sum(vel**2, axis=1))
            potential += -mu * lam * np.sum(w / np.hypot(pts[:, 0], pts[:, 1]))
        if self.spring_free:
            potential += 0.5 * self.spring_stiffness_N_m * y[n - 1] ** 2
        return float(kinetic + potential)

    def angular_momentum(self, y: np.ndarray) -> float:
        """z angular momentum about the planet centre (uniform rods integrated exactly)."""
        m = self.maneuver
        L = self.par[layout.L_ROD]
        lam = self.par[layout.LINEAR_DENSITY]
        rods, orbiter, orbiter_v = self._chain(y)
        total = m.probe_mass_kg * _cross(rods[0][0], rods[0][1]) + m.orbiter_mass_kg * _cross(orbiter, orbiter_v)
        for base, base_v, e, n_vec, thd in rods:
            # int_0^L (b + s e) x (v + s thd n) ds
            total += lam * (
                L * _cross(base, base_v) + 0.5 * L**2 * (_cross(e, base_v) + thd * _cross(base, n_vec)) + L**3 / 3 * thd
            )
        return float(total)


def _cross(a, b) -> float:
    return a[0] * b[1] - a[1] * b[0]


def build_system(m: Maneuver, spring_free: bool | None = None, quadrature_points: int | None = None) -> TetherSystem:
    body = m.body
    mat = m.material_data
    atm = m.atmosphere
    n_rods = m.rods
    free = (m.spring != "locked") if spring_free is None else spring_free
    rod_length = m.tether_length_m / n_rods
    area = m.tether_area_m2
    stiffness = mat.tensile_modulus_Pa * area / m.tether_length_m
    reduced = m.orbiter_mass_kg * m.probe_mass_kg / (m.orbiter_mass_kg + m.probe_mass_kg)
    damping = 2.0 * math.sqrt(stiffness * reduced) if m.damper else 0.0
    par = np.zeros(layout.N_PAR)
    par[layout.MU] = body.mu_m3_s2
    par[layout.RHO_REF] = atm.density_ref_kg_m3
    par[layout.R_REF] = atm.radius_ref_m
    par[layout.SCALE_HEIGHT] = atm.scale_height_m
    par[layout.M_ORBITER] = m.orbiter_mass_kg
    par[layout.M_PROBE] = m.probe_mass_kg
    par[layout.M_ROD] = m.tether_mass_kg / n_rods
    par[layout.L_ROD] = rod_length
    par[layout.LINEAR_DENSITY] = mat.density_kg_m3 * area
    par[layout.DRAG_ORBITER] = 0.5 * m.drag_coefficient * m.orbiter_area_m2
    par[layout.DRAG_PROBE] = 0.5 * m.drag_coefficient * m.probe_area_m2
    par[layout.DRAG_PER_LENGTH] = 0.5 * m.drag_coefficient * m.tether_diameter_m
    par[layout.K_SPRING] = stiffness
    par[layout.C_SPRING] = damping
    par[layout.R_PLANET] = body.radius_m
    par[layout.ATMOSPHERE_RATE] = m.atmosphere_rate_rad_s
    par = atmosphere.atmosphere_par(m, par)
    points = quadrature_points or quadrature_points_for(rod_length, atmosphere.steepest_scale_height_m(par))
    nodes, weights = gauss_legendre_01(points)
    return TetherSystem(m, par, n_rods, int(free), nodes, weights, stiffness, damping, m.probe_area_m2)


def initial_state(system: TetherSystem, stretch: float = 0.0) -> np.ndarray:
    """Straight, aligned rods spinning together, the centre of mass on the inbound hyperbola."""
    m = system.maneuver
    mu = system.par[layout.MU]
    r_cm, v_cm = hyperbola_state(mu, m.periapsis_radius_m, m.effective_v_inf_m_s, -m.start_before_periapsis_s)
    radius = np.hypot(*r_cm)
    phi = math.atan2(r_cm[1], r_cm[0])
    phi_rate = (r_cm[0] * v_cm[1] - r_cm[1] * v_cm[0]) / radius**2
    theta = phi + math.radians(m.alpha0_deg)
    theta_rate = phi_rate - m.spin_rate_rad_s  # retrograde spin relative to the local vertical
    e = np.array([math.cos(theta), math.sin(theta)])
    n_vec = np.array([-math.sin(theta), math.cos(theta)])
    length = m.tether_length_m
    # distance of the centre of mass from the probe along the straight tether
    d_cm = (m.tether_mass_kg * 0.5 * length + m.orbiter_mass_kg * (length + stretch)) / system.total_mass_kg
    n = system.n_dof
    y = np.zeros(2 * n)
    y[0:2] = r_cm - d_cm * e
    y[n : n + 2] = v_cm - d_cm * theta_rate * n_vec
    y[2 : 2 + system.n_rods] = theta
    y[n + 2 : n + 2 + system.n_rods] = theta_rate
    if system.spring_free:
        y[n - 1] = stretch
    return y
