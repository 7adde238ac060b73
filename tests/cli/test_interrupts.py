"""Ctrl-C stops every command: exit 130, one line saying what was kept, partial output marked."""

from __future__ import annotations

from tetherviz import load_preset


def test_optimize_keeps_its_best_point_marked_partial(interrupt, tmp_path):
    target = tmp_path / "best.toml"
    code, out, err, took = interrupt(
        "evaluation", "optimize", "mars-matched", "--rods", "3", "--max-evaluations", "400", "-o", target
    )
    assert code == 130, err
    assert "Traceback" not in err and "interrupted: after" in err and "marked PARTIAL" in err
    assert "PARTIAL" in load_preset(target).name and "not an optimum" in load_preset(target).description
    assert took < 15


def test_simulate_stops_and_writes_nothing(interrupt, tmp_path):
    target = tmp_path / "h.csv"
    code, out, err, took = interrupt(
        "flying",
        "simulate",
        "mars-matched",
        "--rods",
        "100",
        "--set",
        "tolerance=1e-13",
        "--set",
        "start_before_periapsis_s=1000",  # a run of several seconds: long enough to interrupt
        "--csv",
        target,
    )
    assert code == 130, err
    assert err.strip().splitlines()[-1] == "tetherviz simulate: interrupted: stopped; nothing written"
    assert not target.exists() and not list(tmp_path.iterdir()) and took < 15


def test_reproduce_stops_at_the_first_ctrl_c(interrupt, tmp_path):
    target = tmp_path / "r.md"
    code, out, err, took = interrupt("2. Rigid minimum-mass optimisation", "reproduce", "-o", target)
    assert code == 130, err
    assert "Traceback" not in err and "no report written" in err
    assert "reproduce: 3." not in err  # it did not carry on with the next part
    assert not list(tmp_path.iterdir()) and took < 15
