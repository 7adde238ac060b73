"""Shared fixtures: reference systems built once, and a headless Chromium for browser tests."""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
from pathlib import Path

import pytest

from tetherviz import load_preset
from tetherviz.core import _ahead_of_time


def pytest_sessionstart(session):
    """Ctrl-C as a user's: a shell that runs the suite in the background (`pytest &` in a script) starts it
    ignoring SIGINT, which the commands it runs would inherit; a handler here is reset to the default in them.

    Every process of the suite (this one, the commands it runs, the study workers) uses the kernels
    built ahead of time, as a user's commands do after their first one: built here, once, when missing,
    before any test chooses its kernels. tests/test_ahead_of_time.py checks they give the JIT's numbers."""
    signal.signal(signal.SIGINT, signal.default_int_handler)
    if not _ahead_of_time.module_path().is_file():
        subprocess.run(_ahead_of_time.build_command(), capture_output=True, check=False)


ARTIFACTS = Path(__file__).resolve().parent.parent / "test-artifacts"
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-background-networking",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-component-update",
    "--no-first-run",
    # many tabs at once: a tab in the background keeps its timers, so viser's throttled sender (one
    # pending message for all widgets) does not drop a change
    "--disable-background-timer-throttling",
    "--disable-renderer-backgrounding",
    "--disable-backgrounding-occluded-windows",
]


@pytest.fixture(scope="session")
def screenshot_dir() -> Path:
    """Where the browser tests put their screenshots: test-artifacts/ (untracked), unless
    `python tools/make_screenshots.py` points them at docs/screenshots."""
    path = Path(os.environ.get("TETHERVIZ_SCREENSHOTS", ARTIFACTS / "screenshots"))
    path.mkdir(parents=True, exist_ok=True)
    return path


@pytest.fixture(scope="session")
def published():
    """The four published rigid optima (tetherviz.study.published), alpha0 already trimmed."""
    return {
        name: load_preset(name) for name in ("mars-matched", "mars-unmatched", "jupiter-matched", "jupiter-unmatched")
    }


@pytest.fixture(scope="session")
def chromium_path() -> str:
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed; CI must install Debian's chromium")
        pytest.skip("chromium is not installed (apt-get install -y chromium)")
    return path


@pytest.fixture(scope="session")
def browser(chromium_path):
    """One headless Debian Chromium for the session, driven by playwright (never downloaded)."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        instance = p.chromium.launch(executable_path=chromium_path, headless=True, args=CHROMIUM_ARGS)
        yield instance
        instance.close()


@pytest.fixture
def page(browser, request):
    """A fresh page; on failure its screenshot lands in test-artifacts/."""
    context = browser.new_context(viewport={"width": 1400, "height": 900})
    pg = context.new_page()
    yield pg
    report = getattr(request.node, "rep_call", None)
    if report is not None and report.failed:
        ARTIFACTS.mkdir(exist_ok=True)
        with contextlib.suppress(Exception):  # the page may be gone; the failure itself is what matters
            pg.screenshot(path=str(ARTIFACTS / f"{request.node.name}.png"))
    context.close()


@pytest.hookimpl(tryfirst=True, hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    setattr(item, f"rep_{report.when}", report)
