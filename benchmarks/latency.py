"""Explorer latency in a real browser: slider change -> first new frame shown -> complete maneuver shown.

    python benchmarks/latency.py [--trials 15] [--preset mars-matched] [--playing]

Rows: the rigid model, 3 rods and 50 rods, each at both paces below.

Starts the explorer in its own process (as `tetherviz serve` would run), opens it in
headless Debian Chromium, clicks the alpha0 slider's track a few pixels either side of its
thumb and times, in the page, from the pointer press to the next painted frame after (a)
the first new frame of the run and (b) its complete maneuver appear. The status line is
updated in the same message batch as the scene, so its appearance marks the scene's update.

- The pointer, not the arrow keys: viser's camera controls also listen to arrow keys on the
  slider thumb and would turn the camera, adding frames that are not the explorer's.
- The tab opens paused; playback is started for a few seconds first, so that viser's adaptive
  resolution (which steps down while software WebGL is slow) has settled, and is then paused:
  a repainting scene would measure swiftshader rather than the explorer (`--playing` keeps it
  playing, to show how much).
- The page is polled every 50 ms, never per animation frame, so that the measuring does not
  add frames of its own.
- Every change is flown: the explorer's cache of results (which would serve the value the
  trials come back to) is bypassed, so "complete" is a whole maneuver computed, streamed and shown.
- Two paces: "isolated" changes (the next one 0.6 s after the last was shown, a person
  nudging a slider) and "back-to-back" (the next one as soon as the last was shown). viser
  keeps rendering for 250 ms after every scene update; in software WebGL those frames are
  slow, and a change arriving among them waits for them.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

from _explorer_process import CHROMIUM_ARGS, ExplorerProcess, chromium, control
from playwright.sync_api import sync_playwright

PIXELS_PER_CHANGE = 3.0  # about 4 degrees of alpha0
PACES = {"isolated": 0.6, "back-to-back": 0.0}  # seconds from one change shown to the next change
SETTLE_S = 8.0  # playback before measuring: viser's adaptive resolution decides every 2.5 s of frames
ALPHA0_FOLDER = "Advanced"  # the explorer folder holding the alpha0 slider (collapsed at start)

# Records, per run number, when the pointer went down and when each status first got painted.
OBSERVER_JS = """
() => {
  window.__marks = {first: {}, complete: {}, press: []};
  document.addEventListener('pointerdown', () => window.__marks.press.push(performance.now()), true);
  const seen = (kind, n) => {
    if (window.__marks[kind][n] !== undefined) return;
    window.__marks[kind][n] = -1;
    requestAnimationFrame(() => { window.__marks[kind][n] = performance.now(); });
  };
  new MutationObserver(() => {
    for (const m of document.body.innerText.matchAll(/Run (\\d+): (streaming|complete)/g)) {
      seen('first', m[1]);
      if (m[2] === 'complete') seen('complete', m[1]);
    }
  }).observe(document.body, {subtree: true, childList: true, characterData: true});
}
"""


class ServerClock:
    """Server-side timestamps of the latest change, its first painted frame and its result."""

    def __init__(self, app):  # the session of the measured tab
        self.marks = {}
        for owner, name, key in (
            (app, "change", "change"),
            (app.view, "paint", "first"),
            (app.view, "show_result", "complete"),
        ):
            setattr(owner, name, self._wrap(getattr(owner, name), key))

    def _wrap(self, method, key):
        def wrapped(*args, **kwargs):
            out = method(*args, **kwargs)
            if key == "change" or key not in self.marks:
                if key == "change":
                    self.marks.clear()
                self.marks[key] = time.perf_counter()
            return out

        return wrapped

    def since_change_ms(self, key: str) -> float:
        return 1e3 * (self.marks[key] - self.marks["change"]) if key in self.marks else float("nan")


def browser_session(app, timeout_s: float = 60.0):
    """The session of the (one) browser tab, once it has connected."""
    deadline = time.monotonic() + timeout_s
    while not app.all_sessions():
        if time.monotonic() > deadline:
            raise RuntimeError("no browser tab connected to the explorer")
        time.sleep(0.05)
    return app.all_sessions()[0]


def bypass_cache_after_warm_up() -> None:
    """The explorer's process, before the explorer is made: once it has flown the preset (as it does
    before any tab asks), its cache of results serves nothing."""
    from tetherviz.explorer import Explorer

    fly_preset_once = Explorer._fly_preset_once

    def then_bypass(self) -> None:
        fly_preset_once(self)
        # The trials go back and forth between two values: without this, every change after the first
        # two would be served from the explorer's cache of results instead of flown.
        self.known_result = lambda maneuver: None

    Explorer._fly_preset_once = then_bypass


def answer(app, state: dict, command: str, *args) -> dict:
    """The explorer's process: the benchmark's few commands, about the session of the browser tab
    (the explorer gives every tab its own)."""
    if "session" not in state:  # the first command after the page has loaded
        state["session"] = browser_session(app)
        state["session"].wait_until_idle(120)
        state["clock"] = ServerClock(state["session"])
    session, clock = state["session"], state["clock"]
    if command == "model":
        session.change_model(model=args[0], rods=args[1])
        session.wait_until_idle(60)
    elif command == "playing" and session.playback.playing != args[0]:  # Play/Pause toggles
        session.playback.toggle_playing()
    return {
        "run": session.runs.run_number,
        "busy": session.runs.lane.busy,
        "server first": clock.since_change_ms("first"),
        "server complete": clock.since_change_ms("complete"),
    }


def alpha0_thumb(page):
    """The alpha0 slider's thumb, its folder opened first if it starts collapsed."""
    thumb = control(page, "alpha0 (deg)", "*[@role='slider']")
    if not thumb.is_visible():
        page.get_by_text(ALPHA0_FOLDER, exact=True).first.click()
        thumb.wait_for(state="visible", timeout=10_000)
        page.wait_for_timeout(1000)  # the folder animates open: the thumb moves until it has
    thumb.scroll_into_view_if_needed()  # a click outside the viewport would reach nothing
    page.wait_for_timeout(300)
    return thumb


def measure(server: ExplorerProcess, page, label: str, trials: int, gap_s: float) -> dict[str, list[float]]:
    box = alpha0_thumb(page).bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    times = {"first": [], "complete": [], "server first": [], "server complete": []}
    for i in range(trials + 1):  # the first trial warms up
        before = server.ask("state")["run"]
        presses = page.evaluate("() => window.__marks.press.length")
        page.mouse.click(x + (PIXELS_PER_CHANGE if i % 2 == 0 else 0.0), y)
        run = before + 1
        page.wait_for_function(f"() => (window.__marks.complete[{run}] || -1) > 0", polling=50, timeout=60_000)
        state = server.ask("state")
        if state["run"] != run or state["busy"]:
            raise RuntimeError(f"expected run {run} to be the last and finished, the explorer says {state}")
        press, first, complete = page.evaluate(
            f"() => [window.__marks.press[{presses}], window.__marks.first[{run}], window.__marks.complete[{run}]]"
        )
        page.wait_for_timeout(1e3 * gap_s)
        if i > 0:
            times["first"].append(first - press)
            times["complete"].append(complete - press)
            times["server first"].append(state["server first"])
            times["server complete"].append(state["server complete"])
    print(f"  {label}: {trials} trials done", file=sys.stderr)
    return times


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=15)
    parser.add_argument("--preset", default="mars-matched")
    parser.add_argument("--playing", action="store_true", help="measure with playback running")
    args = parser.parse_args(argv)
    executable = chromium()
    server = ExplorerProcess(answer, bypass_cache_after_warm_up, preset=args.preset)
    rows = []
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=executable, headless=True, args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": 1400, "height": 900})
            page.goto(server.url)
            run = server.ask("state")["run"]
            page.wait_for_selector(f"text=/Run {run}: complete/", timeout=60_000)
            server.ask("playing", True)
            page.wait_for_timeout(1e3 * SETTLE_S)
            server.ask("playing", args.playing)
            page.wait_for_timeout(1500)
            page.evaluate(OBSERVER_JS)
            for label, model, rods in (("rigid", "rigid", 1), ("3 rods", "flexible", 3), ("50 rods", "flexible", 50)):
                server.ask("model", model, rods)
                for pace, gap_s in PACES.items():
                    page.wait_for_timeout(1500)
                    times = measure(server, page, f"{label}, {pace}", args.trials, gap_s)
                    rows.append((label, pace, *(statistics.median(times[k]) for k in times), max(times["complete"])))
            browser.close()
    finally:
        server.stop()
    playback = "playing" if args.playing else "paused"
    print(
        f"\nexplorer latency, preset {args.preset}, playback {playback}, {args.trials} slider changes each (medians, ms)"
    )
    print(
        f"{'model':<8} {'pace':<13} {'first frame':>12} {'complete':>10} {'worst complete':>15} {'server first':>13} {'server complete':>16}"
    )
    for label, pace, first, complete, server_first, server_complete, worst in rows:
        print(
            f"{label:<8} {pace:<13} {first:>12.0f} {complete:>10.0f} {worst:>15.0f} {server_first:>13.1f} {server_complete:>16.1f}"
        )
    print("browser columns: pointer press -> painted; server columns: change received -> frame painted / result queued")
    print("targets: first frame <= 200 ms, complete <= 500 ms with 3 rods and with 50 rods")
    return 0


if __name__ == "__main__":
    sys.exit(main())
