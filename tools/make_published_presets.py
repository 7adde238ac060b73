from tetherviz import Maneuver, save_preset
from tetherviz.design.trim import trim_alpha0
rows = {
 "mars-matched": ("Mars, matched probe (published rigid optimum)", "Published rigid-model optimum at Mars with a probe of 560 m^2, so large that probe and tether have equal ballistic coefficients. An inclined maneuver: the tether leans about 49 deg from the vertical at closest approach. alpha0 found by trim.",
   dict(planet="Mars", v_inf_m_s=2649.0, probe_area_m2=560.0, tether_length_m=19.0e3, tether_diameter_m=1.52e-3, spin_rate_rad_s=1.74e-2, periapsis_radius_m=3484e3, clearance_target_m=12.4e3)),
 "mars-unmatched": ("Mars, unmatched probe (published rigid optimum)", "Published rigid-model optimum at Mars with a 100 m^2 probe (unmatched ballistic coefficients). Inclined maneuver, alpha_min about 48 deg. alpha0 found by trim.",
   dict(planet="Mars", v_inf_m_s=2649.0, probe_area_m2=100.0, tether_length_m=18.6e3, tether_diameter_m=1.49e-3, spin_rate_rad_s=1.66e-2, periapsis_radius_m=3471e3, clearance_target_m=12.4e3)),
 "jupiter-matched": ("Jupiter, matched probe (published rigid optimum)", "Published rigid-model optimum at Jupiter with a 2400 m^2 probe (matched ballistic coefficients). A vertical-dumbbell maneuver: the tether hangs almost straight down at closest approach. alpha0 found by trim.",
   dict(planet="Jupiter", v_inf_m_s=5643.0, probe_area_m2=2400.0, tether_length_m=36.4e3, tether_diameter_m=0.605e-3, spin_rate_rad_s=8.06e-3, periapsis_radius_m=71877e3, clearance_target_m=36.1e3)),
 "jupiter-unmatched": ("Jupiter, unmatched probe (published rigid optimum)", "Published rigid-model optimum at Jupiter with a 500 m^2 probe. Vertical dumbbell, alpha_min about 3 deg. alpha0 found by trim.",
   dict(planet="Jupiter", v_inf_m_s=5643.0, probe_area_m2=500.0, tether_length_m=38.3e3, tether_diameter_m=0.587e-3, spin_rate_rad_s=7.47e-3, periapsis_radius_m=71848e3, clearance_target_m=36.1e3)),
}
for key, (name, desc, kw) in rows.items():
    m = Maneuver(name=name, description=desc, **kw)
    tr = trim_alpha0(m)
    save_preset(tr.maneuver.replace(alpha0_deg=round(tr.alpha0_deg, 6)), f"presets/{key}.toml")
    print(key, tr.alpha0_deg)
