"""Exit codes, --check, the JSON outcome, and arguments checked like parameters (one line, before work)."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time

import pytest

from tetherviz.core._compiled import COMPILING

FAST = ["--set", "output_step_s=10"]
# A command run with every flight's wall-clock budget set to argv[1] seconds (the CLI has no option for it).
WITH_BUDGET = """
import sys
from tetherviz.cli import main
from tetherviz.core.maneuver import Budget, simulate
simulate.__defaults__ = tuple(Budget(wall_s=float(sys.argv[1])) if isinstance(d, Budget) else d for d in simulate.__defaults__)
sys.exit(main(sys.argv[2:]))
"""


def run_with_budget(wall_s: float, *args, **env):
    command = [sys.executable, "-c", WITH_BUDGET, str(wall_s), *args]
    return subprocess.run(command, capture_output=True, text=True, timeout=600, env={**os.environ, **env})


def test_a_first_run_says_it_compiles_once_and_its_budget_counts_only_the_flight(tmp_path):
    budget_s = 2.0  # mars-matched flies in a tenth of that; numba compiles the kernels in 10 s or more
    started = time.monotonic()
    done = run_with_budget(
        budget_s, "simulate", "mars-matched", *FAST, TETHERVIZ_KERNELS="jit", NUMBA_CACHE_DIR=str(tmp_path)
    )
    assert time.monotonic() - started > budget_s  # the compilation alone outlasted the budget ...
    assert done.returncode == 0, done.stderr  # ... which the flight kept to
    assert done.stderr.count(COMPILING) == 1, done.stderr
    done = run_with_budget(
        budget_s, "simulate", "mars-matched", *FAST, TETHERVIZ_KERNELS="jit", NUMBA_CACHE_DIR=str(tmp_path)
    )
    assert done.returncode == 0 and COMPILING not in done.stderr, done.stderr  # loaded from numba's cache


def test_a_flight_over_its_budget_is_not_bad_input(tmp_path):
    done = run_with_budget(0.01, "simulate", "mars-matched", "--rods", "20")
    assert done.returncode == 4 and "stopped after" in done.stderr and "Traceback" not in done.stderr, done.stderr


def test_check_exits_3_when_not_captured_and_json_says_why(cli):
    done = cli("simulate", "mars-matched", "--set", "output_step_s=1", "--check", "--json")  # F_max 101 %: break
    data = json.loads(done.stdout)
    assert done.returncode == 3 and data["outcome"] == "break" and data["breaks"] is True
    assert "--check: the outcome is break, not a capture" in done.stderr
    done = cli("simulate", "mars-matched", "--set", "output_step_s=1", "--json")  # without --check: it ran
    assert done.returncode == 0


@pytest.mark.parametrize(
    "args, line",
    [
        (["optimize", "mars-matched", "--max-evaluations", "0"], "--max-evaluations: 0 is outside the allowed range"),
        (["optimize", "mars-matched", "--max-evaluations", "-3"], "--max-evaluations: -3 is outside"),
        (["optimize", "mars-matched", "--time-budget", "-5"], "--time-budget: -5 is outside the allowed range"),
        (["optimize", "mars-matched", "--model", "rigid", "--rods", "3"], "--rods: the rigid model has 1 rod"),
        (["serve", "--replay", "h.csv", "--preset", "mars-matched"], "give --replay or --preset, not both"),
        (["serve", "--replay", "h.csv"], "h.csv cannot be read as a rerun recording"),
        (["simulate", "mars-matched", "--rods", "0"], "rods: 0 is outside the allowed range [1, 100]"),
        (["simulate", "Mars-Matchd"], "(did you mean 'mars-matched'?)"),
        (["serve", "--budget", "0"], "--budget: 0 s is outside the allowed range [0.1, 3600] s"),
    ],
)
def test_bad_arguments_are_one_line_before_any_work(cli, tmp_path, args, line):
    (tmp_path / "h.csv").write_text("time_s,x\n0,1\n")
    done = cli(*args, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and line in done.stderr and "Traceback" not in done.stderr
    assert "Serving" not in done.stdout + done.stderr and "http" not in done.stdout


def test_an_explicit_busy_port_is_an_error(cli):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        done = cli("serve", "--port", port)
    assert done.returncode == 2 and f"--port: port {port} is in use" in done.stderr


@pytest.mark.parametrize("host", ["0.0.0.0", "192.168.1.20", "::", "teacher-laptop.local"])
def test_listening_beyond_this_machine_warns_that_anyone_there_can_use_it(host):
    from tetherviz.cli.serve import exposure_warning

    warning = exposure_warning(host, 8080)
    assert warning.startswith("warning:") and host in warning and "anyone" in warning and "8080" in warning


@pytest.mark.parametrize("host", ["127.0.0.1", "localhost", "::1", "127.0.0.2"])
def test_loopback_needs_no_warning(host):
    from tetherviz.cli.serve import exposure_warning

    assert exposure_warning(host, 8080) is None


def test_a_busy_default_port_moves_to_the_next(monkeypatch, capsys):
    from tetherviz.cli import serve

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        monkeypatch.setattr(serve, "DEFAULT_PORT", port)
        chosen = serve.choose_port("127.0.0.1", None)
    assert chosen > port
    assert f"port {port} is in use; using {chosen}" in capsys.readouterr().err


def test_optimize_says_no_internals(cli):
    done = cli("optimize", "mars-matched", "--max-evaluations", "3")
    assert done.returncode == 0
    text = done.stdout + done.stderr
    assert "Warning" not in text and "maxcv" not in text and "MAXFUN" not in text


def test_a_long_run_says_what_it_is_doing(monkeypatch, capsys):
    import time

    from tetherviz.cli import _common

    with _common.Heartbeat("simulate", "flying x (flexible, 40 rods, spring locked)", first_s=0.1):
        time.sleep(0.4)
    assert "tetherviz simulate: flying x (flexible, 40 rods, spring locked) ... 0 s" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, model",
    [
        (["--set", "rods=3"], "flexible, 3 rods, spring unstretched"),
        (["--rods", "3"], "flexible, 3 rods, spring unstretched"),
        (["--model", "pinned-chain", "--rods", "3"], "pinned chain, 3 rods, no spring"),
        (["--set", "rods=3", "--set", "spring=locked"], "pinned chain, 3 rods, no spring"),
        (["--model", "rigid"], "rigid"),
    ],
)
def test_the_model_flown_is_the_model_chosen_and_is_named(cli, args, model):
    done = cli("simulate", "jupiter-unmatched", *FAST, *args)
    assert done.returncode == 0, done.stderr
    assert f"model: {model}\n" in done.stdout or f"({model})" in done.stdout, done.stdout


def test_bound_to_every_interface_it_prints_an_address_other_machines_can_use():
    from tetherviz.explorer._app import address_lines, browser_hosts

    hosts = browser_hosts("0.0.0.0")
    assert hosts[0] == "127.0.0.1" and all(not host.startswith("127.") for host in hosts[1:])
    assert browser_hosts("192.168.1.20") == ["192.168.1.20"]
    lines = address_lines(["http://127.0.0.1:8080", "http://192.168.1.20:8080"], shared=True)
    assert lines[:2] == ["tetherviz explorer: http://127.0.0.1:8080", "  from other machines: http://192.168.1.20:8080"]
    # an audience's watch address must point its websocket at the teacher's machine, not at its own loopback
    assert lines[-1].strip() == "http://192.168.1.20:8080/?websocket=ws://192.168.1.20:8080/watch"
