"""Regenerate the README's screenshots in docs/screenshots/ with the browser tests that take them.

    python tools/make_screenshots.py

A plain test run writes its screenshots to test-artifacts/screenshots/ instead (never into
tracked files); this tool points the same tests at docs/screenshots/.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TESTS = [
    "tests/explorer/test_screenshots.py",
    "tests/explorer/test_compare.py::test_screenshot_of_a_comparison",
    "tests/explorer/test_offline.py",
    "tests/explorer/test_study_panel.py::test_study_tab_in_the_browser_shows_the_odds",
    "tests/recording/test_web_viewer.py",
]

if __name__ == "__main__":
    env = {**os.environ, "TETHERVIZ_SCREENSHOTS": str(ROOT / "docs" / "screenshots")}
    sys.exit(subprocess.call([sys.executable, "-m", "pytest", "-q", *TESTS], cwd=ROOT, env=env))
