"""The kernels built ahead of time: the JIT's numbers, no numba in a command, built once, fallbacks."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from tetherviz import load_preset, simulate, with_rods
from tetherviz.cli import _common
from tetherviz.core import _ahead_of_time, _compiled

CASES = (("mars-matched", 1), ("mars-matched", 3), ("jupiter-unmatched", 10))
SUMMARY_FIELDS = ("max_tension_N", "min_tension_N", "max_normal_at_orbiter_N", "e_final", "clearance_m")

# Flies CASES with the kernels the environment chooses and prints their kind, imports and summaries.
FLY = f"""
import json, sys
from tetherviz import load_preset, simulate, with_rods
from tetherviz.core import _compiled
rows = [simulate(with_rods(load_preset(name), rods)).summary for name, rods in {CASES!r}]
print(json.dumps({{
    "kind": _compiled.kind(),
    "numba": "numba" in sys.modules,
    "summaries": [[getattr(s, field) for field in {SUMMARY_FIELDS!r}] for s in rows],
}}))
"""


def fly_in_a_process(**environment) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", FLY], env=dict(os.environ, **environment), capture_output=True, text=True
    )
    assert done.returncode == 0, f"the flight with {environment} failed:\n{done.stderr[-3000:]}"
    return json.loads(done.stdout)


def test_the_suite_runs_the_kernels_it_was_asked_for():
    """The fast lane runs the kernels built ahead of time; the JIT lane (tools/check.sh) numba's JIT."""
    simulate(load_preset("mars-matched"))
    if _compiled.forced_jit():
        assert _compiled.kind() == _compiled.JIT and _compiled.jit_loaded()
        return
    assert _ahead_of_time.build_failure() is None, _ahead_of_time.build_failure()
    assert _compiled.kind() == _compiled.AHEAD_OF_TIME  # conftest built them before the first simulation


# Compiles a flight's kernels afresh (numba shows the code of no kernel it loaded from its cache) and prints, for
# every kernel compiled with the KERNEL options, the calls to numba's reference counters in its code.
COUNT_REFERENCES = r"""
import json, re
from tetherviz import load_preset, simulate, with_rods
from tetherviz.core import _kernels
simulate(with_rods(load_preset("mars-matched"), 3).replace(spring="unstretched", atmosphere_table="mars-exponential"))
uncounted = {n for n in dir(_kernels) if getattr(getattr(_kernels, n), "targetoptions", {}).get("_nrt") is False}
counted = {}
for entry in (_kernels.integrate, _kernels.recover_frames):  # their code holds every kernel they call
    for function in "".join(entry.inspect_llvm().values()).split("\ndefine ")[1:]:
        mangled = re.search(r"@\W?\w+_kernels(\d+)(\w+)", function.split("\n", 1)[0])
        name = mangled.group(2)[: int(mangled.group(1))] if mangled else ""
        if name in uncounted:
            counted[name] = counted.get(name, 0) + function.count("@NRT_incref(") + function.count("@NRT_decref(")
print(json.dumps(counted))
"""


def test_the_jit_kernels_count_no_references(tmp_path):
    """Every kernel compiled with the KERNEL options calls neither of numba's reference counters (`_nrt=False`
    honoured), and the hot ones are such kernels."""
    if not _compiled.forced_jit():
        pytest.skip("the JIT lane (TETHERVIZ_KERNELS=jit, tools/check.sh) checks the JIT kernels")
    done = subprocess.run(
        [sys.executable, "-c", COUNT_REFERENCES],
        env=dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path)),
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    counted = json.loads(done.stdout)
    assert {"derivative", "attempt_step", "sample_state", "recover_frame", "prepare_dense_output"} <= set(counted)
    assert counted == dict.fromkeys(counted, 0)


def test_both_kinds_of_kernels_give_the_same_numbers_and_only_the_jit_imports_numba():
    ahead = fly_in_a_process(TETHERVIZ_KERNELS="auto")
    jit = fly_in_a_process(TETHERVIZ_KERNELS="jit")
    assert (ahead["kind"], ahead["numba"]) == (_compiled.AHEAD_OF_TIME, False)
    assert (jit["kind"], jit["numba"]) == (_compiled.JIT, True)
    # the same source compiled twice: on some CPUs the two compilers round differently (1.5e-13 seen in CI),
    # so rounding is allowed, a hundred times inside the integrator's tolerance, and nothing else
    tolerance = load_preset("mars-matched").tolerance
    for ahead_row, jit_row in zip(ahead["summaries"], jit["summaries"], strict=True):
        assert ahead_row == pytest.approx(jit_row, rel=tolerance / 100, abs=1e-6)
    here = [[getattr(simulate(with_rods(load_preset(n), r)).summary, f) for f in SUMMARY_FIELDS] for n, r in CASES]
    assert here == ahead["summaries"]  # and this process (ahead of time too) agrees


def test_a_command_starts_without_numba_scipy_or_dask():
    script = (
        "import sys\nfrom tetherviz.cli import main\ncode = main(['simulate', 'mars-matched', '--json'])\n"
        "print([m for m in ('numba', 'scipy', 'distributed', 'matplotlib') if m in sys.modules], code, file=sys.stderr)"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert done.stderr.strip().splitlines()[-1] == "[] 0"  # numba costs 0.7 s to start, dask 0.5 s, scipy 0.2 s
    assert json.loads(done.stdout)["e_final"] == simulate(load_preset("mars-matched")).summary.e_final


@pytest.mark.cli
def test_the_first_command_prepares_the_fast_start_and_the_next_one_uses_it(tmp_path):
    environment = dict(os.environ, TETHERVIZ_CACHE_DIR=str(tmp_path / "cache"))
    command = ["tetherviz", "simulate", "mars-matched", "--json"]
    first, second = (subprocess.run(command, env=environment, capture_output=True, text=True) for _ in range(2))
    assert first.returncode == second.returncode == 0
    assert "preparing a fast start for later commands" in first.stderr
    assert "fast start" not in second.stderr
    results = [{k: v for k, v in json.loads(done.stdout).items() if k != "compute_time_s"} for done in (first, second)]
    assert results[0] == results[1]
    built = list((tmp_path / "cache").glob("*/_tetherviz_kernels*"))
    assert len(built) == 1 and not list((tmp_path / "cache").glob(".building-*"))  # nothing half-written left
    forced = subprocess.run(command, env=dict(environment, TETHERVIZ_KERNELS="jit"), capture_output=True)
    assert forced.returncode == 0 and b"fast start" not in forced.stderr


def test_a_failed_build_is_recorded_and_not_tried_again(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("TETHERVIZ_CACHE_DIR", str(tmp_path))

    def no_compiler():
        raise RuntimeError("unable to find a C compiler")

    monkeypatch.setattr(_ahead_of_time, "build", no_compiler)
    assert _ahead_of_time.main() == 1
    assert _ahead_of_time.build_failure() == "RuntimeError: unable to find a C compiler"
    assert not _ahead_of_time.worth_building()
    monkeypatch.setattr(_compiled, "jit_loaded", lambda: True)
    capsys.readouterr()
    _common.prepare_fast_start("simulate")
    assert capsys.readouterr().err == ""  # recorded: not tried again after every command


def test_a_build_that_fails_in_its_process_is_said_in_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("TETHERVIZ_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(_compiled, "jit_loaded", lambda: True)
    monkeypatch.delenv("TETHERVIZ_KERNELS", raising=False)
    failed = subprocess.CompletedProcess(
        [], 1, "", "Traceback (most recent call last):\nOSError: No space left on device\n"
    )
    monkeypatch.setattr(_common.subprocess, "run", lambda *args, **kwargs: failed)
    _common.prepare_fast_start("simulate")
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines[0].startswith("tetherviz simulate: preparing a fast start")
    assert lines[1] == (
        "tetherviz simulate: fast start not prepared (OSError: No space left on device); "
        "commands work as before, loading numba each time"
    )


def test_a_stale_or_damaged_module_is_not_loaded(tmp_path, monkeypatch):
    monkeypatch.setenv("TETHERVIZ_CACHE_DIR", str(tmp_path))
    assert _ahead_of_time.load() is None  # nothing built for this key here
    damaged = _ahead_of_time.module_path()
    damaged.parent.mkdir(parents=True)
    damaged.write_bytes(b"not a shared object")
    assert _ahead_of_time.load() is None  # the JIT kernels are used instead
    assert not damaged.exists()  # removed, so that the next command builds it again
    monkeypatch.setattr(_ahead_of_time, "SOURCES", (*_ahead_of_time.SOURCES, "params.py"))
    _ahead_of_time.key.cache_clear()
    assert _ahead_of_time.module_path() != damaged  # any change of what the kernels are made from: a new key
    _ahead_of_time.key.cache_clear()  # back to this process's key once SOURCES is restored


def test_a_cache_that_cannot_be_written_is_said_without_trying_a_build(tmp_path, monkeypatch, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    monkeypatch.setenv("TETHERVIZ_CACHE_DIR", str(blocker / "cache"))
    monkeypatch.setattr(_compiled, "jit_loaded", lambda: True)
    monkeypatch.delenv("TETHERVIZ_KERNELS", raising=False)
    monkeypatch.setattr(_common.subprocess, "run", lambda *args, **kwargs: pytest.fail("a build was started"))
    _common.prepare_fast_start("simulate")
    assert capsys.readouterr().err.startswith("tetherviz simulate: no fast start: cannot write")


@pytest.mark.cli
def test_a_bad_kernels_choice_is_one_line_naming_the_variable():
    done = subprocess.run(
        ["tetherviz", "simulate", "mars-matched"],
        env=dict(os.environ, TETHERVIZ_KERNELS="fast"),
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr == (
        "tetherviz simulate: error: TETHERVIZ_KERNELS: 'fast' is not one of the allowed values: auto, jit\n"
    )


@pytest.mark.parametrize("command", [["sweep", "--vary", "spin_rate_rad_s=0.1:0.2:2"], ["corridor"], ["montecarlo"]])
def test_a_study_whose_workers_loaded_the_jit_prepares_the_fast_start(command, tmp_path, monkeypatch, capsys):
    from tetherviz.cli import build_parser

    args = build_parser().parse_args([*command, "mars-matched"])
    assert args.simulates_on_workers  # main() passes this on: the workers, not this process, simulated
    monkeypatch.setenv("TETHERVIZ_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("TETHERVIZ_KERNELS", raising=False)
    started = []
    built = subprocess.CompletedProcess([], 0, "", "")
    monkeypatch.setattr(_common.subprocess, "run", lambda argv, **kwargs: started.append(argv) or built)
    _common.prepare_fast_start(args.command, on_workers=args.simulates_on_workers)
    assert started == [_ahead_of_time.build_command()]  # this process ran the built kernels: only the flag says so
    assert "preparing a fast start" in capsys.readouterr().err


def test_a_build_keeps_the_newest_builds_of_other_installs(tmp_path, monkeypatch):
    monkeypatch.setenv("TETHERVIZ_CACHE_DIR", str(tmp_path))
    others = []
    for age in range(6):  # six other installs' builds, the first the newest
        build = tmp_path / f"key{age}"
        build.mkdir()
        os.utime(build, (1e9 - age, 1e9 - age))
        others.append(build)
    ours = tmp_path / "ours"
    ours.mkdir()
    os.utime(ours, (1.0, 1.0))  # older than all: it is kept anyway
    (tmp_path / ".building-x").mkdir()  # a build under way elsewhere
    _ahead_of_time.remove_old_builds(keep=ours)
    kept = sorted(p.name for p in tmp_path.iterdir())
    assert kept == sorted([".building-x", "ours", *(b.name for b in others[: _ahead_of_time.KEPT_BUILDS - 1])])
