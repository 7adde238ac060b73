"""Trim and size a tether for a new case.

Starts from the Jupiter matched preset with a 10 % longer tether, finds every alpha0 that
reaches the target eccentricity (trim), then sizes the diameter so that the peak tension
equals the breaking load, and trims again with the new diameter.
"""

from tetherviz import load_preset
from tetherviz.design.sizing import size_tether
from tetherviz.design.trim import trim_alpha0

maneuver = load_preset("jupiter-matched")
maneuver = maneuver.replace(tether_length_m=1.1 * maneuver.tether_length_m)
for _ in range(2):
    trimmed = trim_alpha0(maneuver)
    for root in trimmed.roots:
        print(
            f"  root alpha0 = {root.alpha0_deg:8.3f} deg -> alpha_min {root.result.summary.alpha_min_deg:6.2f} deg, "
            f"{root.result.summary.outcome}"
        )
    sized = size_tether(trimmed.maneuver)
    maneuver = sized.maneuver
    print(
        f"alpha0 {trimmed.alpha0_deg:.3f} deg ({trimmed.rule}); diameter {sized.diameter_m * 1e3:.4f} mm "
        f"after {sized.iterations} iterations, tether mass {maneuver.tether_mass_kg:.2f} kg"
    )
