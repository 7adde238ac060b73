"""The Study panel: the capture corridor or a small Monte Carlo of the maneuver on screen.

A study flies hundreds of maneuvers, so studies run on one thread of the explorer's that owns
the study engine (an embedded Dask LocalCluster, started on the first study and closed by the
same thread when the explorer stops), beside the sessions' own runs: a slider moved meanwhile
still re-simulates at once. Every tab's studies share that engine, one study at a time, first
asked first run. Its pictures are the command line's figures (`tetherviz.study` plots), shown
as images.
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
            ahead = self._service.submit(self, kind, self._app.maneuver)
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
        self.status.content = outcome_markdown(kind, result.table)
        self.summary.content = corridor_markdown(result) if kind == "corridor" else monte_carlo_markdown(result)
        self.figure.image = _figure_pixels(
            studies.plot_corridor if kind == "corridor" else studies.plot_monte_carlo, result
        )
        self.figure.visible = True
        self.progress.value = 100.0
        self.save.disabled = False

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
    return "\n".join(lines)


def _figure_pixels(plot, result) -> np.ndarray:
    """The command line's figure of a result, as RGB pixels for the GUI."""
    from PIL import Image

    with tempfile.TemporaryDirectory() as folder:
        path = plot(result, Path(folder) / "study.png")
        with Image.open(io.BytesIO(path.read_bytes())) as image:
            return np.asarray(image.convert("RGB"))
