"""The published study, stored once: *Optimal Mass Flexible Tethers for Aerobraking Maneuvers*.

Its four cases, the rigid-model optima it tabulates (graphite, m_o = m_p = 1000 kg,
e_t = 0.9999) and its findings for the flexible tether, in words. The presets under
`presets/` (written by `tools/make_published_presets.py`), the tests and `tetherviz reproduce`
read them from here. Plain data: nothing here flies a maneuver.
"""

from __future__ import annotations

from dataclasses import dataclass

TITLE = "Optimal Mass Flexible Tethers for Aerobraking Maneuvers"

CASES = ("mars-matched", "mars-unmatched", "jupiter-matched", "jupiter-unmatched")

CASE_LABELS = {
    "mars-matched": "Mars, matched probe",
    "mars-unmatched": "Mars, unmatched probe",
    "jupiter-matched": "Jupiter, matched probe",
    "jupiter-unmatched": "Jupiter, unmatched probe",
}


@dataclass(frozen=True)
class PublishedRigid:
    """One published rigid-model optimum, in the units the study tabulates.

    "Matched": the probe area is so large that probe and tether have equal ballistic
    coefficients. The arrival speed is the Hohmann v_inf from Earth (circular coplanar orbits).
    """

    planet: str
    probe_area_m2: float
    clearance_target_km: float  # Delta_h_t
    v_inf_km_s: float
    length_km: float
    diameter_mm: float
    mass_kg: float
    spin_rad_s: float
    periapsis_km: float
    alpha_min_deg: float
    delta_v_km_s: float
    propellant_kg: float

    @property
    def tether_length_m(self) -> float:
        return self.length_km * 1e3

    @property
    def tether_diameter_m(self) -> float:
        return self.diameter_mm / 1e3

    @property
    def periapsis_radius_m(self) -> float:
        return self.periapsis_km * 1e3

    @property
    def clearance_target_m(self) -> float:
        return self.clearance_target_km * 1e3

    @property
    def v_inf_m_s(self) -> float:
        return self.v_inf_km_s * 1e3

    def maneuver_fields(self) -> dict:
        """The row as `Maneuver` fields (SI units); alpha0 is not published and is found by trim."""
        return dict(
            planet=self.planet,
            v_inf_m_s=self.v_inf_m_s,
            probe_area_m2=self.probe_area_m2,
            tether_length_m=self.tether_length_m,
            tether_diameter_m=self.tether_diameter_m,
            spin_rate_rad_s=self.spin_rad_s,
            periapsis_radius_m=self.periapsis_radius_m,
            clearance_target_m=self.clearance_target_m,
        )


def _row(planet, area, clearance, length, diameter, mass, spin, periapsis, alpha_min, dv, propellant):
    v_inf = {"Mars": 2.649, "Jupiter": 5.643}[planet]
    return PublishedRigid(
        planet, area, clearance, v_inf, length, diameter, mass, spin, periapsis, alpha_min, dv, propellant
    )


PUBLISHED_RIGID = {  # case: body, probe area (m^2), Delta_h_t (km), l (km), d (mm), m_t (kg), Omega (rad/s),
    # R_p (km), alpha_min (deg), dV (km/s), m_prop (kg)
    "mars-matched": _row("Mars", 560.0, 12.4, 19.0, 1.52, 62.2, 1.74e-2, 3484, 49.2, 0.67, 256),
    "mars-unmatched": _row("Mars", 100.0, 12.4, 18.6, 1.49, 58.4, 1.66e-2, 3471, 48.3, 0.67, 256),
    "jupiter-matched": _row("Jupiter", 2400.0, 36.1, 36.4, 0.605, 18.9, 8.06e-3, 71877, -0.23, 0.27, 96),
    "jupiter-unmatched": _row("Jupiter", 500.0, 36.1, 38.3, 0.587, 18.7, 7.47e-3, 71848, 3.30, 0.27, 96),  # m_t ≈18.7
}

PUBLISHED_FORCE_RISE_PCT = 100.0  # Jupiter unmatched, flexible flight of the rigid optimum: F_max up by more than this

PUBLISHED_SPIN_MATCHING = "spin tension about equal before and after the pass"  # of the rigid optima

PUBLISHED_FLEXIBLE_FLIGHT = {  # the published rigid optimum flown with the flexible tether, 3 rods
    "mars-matched": "tension rises slightly; e_f shifts slightly; rod angles indistinguishable (no bending)",
    "mars-unmatched": "tension rises slightly; e_f shifts slightly; visible bending during the pass, gone afterwards",
    "jupiter-matched": "larger tension; large normal forces at the orbiter, much smaller at the probe; "
    "small bending with small oscillations left after the pass",
    "jupiter-unmatched": f"large bending; tether forces up by more than {PUBLISHED_FORCE_RISE_PCT:g} %; "
    "target eccentricity missed",
}

PUBLISHED_FLEXIBLE_OPTIMUM = {  # the flexible minimum-mass optimisation, 3 rods
    "mars-matched": "close to the rigid optimum, small mass increase",
    "mars-unmatched": "close to the rigid optimum, mass increase larger than for the matched probe",
    "jupiter-matched": "higher spin, noticeably larger mass increase",
    "jupiter-unmatched": "turns into an inclined-like maneuver (peak tension at closest approach, alpha_min > 0), "
    "bending and orbiter normal forces much reduced",
}
