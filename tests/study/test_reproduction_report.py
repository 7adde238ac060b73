"""The committed reproduction report (docs/reproduction.md) was computed by the code as it is now, and says
the things only it can say: how long its run took, the material it flew."""

from __future__ import annotations

import re
from pathlib import Path

from committed_reports import assert_computed_by_this_code

import tetherviz
from tetherviz.core.presets import load_preset
from tetherviz.study import reproduce as reproduce_package
from tetherviz.study.reproduce import FINGERPRINTED, reproduce
from tetherviz.study.reproduce._report import _tether_and_masses

ROOT = Path(__file__).resolve().parents[2]
REPORT = ROOT / "docs" / "reproduction.md"


def test_the_committed_report_comes_from_this_code():
    assert_computed_by_this_code("reproduction.md", "tetherviz reproduce -o docs/reproduction.md")


def test_the_fingerprint_covers_the_reproduction_package():
    package = Path(tetherviz.__file__).resolve().parent
    covered = {path for pattern in FINGERPRINTED for path in package.glob(pattern)}
    assert set((package / "study" / "reproduce").glob("*.py")) <= covered


def test_only_the_report_says_how_long_reproduce_takes():
    """The README and the docstrings point at the time the report's header records instead of guessing one."""
    duration = re.compile(r"\d+(\.\d+)?\s*(s|min|minutes|seconds)\b")
    readme = [line for line in (ROOT / "README.md").read_text().splitlines() if "tetherviz reproduce" in line]
    claims = [*readme, reproduce.__doc__, reproduce_package.__doc__]
    assert readme and not [text for text in claims if duration.search(text)]
    assert re.search(r"\) in \d+ s\.$", REPORT.read_text().split("\n", 3)[2])


def test_the_settings_state_the_material_data():
    kevlar = load_preset("mars-matched").replace(material="kevlar49", probe_mass_kg=500.0)
    assert _tether_and_masses(kevlar) == (
        "kevlar49 tether: sigma_u 3 GPa, 1440 kg/m^3, E 112 GPa; m_o = 1000 kg, m_p = 500 kg"
    )
    assert _tether_and_masses(load_preset("mars-matched")) == (
        "graphite tether: sigma_u 3.6 GPa, 1800 kg/m^3, E 240 GPa; m_o = m_p = 1000 kg"
    )
