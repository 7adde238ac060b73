"""The report beyond the paper (docs/beyond-the-paper.md): its verdicts come from the flights' numbers by the one
stated criterion, the writer only formats, and the committed report was computed by the code as it is now."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from committed_reports import assert_computed_by_this_code

from tetherviz.study.beyond import (
    FEASIBLE,
    HEATED,
    VARIANTS,
    Beyond,
    Flight,
    below_service_limit,
    feasibility,
    report_markdown,
    survivors,
)

ROOT = Path(__file__).resolve().parents[2]


def _flight(case, variant, material="graphite", success=True, peak=None):
    outcome = "captured" if success else "overheat"
    return Flight(case, variant, material, outcome, success, 0.9999, 1e9, 0.98, peak, 673.0, None)


def _beyond(heated_success: dict[tuple[str, str], bool]) -> Beyond:
    cases = sorted({case for case, _ in heated_success})
    flights = [_flight(case, variant) for case in cases for variant in VARIANTS]
    flights += [_flight(c, HEATED, m, ok, 700.0) for (c, m), ok in heated_success.items()]
    return Beyond(published=dict.fromkeys(cases), flights=flights, elapsed_s=1.0, code_fingerprint="0" * 16)


def test_the_verdicts_are_the_criterion_applied_to_the_flights():
    found = _beyond({("mars-matched", "graphite"): False, ("mars-matched", "zylon"): True})
    found.flights[1] = replace(found.flights[1], success=False, outcome="escape")  # rotating prograde
    table = feasibility(found)["mars-matched"]
    assert table["as published"] and not table["rotating prograde"]
    assert not table[f"{HEATED}, graphite"] and table[f"{HEATED}, zylon"]
    assert survivors(found) == {"mars-matched": ["zylon"]}
    assert below_service_limit(found) == {"mars-matched": []}  # 700 K against 673 K, both
    found.flights[-1] = replace(found.flights[-1], peak_tether_temperature_K=600.0)
    assert below_service_limit(found) == {"mars-matched": ["zylon"]}


def test_the_report_states_its_criterion_and_the_survivors_it_was_given():
    found = _beyond({("jupiter-matched", "graphite"): True, ("mars-matched", "graphite"): False})
    text = report_markdown(found, output="docs/beyond-the-paper.md")
    assert FEASIBLE in text and "`tetherviz beyond -o docs/beyond-the-paper.md`" in text
    closing = text.strip().splitlines()[-1]
    assert "Jupiter, matched probe with graphite" in closing and "Mars, matched probe with none of them" in closing


def test_the_committed_report_comes_from_this_code():
    assert_computed_by_this_code("beyond-the-paper.md", "tetherviz beyond -o docs/beyond-the-paper.md")
    assert (ROOT / "docs" / "figures" / "beyond-peak-temperature.png").is_file()
