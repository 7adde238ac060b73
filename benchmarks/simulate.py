"""Speed of whole maneuvers: the fast core against a straightforward solve_ivp baseline.

    python benchmarks/simulate.py [--repeats 7] [--preset mars-matched]

For the full Mars matched maneuver (start to exit, whole time history at 1 s output) it
times the numba core with a rigid, a 3-rod and a 20-rod tether (medians of several runs,
after one warm-up run that loads the compiled kernels), times the independent rigid model of
`tetherviz.core.reference` on scipy's solve_ivp (DOP853) at the loosest tolerance that is at
least as accurate as the fast path, prints the ratio, and checks the fast path against a
tight-tolerance run of itself: forces within 1e-5 relative, e_f within 1e-7.
Targets (2-core machine): rigid <= 20 ms, 3 rods <= 60 ms, 20 rods <= 600 ms.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from tetherviz import load_preset, simulate
from tetherviz.core.reference import fly_rigid_reference

TARGET_MS = {1: 20.0, 3: 60.0, 20: 600.0}
FORCE_COLUMNS = ("tension_at_orbiter_N", "tension_at_probe_N", "normal_at_orbiter_N", "normal_at_probe_N")


def median_seconds(run, repeats: int):
    """The median wall time of `run()` over `repeats` calls after a warm-up, and its last result."""
    result = run()  # warm-up: loads the cached numba kernels
    samples = []
    for _ in range(repeats):
        started = time.perf_counter()
        result = run()
        samples.append(time.perf_counter() - started)
    return statistics.median(samples), result


def force_error(history, reference_history, columns=FORCE_COLUMNS) -> float:
    """Largest force difference over the common output grid, relative to the largest tension."""
    frames = min(len(history.time_s), len(reference_history.time_s)) - 1  # the exit frames differ slightly
    scale = np.abs(reference_history.tension_at_orbiter_N).max()
    return max(
        np.abs(getattr(history, c)[:frames] - getattr(reference_history, c)[:frames]).max() / scale for c in columns
    )


def rigid_baseline(maneuver, tight, fast_error: float, repeats: int):
    """The loosest solve_ivp tolerance whose orbiter tension is as accurate as the fast path's."""
    for rtol in (1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12):
        ref = fly_rigid_reference(maneuver, rtol=rtol)
        error = force_error(ref, tight.history, ("tension_at_orbiter_N", "tension_at_probe_N"))
        if error <= max(fast_error, 1e-9):
            seconds, _ = median_seconds(lambda rtol=rtol: fly_rigid_reference(maneuver, rtol=rtol), repeats)
            return rtol, error, seconds, ref.evaluations
    raise RuntimeError("solve_ivp did not reach the fast path's accuracy")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--preset", default="mars-matched")
    args = parser.parse_args()
    base = load_preset(args.preset)
    print(
        f"{args.preset}: full maneuver, {base.output_step_s:g} s output, tolerance {base.tolerance:g}, "
        f"median of {args.repeats} runs\n"
    )
    print(
        f"{'model':>10} {'median ms':>10} {'target ms':>10} {'frames':>7} {'force err':>10} {'e_f err':>9}  within target"
    )
    rigid_error = None
    all_ok = True
    for rods in (1, 3, 20):
        m = base if rods == 1 else base.replace(rods=rods, spring="unstretched")
        seconds, run = median_seconds(lambda m=m: simulate(m), args.repeats)
        tight = simulate(m, tolerance=1e-13)
        f_err = force_error(run.history, tight.history)
        e_err = abs(run.summary.e_final - tight.summary.e_final)
        ok = seconds * 1e3 <= TARGET_MS[rods] and f_err <= 1e-5 and e_err <= 1e-7
        all_ok &= ok
        label = "rigid" if rods == 1 else f"{rods} rods"
        print(
            f"{label:>10} {seconds * 1e3:10.2f} {TARGET_MS[rods]:10.0f} {run.history.frames:7d} {f_err:10.2e} {e_err:9.1e}  {'yes' if ok else 'NO'}"
        )
        if rods == 1:
            rigid_error, rigid_seconds, rigid_tight = f_err, seconds, tight
    rtol, ref_error, ref_seconds, evaluations = rigid_baseline(base, rigid_tight, rigid_error, args.repeats)
    print(
        f"\nbaseline: solve_ivp DOP853 rigid model (numpy right-hand side), rtol {rtol:g}: "
        f"{ref_seconds * 1e3:.1f} ms, {evaluations} evaluations, force error {ref_error:.1e}"
    )
    print(
        f"speed-up of the fast rigid path over the baseline at equal or better accuracy: {ref_seconds / rigid_seconds:.1f}x"
    )
    print("all targets met" if all_ok else "SOME TARGETS MISSED")


if __name__ == "__main__":
    main()
