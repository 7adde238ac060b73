"""The odds of capture: a corridor and a Monte Carlo study for two tethers.

The published Mars optimum is a minimum-mass design: sized so that its peak tension equals the
breaking load, and trimmed so that it just reaches the target eccentricity. It sits at both edges
of its capture corridor at once: a little deeper and it breaks, a little higher and it escapes.
Under the illustrative dispersions of presets/dispersions/default.toml (density 30 %, delivery
300 m, spin 1 %, ...) it is captured only rarely.

A designer buys odds with mass: size the tether with a safety factor of 2, find its corridor,
aim at the middle of it, and fly the same Monte Carlo again. Both studies run on one embedded
Dask cluster (worker processes on 127.0.0.1), hence the `if __name__ == "__main__"` guard that
every script starting worker processes needs.
"""

from tetherviz import load_preset
from tetherviz.study import corridor, monte_carlo, open_engine

CASES = 300
SEED = 1


def odds(label, maneuver, engine):
    band = corridor(maneuver, engine=engine)
    centre = 0.5 * (band.lower_edge_m + band.upper_edge_m)
    print(
        f"{label}: tether {band.maneuver.tether_mass_kg:.1f} kg, corridor {band.width_m:,.0f} m wide "
        f"({band.lower_cause} below {band.lower_edge_m / 1e3:,.3f} km, {band.upper_cause} above "
        f"{band.upper_edge_m / 1e3:,.3f} km)"
    )
    return band, centre


if __name__ == "__main__":
    published = load_preset("mars-matched").replace(output_step_s=5.0, auto_size=True)
    with open_engine() as engine:
        band, _ = odds("published optimum, no margin", published, engine)
        as_published = monte_carlo(band.maneuver, CASES, SEED, engine=engine)

        margin, centre = odds("safety factor 2", published.replace(safety_factor=2.0), engine)
        aimed = margin.maneuver.replace(periapsis_radius_m=centre)
        with_margin = monte_carlo(aimed, CASES, SEED, engine=engine)

    print(f"aiming the safety-factor-2 design at the corridor centre, {centre / 1e3:,.3f} km; {CASES} cases each:")
    for label, result in (("published", as_published), ("factor 2, aimed", with_margin)):
        shares = ", ".join(
            f"{name} {100 * s.p:.0f} % [{100 * s.ci95[0]:.0f}-{100 * s.ci95[1]:.0f}]"
            for name, s in result.outcomes.items()
            if s.count
        )
        print(f"  {label:<16} {shares}")
