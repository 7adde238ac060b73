"""The committed reproduction report (docs/reproduction.md) was computed by the code as it is now, and its
settings are the model's."""

from __future__ import annotations

import re
from pathlib import Path

import tetherviz
from tetherviz.core.presets import load_preset
from tetherviz.study.reproduce import FINGERPRINTED, code_fingerprint
from tetherviz.study.reproduce._report import _tether_and_masses

ROOT = Path(__file__).resolve().parents[2]
REPORT = ROOT / "docs" / "reproduction.md"


def test_the_committed_report_comes_from_this_code():
    header = REPORT.read_text().split("\n## ", 1)[0]
    found = re.search(r"code fingerprint `([0-9a-f]+)`", header)
    assert found, "docs/reproduction.md names no code fingerprint: regenerate it"
    assert found.group(1) == code_fingerprint(), (
        "docs/reproduction.md is stale (the code it was computed from has changed): "
        "regenerate it with `tetherviz reproduce -o docs/reproduction.md --force`"
    )
    assert "`tetherviz reproduce -o docs/reproduction.md`" in header


def test_the_fingerprint_covers_the_reproduction_package():
    package = Path(tetherviz.__file__).resolve().parent
    covered = {path for pattern in FINGERPRINTED for path in package.glob(pattern)}
    assert set((package / "study" / "reproduce").glob("*.py")) <= covered


def test_the_settings_state_the_material_data():
    kevlar = load_preset("mars-matched").replace(material="kevlar49", probe_mass_kg=500.0)
    assert _tether_and_masses(kevlar) == (
        "kevlar49 tether: sigma_u 3 GPa, 1440 kg/m^3, E 112 GPa; m_o = 1000 kg, m_p = 500 kg"
    )
    assert _tether_and_masses(load_preset("mars-matched")) == (
        "graphite tether: sigma_u 3.6 GPa, 1800 kg/m^3, E 240 GPa; m_o = m_p = 1000 kg"
    )
