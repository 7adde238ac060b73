"""Benchmark of the minimum-mass optimiser (issues 3 and 10): median wall time of rigid and 3-rod
flexible optimisations, evaluations per second, and where the time goes.

    python benchmarks/optimize.py [--repeats 3]

Targets on the 2-core CI machine (issue 10): rigid <= 10 s, 3-rod flexible <= 15 s. The rigid runs
start away from the optimum (the reproduction's start); the flexible ones from the published rigid
optimum of Mars unmatched (the issue's case) and of Jupiter unmatched (the hardest flexible case:
the rigid design bends).

Every point is trimmed (Newton on alpha0); the diameter is a variable of SLSQP's, and only its
answers are sized (Broyden on alpha0 and the diameter); full trim scans run only to find the
starts. The breakdown below is of cumulative times, so the nested lines overlap their parents.
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import statistics
import time

from tetherviz import load_preset, simulate
from tetherviz.design import optimize, with_model
from tetherviz.study.reproduce import away_from_optimum

RIGID_TARGET_S, FLEXIBLE_TARGET_S = 10.0, 15.0
CASES = {  # title: (start maneuver, model, target seconds)
    "rigid (Mars matched, from -15 % l, +15 % spin, +5 km R_p)": (
        lambda: away_from_optimum(load_preset("mars-matched")),
        "rigid",
        RIGID_TARGET_S,
    ),
    "rigid (Jupiter unmatched, from -15 % l, +15 % spin, +5 km R_p)": (
        lambda: away_from_optimum(load_preset("jupiter-unmatched")),
        "rigid",
        RIGID_TARGET_S,
    ),
    "flexible 3 rods (Mars unmatched, from the rigid optimum)": (
        lambda: load_preset("mars-unmatched"),
        "flexible",
        FLEXIBLE_TARGET_S,
    ),
    "flexible 3 rods (Jupiter unmatched, from the rigid optimum)": (
        lambda: load_preset("jupiter-unmatched"),
        "flexible",
        FLEXIBLE_TARGET_S,
    ),
}

# Where the time goes: cumulative time of these functions in one profiled run.
BREAKDOWN = {
    "simulate (all maneuvers)": ("maneuver.py", "simulate"),
    "  integrator (numba)": ("dynamics.py", "advance"),
    "  force recovery, history (numba + numpy)": ("recovery.py", "add"),
    "  summary (F_max, T_min, e_f ...)": ("summary.py", "summarise"),
    "restoration: trim scans for the starts": ("optimize.py", "_restore"),
    "points: trim (Newton on alpha0)": ("optimize.py", "trim"),
    "gradients (5 extra maneuvers a point)": ("optimize.py", "gradients"),
    "answers: trim + sizing together (Broyden)": ("optimize.py", "sized"),
}


def _profile_breakdown(make, model) -> dict[str, float]:
    profiler = cProfile.Profile()
    profiler.enable()
    optimize(make(), model=model, rods=3)
    profiler.disable()
    stats = pstats.Stats(profiler).stats

    def cumulative(filename, function):
        return sum(v[3] for (f, _, name), v in stats.items() if f.endswith(filename) and name == function)

    out = {label: cumulative(*where) for label, where in BREAKDOWN.items()}
    total = cumulative("optimize.py", "optimize")
    out["optimiser (SLSQP) and bookkeeping"] = total - out["simulate (all maneuvers)"]
    return {"total (profiled)": total, **out}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start")
    for make, model, _ in CASES.values():  # compile and cache the numba kernels outside the timings
        simulate(with_model(make(), model, rods=3))
    for title, (make, model, target) in CASES.items():
        times, evals, flights, masses = [], [], [], []
        for _ in range(args.repeats):
            started = time.perf_counter()
            opt = optimize(make(), model=model, rods=3)
            times.append(time.perf_counter() - started)
            evals.append(opt.evaluations)
            flights.append(opt.simulations)
            masses.append(opt.result.summary.tether_mass_kg)
        median = statistics.median(times)
        print(f"\n{title}")
        print(
            f"  median {median:.1f} s over {args.repeats} (min {min(times):.1f}, max {max(times):.1f}); "
            f"target <= {target:.0f} s: {'met' if median <= target else 'MISSED'} ({median / target:.2f} of it)"
        )
        points_per_s = statistics.median(e / t for e, t in zip(evals, times, strict=True))
        flights_per_s = statistics.median(f / t for f, t in zip(flights, times, strict=True))
        print(
            f"  {statistics.median(evals):.0f} points, {statistics.median(flights):.0f} maneuvers: "
            f"{points_per_s:.1f} points/s, {flights_per_s:.0f} maneuvers/s; mass {masses[0]:.2f} kg, {opt.message}"
        )
        breakdown = _profile_breakdown(make, model)
        total = breakdown.pop("total (profiled)")
        print(f"  where the time goes (one profiled run, {total:.1f} s under cProfile):")
        for label, seconds in breakdown.items():
            print(f"    {label:42s} {seconds:7.2f} s  {100 * seconds / total:5.1f} %")


if __name__ == "__main__":
    main()
