"""A real cluster of separate processes: `dask scheduler` and two `dask worker`s on 127.0.0.1."""

import re
import subprocess

import numpy as np
import pytest
from waiting import wait_until

from tetherviz.study import (
    EngineError,
    StudySpec,
    _engine,
    design_map,
    load_dispersions,
    open_engine,
    read_study,
    run_study,
)
from tetherviz.study._engine import require_whole
from tetherviz.study._montecarlo import summarise

pytestmark = pytest.mark.distributed
# How the client hears of it: its futures cancelled, or a result's transfer broken
LOST = r"(scheduler connection lost|connection to the cluster lost \(\w+\))"


@pytest.fixture(scope="module")
def spec(rigid):
    return StudySpec.random(rigid, load_dispersions(), 120, seed=5)


@pytest.fixture(scope="module")
def serial(spec):
    return run_study(spec, workers=0)


def test_cli_on_an_existing_cluster_gives_the_serial_table(external_cluster, cli, tmp_path, rigid):
    out = tmp_path / "mc.parquet"
    done = cli(
        "montecarlo",
        "mars-matched",
        "--set",
        "output_step_s=10",
        "--cases",
        "120",
        "--seed",
        "5",
        "--scheduler",
        external_cluster.address,
        "--chunk-size",
        "8",
        "-o",
        str(out),
        "--json",
    )
    assert done.returncode == 0, done.stderr
    table = read_study(out)
    expected = run_study(table.spec, workers=0)
    assert table.spec.base == rigid and table.complete and table.results_equal(expected)


def test_a_worker_killed_mid_study_loses_no_case(external_cluster, spec, serial):
    killed = []

    def kill_one_worker(progress):
        if progress.done > 0 and not killed:  # the first chunks are back: the others are queued or running
            external_cluster.kill_worker(0)
            killed.append(progress.done)

    table = run_study(spec, scheduler=external_cluster.address, chunk_size=4, progress=kill_one_worker)
    assert killed and killed[0] <= spec.cases // 2, killed  # the kill came before half the cases were back
    assert table.complete and table.column("case").tolist() == list(range(spec.cases))  # every case, exactly once
    assert table.results_equal(serial)


def test_the_scheduler_lost_mid_study_keeps_the_finished_rows_marked_incomplete(external_cluster, spec, serial):
    killed = []

    def kill_the_scheduler(progress):
        if progress.done >= 20 and not killed:
            external_cluster.kill_scheduler()
            killed.append(progress.done)

    table = run_study(spec, scheduler=external_cluster.address, chunk_size=4, progress=kill_the_scheduler)
    assert killed and not table.complete and table.engine_lost
    assert re.fullmatch(f"engine lost: {LOST} after {len(table)} of {spec.cases} cases", table.stopped), table.stopped
    assert killed[0] <= len(table) < spec.cases and not any(table.column("error"))  # no row for a case not flown
    cases = table.column("case").tolist()
    flown = table.table.drop_columns(["compute_time_s"])
    assert flown.equals(serial.table.take(cases).drop_columns(["compute_time_s"]))  # the rows kept are as flown
    odds = summarise(table)
    assert odds.outcomes["error"].count == 0 and sum(s.count for s in odds.outcomes.values()) == len(table)


def test_cli_with_the_scheduler_lost_writes_the_rows_and_exits_4(external_cluster, cli_command, tmp_path):
    out, csv = tmp_path / "mc.parquet", tmp_path / "mc.csv"
    args = ["montecarlo", "mars-matched", "--set", "output_step_s=10", "--cases", "3000", "--seed", "11"]
    process = subprocess.Popen(
        [*cli_command, *args, "--scheduler", external_cluster.address, "-o", str(out), "--csv", str(csv)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    for line in process.stderr:  # a progress line past 0/3000 (one every 5 s): rows are finished
        if "cases" in line and not line.startswith("montecarlo: 0/"):
            break
    external_cluster.kill_scheduler()
    stdout, stderr = process.communicate(timeout=60)
    table = read_study(out)
    assert process.returncode == 4, stderr
    assert re.fullmatch(
        f"tetherviz montecarlo: error: engine lost: {LOST} after {len(table)} of 3000 cases; "
        f"the finished rows written to {re.escape(str(out))}, marked incomplete, "
        f"and to {re.escape(str(csv))}, not marked \\(CSV has no metadata\\)",  # only Parquet can carry the mark
        stderr.splitlines()[-1],
    ), stderr
    assert csv.read_text().count("\n") == len(table) + 1  # the same rows, under a header
    assert "Traceback" not in stderr and "ERROR" not in stderr
    assert f"INCOMPLETE: {len(table)} of 3000 cases (engine lost:" in stdout
    assert not table.complete and 0 < len(table) < 3000 and not any(table.column("error"))


def _lose_the_scheduler(cluster, engine, until: str):
    """Kill the scheduler and wait until the engine's client says `until` ("connecting" again, or "closed"
    after it gave up reconnecting): either way before a study's first task is sent."""
    cluster.kill_scheduler()
    wait_until(lambda: engine.client.status == until, 30, f"the client never became {until!r}")


@pytest.mark.parametrize("client_status", ["connecting", "closed"])
def test_the_scheduler_lost_before_a_study_starts_gives_an_empty_incomplete_table(
    external_cluster, spec, monkeypatch, client_status
):
    monkeypatch.setattr(_engine, "CONNECT_TIMEOUT_S", 2.0)  # how long the client tries to reconnect
    with open_engine(external_cluster.address) as engine:
        _lose_the_scheduler(external_cluster, engine, client_status)
        table = run_study(spec, engine=engine)
    assert not table.complete and len(table) == 0
    assert re.fullmatch(f"engine lost: {LOST} after 0 of {spec.cases} cases", table.stopped), table.stopped


@pytest.fixture(scope="module")
def map_grid(rigid):
    """Six points of a design map around the Mars matched optimum: about a second each."""
    return {
        "spins_rad_s": rigid.spin_rate_rad_s * np.array([0.98, 1.02]),
        "lengths_m": rigid.tether_length_m * np.array([0.97, 1.0, 1.03]),
    }


def test_the_scheduler_lost_mid_map_keeps_the_points_gathered_and_fails_the_report(external_cluster, rigid, map_grid):
    killed = []

    def kill_the_scheduler(progress):
        if progress.done > 0 and not killed:
            external_cluster.kill_scheduler()
            killed.append(progress.done)

    found = design_map(rigid, scheduler=external_cluster.address, progress=kill_the_scheduler, **map_grid)
    assert killed and not found.complete and killed[0] <= len(found.points) < 6
    assert re.fullmatch(f"engine lost: {LOST} after {len(found.points)} of 6 points", found.stopped), found.stopped
    assert all(not p.error for p in found.points) and found.to_dict()["complete"] is False
    assert np.isnan(found.grid("mass_kg")).sum() == 6 - len(found.points)  # a point not gathered is no design
    with pytest.raises(EngineError, match=f"^the design map of x: {re.escape(found.stopped)}; no report written"):
        require_whole("the design map of x", found.complete, found.stopped)


def test_the_scheduler_lost_before_a_map_starts_gives_no_points(external_cluster, rigid, map_grid, monkeypatch):
    monkeypatch.setattr(_engine, "CONNECT_TIMEOUT_S", 2.0)
    with open_engine(external_cluster.address) as engine:
        _lose_the_scheduler(external_cluster, engine, "closed")
        found = design_map(rigid, engine=engine, **map_grid)
    assert not found.complete and found.points == []
    assert re.fullmatch(f"engine lost: {LOST} after 0 of 6 points", found.stopped), found.stopped
