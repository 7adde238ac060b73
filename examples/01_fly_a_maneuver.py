"""Fly one maneuver and read its result.

Loads the published Mars rigid optimum (matched probe), flies it from 250 s before
periapsis until the centre of mass leaves the atmosphere, and prints the derived quantities
and a few samples of the time history. Everything downstream (explorer, recordings, CSV)
reads this same `ManeuverResult`.
"""

import numpy as np

from tetherviz import load_preset, simulate

result = simulate(load_preset("mars-matched"))
s = result.summary
print(f"outcome {s.outcome}, e_f = {s.e_final:.7f}, alpha_min = {s.alpha_min_deg:.1f} deg")
print(f"F_max = {s.max_tension_N:.0f} N against a breaking load of {s.breaking_load_N:.0f} N")
print(f"tether {s.tether_mass_kg:.1f} kg instead of {s.propellant_mass_kg:.0f} kg of propellant")

h = result.history
i = int(np.argmin(h.altitude_probe_m))
print(
    f"at closest approach (t = {h.time_s[i]:.0f} s): probe at {h.altitude_probe_m[i] / 1e3:.1f} km, "
    f"orbiter at {h.altitude_orbiter_m[i] / 1e3:.1f} km, tension at the orbiter {h.tension_at_orbiter_N[i]:.0f} N"
)
