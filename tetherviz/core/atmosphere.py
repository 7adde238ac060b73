"""The density a flight meets (docs/model.md: Atmosphere profiles): the body's exponential, or a table.

A table gives density (and optionally temperature) against altitude. Its ln rho is interpolated by a
natural cubic spline in radius (C2, so that the integrator's step control meets no kink), and beyond its
first and last rows continued by the straight line of the spline's end slope: the exponential of the end's
local scale height, which joins the spline with its value, slope and (zero) curvature. An exponential
written as a table is flown exactly, since a straight line is its own natural spline.

The kernels read the density from the parameter vector: `TABLE_NODES` = 0 is the exponential of `RHO_REF`,
`R_REF` and `SCALE_HEIGHT` (the paper's, its arithmetic unchanged); otherwise the table follows the fixed
part of the vector (`spline_par`): its node radii, then one piece per interval (below the first node, between
nodes, above the last), the radius it starts at and ln rho's cubic in the distance from it, read by the
kernels' `tabulated_density`. `density` here is the same definition on arrays.

For Monte Carlo, `density_perturbation` adds to ln rho a smooth random profile of altitude, stationary and
Gaussian in the limit of many modes, with standard deviation `density_perturbation` and correlation
exp(-(d / l)^2) at a distance d (e^-1 at one correlation length l): a sum of PERTURBATION_MODES random
Fourier modes drawn from `density_perturbation_seed` (random Fourier features of that covariance).
"""

from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from . import _layout as layout
from .errors import ParameterError, shown
from .files import atomic_write

FIELD = "atmosphere_table"
SHIPPED_DIR = Path(str(resources.files("tetherviz.data").joinpath("atmospheres")))
TABLE_SUFFIX = ".csv"
MIN_ROWS = 3  # a spline through fewer says nothing an exponential does not
MAX_TABLE_BYTES = 5_000_000
PERTURBATION_MODES = 64
# Nodes of a perturbed profile per correlation length: the spline follows its modes to about 1e-6 of the amplitude
PERTURBATION_NODES_PER_LENGTH = 8
# Where an exponential is tabulated (`exponential_span`): from this many scale heights below its reference
# radius (or the surface) to this many above, beyond which the density is below e^-40 of the reference
PERTURBED_BELOW_SCALE_HEIGHTS, PERTURBED_ABOVE_SCALE_HEIGHTS = 10.0, 40.0
FORM = (
    "a CSV file (or a shipped name) of rows `altitude_m, density_kg_m3[, temperature_K]`, altitudes increasing, "
    f"densities and temperatures > 0, at least {MIN_ROWS} rows, `#` comments"
)


@dataclass(frozen=True)
class AtmosphereTable:
    """A tabulated atmosphere as read from its file."""

    path: Path
    altitude_m: np.ndarray
    density_kg_m3: np.ndarray
    temperature_K: np.ndarray | None
    notes: str  # its comment lines: the source and licence
    sha256: str  # of the file's bytes (`sha256sum FILE`): which table it is, wherever it is read


# Tables restored whole from recordings, by the name their maneuver gives them: found before any file of that name
_RESTORED: dict[str, AtmosphereTable] = {}


def shipped_tables() -> list[str]:
    return sorted(p.stem for p in SHIPPED_DIR.glob(f"*{TABLE_SUFFIX}"))


def table_path(name: str) -> Path:
    """A shipped table's name, or a path to a user's file."""
    if name in shipped_tables():
        return SHIPPED_DIR / f"{name}{TABLE_SUFFIX}"
    return Path(name)


def read_table(name: str) -> AtmosphereTable:
    """The table a preset names, checked: every refusal is one line naming the field and the form allowed. A table
    restored from a recording (`restore_table`) under this name comes first."""
    restored = _RESTORED.get(name)
    return restored if restored is not None else _table_file(name)


def _table_file(name: str) -> AtmosphereTable:
    path = table_path(name)
    try:
        stat = path.stat()
    except (OSError, ValueError):
        raise _refused(
            f"no such file or shipped table {shown(name)} (shipped: {', '.join(shipped_tables())})"
        ) from None
    return _read_table(path.resolve(), stat.st_mtime_ns, stat.st_size)


def restore_table(name: str, altitude_m, density_kg_m3, temperature_K, notes: str, sha256: str) -> AtmosphereTable:
    """A table recorded whole, checked as a file's, which `read_table(name)` gives from now on in this process, before
    any file of that name: a replay flies the table it was recorded on, wherever it replays. Where the file of that
    name is this very table (the same SHA-256), the file is read as before."""
    columns = [altitude_m, density_kg_m3] + ([] if temperature_K is None else [temperature_K])
    try:
        rows = np.column_stack([np.asarray(column, dtype=float) for column in columns])
    except (TypeError, ValueError) as exc:
        raise _refused(f"the recorded table {shown(name)} is not columns of numbers of one length ({exc})") from None
    table = _checked_table(table_path(name), rows, notes, sha256)
    try:
        on_file = _table_file(name).sha256 == sha256
    except ParameterError:
        on_file = False
    if on_file:
        _RESTORED.pop(name, None)
    else:
        _RESTORED[name] = table
    return table


def _refused(message: str) -> ParameterError:
    return ParameterError(FIELD, f"{message}; allowed: {FORM}", allowed=FORM)


@lru_cache(maxsize=16)
def _read_table(path: Path, mtime_ns: int, size: int) -> AtmosphereTable:
    """The rows of a table file (cached by its path, time and size: every maneuver built validates its table)."""
    if size > MAX_TABLE_BYTES:
        raise _refused(f"{path} is larger than {MAX_TABLE_BYTES:,} bytes")
    try:
        content = path.read_bytes()
        lines = content.decode("utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise _refused(f"{path} cannot be read as text ({exc})") from None
    notes = "\n".join(line.lstrip("# ").rstrip() for line in lines if line.startswith("#"))
    rows: list[list[float]] = []
    for number, line in enumerate(lines, 1):
        text = line.split("#", 1)[0].strip()
        if not text or text.lower().startswith("altitude"):  # blank, comment or header
            continue
        try:
            row = [float(cell) for cell in text.split(",")]
        except ValueError:
            raise _refused(f"{path} line {number}: {shown(text)} is not numbers") from None
        if len(row) not in (2, 3) or (rows and len(row) != len(rows[0])) or not all(map(math.isfinite, row)):
            raise _refused(f"{path} line {number}: {shown(text)} is not 2 or 3 finite numbers like the other rows")
        rows.append(row)
    return _checked_table(path, np.array(rows, dtype=float), notes, hashlib.sha256(content).hexdigest())


def _checked_table(path: Path, table: np.ndarray, notes: str, sha256: str) -> AtmosphereTable:
    """The table of these rows (altitude, density[, temperature]), every refusal one line."""
    if len(table) < MIN_ROWS:
        raise _refused(f"{path} has {len(table)} rows")
    if table.ndim != 2 or table.shape[1] not in (2, 3) or not np.all(np.isfinite(table)):
        raise _refused(f"{path}: its rows are not 2 or 3 finite numbers each")
    if np.any(np.diff(table[:, 0]) <= 0):
        raise _refused(f"{path}: altitudes do not increase at row {int(np.argmin(np.diff(table[:, 0]) > 0)) + 2}")
    if np.any(table[:, 1] <= 0):
        raise _refused(f"{path}: density {table[np.argmax(table[:, 1] <= 0), 1]:g} kg/m^3 is not positive")
    if table.shape[1] == 3 and np.any(table[:, 2] <= 0):
        raise _refused(f"{path}: temperature {table[np.argmax(table[:, 2] <= 0), 2]:g} K is not positive")
    temperature = table[:, 2] if table.shape[1] == 3 else None
    return AtmosphereTable(path, table[:, 0], table[:, 1], temperature, notes, sha256)


def write_table(path: str | os.PathLike, altitude_m, density_kg_m3, notes: str, temperature_K=None) -> None:
    """A table file of the format `read_table` reads, its notes as comment lines (densities to 12 digits), with
    the temperature column when given."""
    header = "".join(f"# {line}\n" for line in notes.splitlines())
    columns = [[f"{z:.6f}" for z in altitude_m], [f"{rho:.12e}" for rho in density_kg_m3]]
    if temperature_K is not None:
        columns.append([f"{t:.6f}" for t in temperature_K])
    names = ("altitude_m", "density_kg_m3", "temperature_K")[: len(columns)]
    rows = "".join(",".join(row) + "\n" for row in zip(*columns, strict=True))
    atomic_write(path, f"{header}{','.join(names)}\n{rows}")


def spline_par(radius_m: np.ndarray, log_density: np.ndarray) -> np.ndarray:
    """The tail of the parameter vector for ln rho through these nodes: the node radii, then (base radius,
    c0, c1, c2, c3) for every piece (below the first node, each interval, above the last), ln rho = sum c_k dr^k."""
    from scipy.interpolate import CubicSpline  # only a tabulated flight pays for scipy's import

    spline = CubicSpline(radius_m, log_density, bc_type="natural")
    pieces = np.zeros((len(radius_m) + 1, layout.TABLE_PIECE))
    pieces[1:-1, 0] = radius_m[:-1]
    pieces[1:-1, 1:] = spline.c[::-1].T  # scipy's coefficients, highest power first
    pieces[[0, -1], 0] = radius_m[[0, -1]]
    pieces[[0, -1], 1] = log_density[[0, -1]]
    pieces[[0, -1], 2] = spline(radius_m[[0, -1]], 1)  # straight on with the end slope (the curvature there is 0)
    return np.concatenate([radius_m, pieces.ravel()])


def _pieces(radius_m, par: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The piece of the table every radius lies on (its rows: base radius, c0 .. c3), and the distance from its base."""
    nodes = int(par[layout.TABLE_NODES])
    start = layout.N_PAR + nodes
    pieces = par[start : start + (nodes + 1) * layout.TABLE_PIECE].reshape(nodes + 1, layout.TABLE_PIECE)
    piece = pieces[np.searchsorted(par[layout.N_PAR : start], radius_m, side="right")]
    return piece, radius_m - piece[..., 0]


def density(radius_m, par: np.ndarray):
    """The density at every radius, by the kernels' definition (`_kernels.density`) on arrays."""
    radius = np.asarray(radius_m, dtype=float)
    if par[layout.TABLE_NODES] == 0:
        return par[layout.RHO_REF] * np.exp(-(radius - par[layout.R_REF]) / par[layout.SCALE_HEIGHT])
    c, dr = _pieces(radius, par)
    return np.exp(c[..., 1] + dr * (c[..., 2] + dr * (c[..., 3] + dr * c[..., 4])))


def local_scale_height_m(radius_m, par: np.ndarray):
    """-1 / (d ln rho / dr) at every radius: the exponential's H, or the table's local one (negative where the
    density grows with height)."""
    radius = np.asarray(radius_m, dtype=float)
    if par[layout.TABLE_NODES] == 0:
        return np.full(radius.shape, par[layout.SCALE_HEIGHT])
    c, dr = _pieces(radius, par)
    return -1.0 / (c[..., 2] + dr * (2.0 * c[..., 3] + 3.0 * dr * c[..., 4]))


def steepest_scale_height_m(par: np.ndarray) -> float:
    """The smallest |local scale height| at the table's nodes (the exponential's H): what the quadrature resolves."""
    nodes = int(par[layout.TABLE_NODES])
    if nodes == 0:
        return float(par[layout.SCALE_HEIGHT])
    return float(np.min(np.abs(local_scale_height_m(par[layout.N_PAR : layout.N_PAR + nodes], par))))


def perturbation(altitude_m, amplitude: float, length_m: float, seed: int) -> np.ndarray:
    """The random profile added to ln rho at these altitudes (see the module's docstring)."""
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    frequency = rng.standard_normal(PERTURBATION_MODES) * math.sqrt(2.0) / length_m  # E cos(w d) = exp(-(d/l)^2)
    phase = rng.uniform(0.0, 2.0 * math.pi, PERTURBATION_MODES)
    modes = np.cos(np.multiply.outer(np.asarray(altitude_m, dtype=float), frequency) + phase)
    return amplitude * math.sqrt(2.0 / PERTURBATION_MODES) * modes.sum(axis=-1)


def table_nodes(maneuver) -> tuple[np.ndarray, np.ndarray] | None:
    """(radii, ln rho) of the maneuver's tabulated atmosphere with its density and scale-height factors,
    or None for the exponential."""
    if not maneuver.atmosphere_table:
        return None
    table = read_table(maneuver.atmosphere_table)
    return _node_radii(maneuver, table), np.log(maneuver.density_factor * table.density_kg_m3)


def _node_radii(maneuver, table: AtmosphereTable) -> np.ndarray:
    """The radii of the table's rows, its heights stretched by the scale-height factor about the reference radius
    (as the factor stretches the exponential's H)."""
    body = maneuver.body
    r_ref = body.atmosphere.radius_ref_m
    return r_ref + maneuver.scale_height_factor * (body.radius_m + table.altitude_m - r_ref)


def isothermal_temperature_K(body, scale_height_m: float) -> float:
    """T = g(r_ref) H / R: the temperature of the isothermal atmosphere in hydrostatic balance whose density falls
    off with the scale height H (g = mu / r_ref^2 at the exponential's reference radius, R the gas's)."""
    return body.mu_m3_s2 / body.atmosphere.radius_ref_m**2 * scale_height_m / body.gas_constant_J_kg_K


def free_stream_temperature_K(maneuver, radius_m) -> np.ndarray:
    """The gas's temperature at every radius, times the scale-height factor (in hydrostatic balance H goes as T).

    A table's temperature column: ln T by a natural cubic spline at its rows' radii, as ln rho, and constant
    beyond its first and last rows (isothermal, as the density's exponential continuation there). Otherwise (the
    exponential, or a table without the column) the exponential's `isothermal_temperature_K`.
    """
    radius = np.asarray(radius_m, dtype=float)
    table = read_table(maneuver.atmosphere_table) if maneuver.atmosphere_table else None
    if table is None or table.temperature_K is None:
        temperature = isothermal_temperature_K(maneuver.body, maneuver.body.atmosphere.scale_height_m)
        return np.full(radius.shape, maneuver.scale_height_factor * temperature)
    from scipy.interpolate import CubicSpline  # only a tabulated flight pays for scipy's import

    nodes = _node_radii(maneuver, table)
    spline = CubicSpline(nodes, np.log(table.temperature_K), bc_type="natural")
    return maneuver.scale_height_factor * np.exp(spline(np.clip(radius, nodes[0], nodes[-1])))


def atmosphere_par(maneuver, base: np.ndarray) -> np.ndarray:
    """The parameter vector `base` (its fixed part filled) with the maneuver's atmosphere: unchanged for the
    exponential, else with TABLE_NODES set and the table (perturbed, when asked) after it."""
    nodes = table_nodes(maneuver)
    if nodes is None and maneuver.density_perturbation == 0.0:
        return base
    if nodes is not None:
        base = _with_nodes(base, *nodes)
    if maneuver.density_perturbation == 0.0:
        return base
    radius = _perturbation_grid(maneuver, nodes)
    log_density = np.log(density(radius, base)) + perturbation(
        radius - maneuver.body.radius_m,
        maneuver.density_perturbation,
        maneuver.density_perturbation_length_m,
        maneuver.density_perturbation_seed,
    )
    return _with_nodes(base, radius, log_density)


def _with_nodes(base: np.ndarray, radius: np.ndarray, log_density: np.ndarray) -> np.ndarray:
    """`base`'s fixed part with the table of ln rho through these nodes."""
    par = np.concatenate([base[: layout.N_PAR], spline_par(radius, log_density)])
    par[layout.TABLE_NODES] = len(radius)
    return par


def _perturbation_grid(maneuver, nodes) -> np.ndarray:
    """Radii at which a perturbed profile is tabulated: over the table, or the exponential's span that matters
    (`exponential_span`), PERTURBATION_NODES_PER_LENGTH to a correlation length."""
    if nodes is not None:
        lo, hi = nodes[0][0], nodes[0][-1]
    else:
        lo, hi = exponential_span(maneuver.atmosphere, maneuver.body.radius_m)
    count = math.ceil((hi - lo) / maneuver.density_perturbation_length_m * PERTURBATION_NODES_PER_LENGTH) + 1
    return np.linspace(lo, hi, max(count, MIN_ROWS))


def exponential_span(atm, surface_radius_m: float) -> tuple[float, float]:
    """The radii between which an exponential is tabulated: from the surface, or 10 H below its reference radius,
    to 40 H above it (the density there below e^-40 of the reference)."""
    lo = max(surface_radius_m, atm.radius_ref_m - PERTURBED_BELOW_SCALE_HEIGHTS * atm.scale_height_m)
    return lo, atm.radius_ref_m + PERTURBED_ABOVE_SCALE_HEIGHTS * atm.scale_height_m


def exponential_rows(body, spacing_scale_heights: float = 0.25) -> tuple[np.ndarray, np.ndarray]:
    """(altitudes, densities) of the body's exponential every `spacing_scale_heights` scale heights over its
    `exponential_span`."""
    atm = body.atmosphere
    lo, hi = exponential_span(atm, body.radius_m)
    step = spacing_scale_heights * atm.scale_height_m
    radius = lo + step * np.arange(math.floor((hi - lo) / step + 1e-9) + 1)
    return radius - body.radius_m, np.array([atm.density(r) for r in radius])
