"""Discrete-event drag modulation: the probe jettisons a fraction of its drag area once, when an on-board
predictor-corrector says that doing so now brings the final orbit to the target eccentricity e_t.

- The density estimate: the drag the probe measures (C_D A q at the flown atmosphere) against the drag the on-board
  model gives at the same state (the nominal atmosphere at the probe's altitude, the speed from navigation, which
  is exact here), as one density factor, the ratio of their sums over every sample since the drag was sensed (so
  the deepest, strongest readings weigh most). The probe's own drag area is known to it; the density is not.
- The predictor: the remaining flight, in the same model and kernels, from the state now to the exit, in the
  nominal atmosphere scaled by the estimate, with the probe's area already reduced: the final eccentricity if the
  probe jettisoned now. A later jettison means more drag, a lower e_f, so the first decision whose prediction is at
  or below e_t jettisons.
- The corrector: from the last two predictions' misses (predicted e_f - e_t), the secant gives the time the miss
  crosses zero; the next decision lands exactly CORRECTOR_REACH of the way there (or after `guidance_interval_s`,
  if sooner), and a crossing closer than MIN_DECISION_GAP_S is taken at once.

Decisions start when the probe first senses drag (SENSED_DRAG_M_S2) and end when it no longer does: a probe that
never senses drag (a pass above the atmosphere) never jettisons, and flies exactly as unguided.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import _layout as layout
from . import atmosphere
from .dynamics import StepSamples, TetherSystem
from .kepler import orbit_elements

SENSED_DRAG_M_S2 = 0.05  # the probe's accelerometer resolves drag decelerations above this (about 5 milli-g)
MIN_DECISION_GAP_S = 0.5  # a crossing the corrector puts closer than this is taken now
MISS_TOLERANCE = 1e-6  # a predicted e_f this close above e_t is on target
# The corrector lands this far toward the secant's crossing: the miss falls faster than the secant of predictions
# seconds apart says (the drag grows toward periapsis), so a landing short of it, then a closer secant, overshoots less
CORRECTOR_REACH = 0.7


@dataclasses.dataclass
class JettisonGuidance:
    """The on-board guidance of one flight: its density estimate, its decisions so far and the jettison."""

    system: TetherSystem
    tolerance: float
    t_limit: float
    exit_radius_m: float
    exit_after_s: float
    read: int = 0  # the flight's samples read so far
    measured_N: float = 0.0  # the sums of measured and modelled drag over the sensed samples
    modelled_N: float = 0.0
    sensed: bool = False
    done: bool = False  # out of the atmosphere again, or jettisoned: no more decisions
    next_decision_s: float = math.inf
    crossing_s: float = math.inf  # the corrector's estimate of when the miss crosses zero, to land on exactly
    last_miss: tuple[float, float] | None = None  # (time, miss) of the previous prediction
    predictions: int = 0
    jettison_time_s: float | None = None

    @property
    def density_factor(self) -> float | None:
        """The estimated flown / nominal density; None before any drag was sensed."""
        return self.measured_N / self.modelled_N if self.modelled_N > 0.0 else None

    def watch_until(self, t: float) -> float:
        """Where the flight's next integrator call may stop: the next decision, and at most one interval ahead (the
        call ends at its first step past it, so the steps stay those of the unguided flight)."""
        if self.done:
            return math.inf
        return min(self.next_decision_s, t + self.system.maneuver.guidance_interval_s)

    def land_at(self, t: float, h: float) -> float | None:
        """The corrector's crossing, when the next step of size h would pass it (within the run's time limit): the
        call must land on it."""
        landing = not self.done and self.crossing_s < min(t + h, self.t_limit)
        return self.crossing_s if landing else None

    def observe(self, t: float, y: np.ndarray, h: float, samples: StepSamples) -> bool:
        """After an integrator call ending at (t, y), next step h: read its samples, decide if it is time; True to
        jettison now."""
        if self.done:
            return False
        self._read(samples)
        if self.done or not self.sensed or t < self.next_decision_s - 1e-9 * max(1.0, t):
            return False
        miss = self.predicted_eccentricity(t, y, h) - self.system.maneuver.target_eccentricity
        if miss <= MISS_TOLERANCE:
            return True
        self._schedule(t, miss)
        return self.crossing_s - t < MIN_DECISION_GAP_S

    def _schedule(self, t: float, miss: float) -> None:
        """The corrector: the secant's zero of the miss, landed on when the flight gets there; a decision at the
        first step's end past it or an interval ahead, whichever comes first."""
        self.crossing_s = math.inf
        if self.last_miss is not None:
            t_before, miss_before = self.last_miss
            if miss_before > miss and t > t_before:
                self.crossing_s = t + CORRECTOR_REACH * miss * (t - t_before) / (miss_before - miss)
        self.last_miss = (t, miss)
        self.next_decision_s = min(self.crossing_s, t + self.system.maneuver.guidance_interval_s)

    def jettisoned(self, t: float) -> None:
        """Record the jettison at t (the flight drops the area); no decisions after it."""
        self.jettison_time_s, self.done = t, True

    def _read(self, samples: StepSamples) -> None:
        """Fold the samples since the last call into the estimate; sensing starts and ends with the drag."""
        rows = samples.table[self.read :]
        self.read = samples.count
        if len(rows) == 0:
            return
        m, par = self.system.maneuver, self.system.par
        measured = 2.0 * par[layout.DRAG_PROBE] * rows[:, layout.SAMPLE_DYNAMIC_PRESSURE_AT_PROBE]
        sensed = measured / m.probe_mass_kg >= SENSED_DRAG_M_S2
        if self.sensed and not sensed[-1]:
            self.done = True  # the drag is over: a jettison now would change nothing
        if not self.sensed and sensed.any():
            self.sensed = True
            self.next_decision_s = float(rows[np.argmax(sensed), layout.SAMPLE_TIME])
        radius = m.body.radius_m + rows[sensed, layout.SAMPLE_ALTITUDE_PROBE]
        # the model's drag at the measured state: the nominal density there, the navigated speed (measured q / rho);
        # the flown density is whatever the flight meets (dispersed exponential, table or perturbed profile)
        nominal_over_flown = atmosphere.density(radius, self._on_board_par(1.0)) / atmosphere.density(radius, par)
        self.measured_N += float(measured[sensed].sum())
        self.modelled_N += float((measured[sensed] * nominal_over_flown).sum())

    def predicted_eccentricity(self, t: float, y: np.ndarray, h: float) -> float:
        """The predictor: e_f of the rest of the flight from (t, y) if the probe jettisoned now, in the nominal
        atmosphere scaled by the estimate (0 for a predicted impact, inf when the predictor's integration fails)."""
        self.predictions += 1
        m = self.system.maneuver
        par = self._on_board_par(self.density_factor or 1.0)  # nominal until drag is sensed
        par[layout.DRAG_PROBE] *= 1.0 - m.jettison_area_fraction
        predictor = dataclasses.replace(self.system, par=par)
        status, end = predictor.fly_to_end(t, y, h, self.t_limit, self.tolerance, self.exit_radius_m, self.exit_after_s)
        if status == layout.IMPACT:
            return 0.0
        if status == layout.STEP_FAILURE:
            return math.inf
        position, velocity = predictor.centre_of_mass(end)
        return orbit_elements(par[layout.MU], position, velocity).eccentricity

    def _on_board_par(self, density_factor: float) -> np.ndarray:
        """The flight's parameters in the on-board model: the body's nominal exponential times `density_factor`,
        whatever atmosphere the flight meets (dispersed, tabulated or perturbed)."""
        nominal, par = self.system.maneuver.body.atmosphere, self.system.par.copy()
        par[layout.RHO_REF] = density_factor * nominal.density_ref_kg_m3
        par[layout.R_REF], par[layout.SCALE_HEIGHT] = nominal.radius_ref_m, nominal.scale_height_m
        par[layout.TABLE_NODES] = 0
        return par

    def summary_fields(self) -> dict:
        """The Summary's guidance fields."""
        fraction = self.system.maneuver.jettison_area_fraction
        area = self.system.maneuver.probe_area_m2
        return {
            "jettison_time_s": self.jettison_time_s,
            "probe_area_before_m2": area,
            "probe_area_after_m2": area * (1.0 - fraction) if self.jettison_time_s is not None else area,
            "estimated_density_factor": self.density_factor,
            "guidance_predictions": self.predictions,
        }
