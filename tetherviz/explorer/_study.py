"""The Study panel: the capture corridor, a small Monte Carlo, or a robust design of the maneuver on screen.

A study flies hundreds of maneuvers, so studies run on one thread of the explorer's that owns
the study engine (an embedded Dask LocalCluster, started on the first study and closed by the
same thread when the explorer stops), beside the sessions' own runs: a slider moved meanwhile
still re-simulates at once. Every tab's studies share that engine, one study at a time, first
asked first run. Its pictures are drawn for the panel (`panel_figure`: one chart, text as large
as the panel's), in the study figures' outcome colours; once the design on screen changes, the
last study is marked as of an earlier design and its picture is taken down.

*Design for 99 %* runs `study.robust` on the design on screen: its progress (cases flown, candidates tried), the
best design so far and its odds while it searches; Cancel stops it and keeps that best so far, marked not
complete; the design found loads into the scene with one button.
"""

from __future__ import annotations

import io
import queue
import tempfile
import threading
from pathlib import Path

import numpy as np

from .. import study as studies  # dask and matplotlib load with the first study, not with the explorer
from ..core.errors import TetherVizError
from ..core.params import Maneuver
from ._controls import clicked

MONTE_CARLO_CASES = 500
MONTE_CARLO_SEED = 1  # one seed: the same maneuver gives the same odds every time it is asked
LOW_CAPTURE_ODDS = 0.5  # below this share of dispersed flights captured, a design is said to sit on a knife edge
PANEL_FIGURE_INCHES = (4.3, 3.1)  # at PANEL_DPI: the results panel's width, so the figure is shown unscaled
PANEL_DPI = 100
PANEL_FONT_PT = 11.5  # 16 px at PANEL_DPI, as the panel's text
PANEL_STYLE = {"face": "#242424", "ink": "#e6e6e6", "grid": "#4a4a4a"}  # the dark panel's colours
ROBUST_PROBABILITY = 0.99
ROBUST_CONFIDENCE = 0.95
ROBUST = f"design for {100 * ROBUST_PROBABILITY:g} %"  # the study's kind, as its status names it
ROBUST_CASES = ("400", "1000", "2000")  # common cases per candidate offered; the fewest (a browser's) first
STALE_DESIGN = "*Of an earlier design"  # how a design search of another design than the one on screen begins


class StudyService:
    """The one thread that owns the study engine and runs every panel's studies in turn."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None  # owns the engine: a Dask client is closed where it opened
        self._requests: queue.Queue = queue.Queue()
        self._engine_live = threading.Event()  # set while the engine runs studies

    def submit(self, panel, kind: str, maneuver) -> int:
        """Queue a study; returns how many studies are ahead of it."""
        with self._lock:
            if self._thread is None:
                self._thread = threading.Thread(target=self._serve, name="tetherviz-study", daemon=True)
                self._thread.start()
            ahead = self._requests.qsize()
            self._requests.put((panel, kind, maneuver))
            return ahead

    @property
    def engine_live(self) -> bool:
        return self._engine_live.is_set()

    def stop(self) -> None:
        with self._lock:
            thread, self._thread = self._thread, None
        if thread is not None:
            self._requests.put(None)
            thread.join(30)

    def _serve(self) -> None:
        try:
            with studies.open_engine() as engine:
                self._engine_live.set()
                while (request := self._requests.get()) is not None:
                    panel, kind, maneuver = request
                    panel._run(kind, maneuver, engine)
        except Exception as exc:  # the engine did not start or died: say so, and start afresh next time
            with self._lock:
                self._thread = None
                self._engine_live.clear()
            while True:
                try:
                    request = self._requests.get_nowait()
                except queue.Empty:
                    break
                if request is not None:
                    request[0]._failed(f"**study engine failed**: {type(exc).__name__}: {exc}")


class StudyPanel:
    """Widgets of the explorer's studies, in one session; the studies run on the shared service."""

    def __init__(self, gui, app, service: StudyService):
        """Build inside the GUI container the panel belongs in (the results panel's Study tab)."""
        self._app = app
        self._service = service
        self._lock = threading.Lock()
        self._idle = threading.Event()
        self._idle.set()
        self._cancelled = threading.Event()
        # the last study's result; its .table holds every case
        self.result: studies.CorridorResult | studies.MonteCarloResult | None = None
        self._studied = None  # the design the last study was asked for (the design on screen then)
        self._asked = None  # and the one a running study was asked for
        gui.add_markdown(
            "Many maneuvers around the one on screen. *Corridor*: the band of periapsis radii in which "
            "this tether captures without breaking, going slack or hitting the ground. *Monte Carlo*: "
            f"{MONTE_CARLO_CASES} maneuvers with the atmosphere, delivery, spin, alpha0, probe area and "
            "tether strength dispersed (presets/dispersions/default.toml): the odds of each outcome."
        )
        self.corridor_button = gui.add_button(
            "Capture corridor", hint="scan the periapsis radius, then bisect each edge to 10 m"
        )
        self.corridor_button.on_click(clicked(app, lambda client: self.start("corridor")))
        self.monte_carlo_button = gui.add_button(
            f"Monte Carlo ({MONTE_CARLO_CASES} cases)", hint="dispersions of the shipped default file, seed 1"
        )
        self.monte_carlo_button.on_click(clicked(app, lambda client: self.start("monte carlo")))
        self.designed = None  # the last robust search's result (a RobustResult), beside the last study
        self._designed_for: Maneuver | None = None  # the design on screen it was asked for
        self._design_cases = int(ROBUST_CASES[0])
        self._add_robust(gui, app)
        self.cancel_button = gui.add_button("Cancel study", disabled=True)
        self.cancel_button.on_click(clicked(app, lambda client: self.cancel()))
        self.progress = gui.add_progress_bar(0.0, animated=False)
        self.status = gui.add_markdown("")
        self.robust_summary = gui.add_markdown("")  # the design search's best so far, beside the last study's
        self.load_design = gui.add_button(
            "Load the design found",
            disabled=True,
            hint="put the search's design on screen (the best so far if stopped)",
        )
        self.load_design.on_click(clicked(app, lambda client: self.show_design()))
        self.summary = gui.add_markdown("")
        self.figure = gui.add_image(np.zeros((2, 2, 3), np.uint8), format="png", visible=False)
        self.save = gui.add_button(
            "Save study table (.parquet)", disabled=True, hint="one row per maneuver flown: inputs, outcome, forces"
        )
        self.save.on_click(clicked(app, self.download))  # gated as the other downloads are

    def _add_robust(self, gui, app) -> None:
        gui.add_markdown(
            f"*Design for {100 * ROBUST_PROBABILITY:g} %*: the lightest tether near this one that succeeds (captured "
            f"intact, into an orbit the planet holds) in {100 * ROBUST_PROBABILITY:g} % of dispersed flights, as the "
            f"lower Wilson bound at {100 * ROBUST_CONFIDENCE:g} % confidence on the same cases for every candidate. "
            f"With {ROBUST_CASES[0]} cases every one must succeed. *Cancel study* keeps the best so far."
        )
        self.robust_cases = gui.add_dropdown("Cases per design", ROBUST_CASES, initial_value=ROBUST_CASES[0])
        self.robust_button = gui.add_button(
            f"Design for {100 * ROBUST_PROBABILITY:g} %",
            hint="search length, spin, periapsis, diameter and target orbit",
        )
        self.robust_button.on_click(clicked(app, lambda client: self.start(ROBUST)))

    def show_design(self) -> None:
        """The design the last robust search found (or the best so far of a stopped one) on screen."""
        if self.designed is not None and self.designed.maneuver is not None:
            self._app.fly_design(self.designed.maneuver)

    # Running ---------------------------------------------------------------------------
    @property
    def running(self) -> bool:
        return not self._idle.is_set()

    def start(self, kind: str) -> None:
        with self._lock:
            if self.running:
                return
            if kind == ROBUST:
                if self.robust_cases.value not in ROBUST_CASES:  # a browser's value: only one the control offers
                    self.status.content = f"**{kind}**: cases must be one of {', '.join(ROBUST_CASES)}"
                    return
                self._design_cases = int(self.robust_cases.value)
            self._idle.clear()
            self._cancelled.clear()
            self._set_busy(True)
            self.progress.value = 0.0
            self._asked = self._app.maneuver
            ahead = self._service.submit(self, kind, self._asked)
            if ahead:
                self.status.content = f"**{kind}**: waiting for {ahead} other {'study' if ahead == 1 else 'studies'}…"
            elif not self._service.engine_live:
                self.status.content = f"**{kind}**: starting the study engine…"
            else:
                self.status.content = f"**{kind}**: running…"

    def cancel(self) -> None:
        self._cancelled.set()

    def wait(self, timeout: float | None = None) -> bool:
        """True once no study is running (False if `timeout` passed first)."""
        return self._idle.wait(timeout)

    def _failed(self, message: str) -> None:
        self.status.content = message
        self._set_busy(False)
        self._idle.set()

    def _run(self, kind: str, maneuver, engine) -> None:
        try:
            if self._cancelled.is_set():  # cancelled, or its tab closed, while it waited
                self.status.content = f"**{kind}**: cancelled"
                return
            options = {"engine": engine, "progress": self._on_progress, "cancel": self._cancelled.is_set}
            result: studies.CorridorResult | studies.MonteCarloResult
            if kind == ROBUST:
                self._show_design(self._design(maneuver, engine))
                return
            if kind == "corridor":
                result = studies.corridor(maneuver, **options)
            else:
                result = studies.monte_carlo(maneuver, MONTE_CARLO_CASES, MONTE_CARLO_SEED, **options)
            self._show(kind, result)
        except TetherVizError as exc:
            self.status.content = f"**{kind} failed**: {exc}"
        except Exception as exc:  # a lost cluster is not the maneuver's fault: say so, keep the panel alive
            self.status.content = f"**{kind} failed**: {type(exc).__name__}: {exc}"
        finally:
            self._set_busy(False)
            self._idle.set()

    def _on_progress(self, progress) -> None:
        self.progress.value = float(100.0 * progress.done / max(progress.total, 1))
        self.status.content = (
            f"{progress.done} / {progress.total} maneuvers, {progress.rate_per_s:.0f} per s, "
            f"{progress.eta_s:.0f} s left"
            if np.isfinite(progress.eta_s)
            else f"{progress.done} / {progress.total} maneuvers"
        )

    def _design(self, maneuver, engine):
        """The robust search of `maneuver`; Cancel stops it with its best so far."""
        self.robust_summary.content = ""
        return studies.robust(
            maneuver, ROBUST_PROBABILITY, ROBUST_CONFIDENCE, self._design_cases, MONTE_CARLO_SEED,
            engine=engine, progress=self._on_design_progress, cancel=self._cancelled.is_set,
        )  # fmt: skip

    def _on_design_progress(self, progress) -> None:
        self.progress.value = float(100.0 * min(progress.candidates / max(progress.max_candidates, 1), 1.0))
        self.status.content = (
            f"**{ROBUST}**: {progress.candidates} of at most {progress.max_candidates} candidates tried, "
            f"{progress.flights:,} cases flown ({progress.elapsed_s:.0f} s)"
        )
        if progress.best is not None:
            self.robust_summary.content = f"**Best so far**: {design_odds(progress.best, ROBUST_PROBABILITY)}"

    def _set_busy(self, busy: bool) -> None:
        self.corridor_button.disabled = busy
        self.monte_carlo_button.disabled = busy
        self.robust_button.disabled = busy
        self.cancel_button.disabled = not busy

    # Showing ---------------------------------------------------------------------------
    def _show(self, kind: str, result) -> None:
        self.result = result
        self._studied = self._asked
        self.status.content = outcome_markdown(kind, result.table)
        self.summary.content = corridor_markdown(result) if kind == "corridor" else monte_carlo_markdown(result)
        self.figure.image = _figure_pixels(panel_figure(kind, result))
        self.figure.visible = True
        self.progress.value = 100.0
        self.save.disabled = False
        self.design_changed(self._app.maneuver)  # changed while the study ran

    def _show_design(self, result) -> None:
        self.designed, self._designed_for = result, self._asked
        self.status.content = design_outcome(result)
        self.robust_summary.content = design_markdown(result)
        self.progress.value = 100.0
        self.load_design.disabled = result.maneuver is None
        self.design_changed(self._app.maneuver)  # changed while the search ran

    def design_changed(self, maneuver) -> None:
        """The design on screen is now `maneuver`: a study of another is marked as such and its picture taken down."""
        searched = self._designed_for
        if searched is not None and maneuver != searched and not self.robust_summary.content.startswith(STALE_DESIGN):
            self.robust_summary.content = (
                f"{STALE_DESIGN} ({searched.name} as it was then), not the one on screen.*\n\n"
                + self.robust_summary.content
            )
        if self.result is None or self._studied is None or maneuver == self._studied:
            return
        if self.figure.visible:
            self.figure.visible = False
            self.summary.content = (
                f"*The last study was of an earlier design ({self._studied.name} as it was then), "
                "not the one on screen: run it again for this one.*\n\n" + self.summary.content
            )

    def download(self, client) -> None:
        if self.result is None or client is None:
            return
        with tempfile.TemporaryDirectory() as folder:
            path = self.result.table.to_parquet(Path(folder) / "study.parquet")
            client.send_file_download("tetherviz-study.parquet", path.read_bytes(), save_immediately=True)


def outcome_markdown(kind: str, table) -> str:
    """How a study ended: done, or stopped and why, as its table says ("cancelled", "engine lost: ...")."""
    if table.complete:
        return f"**{kind}** done: {len(table)} maneuvers flown"
    return f"**{kind}** stopped ({table.stopped}): the {len(table)} maneuvers finished so far"


def design_odds(candidate, probability: float) -> str:
    """A candidate's mass and odds: its successes on the common cases, their share and lower Wilson bound."""
    reach = "reaches" if candidate.meets else "below"
    return (
        f"{candidate.tether_mass_kg:.1f} kg, success {candidate.successes} of {candidate.cases} "
        f"({100 * candidate.successes / max(candidate.cases, 1):.1f} %), lower Wilson bound "
        f"{candidate.lower_bound:.4f} ({reach} {probability:g})"
    )


def design_outcome(result) -> str:
    """How a robust search ended: never "complete" when it was stopped."""
    if result.stopped:
        return f"**{ROBUST}** stopped ({result.stopped}): not complete, the best design so far is kept"
    return f"**{ROBUST}** complete: {result.message}"


def design_markdown(result) -> str:
    """The design found (or the best so far): its odds, geometry and the propellant it is weighed against."""
    best, m = result.best, result.maneuver
    if best is None or m is None:
        return f"**No design flown**: {result.message}"
    title = "Design found" if result.found and result.final else "Best so far" if result.final else (
        "Best so far (search stopped, not complete)"
    )  # fmt: skip
    _, propellant = result.propellant
    lines = [
        f"**{title}**: {design_odds(best, result.probability)}",
        "",
        f"- d {best.diameter_m * 1e3:.3f} mm, l {m.tether_length_m / 1e3:.2f} km, spin {m.spin_rate_rad_s:.4f} rad/s, "
        f"R_p {m.periapsis_radius_m / 1e3:,.2f} km, e_t {m.target_eccentricity:.4f}",
        f"- propellant of a propulsive capture into the same orbit: {propellant:.0f} kg",
        f"- {result.cases} common cases, seed {result.seed}, {100 * result.confidence:g} % confidence; dispersions "
        f"{Path(result.dispersion_source).name}"
        + (f" ({studies.ILLUSTRATIVE})" if result.dispersion_source == str(studies.DEFAULT_DISPERSIONS) else ""),
    ]
    if not result.found:
        lines.insert(1, f"\nNo candidate reached {result.probability:g}: {result.message}.")
    return "\n".join(lines)


def corridor_markdown(result) -> str:
    """The corridor in words: its edges, width and what bounds each side; the periapsis on screen."""
    here = result.maneuver.periapsis_radius_m
    if result.lower_edge_m is None:
        return f"**No corridor**: no periapsis radius near {here / 1e3:,.1f} km captures this tether."
    inside = result.lower_edge_m <= here <= result.upper_edge_m
    return "\n".join(
        [
            f"**Corridor {result.width_m / 1e3:.3f} km wide** (periapsis radius "
            f"{result.lower_edge_m / 1e3:,.3f} to {result.upper_edge_m / 1e3:,.3f} km, edges to {result.tolerance_m:g} m)",
            "",
            f"- below it: **{result.lower_cause}**; above it: **{result.upper_cause}**",
            f"- the periapsis on screen, {here / 1e3:,.3f} km, is {'inside' if inside else 'outside'} the corridor",
        ]
    )


def monte_carlo_markdown(result) -> str:
    """The odds of every outcome seen, with their 95 % intervals."""
    lines = [
        f"**{result.cases} dispersed maneuvers** (seed {result.table.spec.seed})",
        "",
        "| outcome | share | 95 % interval |",
        "|---|---|---|",
    ]
    for name, share in result.outcomes.items():
        if share.count:
            lines.append(
                f"| {name} | {100 * share.p:.1f} % ({share.count}) | "
                f"{100 * share.ci95[0]:.1f} – {100 * share.ci95[1]:.1f} % |"
            )
    captured = result.outcomes["captured"].p
    if captured < LOW_CAPTURE_ODDS:
        lines[:0] = [
            f"**On a knife edge**: only {100 * captured:.1f} % of these flights capture, so small errors in the air, "
            "the arrival or the aim make this design fail; it needs a margin (a thicker tether, a wider corridor).",
            "",
        ]
    return "\n".join(lines)


def panel_figure(kind: str, result):
    """The study as one chart made for the panel: the corridor's outcomes over the periapsis radius
    about the corridor, or the share of each outcome; text at PANEL_FONT_PT, on the panel's colours."""
    from matplotlib import rc_context
    from matplotlib.figure import Figure

    colours: dict = {
        "font.size": PANEL_FONT_PT,
        "text.color": PANEL_STYLE["ink"],
        "axes.labelcolor": PANEL_STYLE["ink"],
    }
    colours |= {
        "xtick.color": PANEL_STYLE["ink"],
        "ytick.color": PANEL_STYLE["ink"],
        "axes.edgecolor": PANEL_STYLE["grid"],
    }
    with rc_context(colours):
        figure = Figure(figsize=PANEL_FIGURE_INCHES, dpi=PANEL_DPI, layout="constrained", facecolor=PANEL_STYLE["face"])
        ax = figure.subplots()
        ax.set_facecolor(PANEL_STYLE["face"])
        (_corridor_chart if kind == "corridor" else _odds_chart)(ax, result)
    return figure


def _corridor_chart(ax, result) -> None:
    """Each flown radius coloured by its outcome, about the corridor; the periapsis on screen dashed."""
    radius = result.table.column("periapsis_radius_m") / 1e3
    outcomes = result.table.column("outcome")
    here = result.maneuver.periapsis_radius_m / 1e3
    if result.lower_edge_m is not None:
        ax.axvspan(
            result.lower_edge_m / 1e3, result.upper_edge_m / 1e3, color=studies.OUTCOME_COLORS["captured"], alpha=0.35
        )
        middle, half = (result.lower_edge_m + result.upper_edge_m) / 2e3, max(1.5 * result.width_m / 1e3, 2.0)
        half = max(half, 1.2 * abs(here - middle))
        ax.set_xlim(middle - half, middle + half)
    for outcome in studies.STUDY_OUTCOMES:
        chosen = outcomes == outcome
        if chosen.any():
            ax.plot(radius[chosen], np.zeros(chosen.sum()), "o", color=studies.OUTCOME_COLORS[outcome], label=outcome)
    ax.axvline(here, color=PANEL_STYLE["ink"], ls="--", lw=1.2, label="on screen")
    ax.set_yticks([])
    ax.set_xlabel("periapsis radius (km)")
    ax.ticklabel_format(axis="x", useOffset=False, style="plain")
    ax.locator_params(axis="x", nbins=4)
    ax.legend(loc="upper center", ncols=2, frameon=False, bbox_to_anchor=(0.5, 1.0))
    ax.set_ylim(-0.5, 1.6)


def _odds_chart(ax, result) -> None:
    """The share of each outcome seen, with its 95 % interval."""
    names = [name for name, share in result.outcomes.items() if share.count]
    shares = np.array([100 * result.outcomes[name].p for name in names])
    low = shares - np.array([100 * result.outcomes[name].ci95[0] for name in names])
    high = np.array([100 * result.outcomes[name].ci95[1] for name in names]) - shares
    ax.barh(
        names, shares, xerr=[low, high], color=[studies.OUTCOME_COLORS[n] for n in names], ecolor=PANEL_STYLE["ink"]
    )
    for i, share in enumerate(shares):
        ax.text(min(share + high[i] + 2, 75), i, f"{share:.1f} %", va="center")
    ax.set_xlim(0, 100)
    ax.set_xlabel(f"share of the {result.cases} flights (%)")
    ax.invert_yaxis()


def _figure_pixels(figure) -> np.ndarray:
    """A figure as RGB pixels for the GUI, at its own size."""
    from PIL import Image

    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=PANEL_DPI, facecolor=figure.get_facecolor())
    with Image.open(buffer) as image:
        return np.asarray(image.convert("RGB"))
