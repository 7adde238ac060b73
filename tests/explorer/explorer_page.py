"""Helpers to drive the explorer's viser page from playwright (controls are found by label)."""

from __future__ import annotations

import contextlib
import socket

from playwright.sync_api import Error as PlaywrightError
from waiting import wait_until


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def pause(app):
    """Stop the session's playback: headless Chromium repaints a playing scene in software, a core's worth,
    which the other tests and lanes then wait for."""
    if app.playback.playing:
        app.playback.toggle_playing()


def open_explorer(page, app):
    """Load the page and wait until it shows the explorer's latest complete run."""
    page.goto(app.url)
    wait_for_run(page, app.runs.run_number)
    page.wait_for_function("() => document.querySelectorAll('.uplot').length >= 1", timeout=60_000)
    dismiss_notifications(page)


PLOT_TABS = ("Tension", "Normal force", "Rod angles", "Altitude")


def plot_titles(page) -> list[str]:
    """Open each plot tab in turn; the title of the chart it shows."""
    titles = []
    for tab in PLOT_TABS:
        page.get_by_role("tab", name=tab, exact=True).click()
        chart = page.locator(".uplot .u-title").filter(has_text=tab.split()[0]).first
        chart.wait_for(state="visible", timeout=10_000)
        titles.append(chart.inner_text())
    page.get_by_role("tab", name=PLOT_TABS[0], exact=True).click()
    return titles


def open_advanced(page):
    """Unfold the Advanced section and its More design folder (closed on the first screen; a replay has
    no design folder)."""
    for folder, inside in (("Advanced", "Reset camera"), ("More design", "Set field")):
        heading = page.get_by_text(folder, exact=True).first
        if heading.count() and heading.is_visible() and not page.get_by_text(inside, exact=True).first.is_visible():
            heading.click()
            page.get_by_text(inside, exact=True).first.wait_for(state="visible", timeout=5_000)


def dismiss_notifications(page):
    """The 'software WebGL' notice of headless Chromium covers part of the scene."""
    for button in page.locator(".mantine-Notification-closeButton").all():
        with contextlib.suppress(PlaywrightError):  # already gone
            button.click(timeout=1_000)
    with contextlib.suppress(PlaywrightError):  # let the notice fade out before any screenshot
        page.locator(".mantine-Notification-root").first.wait_for(state="detached", timeout=5_000)


def status_text(page) -> str:
    return page.locator("text=/Run \\d+:/").first.inner_text()


def wait_for_run(page, number: int, timeout: float = 60_000):
    page.wait_for_selector(f"text=/Run {number}: complete/", timeout=timeout)


def readouts_text(page) -> str:
    return page.locator("text=/Outcome/").first.locator("xpath=ancestor::div[1]").inner_text()


def control(page, label: str, inner: str = "input"):
    """The element `inner` (an XPath step) in the GUI row whose label reads `label`."""
    return page.locator(f"xpath=//label[normalize-space(.)='{label}']/ancestor::p/../..//{inner}").first


def nudge_slider(page, label: str, steps: int = 1, key: str = "ArrowRight"):
    thumb = control(page, label, "*[@role='slider']")
    thumb.focus()
    for _ in range(steps):
        thumb.press(key)


def choose(page, label: str, option: str):
    control(page, label).click()
    page.get_by_role("option", name=option, exact=True).click()


def fill(page, label: str, value: str, submit: bool = True):
    field = control(page, label)
    field.fill(value)
    if submit:
        field.press("Enter")


def settle(page, app, done, timeout_s: float = 20.0):
    """Wait until `done(app)` holds and the session's runs are done, then until the page shows that run."""
    wait_until(
        lambda: done(app) and not app.runs.lane.busy,
        timeout_s,
        "the explorer did not settle",
        interval=0.05,
        pause=lambda seconds: page.wait_for_timeout(seconds * 1000),
    )
    wait_for_run(page, app.runs.run_number)


def scene_pixels(page) -> bytes:
    return page.locator("canvas").first.screenshot()
