"""Monte Carlo odds: Wilson intervals against textbook values, and what a study reports."""

import numpy as np
import pytest

from tetherviz.study import STUDY_OUTCOMES, monte_carlo, wilson_interval


@pytest.mark.parametrize(
    ("count", "n", "lo", "hi"),
    # Newcombe (1998), Statistics in Medicine 17:857, table I, method 3 (score interval without continuity correction)
    [(81, 263, 0.2553, 0.3662), (15, 148, 0.0624, 0.1605), (0, 20, 0.0, 0.1611), (1, 29, 0.0061, 0.1718)],
)
def test_wilson_interval_matches_the_textbook(count, n, lo, hi):
    assert wilson_interval(count, n) == pytest.approx((lo, hi), abs=5e-5)


def test_wilson_interval_ends():
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] == 1.0
    assert wilson_interval(0, 0) == (0.0, 1.0)


@pytest.fixture(scope="module")
def odds(rigid):
    return monte_carlo(rigid.replace(auto_size=True), cases=80, seed=2, workers=0)


def test_outcome_shares_add_up(odds):
    assert odds.cases == 80 and odds.complete
    assert list(odds.outcomes) == list(STUDY_OUTCOMES)
    assert sum(s.count for s in odds.outcomes.values()) == 80
    for share in odds.outcomes.values():
        assert share.p == share.count / 80 and share.ci95[0] <= share.p <= share.ci95[1]
    assert odds.outcomes["break"].count > 0 and odds.outcomes["escape"].count > 0  # a design with no margin at all


def test_one_tether_flies_every_case(odds):
    diameters = odds.table.column("flown_tether_diameter_m")
    assert np.all(diameters == diameters[0])  # auto_size: sized once, nominally, not per dispersed case


def test_percentiles_and_json_shape(odds):
    for column, levels in odds.percentiles.items():
        values = list(levels.values())
        assert list(levels) == ["p1", "p5", "p50", "p95", "p99"]
        assert values == sorted(values), column
    data = odds.to_dict()
    assert data["cases"] == 80 and data["seed"] == 2
    assert data["outcomes"]["captured"].keys() == {"count", "p", "ci95"}


@pytest.fixture(scope="module")
def held_odds(rigid):
    """A tether that never breaks, on the knife edge of e_f = 1: captures with apoapses on both sides of Mars'
    sphere of influence (the default limit)."""
    return monte_carlo(rigid.replace(strength_factor=3.0), cases=40, seed=1, workers=0)


def test_success_is_reported_beside_the_outcomes(held_odds):
    from tetherviz.core.result import apoapsis_within, is_success

    limit = held_odds.table.spec.base.body.sphere_of_influence_m
    rows = held_odds.table.rows()
    expected = [is_success(r["outcome"], apoapsis_within(r["apoapsis_radius_m"], limit)) for r in rows]
    assert [r["success"] for r in rows] == expected
    assert 0 < held_odds.success.count < held_odds.outcomes["captured"].count  # captured is not enough
    assert held_odds.success.ci95 == wilson_interval(held_odds.success.count, 40)
    assert held_odds.to_dict()["success"] == {
        "count": sum(expected),
        "p": sum(expected) / 40,
        "ci95": list(wilson_interval(sum(expected), 40)),
    }


def test_a_study_file_written_before_success_still_reads(held_odds, tmp_path):
    """An older table has no `success` column: read_study computes it from the outcome and the apoapsis."""
    import pyarrow.parquet as pq

    from tetherviz.study import read_study

    held_odds.table.to_parquet(tmp_path / "new.parquet")
    old = pq.read_table(tmp_path / "new.parquet")
    pq.write_table(old.drop_columns(["success"]).replace_schema_metadata(old.schema.metadata), tmp_path / "old.parquet")
    read = read_study(tmp_path / "old.parquet")
    assert read.complete and read.results_equal(held_odds.table)


def test_a_study_file_with_the_column_names_of_earlier_versions_still_reads(held_odds, tmp_path):
    """The as-flown diameter was the column `diameter_m`, now `flown_tether_diameter_m` beside the input's name."""
    import pyarrow.parquet as pq

    from tetherviz.study import read_study
    from tetherviz.study._table import RENAMED_COLUMNS

    held_odds.table.to_parquet(tmp_path / "new.parquet")
    new = pq.read_table(tmp_path / "new.parquet")
    earlier = {today: old for old, today in RENAMED_COLUMNS.items()}
    old = new.rename_columns([earlier.get(name, name) for name in new.column_names])
    pq.write_table(old.replace_schema_metadata(new.schema.metadata), tmp_path / "old.parquet")
    read = read_study(tmp_path / "old.parquet")
    assert read.complete and read.results_equal(held_odds.table)
