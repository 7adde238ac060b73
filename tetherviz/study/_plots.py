"""Figures of studies, written as PNG files (matplotlib's Agg canvas: no display, safe off the main thread)."""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter, ScalarFormatter

from ..core.errors import ParameterError
from ..core.files import atomic_write
from ..core.result import describe_model
from ..display import BREAKING_LOAD_COLOUR, OKABE_ITO, hex_colour
from ._table import ERROR, STUDY_OUTCOMES, StudyTable

# One colour (colour-blind safe) and one marker shape per outcome, for every figure of a study.
OUTCOME_COLORS = {
    "captured": hex_colour(OKABE_ITO["bluish green"]),
    "escape": hex_colour(OKABE_ITO["blue"]),
    "break": hex_colour(BREAKING_LOAD_COLOUR),
    "overheat": hex_colour(OKABE_ITO["yellow"]),
    "surface impact": hex_colour(OKABE_ITO["reddish purple"]),
    "compression": hex_colour(OKABE_ITO["orange"]),
    ERROR: hex_colour(OKABE_ITO["black"]),
}
OUTCOME_MARKERS = {
    "captured": "o",
    "escape": "^",
    "break": "X",
    "overheat": "*",
    "surface impact": "v",
    "compression": "s",
    ERROR: "P",
}
DPI = 110
LABELLED_CELLS = 144  # a sweep map this small gets its values written in the cells


def _save(fig: Figure, path: str | os.PathLike) -> Path:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI)
    return atomic_write(path, buffer.getvalue())


def _legend(ax, outcomes, **kwargs) -> None:
    present = [o for o in STUDY_OUTCOMES if o in set(outcomes)]
    handles = [
        Line2D([], [], ls="none", marker=OUTCOME_MARKERS[o], ms=7, color=OUTCOME_COLORS[o], label=o) for o in present
    ]
    ax.legend(handles=handles, **kwargs)


def _plain_axis(axis) -> None:
    formatter = ScalarFormatter(useOffset=False)
    formatter.set_scientific(False)
    axis.set_major_formatter(formatter)


def _km(x: float) -> str:
    return f"{x / 1e3:,.3f} km"


def _title(table: StudyTable) -> str:
    m = table.spec.base
    model = f"{describe_model(m.model, m.rods, m.spring)} model"
    margin = f", sized with safety factor {m.safety_factor:g}" if m.safety_factor != 1 else ""
    return f"{m.name} ({m.planet}, {model}{margin})"


def _corridor_panel(ax, corridor, xs, outcomes, ratio, e_final, window=None):
    """Outcome bands over the radius (each flown radius colours the interval to its neighbours' midpoints),
    e_f on the left axis and F_max / breaking load on the right."""
    inside = np.ones(len(xs), bool) if window is None else (xs >= window[0]) & (xs <= window[1])
    flown_through = ~np.isin(outcomes, ["surface impact", ERROR])  # a run stopped at the ground has no final orbit
    ratio, e_final = np.where(flown_through, ratio, np.nan), np.where(flown_through, e_final, np.nan)
    mids = np.concatenate([[xs[0]], 0.5 * (xs[1:] + xs[:-1]), [xs[-1]]])
    for i in np.flatnonzero(inside):
        ax.axvspan(mids[i] / 1e3, mids[i + 1] / 1e3, color=OUTCOME_COLORS[outcomes[i]], alpha=0.3, lw=0)
    ax.plot(xs[inside] / 1e3, e_final[inside], "k.-", ms=3, lw=1, label="final eccentricity")
    ax.axhline(1.0, color="k", lw=0.6, ls=":")
    ax.set_ylabel("final eccentricity e_f")
    right = ax.twinx()
    right.plot(xs[inside] / 1e3, ratio[inside], ".-", color="#9467bd", ms=3, lw=1.2)
    right.axhline(1.0, color="#9467bd", lw=0.8, ls="--")
    right.set_ylabel("F_max / breaking load", color="#9467bd")
    right.tick_params(axis="y", colors="#9467bd")
    ax.axvline(corridor.maneuver.periapsis_radius_m / 1e3, color="k", ls="--", lw=1)
    for edge in (corridor.lower_edge_m, corridor.upper_edge_m):
        if edge is not None:
            ax.axvline(edge / 1e3, color=OUTCOME_COLORS["captured"], lw=1.5)
    if window is not None:
        ax.set_xlim(window[0] / 1e3, window[1] / 1e3)
    _plain_axis(ax.xaxis)
    ax.set_xlabel("periapsis radius (km)")


def plot_corridor(corridor, path: str | os.PathLike) -> Path:
    """The whole scan, and a close-up of the corridor: outcome bands, e_f and F_max / breaking load."""
    table = corridor.table
    order = np.argsort(table.column("periapsis_radius_m"))
    xs = table.column("periapsis_radius_m")[order]
    outcomes = table.column("outcome")[order]
    ratio, e_final = table.column("max_tension_over_breaking_load")[order], table.column("e_final")[order]
    fig = Figure(figsize=(10, 7.5), layout="constrained")
    top, bottom = fig.subplots(2, 1)
    _corridor_panel(top, corridor, xs, outcomes, ratio, e_final)
    base = corridor.maneuver.periapsis_radius_m
    if corridor.lower_edge_m is None:
        centre, half = base, 2e3
        verdict = f"no corridor: {corridor.lower_cause} at the base radius {_km(base)}"
    else:
        centre = 0.5 * (corridor.lower_edge_m + corridor.upper_edge_m)
        half = max(1.5 * corridor.width_m, 2e3, abs(base - centre) * 1.2)
        span = f"{_km(corridor.lower_edge_m)} to {_km(corridor.upper_edge_m)}"
        verdict = (
            f"corridor {corridor.width_m:,.0f} m wide ({span}): "
            f"{corridor.lower_cause} below, {corridor.upper_cause} above"
        )
    _corridor_panel(bottom, corridor, xs, outcomes, ratio, e_final, window=(centre - half, centre + half))
    top.set_title(f"Capture corridor of {_title(table)}\n{verdict}; dashed: the base radius", fontsize=10)
    bottom.set_title(f"close-up of the corridor (edges in green, to within {corridor.tolerance_m:g} m)", fontsize=9)
    _legend(top, outcomes, loc="upper left", fontsize=8, title="outcome", title_fontsize=8)
    return _save(fig, path)


def plot_corridor_sweep(sweep, path: str | os.PathLike) -> Path:
    """The corridor against a second key: every radius flown coloured by outcome, the band between the edges."""
    table, key = sweep.table, sweep.axis.key
    fig = Figure(figsize=(9, 6), layout="constrained")
    ax = fig.subplots()
    outcomes = table.column("outcome")
    for outcome in STUDY_OUTCOMES:
        mask = outcomes == outcome
        if mask.any():
            ax.scatter(
                table.column(key)[mask],
                table.column("periapsis_radius_m")[mask] / 1e3,
                s=14,
                color=OUTCOME_COLORS[outcome],
                marker=OUTCOME_MARKERS[outcome],
                label=outcome,
            )
    values = np.array(sweep.values, float)
    lower = np.array([np.nan if c.lower_edge_m is None else c.lower_edge_m for c in sweep.corridors]) / 1e3
    upper = np.array([np.nan if c.upper_edge_m is None else c.upper_edge_m for c in sweep.corridors]) / 1e3
    ax.fill_between(values, lower, upper, color=OUTCOME_COLORS["captured"], alpha=0.35, label="corridor")
    ax.plot(values, lower, color=OUTCOME_COLORS["captured"], lw=1.2)
    ax.plot(values, upper, color=OUTCOME_COLORS["captured"], lw=1.2)
    ax.axhline(table.spec.base.periapsis_radius_m / 1e3, color="k", ls="--", lw=1, label="base radius")
    if key.endswith("_factor"):
        ax.set_xscale("log")  # the edges move by H ln(factor): straight lines on a log axis
        ax.set_xticks(values, [f"{v:g}" for v in values])
        ax.minorticks_off()
    if np.isfinite(lower).any():  # close in on the band: two corridor widths either side
        margin = 2.0 * max(np.nanmax(upper - lower), 1.0)
        ax.set_ylim(np.nanmin(lower) - margin, np.nanmax(upper) + margin)
    _plain_axis(ax.yaxis)
    ax.set_xlabel(key)
    ax.set_ylabel("periapsis radius (km)")
    widths = ", ".join(f"{c.width_m / 1e3:.2f}" for c in sweep.corridors)
    ax.set_title(f"Capture corridor of {_title(table)}\nagainst {key}; widths (km): {widths}", fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return _save(fig, path)


def _stacked_histogram(ax, values, outcomes, bins, xlabel):
    stacks = [(values[(outcomes == o) & np.isfinite(values)], o) for o in STUDY_OUTCOMES]
    stacks = [(v, o) for v, o in stacks if len(v)]
    if stacks:
        ax.hist([v for v, _ in stacks], bins=bins, stacked=True, color=[OUTCOME_COLORS[o] for _, o in stacks])
    ax.set_xlabel(xlabel)
    ax.set_ylabel("cases")


def plot_monte_carlo(result, path: str | os.PathLike) -> Path:
    """Outcome shares with their 95 % intervals, histograms of F_max / breaking load and e_f, and F_max
    against the density factor (or the first dispersed field), all coloured by outcome."""
    table = result.table
    outcomes = table.column("outcome")
    ratio, e_final = table.column("max_tension_over_breaking_load"), table.column("e_final")
    fig = Figure(figsize=(11, 8), layout="constrained")
    (shares, scatter), (hist_ratio, hist_e) = fig.subplots(2, 2)

    names = [n for n in STUDY_OUTCOMES if n != ERROR or result.outcomes[n].count]
    p = np.array([result.outcomes[n].p for n in names])
    lo = np.array([result.outcomes[n].ci95[0] for n in names])
    hi = np.array([result.outcomes[n].ci95[1] for n in names])
    shares.bar(
        names, 100 * p, color=[OUTCOME_COLORS[n] for n in names], yerr=100 * np.vstack([p - lo, hi - p]), capsize=4
    )
    for i in range(len(names)):
        shares.text(i, 100 * hi[i] + 1, f"{100 * p[i]:.1f} %", ha="center", fontsize=8)
    shares.set_ylabel("share of cases (%), with 95 % Wilson interval")
    shares.set_ylim(0, min(100, 100 * hi.max() + 10))
    shares.tick_params(axis="x", labelsize=8)

    fields = [d.field for d in table.spec.dispersions]
    x_field = "density_factor" if "density_factor" in fields else fields[0]
    x = table.column(x_field)
    for outcome in STUDY_OUTCOMES:
        mask = (outcomes == outcome) & np.isfinite(ratio)
        if mask.any():
            scatter.scatter(
                x[mask],
                ratio[mask],
                s=12,
                alpha=0.7,
                color=OUTCOME_COLORS[outcome],
                marker=OUTCOME_MARKERS[outcome],
                lw=0,
                label=outcome,
            )
    scatter.axhline(1.0, color="k", ls="--", lw=0.8)
    if x_field.endswith("_factor"):
        scatter.set_xscale("log")
        for axis in (scatter.xaxis.set_major_formatter, scatter.xaxis.set_minor_formatter):
            axis(FuncFormatter(lambda value, _: f"{value:g}"))
    scatter.set_xlabel(x_field)
    scatter.set_ylabel("F_max / breaking load")
    _legend(scatter, outcomes, fontsize=8, loc="upper left")

    _stacked_histogram(hist_ratio, ratio, outcomes, 40, "F_max / breaking load")
    hist_ratio.axvline(1.0, color="k", ls="--", lw=0.8)
    _stacked_histogram(hist_e, e_final, outcomes, 40, "final eccentricity e_f")
    hist_e.axvline(1.0, color="k", ls="--", lw=0.8)
    fig.suptitle(
        f"Monte Carlo of {_title(table)}: {len(table)} cases, seed {table.spec.seed}"
        + ("" if result.complete else " (INCOMPLETE)"),
        fontsize=11,
    )
    return _save(fig, path)


def check_sweep_plot(keys) -> None:
    """A sweep's picture is a line (one varied key) or a map (two)."""
    if not 1 <= len(keys) <= 2:
        raise ParameterError("--plot", f"a sweep's figure needs one or two varied keys, got {len(keys)}")


def plot_sweep(table: StudyTable, path: str | os.PathLike) -> Path:
    """One varied key: F_max / breaking load and e_f against it. Two: maps of the outcome and of the tether
    mass (sized sweeps) or of F_max / breaking load."""
    keys = [a.key for a in table.spec.axes]
    check_sweep_plot(keys)
    outcomes = table.column("outcome")
    fig = Figure(figsize=(11, 4.8), layout="constrained")
    left, right = fig.subplots(1, 2)
    if len(keys) == 1:
        x = table.column(keys[0])
        for ax, column, label in (
            (left, "max_tension_over_breaking_load", "F_max / breaking load"),
            (right, "e_final", "final eccentricity e_f"),
        ):
            ax.plot(x, table.column(column), color="0.6", lw=1)
            for outcome in set(outcomes):
                mask = outcomes == outcome
                ax.scatter(
                    x[mask],
                    table.column(column)[mask],
                    color=OUTCOME_COLORS[outcome],
                    marker=OUTCOME_MARKERS[outcome],
                    s=30,
                    zorder=3,
                )
            ax.axhline(1.0, color="k", ls="--", lw=0.8)
            ax.set_xlabel(keys[0])
            ax.set_ylabel(label)
        _legend(left, outcomes, fontsize=8)
    else:
        axes = table.spec.axes
        shape = (axes[0].count, axes[1].count)
        xv, yv = np.array(axes[1].values(), float), np.array(axes[0].values(), float)
        codes = np.array([STUDY_OUTCOMES.index(o) for o in outcomes]).reshape(shape)
        rgb = np.array([[_rgb(OUTCOME_COLORS[STUDY_OUTCOMES[c]]) for c in row] for row in codes])
        left.imshow(rgb, origin="lower", aspect="auto", interpolation="nearest", extent=_extent(xv, yv))
        if codes.size <= LABELLED_CELLS:  # each cell's marker too, so the map reads without its colours
            cell_x, cell_y = np.meshgrid(xv, yv)
            for outcome in set(outcomes):
                cells = codes == STUDY_OUTCOMES.index(outcome)
                left.scatter(cell_x[cells], cell_y[cells], marker=OUTCOME_MARKERS[outcome], color="white", s=30)
        _legend(left, outcomes, fontsize=8, loc="upper right")
        left.set_title("outcome", fontsize=10)
        column = "tether_mass_kg" if table.spec.size else "max_tension_over_breaking_load"
        values = table.column(column).reshape(shape)
        image = right.imshow(
            values, origin="lower", aspect="auto", interpolation="nearest", cmap="viridis", extent=_extent(xv, yv)
        )
        fig.colorbar(image, ax=right, label=column)
        if values.size <= LABELLED_CELLS:
            for (i, j), value in np.ndenumerate(values):
                bright = image.norm(value) > 0.6  # viridis turns yellow: dark text there
                right.text(
                    xv[j], yv[i], f"{value:.3g}", ha="center", va="center", fontsize=7, color="k" if bright else "w"
                )
        right.set_title("tether mass (kg), sized" if table.spec.size else "F_max / breaking load", fontsize=10)
        for ax in (left, right):
            ax.set_xlabel(keys[1])
            ax.set_ylabel(keys[0])
    fig.suptitle(
        f"Sweep of {_title(table)}: {len(table)} cases"
        + (", trimmed" if table.spec.trim else "")
        + (", sized" if table.spec.size else ""),
        fontsize=11,
    )
    return _save(fig, path)


def _rgb(color: str) -> tuple[float, float, float]:
    red, green, blue = (int(color[i : i + 2], 16) / 255 for i in (1, 3, 5))
    return red, green, blue


def _extent(xv: np.ndarray, yv: np.ndarray) -> list[float]:
    """Image extent with each grid value at the centre of its cell."""

    def edges(v):
        step = (v[-1] - v[0]) / (len(v) - 1) if len(v) > 1 else max(abs(v[0]) * 0.05, 1e-9)
        return v[0] - step / 2, v[-1] + step / 2

    return [*edges(xv), *edges(yv)]


def _sobol_panel(ax, result, output: str, inputs: list[str]) -> None:
    """Horizontal bars of each input's first-order and total index for one output, with 95 % intervals."""
    from ._sensitivity import OUTPUT_LABELS

    ax.set_title(OUTPUT_LABELS[output], fontsize=12)
    if output not in result.indices:
        ax.text(0.5, 0.5, "no indices:\n" + result.missing[output], ha="center", va="center", wrap=True, fontsize=10)
        ax.set_axis_off()
        return
    found = [result.indices[output][name] for name in inputs]
    y = np.arange(len(inputs))
    for offset, label, values, errors, colour in (
        (-0.2, "first order S1", [i.first_order for i in found], [i.first_order_ci95 for i in found], "blue"),
        (0.2, "total ST", [i.total for i in found], [i.total_ci95 for i in found], "orange"),
    ):
        ax.barh(
            y + offset, values, height=0.4, xerr=errors, capsize=3, color=hex_colour(OKABE_ITO[colour]), label=label
        )
    ax.set_yticks(y, inputs, fontsize=10)
    ax.invert_yaxis()  # the first input at the top, as in the table
    ax.axvline(0.0, color="k", lw=0.6)
    ax.set_xlim(min(-0.05, ax.get_xlim()[0]), max(1.05, ax.get_xlim()[1]))
    ax.set_xlabel("share of the output's variance", fontsize=10)
    ax.tick_params(labelsize=10)
    ax.legend(fontsize=10, loc="lower right")


def plot_sensitivity(result, path: str | os.PathLike) -> Path:
    """Sobol' first-order and total indices of success, F_max / breaking load and e_f to each dispersed input."""
    from ._sensitivity import OUTPUTS

    inputs = list(result.inputs)
    fig = Figure(figsize=(15, 2.5 + 0.55 * len(inputs)), layout="constrained")
    # not sharey: a shared axis labels only the first panel, which has no axes when it has no indices
    for ax, output in zip(fig.subplots(1, len(OUTPUTS)), OUTPUTS, strict=True):
        _sobol_panel(ax, result, output, inputs)
    share = result.success
    fig.suptitle(
        f"What drives failure, {_title(result.table)}: {len(result.table)} flights, success "
        f"{100 * share.p:.1f} % [{100 * share.ci95[0]:.1f}, {100 * share.ci95[1]:.1f}]"
        + ("" if result.complete else " (INCOMPLETE)"),
        fontsize=12,
    )
    return _save(fig, path)
