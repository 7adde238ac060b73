"""The Study panel: the capture corridor or a small Monte Carlo of the maneuver on screen.

A study flies hundreds of maneuvers, so studies run on one thread of the explorer's that owns
the study engine (an embedded Dask LocalCluster, started on the first study and closed by the
same thread when the explorer stops), beside the sessions' own runs: a slider moved meanwhile
still re-simulates at once. Every tab's studies share that engine, one study at a time, first
asked first run. Its pictures are drawn for the panel (`panel_figure`: one chart, text as large
as the panel's), in the study figures' outcome colours; once the design on screen changes, the
last study is marked as of an earlier design and its picture is taken down.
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
from ._controls import clicked

MONTE_CARLO_CASES = 500
MONTE_CARLO_SEED = 1  # one seed: the same maneuver gives the same odds every time it is asked
LOW_CAPTURE_ODDS = 0.5  # below this share of dispersed flights captured, a design is said to sit on a knife edge
PANEL_FIGURE_INCHES = (4.3, 3.1)  # at PANEL_DPI: the results panel's width, so the figure is shown unscaled
PANEL_DPI = 100
PANEL_FONT_PT = 11.5  # 16 px at PANEL_DPI, as the panel's text
PANEL_STYLE = {"face": "#242424", "ink": "#e6e6e6", "grid": "#4a4a4a"}  # the dark panel's colours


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
        self.cancel_button = gui.add_button("Cancel study", disabled=True)
        self.cancel_button.on_click(clicked(app, lambda client: self.cancel()))
        self.progress = gui.add_progress_bar(0.0, animated=False)
        self.status = gui.add_markdown("")
        self.summary = gui.add_markdown("")
        self.figure = gui.add_image(np.zeros((2, 2, 3), np.uint8), format="png", visible=False)
        self.save = gui.add_button(
            "Save study table (.parquet)", disabled=True, hint="one row per maneuver flown: inputs, outcome, forces"
        )
        self.save.on_click(clicked(app, self.download))  # gated as the other downloads are

    # Running ---------------------------------------------------------------------------
    @property
    def running(self) -> bool:
        return not self._idle.is_set()

    def start(self, kind: str) -> None:
        with self._lock:
            if self.running:
                return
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

    def _set_busy(self, busy: bool) -> None:
        self.corridor_button.disabled = busy
        self.monte_carlo_button.disabled = busy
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

    def design_changed(self, maneuver) -> None:
        """The design on screen is now `maneuver`: a study of another is marked as such and its picture taken down."""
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
