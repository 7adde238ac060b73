"""A class in the explorer: many tabs at once, in headless Chromium, on loopback only.

    python benchmarks/classroom.py [--tabs 8] [--seconds 60] [--crowd 30] [--only per-tab|shared|crowd]

Three phases, each against an explorer in its own process (as `tetherviz serve` runs it):

1. **per-tab** (the default mode): `--tabs` tabs, each in a browser of its own (as each student
   has: its one page in the foreground), move the Spin, Periapsis and Length sliders at random (a
   pointer click on the slider's track, then a pause of 0.3 to 1.5 s) for `--seconds`. For every
   change: the time from the click to that tab showing a complete run newer than the one before
   (browser), and from the change reaching the server to its complete result sent (server). At the
   end: page errors, the server's memory growth (resident set, from the tabs connected to the end),
   whether each tab's readouts show its own session's result (and no other tab's), and how many
   tabs' sliders show exactly the maneuver their session holds.
2. **shared** (`tetherviz serve --shared`): the same, and at the end every tab shows the one
   maneuver.
3. **crowd**: `--crowd` tabs (one browser) opened at once; per tab, the time until it shows its
   first complete run, and on the server from its session made to that run sent.

Tabs open paused (as the explorer opens a tab; the shared phase pauses its one maneuver). All
browsers render WebGL in software (swiftshader) on the same machine as the server, so with many
tabs the browser columns measure the machine's two cores drawing many scenes; the server columns
are what each student's own browser would wait for on top of its own drawing.
"""

from __future__ import annotations

import argparse
import asyncio
import random
import re
import statistics
import sys
import time

from _explorer_process import CHROMIUM_ARGS, ExplorerProcess, chromium, control
from playwright.async_api import Error as PlaywrightError
from playwright.async_api import async_playwright

BROWSER_ARGS = [
    *CHROMIUM_ARGS,
    # A background tab keeps its timers (viser's throttled sender holds one pending message for all
    # widgets until its timer fires), but not its frame rate: twenty software-rendered tabs drawing
    # at once would measure swiftshader on two cores.
    "--disable-background-timer-throttling",
]
SLIDERS = ("Spin (mrad/s)", "Periapsis radius (km)", "Length (km)")
TRACK_SPAN = (0.3, 0.7)  # clicked between these fractions of a track: maneuvers that fly, not errors
THINK_S = (0.3, 1.5)
SETTLE_S = 3.0
VIEWPORT = {"width": 1100, "height": 800}
COMPLETE = re.compile(r"Run (\d+): complete")
TARGETS = {"median_ms": 300.0, "p95_ms": 1000.0, "memory_mb": 50.0, "first_s": 5.0}


def resident_mb() -> float:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def time_sessions(session_class, view_class) -> tuple[dict, list]:
    """Server side, per tab: seconds from its session being made to its first complete result sent;
    and for every change, seconds from the change arriving to its complete result sent."""
    firsts, changes = {}, []
    make, change, show = session_class.__init__, session_class.change, view_class.show_result

    def timed_init(self, *args, **kwargs):
        self._made_at, self._changed_at = time.perf_counter(), None
        make(self, *args, **kwargs)

    def timed_change(self, **fields):
        self._changed_at = time.perf_counter()
        change(self, **fields)

    def timed_show(self, *args, **kwargs):
        show(self, *args, **kwargs)
        now, session = time.perf_counter(), self.session
        firsts.setdefault(id(session), now - session._made_at)
        if session._changed_at is not None:
            changes.append(now - session._changed_at)
            session._changed_at = None

    session_class.__init__, session_class.change, view_class.show_result = timed_init, timed_change, timed_show
    return firsts, changes


def prepare() -> dict:
    """The explorer's process, before the explorer is made: its sessions timed."""
    from tetherviz.explorer._app import Session
    from tetherviz.explorer._view import View

    firsts, changes = time_sessions(Session, View)
    return {"firsts": firsts, "changes": changes}


def answer(app, state: dict, command: str):
    """The explorer's process: answers the benchmark's few commands."""
    if command == "memory":
        return resident_mb()
    if command == "firsts":
        return list(state["firsts"].values())
    if command == "changes":
        return list(state["changes"])
    if command == "state":
        app.wait_until_idle(30)
        return [
            (
                (
                    round(s.maneuver.spin_rate_rad_s * 1e3, 2),
                    round(s.maneuver.periapsis_radius_m / 1e3, 1),
                    round(s.maneuver.tether_length_m / 1e3, 1),
                ),
                (f"{s.result.summary.e_final:.7f}", f"{s.result.summary.max_tension_N / 1e3:.3f} kN"),
            )
            for s in app.all_sessions()
        ]
    raise ValueError(f"unknown command {command!r}")


async def latest_complete(page) -> int:
    text = await page.locator("body").inner_text()
    found = [int(n) for n in COMPLETE.findall(text)]
    return max(found) if found else 0


async def launch(playwright):
    return await playwright.chromium.launch(executable_path=chromium(), args=BROWSER_ARGS)


async def open_tab(browser, url: str, errors: list):
    context = await browser.new_context(viewport=VIEWPORT)
    page = await context.new_page()
    page.on("pageerror", lambda error: errors.append(str(error)))
    await page.goto(url, wait_until="commit", timeout=120_000)
    return page


async def wait_for_complete(page, newer_than: int, timeout_s: float = 30.0) -> int:
    handle = await page.wait_for_function(
        """(n) => {
          if (!document.body) return false;
          const runs = [...document.body.innerText.matchAll(/Run (\\d+): complete/g)].map(m => +m[1]);
          return runs.some(r => r > n) && Math.max(...runs);
        }""",
        arg=newer_than,
        timeout=timeout_s * 1e3,
        polling=20,
    )
    return await handle.json_value()


async def pause(page, click: bool = True) -> None:
    """Pause this tab's playback (per tab, tabs open paused; shared mode: one tab pauses everyone's,
    since Play/Pause toggles, and the others wait to see it)."""
    play = page.get_by_role("button", name="Play")
    if click and not await play.count():
        await page.get_by_role("button", name="Pause").first.click(timeout=30_000)
    await play.first.wait_for(timeout=60_000)


async def slider_values(page) -> tuple:
    """The Spin, Periapsis and Length a tab shows (None for one it does not show)."""
    values = []
    for label in SLIDERS:
        field = control(page, label)
        try:
            values.append(float(await field.input_value(timeout=10_000)))
        except PlaywrightError:
            values.append(None)
    return tuple(values)


async def move_sliders(page, seconds: float, seed: int, latencies: list, misses: list) -> None:
    """One student: click a random slider's track, wait for its complete run, think, again."""
    rng = random.Random(seed)
    deadline = time.monotonic() + seconds
    shown = await latest_complete(page)
    while time.monotonic() < deadline:
        label = rng.choice(SLIDERS)
        track = control(page, label, "*[contains(@class,'Slider-root')]")
        # the panel scrolls, and a click off screen lands elsewhere; scrolled by script, since playwright's
        # own scrolling waits for animation frames, which a background tab does not draw
        await track.evaluate("element => element.scrollIntoView({block: 'center'})")
        box = await track.bounding_box()
        if box is None:
            continue
        x = box["x"] + box["width"] * rng.uniform(*TRACK_SPAN)
        field = control(page, label)
        before = await field.input_value()
        started = time.perf_counter()
        await page.mouse.click(x, box["y"] + box["height"] / 2)
        await page.wait_for_timeout(50)  # the slider shows its new value on its next render
        if await field.input_value() == before:  # clicked where the thumb already was: no change, no run
            continue
        try:
            shown = await wait_for_complete(page, shown)
            latencies.append(1e3 * (time.perf_counter() - started))
        except Exception:  # noqa: BLE001  a change whose run never showed as complete
            misses.append(label)
            shown = await latest_complete(page)
        await asyncio.sleep(rng.uniform(*THINK_S))


def percentile(values: list, q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))] if ordered else float("nan")


async def sliders_phase(playwright, shared: bool, tabs: int, seconds: float) -> dict:
    """Each tab in a browser of its own, as each student has: its one page is in the foreground."""
    server = ExplorerProcess(answer, prepare, shared=shared)
    errors: list = []
    browsers = []
    try:
        browsers = [await launch(playwright) for _ in range(tabs)]
        pages = [await open_tab(browser, server.url, errors) for browser in browsers]
        for i, page in enumerate(pages):
            await wait_for_complete(page, 0, 60)
            await pause(page, click=not shared or i == 0)
        memory_start = server.ask("memory")
        latencies: list = []
        misses: list = []
        await asyncio.gather(*(move_sliders(p, seconds, i, latencies, misses) for i, p in enumerate(pages)))
        memory_end = server.ask("memory")
        server_side = [1e3 * t for t in server.ask("changes")]
        await asyncio.sleep(SETTLE_S)  # a busy page may still be sending its last change
        held = server.ask("state")
        shown = [(await slider_values(p), await p.locator("body").inner_text()) for p in pages]
    finally:
        for browser in browsers:
            await browser.close()
        server.stop()
    # Each tab's readouts show exactly one session's result, and no two tabs the same session's.
    owners = [[i for i, (_, words) in enumerate(held) if all(w in text for w in words)] for _, text in shown]
    if shared:
        own = all(found == [0] for found in owners)
    else:
        own = all(len(found) == 1 for found in owners) and len({f[0] for f in owners}) == len(pages)
    sliders = sum(
        1 for (values, _), found in zip(shown, owners, strict=True) if len(found) == 1 and values == held[found[0]][0]
    )
    return {
        "mode": "shared" if shared else "per-tab",
        "changes": len(latencies) + len(misses),
        "incomplete": len(misses),
        "median_ms": statistics.median(latencies) if latencies else float("nan"),
        "p95_ms": percentile(latencies, 0.95),
        "server_median_ms": statistics.median(server_side) if server_side else float("nan"),
        "server_p95_ms": percentile(server_side, 0.95),
        "memory_mb": memory_end - memory_start,
        "page_errors": len(errors),
        "final_own" if not shared else "final_agree": own,
        "sliders_as_sent": f"{sliders}/{len(pages)}",
    }


async def crowd_phase(browser, tabs: int) -> dict:
    server = ExplorerProcess(answer, prepare, shared=False)
    errors: list = []
    try:
        started = time.perf_counter()

        async def first_complete():
            page = await open_tab(browser, server.url, errors)
            await wait_for_complete(page, 0, 180)
            return time.perf_counter() - started, page

        done = await asyncio.gather(*(first_complete() for _ in range(tabs)))
        server_side = server.ask("firsts")
        for _, page in done:
            await page.context.close()
    finally:
        server.stop()
    times = [t for t, _ in done]
    return {
        "mode": f"{tabs} tabs at once",
        "first_median_s": statistics.median(times),
        "first_max_s": max(times),
        "server_first_median_s": statistics.median(server_side),
        "server_first_max_s": max(server_side),
        "page_errors": len(errors),
    }


def report(row: dict) -> bool:
    """Print one phase's row and whether it meets the issue's targets (browser columns)."""
    print(" · ".join(f"{k} {v:.0f}" if isinstance(v, float) else f"{k} {v}" for k, v in row.items()))
    if "median_ms" in row:
        ok = (
            row["median_ms"] <= TARGETS["median_ms"]
            and row["p95_ms"] <= TARGETS["p95_ms"]
            and row["memory_mb"] <= TARGETS["memory_mb"]
            and row["page_errors"] == 0
            and row["incomplete"] == 0
            and row.get("final_own", row.get("final_agree"))
        )
    else:
        ok = row["first_max_s"] <= TARGETS["first_s"] and row["page_errors"] == 0
    print(
        f"  targets (median {TARGETS['median_ms']:g} ms, p95 {TARGETS['p95_ms']:g} ms, memory "
        f"{TARGETS['memory_mb']:g} MB, first run {TARGETS['first_s']:g} s): {'met' if ok else 'NOT met'}",
        flush=True,
    )
    return ok


async def main(args) -> int:
    chromium()  # a missing browser exits (code 2) before any explorer starts
    ok = True
    async with async_playwright() as p:
        if args.only in (None, "per-tab"):
            ok &= report(await sliders_phase(p, False, args.tabs, args.seconds))
        if args.only in (None, "shared"):
            ok &= report(await sliders_phase(p, True, args.tabs, args.seconds))
        if args.only in (None, "crowd"):
            browser = await launch(p)
            try:
                ok &= report(await crowd_phase(browser, args.crowd))
            finally:
                await browser.close()
    return 0 if ok else 1


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tabs", type=int, default=8)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--crowd", type=int, default=30)
    parser.add_argument("--only", choices=("per-tab", "shared", "crowd"))
    sys.exit(asyncio.run(main(parser.parse_args())))
