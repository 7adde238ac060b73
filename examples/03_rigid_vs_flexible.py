"""Rigid against flexible: what bending does to the forces.

Flies the published Jupiter unmatched rigid optimum with the rigid model and with 3 and 10
hinged rods (spring unstretched, as published), and compares peak tension, final
eccentricity, bending (spread of the rod angles) and the normal force at the orbiter.
"""

from tetherviz import load_preset, simulate

rigid = load_preset("jupiter-unmatched")
print(f"{'model':>10} {'F_max N':>9} {'e_f':>10} {'bending deg':>12} {'normal at orbiter N':>20}")
for rods in (1, 3, 10):
    m = rigid if rods == 1 else rigid.replace(rods=rods, spring="unstretched")
    s = simulate(m).summary
    label = "rigid" if rods == 1 else f"{rods} rods"
    print(
        f"{label:>10} {s.max_tension_N:9.0f} {s.e_final:10.6f} {s.max_rod_angle_spread_deg:12.2f} {s.max_normal_at_orbiter_N:20.1f}"
    )
