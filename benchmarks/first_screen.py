"""A fresh page's first screen: opening the explorer -> a complete maneuver -> its labels drawn.

    python benchmarks/first_screen.py [--trials 5] [--warm-up 1] [--preset mars-matched] [--first-tab]

The explorer runs in its own process (as `tetherviz serve`, one session per tab) and has flown its
preset before the first page opens, as a server already running has (with `--first-tab`, each trial's
page is the first tab of an explorer started for it). Each trial opens a new page
in headless Debian Chromium and records, from the start of loading:

- script: the page's script runs (viser's client has made its websocket worker; page clock);
- connected: the page's websocket reached the server;
- session: the server has built the tab's session (begun once the page's viewer reported; its controls sent);
- sent: the server sent the tab its complete maneuver;
- complete: the page shows "Run N: complete" (the moment the page changed, from the page's clock);
- labels: the scene's canvas shows the air lines' and guides' labels (at least MIN_LABELS of them,
  found as label boxes in the canvas's pixels, polled every POLL_MS; the moment of the screenshot);
- all labels: the last time more label boxes appeared, polled until none has for SETTLED_S (the ground
  label's words are a label group of their own, drawn once their letters are).

A browser's first page also starts its GPU process: the `--warm-up` pages before the trials are not counted.
All in software WebGL (swiftshader) on the machine that also runs the server: on a loaded machine
the browser columns measure mostly the machine.
"""

from __future__ import annotations

import argparse
import io
import statistics
import sys
import time

from _explorer_process import CHROMIUM_ARGS, ExplorerProcess, chromium
from playwright.sync_api import sync_playwright

MIN_LABELS = 3
POLL_MS = 100
SETTLED_S = 1.5
TIMEOUT_S = 60.0
VIEWPORT = {"width": 1280, "height": 720}
# Timestamps on the page's clock (ms since it began loading): viser's client runs its websocket in a worker.
PAGE_MARKS = """
window.__marks = {};
const PageWorker = window.Worker;
window.Worker = function (...args) {
  window.__marks.script ??= performance.now();
  return new PageWorker(...args);
};
window.Worker.prototype = PageWorker.prototype;
document.addEventListener('DOMContentLoaded', () => {
  new MutationObserver(() => {
    if (window.__marks.complete === undefined && /Run \\d+: complete/.test(document.body.innerText)) {
      window.__marks.complete = performance.now();
    }
  }).observe(document.body, {subtree: true, childList: true, characterData: true});
});
"""


def prepare() -> dict:
    """The explorer's process, before the explorer is made: timestamps of each tab's connect and result."""
    from tetherviz.explorer import _app, _view

    marks: dict[str, list[float]] = {"connected": [], "session": [], "sent": []}
    connect, open_session, show = _app.Explorer._connect, _app.Explorer._open_session, _view.View.show_result

    async def timed_connect(self, client):
        marks["connected"].append(time.time())
        await connect(self, client)

    def timed_open_session(self, client):
        open_session(self, client)
        marks["session"].append(time.time())

    def timed_show(self, *args, **kwargs):
        show(self, *args, **kwargs)
        marks["sent"].append(time.time())

    _app.Explorer._connect, _app.Explorer._open_session = timed_connect, timed_open_session
    _view.View.show_result = timed_show
    return {"marks": marks}


def answer(app, state: dict, command: str, *args):
    """The latest tab's connect and first result times (wall clock, seconds)."""
    marks = state["marks"]
    return {key: values[-1] if values else float("nan") for key, values in marks.items()}


def label_count(page) -> int:
    """Label boxes (light grey, text high) in the scene's canvas: the largest canvas on the page."""
    import numpy as np
    from PIL import Image
    from scipy import ndimage

    boxes = [box for box in (c.bounding_box() for c in page.locator("canvas").all()) if box and box["width"] > 0]
    if not boxes:
        return 0
    clip = max(boxes, key=lambda box: box["width"] * box["height"])  # a clip: the canvas need not hold still
    pixels = np.asarray(
        Image.open(io.BytesIO(page.screenshot(clip=clip, timeout=1e3 * TIMEOUT_S))).convert("RGB")
    ).astype(int)
    grey = (pixels.min(axis=2) > 190) & (np.ptp(pixels, axis=2) < 25)
    return sum(1 for rows, _ in ndimage.find_objects(ndimage.label(grey)[0]) if 10 <= rows.stop - rows.start <= 24)


def trial(browser, server: ExplorerProcess) -> dict[str, float]:
    context = browser.new_context(viewport=VIEWPORT)
    context.add_init_script(PAGE_MARKS)
    page = context.new_page()
    page.goto(server.url)
    start = page.evaluate("performance.timeOrigin") / 1e3  # the page's clock starts as it begins to load
    # the page's own mark, polled cheaply: a text selector's polling walks the whole page, and slows it
    page.wait_for_function("window.__marks.complete !== undefined", polling=POLL_MS, timeout=1e3 * TIMEOUT_S)
    shot = labels = last_more = None
    most = 0
    while True:
        shot = time.time()
        count = label_count(page)
        if count > most:
            most, last_more = count, shot
        if labels is None and count >= MIN_LABELS:
            labels = shot
        if (labels is not None and shot - last_more > SETTLED_S) or shot - start > TIMEOUT_S:
            break
        page.wait_for_timeout(POLL_MS)
    page_marks = page.evaluate("window.__marks")
    server_marks = server.ask("marks")
    context.close()
    return {
        "script": page_marks["script"] / 1e3,
        "connected": server_marks["connected"] - start,
        "session": server_marks["session"] - start,
        "sent": server_marks["sent"] - start,
        "complete": page_marks["complete"] / 1e3,
        "labels": (labels if labels is not None else shot) - start,
        "all labels": (last_more if last_more is not None else shot) - start,
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=5)
    parser.add_argument("--warm-up", type=int, default=1, help="pages opened first and not counted")
    parser.add_argument("--preset", default="mars-matched")
    parser.add_argument(
        "--first-tab", action="store_true", help="each page the first tab of an explorer started for it"
    )
    args = parser.parse_args(argv)
    executable = chromium()
    server = ExplorerProcess(answer, prepare, preset=args.preset)
    rows = []
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=executable, headless=True, args=CHROMIUM_ARGS)
            for _ in range(args.warm_up):
                trial(browser, server)
            for i in range(args.trials):
                if args.first_tab:
                    server.stop()
                    server = ExplorerProcess(answer, prepare, preset=args.preset)
                rows.append(trial(browser, server))
                print(f"  trial {i + 1}: " + ", ".join(f"{k} {v:.1f} s" for k, v in rows[-1].items()), file=sys.stderr)
            browser.close()
    finally:
        server.stop()
    print("| seconds from opening the page | median | max |\n|---|---|---|")
    for key in rows[0]:
        values = [row[key] for row in rows]
        print(f"| {key} | {statistics.median(values):.1f} | {max(values):.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
