"""Write the shipped atmosphere tables: `python tools/make_atmosphere_tables.py`.

No openly licensed measured profile could be had from the package registries, so the shipped tables are
the calibrated exponentials of Mars and Jupiter (tetherviz/data/bodies.toml) written as tables: the
format's example, and the tests' check that a tabulated flight reproduces the exponential one.
"""

from tetherviz.core.atmosphere import SHIPPED_DIR, TABLE_SUFFIX, exponential_rows, write_table
from tetherviz.core.environment import get_body

NOTES = (
    "{planet}: tetherviz's calibrated exponential atmosphere (tetherviz/data/bodies.toml: H = {h:g} km,\n"
    "rho = {rho:g} kg/m^3 at {alt:g} km), tabulated every H / 4 by tools/make_atmosphere_tables.py.\n"
    "Not a measurement: generated, MIT licensed as tetherviz. Format (docs/model.md: Atmosphere profiles):\n"
    "altitude above the surface in m, density in kg/m^3, optionally temperature in K; altitudes increasing."
)


def main() -> None:
    for planet in ("Mars", "Jupiter"):
        body = get_body(planet)
        atm = body.atmosphere
        altitude, density = exponential_rows(body)
        notes = NOTES.format(
            planet=planet,
            h=atm.scale_height_m / 1e3,
            rho=atm.density_ref_kg_m3,
            alt=(atm.radius_ref_m - body.radius_m) / 1e3,
        )
        write_table(SHIPPED_DIR / f"{planet.lower()}-exponential{TABLE_SUFFIX}", altitude, density, notes)


if __name__ == "__main__":
    main()
