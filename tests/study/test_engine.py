"""Flying studies: the same table for any worker count or chunk size, failed cases as rows, cancel,
the numba kernels loaded once per worker, and the Parquet/CSV files."""

import subprocess
import sys

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from tetherviz._version import __version__
from tetherviz.core.presets import to_toml
from tetherviz.study import (
    Dispersion,
    StudyFileError,
    StudySpec,
    load_dispersions,
    open_engine,
    parse_axis,
    read_study,
    run_study,
)
from tetherviz.study._engine import kernel_cache_stats
from tetherviz.study._montecarlo import summarise


@pytest.fixture(scope="module")
def spec(rigid):
    return StudySpec.random(rigid, load_dispersions(), 40, seed=11)


@pytest.fixture(scope="module")
def serial(spec):
    return run_study(spec, workers=0)


def test_serial_table_has_a_row_per_case(serial, spec):
    assert serial.complete and len(serial) == spec.cases
    assert serial.column("case").tolist() == list(range(spec.cases))
    assert sum(serial.outcome_counts().values()) == spec.cases
    for row in serial.rows()[:5]:
        assert row.keys() >= {
            "alpha0_deg",
            "density_factor",
            "outcome",
            "e_final",
            "max_tension_over_breaking_load",
            "min_tension_N",
            "clearance_m",
            "tether_mass_kg",
            "compute_time_s",
            "error",
        }
        assert row["max_tension_over_breaking_load"] == pytest.approx(row["max_tension_N"] / row["breaking_load_N"])


@pytest.mark.distributed
def test_local_cluster_gives_the_serial_table_for_any_workers_and_chunks(spec, serial):
    with open_engine(workers=2) as engine:
        assert engine.workers == 2
        before = engine.client.run(kernel_cache_stats)
        tables = [run_study(spec, engine=engine, chunk_size=size) for size in (1, 7, 40)]
        after = engine.client.run(kernel_cache_stats)
        addresses = list(engine.client.scheduler_info()["workers"])
    assert all(address.startswith("tcp://127.0.0.1:") for address in addresses)
    for table in tables:
        assert table.complete and table.results_equal(serial)
    # the kernels were loaded once per worker by the warm-up (the prebuilt module, or numba's JIT kernels
    # loaded or compiled); no case loaded or compiled them again
    assert before == after
    assert all(stats["ahead_of_time"] or stats["loaded"] + stats["compiled"] > 0 for stats in before.values())
    with open_engine(workers=1) as engine:
        assert run_study(spec, engine=engine).results_equal(serial)


def test_no_case_pays_for_compilation(serial, spec):
    """Once the kernels are loaded (by the serial run), a study's cases compile nothing: numba signals each
    compilation, never a load from its cache (a timing bound on the cases would also catch a busy machine)."""
    from numba.core import event

    compiled = []

    class Compiles(event.Listener):
        def on_start(self, started):
            compiled.append(started.data)

        def on_end(self, ended):
            pass

    with event.install_listener("numba:compile", Compiles()):
        again = run_study(spec, workers=0)
    assert again.results_equal(serial) and compiled == []


def test_failed_cases_become_rows_with_their_error(rigid):
    points = [{"periapsis_radius_m": 3000e3}, {"periapsis_radius_m": rigid.periapsis_radius_m}]
    table = run_study(StudySpec.explicit(rigid, points), workers=0)
    below, flown = table.rows()
    assert below["outcome"] == "error" and below["error"].startswith("ParameterError: periapsis_radius_m")
    assert below["e_final"] is None and below["periapsis_radius_m"] == 3000e3
    assert flown["error"] is None and flown["outcome"] == "break"

    too_thin = run_study(StudySpec.grid(rigid, [parse_axis("density_factor=0.01:0.01:1")], trim=True), workers=0)
    assert too_thin.complete and too_thin.rows()[0]["error"].startswith("TrimError")


@pytest.mark.parametrize("workers", [0, 1])
def test_a_draw_that_cannot_be_made_is_its_cases_error_row(rigid, workers):
    wild = Dispersion("density_factor", "lognormal", 300.0, relative=True)  # exp(300 z) overflows for |z| > 2.37
    table = run_study(StudySpec.random(rigid, [wild], 400, seed=2), workers=workers)
    assert table.complete and table.column("case").tolist() == list(range(400))
    errors = [e for e in table.column("error") if e]
    overflow = [row for row in table.rows() if (row["error"] or "").startswith("OverflowError")]
    assert overflow and all(row["density_factor"] is None and row["outcome"] == "error" for row in overflow)
    assert any(e.startswith("ParameterError: density_factor") for e in errors)  # drawn, outside its range
    assert len(errors) < 400 and table.outcome_counts()["error"] == len(errors)  # the few near 1 flew


def test_cancel_returns_the_finished_rows_marked_incomplete(spec):
    seen = []
    table = run_study(spec, workers=0, progress=seen.append, cancel=lambda: len(seen) > 5)
    assert not table.complete and table.stopped == "cancelled"
    assert 0 < len(table) < spec.cases
    assert table.column("case").tolist() == list(range(len(table)))
    assert seen[-1].done == len(table) and seen[-1].total == spec.cases


def test_parquet_keeps_preset_spec_seed_and_version(serial, spec, tmp_path):
    path = serial.to_parquet(tmp_path / "mc.parquet")
    meta = pq.read_schema(path).metadata
    assert meta[b"tetherviz.base_preset"].decode() == to_toml(spec.base)
    assert meta[b"tetherviz.seed"] == b"11" and meta[b"tetherviz.version"] == __version__.encode()
    assert meta[b"tetherviz.complete"] == b"true"
    again = read_study(path)
    assert again.spec == spec and again.complete and again.table.equals(serial.table)
    csv = serial.to_csv(tmp_path / "mc.csv").read_text().splitlines()
    assert csv[0].startswith('"case","alpha0_deg"') and len(csv) == spec.cases + 1
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temporary files left


@pytest.mark.distributed
def test_a_script_without_the_main_guard_is_told_what_to_write(tmp_path):
    script = tmp_path / "study_without_guard.py"
    script.write_text("from tetherviz.study import open_engine\nwith open_engine(workers=1) as engine:\n    pass\n")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode == 1
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith("tetherviz.study._engine.EngineError: workers: the embedded cluster's worker processes")
    assert 'if __name__ == "__main__":' in last and "workers=0" in last


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", "not a readable Parquet file (.*Parquet file size is 0 bytes)"),
        ("truncated", "not a readable Parquet file"),
        ("foreign", r"not a tetherviz study table \(no tetherviz.base_preset in its metadata\)"),
        ("damaged", r"its study metadata is damaged \(Expecting property name"),
        ("columns", "its columns are not those of the study its metadata describes"),
    ],
)
def test_a_file_that_is_not_a_study_table_is_one_line(serial, tmp_path, content, message):
    path = tmp_path / "x.parquet"
    written = pq.read_table(serial.to_parquet(tmp_path / "mc.parquet"))
    if content == "truncated":
        content = (tmp_path / "mc.parquet").read_bytes()[:-100]
    elif content == "foreign":
        pq.write_table(pa.table({"a": [1, 2]}), path)
    elif content == "damaged":
        pq.write_table(written.replace_schema_metadata({**written.schema.metadata, b"tetherviz.spec": b"{x"}), path)
    elif content == "columns":
        pq.write_table(written.drop_columns(["e_final"]), path)
    if isinstance(content, bytes):
        path.write_bytes(content)
    with pytest.raises(StudyFileError, match=f"^{path}: {message}") as error:
        read_study(path)
    assert "\n" not in str(error.value)
    with pytest.raises(StudyFileError, match=f"^{tmp_path / 'missing.parquet'}: no such file$"):
        read_study(tmp_path / "missing.parquet")


def test_complete_only_with_every_case_and_no_engine_error(serial, spec, tmp_path):
    written = pq.read_table(serial.to_parquet(tmp_path / "mc.parquet"))  # its metadata says complete
    pq.write_table(written.slice(0, 30), tmp_path / "short.parquet")
    short = read_study(tmp_path / "short.parquet")
    assert not short.complete and short.stopped == f"30 rows for {spec.cases} cases"

    # as an older tetherviz wrote a study whose scheduler was lost: the chunks never flown as error rows
    lost = "FutureCancelledError: fly_cases-1 cancelled for reason: scheduler-connection-lost."
    error = pa.array([None] * 25 + [lost] * 15, type=pa.string())
    outcome = pa.array(written.column("outcome").to_pylist()[:25] + ["error"] * 15, type=pa.string())
    old = written.set_column(written.schema.get_field_index("error"), "error", error)
    old = old.set_column(old.schema.get_field_index("outcome"), "outcome", outcome)
    pq.write_table(old, tmp_path / "old.parquet")
    table = read_study(tmp_path / "old.parquet")
    assert not table.complete and table.engine_lost and len(table) == 25
    assert table.stopped == "engine lost: 15 rows of the cluster's errors dropped, 25 kept"
    odds = summarise(table)  # shares of the flown cases only
    assert odds.outcomes["error"].count == 0 and sum(s.count for s in odds.outcomes.values()) == 25


def test_ctrl_c_while_the_workers_start_is_an_interrupt_not_dasks_assertion(monkeypatch):
    """dask's LocalCluster, interrupted while its workers start, closes them and asserts on a half-started one:
    the engine says it was interrupted."""
    import distributed

    from tetherviz.study import _engine

    def failed_start(**options):
        raise AssertionError("Status.init")

    def interrupted_start(**options):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt:
            raise AssertionError("Status.init")  # noqa: B904 (dask's own clean-up raises it so)

    monkeypatch.setattr(distributed, "LocalCluster", interrupted_start)
    with pytest.raises(KeyboardInterrupt):
        _engine._local_cluster(1, False)
    monkeypatch.setattr(distributed, "LocalCluster", failed_start)
    with pytest.raises(AssertionError):  # an assertion of dask's with no Ctrl-C behind it stays one
        _engine._local_cluster(1, False)
