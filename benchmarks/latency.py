"""Explorer latency in a real browser: slider change -> first new frame shown -> complete maneuver shown.

    python benchmarks/latency.py [--trials 15]

Starts the explorer in-process, opens it in headless Debian Chromium, nudges the alpha0
slider with the keyboard and times, in the page, from the key press to the next painted
frame after (a) the first streamed frame of the new run and (b) its complete maneuver
appear. The status line is updated in the same message batch as the scene, so its
appearance marks the scene's update. Playback is paused: headless Chromium renders WebGL
in software, and a repainting scene would measure swiftshader rather than the explorer.
"""

from __future__ import annotations

import argparse
import shutil
import socket
import statistics
import sys
import time

from playwright.sync_api import sync_playwright

from tetherviz.explorer import Explorer

CHROMIUM_ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update"]

# Records, per run number, when the key went down and when each status first got painted.
OBSERVER_JS = """
() => {
  window.__marks = {first: {}, complete: {}, key: []};
  document.addEventListener('keydown', () => window.__marks.key.push(performance.now()), true);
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


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_idle(app, page, run: int) -> None:
    deadline = time.monotonic() + 60
    while app.worker.busy or page.evaluate(f"() => (window.__marks.complete[{run}] || -1) < 0"):
        if time.monotonic() > deadline:
            raise TimeoutError(f"run {run} did not complete in the page")
        page.wait_for_timeout(10)


class ServerClock:
    """Server-side timestamps of the latest change, its first streamed frame and its result."""

    def __init__(self, app):
        self.marks = {}
        for name, key in (("change", "change"), ("_on_frames", "first"), ("_show_result", "complete")):
            setattr(app, name, self._wrap(getattr(app, name), key))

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


def measure(app, page, clock: ServerClock, label: str, trials: int) -> dict[str, list[float]]:
    thumb = page.locator("xpath=//label[normalize-space(.)='alpha0 (deg)']/ancestor::p/../..//*[@role='slider']").first
    thumb.focus()
    times = {"first": [], "complete": [], "server first": [], "server complete": []}
    for i in range(trials + 1):  # the first trial warms up
        before = app.run_number
        keys = page.evaluate("() => window.__marks.key.length")
        thumb.press("ArrowRight" if i % 2 == 0 else "ArrowLeft")
        deadline = time.monotonic() + 30
        while app.run_number == before:
            if time.monotonic() > deadline:
                raise TimeoutError("the slider change never reached the server")
            page.wait_for_timeout(5)
        run = app.run_number
        wait_idle(app, page, run)
        key, first, complete = page.evaluate(
            f"() => [window.__marks.key[{keys}], window.__marks.first[{run}], window.__marks.complete[{run}]]")
        if i > 0:
            times["first"].append(first - key)
            times["complete"].append(complete - key)
            times["server first"].append(clock.since_change_ms("first"))
            times["server complete"].append(clock.since_change_ms("complete"))
    print(f"  {label}: {trials} trials done", file=sys.stderr)
    return times


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=15)
    parser.add_argument("--preset", default="mars-matched")
    args = parser.parse_args(argv)
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        print("latency: chromium is not installed (apt-get install -y chromium)", file=sys.stderr)
        return 2
    app = Explorer(preset=args.preset, port=free_port())
    app.wait_until_idle(120)
    if app.playing:
        app.toggle_playing()
    clock = ServerClock(app)
    rows = []
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, headless=True, args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": 1400, "height": 900})
            page.goto(app.url)
            page.wait_for_selector(f"text=/Run {app.run_number}: complete/", timeout=60_000)
            page.wait_for_timeout(3000)  # let the first software-rendered frames settle
            page.evaluate(OBSERVER_JS)
            for label, model in (("rigid", "rigid"), ("3 rods", "flexible")):
                app.change_model(model=model, rods=3)
                app.wait_until_idle(60)
                times = measure(app, page, clock, label, args.trials)
                rows.append((label, *(statistics.median(times[k]) for k in times), max(times["complete"])))
            browser.close()
    finally:
        app.stop()
    print(f"\nexplorer latency, preset {args.preset}, {args.trials} slider changes each (medians, ms)")
    print(f"{'model':<8} {'first frame':>12} {'complete':>10} {'worst complete':>15} {'server first':>13} {'server complete':>16}")
    for label, first, complete, server_first, server_complete, worst in rows:
        print(f"{label:<8} {first:>12.0f} {complete:>10.0f} {worst:>15.0f} {server_first:>13.1f} {server_complete:>16.1f}")
    print("browser columns: key press -> painted; server columns: change received -> frame / result queued")
    print("targets: first frame <= 200 ms, complete <= 500 ms with 3 rods")
    return 0


if __name__ == "__main__":
    sys.exit(main())
