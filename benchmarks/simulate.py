"""Speed of whole maneuvers against the number of rods, and the straightforward solve_ivp baseline.

    python benchmarks/simulate.py [--repeats 7] [--preset mars-matched] [--rods 1 3 20 50 100]

For the full maneuver (start to exit, whole time history at the preset's output step, read as a front end reads
it; and beside it the flight only summarised, as a study flies it, the history never read) it times
the numba core with a rigid tether and with 3, 20, 50 and 100 rods (the spring free), medians of
several runs after a warm-up run that loads the compiled kernels, and says where the time goes:
integration (which samples every accepted step), force recovery of the output frames, and the
summary; the integrator's accepted and rejected steps and right-hand sides, the cost of one
right-hand side (timed alone, in a compiled loop), and the mean step against the fastest motion
(h |lambda|, from the Jacobian at the start), which says whether stability or accuracy sets it. Every run is checked against a tight-tolerance
run of itself: forces within 1e-5 relative, e_f within 1e-7. In the same run it times the
independent rigid model of `tetherviz.core.reference` on scipy's solve_ivp (DOP853, numpy
right-hand side) at the loosest tolerance that is at least as accurate as the fast rigid path.
Last, `tetherviz simulate PRESET` as a whole process (imports included), medians of several runs,
with the kernels built ahead of time and with numba's JIT kernels (TETHERVIZ_KERNELS=jit).
The machine is shared and noisy: compare the ratios, which a busy machine moves less.
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import statistics
import subprocess
import sys
import time
from collections import defaultdict
from contextlib import contextmanager

import numpy as np
from numba import njit

from tetherviz import TetherVizError, load_preset, simulate, with_rods
from tetherviz.core import _compiled, _kernels, maneuver, recovery
from tetherviz.core import reference as rigid_reference
from tetherviz.core.dynamics import TetherSystem, build_system, initial_state

TARGET_MS = {1: 4.0, 3: 8.0, 20: 40.0, 50: 120.0, 100: 300.0}
PROCESS_TARGET_S = 0.6  # `tetherviz simulate` as a whole, imports included
FORCE_COLUMNS = ("tension_at_orbiter_N", "tension_at_probe_N", "normal_at_orbiter_N", "normal_at_probe_N")
PHASES = ("integration", "recovery", "summary")


@contextmanager
def phase_clock(patches):
    """Time the patched callables while inside: {phase: seconds}, summed over calls."""
    spent = defaultdict(float)
    originals = [(owner, name, getattr(owner, name)) for owner, name, _ in patches]

    def timed(function, phase):
        def wrapper(*args, **kwargs):
            started = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                spent[phase] += time.perf_counter() - started

        return wrapper

    for (owner, name, original), (_, _, phase) in zip(originals, patches, strict=True):
        setattr(owner, name, timed(original, phase))
    try:
        yield spent
    finally:
        for owner, name, original in originals:
            setattr(owner, name, original)


CORE_PHASES = [
    (TetherSystem, "advance", "integration"),
    (recovery.Recovery, "add", "recovery"),
    (recovery.Recovery, "history", "recovery"),
    (maneuver, "summarise", "summary"),
]
BASELINE_PHASES = [(rigid_reference.RigidDumbbell, "end_tensions", "recovery")]


def timed_runs(run, repeats: int, patches):
    """Median wall time of `run()` over `repeats` calls after a warm-up, the median of every
    phase, and the last result."""
    result = run()  # warm-up: loads the cached numba kernels
    totals, phases = [], defaultdict(list)
    for _ in range(repeats):
        with phase_clock(patches) as spent:
            started = time.perf_counter()
            result = run()
            totals.append(time.perf_counter() - started)
        for phase in {p for _, _, p in patches}:
            phases[phase].append(spent[phase])
    return statistics.median(totals), {p: statistics.median(v) for p, v in phases.items()}, result


def flown_with_history(m):
    """`m` flown and its history read, as a front end reads it (a result recovers its history when first read)."""
    result = simulate(m)
    result.history  # noqa: B018 (recovered on this read)
    return result


@njit
def _repeat_rhs(times, y, chain, rhs, dydt):
    for _ in range(times):
        _kernels.derivative(y, chain, rhs, dydt)


def rhs_seconds(m) -> float:
    """Wall time of one right-hand side at the start state (best of a few compiled loops)."""
    system = build_system(m)
    y = initial_state(system)
    args = (y, system.chain, _kernels.rhs_scratch(system.n_rods), np.empty(len(y)))
    _repeat_rhs(1, *args)
    times = max(1, 200_000 // system.n_rods)
    best = math.inf
    for _ in range(5):
        started = time.perf_counter()
        _repeat_rhs(times, *args)
        best = min(best, (time.perf_counter() - started) / times)
    return best


def fastest_mode(m) -> float:
    """|lambda| of the fastest motion at the start: the largest eigenvalue of the right-hand side's
    Jacobian (central differences), rad/s. With many rods it is an undamped bending mode."""
    system = build_system(m)
    y = initial_state(system)
    chain, rhs = system.chain, _kernels.rhs_scratch(system.n_rods)

    def f(state):
        out = np.empty(len(state))
        _kernels.derivative(state, chain, rhs, out)
        return out

    jacobian = np.empty((len(y), len(y)))
    for j in range(len(y)):
        step = np.zeros(len(y))
        step[j] = 1e-7 * max(abs(y[j]), 1.0)
        jacobian[:, j] = (f(y + step) - f(y - step)) / (2 * step[j])
    return float(np.abs(np.linalg.eigvals(jacobian)).max())


def force_error(history, reference_history, columns=FORCE_COLUMNS) -> float:
    """Largest force difference over the common output grid, relative to the largest tension."""
    frames = min(len(history.time_s), len(reference_history.time_s)) - 1  # the exit frames differ slightly
    scale = np.abs(reference_history.tension_at_orbiter_N).max()
    return max(
        np.abs(getattr(history, c)[:frames] - getattr(reference_history, c)[:frames]).max() / scale for c in columns
    )


def rigid_baseline(m, tight, fast_error: float, repeats: int):
    """The loosest solve_ivp tolerance whose tensions are as accurate as the fast path's, timed."""
    for rtol in (1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12):
        ref = rigid_reference.fly_rigid_reference(m, rtol=rtol)
        error = force_error(ref, tight.history, ("tension_at_orbiter_N", "tension_at_probe_N"))
        if error <= max(fast_error, 1e-9):
            seconds, phases, ref = timed_runs(
                lambda rtol=rtol: rigid_reference.fly_rigid_reference(m, rtol=rtol), repeats, BASELINE_PHASES
            )
            return rtol, error, seconds, phases, ref.evaluations
    raise RuntimeError("solve_ivp did not reach the fast path's accuracy")


def process_seconds(command: list[str], kernels: str, repeats: int) -> float:
    """Median wall time of `command` as a fresh process, with TETHERVIZ_KERNELS=`kernels`."""
    env = dict(os.environ, TETHERVIZ_KERNELS=kernels)
    subprocess.run(command, env=env, capture_output=True, check=True)  # warm-up: the disk caches
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        subprocess.run(command, env=env, capture_output=True, check=True)
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def whole_process(preset: str, repeats: int) -> bool:
    """Print `tetherviz simulate` as a whole process with both kinds of kernels; whether the target is met."""
    executable = shutil.which("tetherviz")
    if executable is None:
        sys.exit("the tetherviz command is not on PATH: pip install -e . first")
    command = [executable, "simulate", preset]
    print(f"\nwhole process: `tetherviz simulate {preset}`, imports included, median of {repeats} runs")
    ahead = process_seconds(command, "auto", repeats)
    jit = process_seconds(command, "jit", repeats)
    ok = ahead <= PROCESS_TARGET_S
    print(f"  kernels built ahead of time: {ahead:.2f} s (target {PROCESS_TARGET_S} s) {'yes' if ok else 'NO'}")
    print(f"  numba's JIT kernels (TETHERVIZ_KERNELS=jit): {jit:.2f} s, {jit / ahead:.1f}x as long")
    return ok


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--preset", default="mars-matched")
    parser.add_argument("--rods", type=int, nargs="+", default=list(TARGET_MS))
    args = parser.parse_args()
    base = load_preset(args.preset)
    print(
        f"{args.preset}: full maneuver, {base.output_step_s:g} s output, tolerance {base.tolerance:g}, "
        f"median of {args.repeats} runs, kernels {_compiled.kind()}; shares of the total: integration (with its "
        "per-step sampling), force recovery of the output frames, summary; every history read (summary only: "
        "not read, as a study flies)\n"
    )
    header = (
        f"{'model':>8} {'ms':>8} {'target':>7} {'accepted':>8} {'rejected':>8} {'rhs':>7} {'us/rhs':>7} "
        f"{'rhs':>5} {'integr':>6} {'recov':>6} {'summ':>5} {'h|lam|':>6} {'force err':>9} {'e_f err':>8}  ok "
        f"{'summary only ms':>15}"
    )
    print(header)
    all_ok = True
    medians = {}
    rigid = None
    for rods in args.rods:
        m = with_rods(base, rods)
        seconds, phases, run = timed_runs(lambda m=m: flown_with_history(m), args.repeats, CORE_PHASES)
        summarised, _, _ = timed_runs(lambda m=m: simulate(m), args.repeats, [])
        tight = simulate(m, tolerance=1e-13)
        f_err = force_error(run.history, tight.history)
        e_err = abs(run.summary.e_final - tight.summary.e_final)
        counts = run.extras["integrator"]
        per_rhs = rhs_seconds(m)
        mean_step = run.summary.duration_s / counts["accepted"]
        target = TARGET_MS.get(rods, math.inf)
        ok = seconds * 1e3 <= target and f_err <= 1e-5 and e_err <= 1e-7
        all_ok &= ok
        medians[rods] = seconds
        shares = " ".join(f"{phases[p] / seconds:6.0%}" for p in PHASES[:2]) + f" {phases['summary'] / seconds:5.0%}"
        label = "rigid" if rods == 1 else f"{rods} rods"
        print(
            f"{label:>8} {seconds * 1e3:8.1f} {target:7.0f} {counts['accepted']:8d} {counts['rejected']:8d} "
            f"{counts['rhs']:7d} {per_rhs * 1e6:7.2f} {counts['rhs'] * per_rhs / seconds:5.0%} {shares} "
            f"{mean_step * fastest_mode(m):6.2f} {f_err:9.1e} {e_err:8.1e}  {'yes' if ok else 'NO':3} "
            f"{summarised * 1e3:15.1f}",
            flush=True,
        )
        if rods == 1:
            rigid = (f_err, seconds, tight)
    print(
        "(us/rhs: one right-hand side alone; the rhs share is rhs x us/rhs over the total; h|lam|: the mean\n"
        " accepted step times the fastest motion's |lambda| at the start, an undamped bending mode with many rods;\n"
        " DOP853 is stable on the imaginary axis up to about 6, Dormand-Prince 5(4) only up to about 1: well\n"
        " below 6 the step is set by following that mode to the tolerance, not by stability)"
    )
    flexible = sorted(r for r in medians if r > 1)
    for low, high in zip(flexible, flexible[1:], strict=False):
        exponent = math.log(medians[high] / medians[low]) / math.log(high / low)
        print(f"scaling {low} -> {high} rods: time x{medians[high] / medians[low]:.1f}, about N^{exponent:.2f}")
    if rigid is not None:
        rigid_error, rigid_seconds, rigid_tight = rigid
        rtol, ref_error, ref_seconds, ref_phases, evaluations = rigid_baseline(
            base, rigid_tight, rigid_error, args.repeats
        )
        print(
            f"\nbaseline: solve_ivp DOP853 rigid model (numpy right-hand side), rtol {rtol:g}: "
            f"{ref_seconds * 1e3:.1f} ms, {evaluations} evaluations, {ref_seconds / evaluations * 1e6:.1f} us each, "
            f"force recovery {ref_phases['recovery'] / ref_seconds:.0%}, force error {ref_error:.1e}"
        )
        print(
            f"speed-up of the fast rigid path over the baseline at equal or better accuracy: "
            f"{ref_seconds / rigid_seconds:.1f}x"
        )
    all_ok &= whole_process(args.preset, args.repeats)
    print("all targets met" if all_ok else "SOME TARGETS MISSED")


if __name__ == "__main__":
    try:
        main()
    except TetherVizError as exc:  # a bad argument: one line naming the field, not a traceback
        sys.exit(f"simulate.py: {exc}")
    except KeyboardInterrupt:
        sys.exit("simulate.py: interrupted (it writes nothing)")
