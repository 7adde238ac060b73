"""Heating in studies: an overheated case is its own outcome in the table, its counts and odds, with the tether's
peak temperature as a column; a table written before the heating columns still reads."""

import math

import pyarrow.parquet as pq
import pytest

from tetherviz import load_preset
from tetherviz.study import STUDY_OUTCOMES, StudySpec, parse_axis, read_study, run_study
from tetherviz.study._montecarlo import summarise


@pytest.fixture(scope="module")
def heated_table():
    """The published Mars design, strong enough not to break, its tether keeping 20 % to 100 % of the flow's energy."""
    design = load_preset("mars-matched").replace(heating="on", strength_factor=1.1)
    return run_study(StudySpec.grid(design, [parse_axis("tether_accommodation=0.2:1:3")]), workers=0)


def test_an_overheated_case_is_counted_as_overheat(heated_table):
    """Graphite's limit is 673 K: the free-molecular upper bound (accommodation 1) exceeds it, 0.2 and 0.6 do not."""
    rows = heated_table.rows()
    assert [r["outcome"] for r in rows] == ["captured", "captured", "overheat"]
    temperatures = [r["peak_tether_temperature_K"] for r in rows]
    assert temperatures == sorted(temperatures) and temperatures[1] < 673.0 < temperatures[2]
    assert not rows[2]["success"] and all(r["peak_probe_heat_rate_W_m2"] > 0 for r in rows)
    assert heated_table.outcome_counts()["overheat"] == 1 and "overheat" in STUDY_OUTCOMES
    odds = summarise(heated_table)
    assert odds.outcomes["overheat"].count == 1 and odds.outcomes["captured"].count == 2


def test_a_table_from_before_heating_reads_with_the_columns_null(heated_table, tmp_path):
    heated_table.to_parquet(tmp_path / "new.parquet")
    new = pq.read_table(tmp_path / "new.parquet")
    old = new.drop_columns(["peak_tether_temperature_K", "peak_probe_heat_rate_W_m2"])
    pq.write_table(old.replace_schema_metadata(new.schema.metadata), tmp_path / "old.parquet")
    read = read_study(tmp_path / "old.parquet")
    assert read.complete and read.column("outcome").tolist() == heated_table.column("outcome").tolist()
    assert all(math.isnan(t) for t in read.column("peak_tether_temperature_K"))
