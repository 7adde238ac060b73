"""`tetherviz robust` and `study.robust`: the lightest design whose success reaches an asked lower Wilson bound.

Small searches (100-200 rigid cases, a few candidates, serially): the full 0.99 search is benchmarks/robust.py.
"""

import json
import signal
import subprocess

import numpy as np
import pyarrow.parquet as pq
import pytest

from tetherviz.cli import main
from tetherviz.core.params import wrap_deg
from tetherviz.core.presets import load_preset
from tetherviz.study import StudySpec, load_dispersions, minimum_cases, monte_carlo, robust
from tetherviz.study._robust import lower_bound, needed_diameters, successes_needed

QUICK = ["--set", "output_step_s=10", "--workers", "0"]


def short_search(rigid):
    """A search at an asked 0.8 on 60 common cases cut short after 2 candidates, each flown serially."""
    return robust(rigid, 0.8, cases=60, seed=3, workers=0, max_candidates=2)


@pytest.fixture(scope="module")
def search(rigid):
    """A search at an asked 0.9 on 150 common cases that finds a design within 16 candidates (a minute)."""
    return robust(rigid, 0.9, cases=150, seed=3, workers=0, max_candidates=16)


def test_the_fewest_cases_that_can_reach_the_bound():
    for p in (0.9, 0.99, 0.999):
        n = minimum_cases(p, 0.95)
        assert lower_bound(n, n, 0.95) >= p > lower_bound(n - 1, n - 1, 0.95)
    assert minimum_cases(0.99, 0.95) == 381  # n / (n + 1.96^2) >= 0.99


def test_common_random_numbers_make_the_search_deterministic(rigid):
    search, again = short_search(rigid), short_search(rigid)
    assert [c.to_dict() for c in again.candidates] == [c.to_dict() for c in search.candidates]
    assert again.maneuver == search.maneuver
    # every candidate flew the same draws: the density factor (a multiple of 1 for every geometry) is the same
    tables = [c.table for c in search.candidates if c.table is not None]
    assert len({c.geometry for c in search.candidates}) > 1
    for table in tables[1:]:
        np.testing.assert_array_equal(table.column("density_factor"), tables[0].column("density_factor"))


def test_the_diameter_stays_fixed_across_a_candidates_cases(rigid):
    result = robust(rigid.replace(auto_size=True), 0.9, cases=60, seed=1, workers=0, max_candidates=1)
    flown = [c for c in result.candidates if c.table is not None]
    assert flown
    for candidate in flown:
        assert candidate.maneuver.auto_size is False
        np.testing.assert_array_equal(candidate.table.column("flown_tether_diameter_m"), candidate.diameter_m)


@pytest.mark.slow
def test_the_design_reaches_the_bound_on_its_cases_and_its_preset_says_so(search):
    best = search.best
    assert search.found and search.final and best.meets
    assert best.lower_bound >= 0.9 and best.successes == best.table.successes
    assert lower_bound(best.successes, best.cases, 0.95) == best.lower_bound
    assert np.isfinite(needed_diameters(best.table, best.diameter_m)).sum() >= best.successes
    m = search.maneuver
    assert m.tether_diameter_m == best.diameter_m and not m.auto_size
    assert m.target_eccentricity == best.geometry[3] and "robust: P(success) >= 0.9" in m.name
    assert "illustrative" in m.description and "default.toml" in m.description


@pytest.mark.slow
def test_a_search_whose_start_breaks_every_case_jumps_to_a_taut_thick_enough_design(rigid):
    # At the published geometry every dispersed case breaks at the 1.52 mm start, and too few could succeed at
    # any diameter (the thin atmospheres leave, the dense ones go slack): the compass search alone never flew a
    # thicker tether (0 successes in every candidate). The jumps lower e_t, spin up and thicken it first.
    result = robust(rigid, 0.95, confidence=0.5, cases=60, seed=0, workers=0, max_candidates=16)
    start = result.candidates[0]
    assert start.successes == 0 and start.possible < successes_needed(0.95, 0.5, 60)
    assert result.found, result.message
    spin, eccentricity = result.best.geometry[1], result.best.geometry[3]
    assert spin > 1.2 * rigid.spin_rate_rad_s and eccentricity < start.geometry[3]
    assert result.best.diameter_m > 1.5 * start.diameter_m


@pytest.mark.slow
def test_the_confirming_monte_carlo_on_fresh_seeds_reaches_the_bound(search):
    # Asked 0.9 on 150 cases (CI-sized): the search picks the lightest design that passes on its own cases, so a
    # fresh sample sees it a little worse; it must still succeed at the asked rate within its 95 % interval. The
    # full check (asked 0.99, 10,000 fresh cases, lower bound >= 0.98) is benchmarks/robust.py.
    confirm = monte_carlo(search.maneuver, 400, seed=1001, workers=0)
    assert confirm.success.ci95[1] >= 0.9 and confirm.success.p >= 0.85, confirm.success


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--probability", "1.2"], "--probability: 1.2 is outside the allowed range: expected a number in (0, 1)"),
        (["--probability", "0"], "--probability: 0.0 is outside the allowed range"),
        (["--probability", "0.9,x"], "--probability: expected numbers in (0, 1), comma separated"),
        (["--confidence", "1"], "--confidence: 1.0 is outside the allowed range: expected a number in (0, 1)"),
        (["--cases", "300"], "cases: 300 cannot reach a lower Wilson bound of 0.99 at 0.95 confidence even if every"),
        (["--cases", "300"], "expected at least 381"),
        (["--seed", "-1"], "seed: expected a whole number >= 0"),
        (["--max-candidates", "0"], "--max-candidates: expected at least 1 candidate"),
        (["--probability", "0.9,0.99"], "-o: writes one design; with several probabilities use --curve"),
        (["--compare-rods", "3"], "--compare-rods: draws a second trade curve"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_no_file(capsys, tmp_path, args, expected):
    target = tmp_path / "design.toml"
    code = main(["robust", "mars-matched", *QUICK, *args, "-o", str(target)])
    _, stderr = capsys.readouterr()
    assert code == 2
    assert stderr.startswith("tetherviz robust: error: ") and stderr.count("\n") == 1, stderr
    assert expected in stderr
    assert not list(tmp_path.iterdir())


def test_the_design_preset_is_written_and_printed(capsys, tmp_path):
    target = tmp_path / "design.toml"
    code = main(["robust", "mars-matched", *QUICK, "--probability", "0.9", "--cases", "60", "--max-candidates", "1"])
    out, _ = capsys.readouterr()
    assert code == 0 and "dispersions from" in out and "illustrative values, not published" in out
    assert "propulsive capture into the same orbit" in out and "periapsis raised at apoapsis" in out
    code = main(["robust", "mars-matched", *QUICK, "--probability", "0.9", "--cases", "60", "--max-candidates", "1",
                 "--json", "-o", str(target)])  # fmt: skip
    data = json.loads(capsys.readouterr()[0])
    design = load_preset(target)
    assert code == 0 and design.tether_diameter_m == data["rigid"][0]["design"]["tether_diameter_m"]


def test_the_trade_curve_is_printed_and_written(capsys, tmp_path):
    curve, figure = tmp_path / "curve.parquet", tmp_path / "curve.png"
    code = main(["robust", "mars-matched", *QUICK, "--probability", "0.8,0.9", "--cases", "40",
                 "--max-candidates", "1", "--curve", str(curve), "--plot", str(figure)])  # fmt: skip
    out, _ = capsys.readouterr()
    assert code == 0 and "asked p" in out and "propellant kg" in out
    table = pq.read_table(curve).to_pylist()
    assert [row["probability"] for row in table] == [0.8, 0.9]
    assert all(row["dispersion_file"].endswith("default.toml") for row in table)
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.cli
def test_ctrl_c_writes_the_best_design_so_far_marked_partial(cli_command, tmp_path):
    target = tmp_path / "design.toml"
    process = subprocess.Popen(
        [*cli_command, "robust", "mars-matched", *QUICK, "--probability", "0.9", "--cases", "100", "-o", str(target)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    for line in process.stderr:  # a progress line past the first candidate: one is flown, the search goes on
        if "candidate " in line and not line.startswith("robust (rigid): candidate 1/"):
            break
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr and "the best design so far written to" in stderr and "marked PARTIAL" in stderr
    design = load_preset(target)
    assert "PARTIAL" in design.name and "not final" in design.description
    assert "best so far" in stdout or "closest" in stdout


def test_a_dispersed_alpha0_near_180_wraps_instead_of_failing(rigid):
    # robust designs are often trimmed near +-180 deg: a draw across it is the same angle, not an error row
    near = rigid.replace(alpha0_deg=179.9)
    spec = StudySpec.random(near, load_dispersions(), 200, seed=0)
    drawn = np.array([spec.case_inputs(i)["alpha0_deg"] for i in range(200)])
    assert (drawn < 0).any() and ((drawn > -180) & (drawn <= 180)).all()
    offsets = wrap_deg(drawn - 179.9)  # the draws' own spread (0.5 deg), across the wrap
    assert np.abs(offsets).max() < 3.0 and 0.3 < offsets.std() < 0.7
