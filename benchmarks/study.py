"""Speed of studies: maneuvers per second, serially and on Dask, and what a bigger cluster would do.

    python benchmarks/study.py [--repeats 3] [--cases 400] [--monte-carlo 10000]

Side by side, medians of `--repeats` runs after a warm-up run:
- throughput of a Monte Carlo study of the Mars matched optimum (default dispersions, 1 s output
  steps), rigid and 3 rods: a serial loop in this process against the embedded LocalCluster with
  1 and 2 worker processes (cluster start-up not counted). Target on 2 cores: 2 workers reach at
  least 80 % of twice the serial rate;
- a 10,000-case rigid Monte Carlo, end to end as `tetherviz montecarlo` runs it (cluster start-up
  included). Target: 60 s or less;
- the overhead of one task: a study flown one case per task against the same study in chunks of
  50 (1 worker), and the rate of empty tasks the scheduler sustains. From them, an estimate of
  the cases per second of a 100-core cluster and the chunk size that keeps overhead under 5 %.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from tetherviz import load_preset
from tetherviz.study import StudySpec, load_dispersions, monte_carlo, open_engine, run_study

CLUSTER_CORES = 100
OVERHEAD_BUDGET = 0.05


def _noop(i):
    return i


def median_rate(spec: StudySpec, engine, repeats: int, chunk_size=None) -> float:
    """Median cases per second over `repeats` runs, after one warm-up run."""
    run_study(spec, engine=engine, chunk_size=chunk_size)
    seconds = []
    for _ in range(repeats):
        started = time.perf_counter()
        run_study(spec, engine=engine, chunk_size=chunk_size)
        seconds.append(time.perf_counter() - started)
    return spec.cases / statistics.median(seconds)


def throughput(base, cases: int, repeats: int) -> dict:
    rows = {}
    for label, maneuver in (("rigid", base), ("3 rods", base.replace(rods=3, spring="unstretched"))):
        spec = StudySpec.random(maneuver, load_dispersions(), cases, seed=1)
        with open_engine(workers=0) as serial:
            rates = {"serial": median_rate(spec, serial, repeats)}
        for workers in (1, 2):
            with open_engine(workers=workers) as engine:
                rates[f"{workers} worker{'s' if workers > 1 else ''}"] = median_rate(spec, engine, repeats)
        rows[label] = rates
    return rows


def task_overhead(base, cases: int, repeats: int) -> tuple[float, float, float]:
    """(seconds of overhead per task, seconds per case, empty tasks per second the scheduler sustains)."""
    spec = StudySpec.random(base, load_dispersions(), cases, seed=2)
    with open_engine(workers=1) as engine:
        one_per_task = cases / median_rate(spec, engine, repeats, chunk_size=1)
        chunked = cases / median_rate(spec, engine, repeats, chunk_size=50)
        client = engine.client
        client.gather(client.map(_noop, range(200), pure=False))
        started = time.perf_counter()
        client.gather(client.map(_noop, range(2000), pure=False))
        noop_rate = 2000 / (time.perf_counter() - started)
    tasks_saved = cases - math.ceil(cases / 50)
    return max(0.0, (one_per_task - chunked) / tasks_saved), chunked / cases, noop_rate


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cases", type=int, default=600, help="cases per throughput run")
    parser.add_argument("--monte-carlo", type=int, default=10_000, help="cases of the end-to-end Monte Carlo")
    args = parser.parse_args()
    base = load_preset("mars-matched")

    rows = throughput(base, args.cases, args.repeats)
    print(
        f"throughput, maneuvers per second (Monte Carlo of {base.name}, {args.cases} cases, median of {args.repeats}):"
    )
    print(f"  {'model':<8}{'serial':>10}{'1 worker':>11}{'2 workers':>11}   2 workers / (2 x serial)")
    for label, rates in rows.items():
        ratio = rates["2 workers"] / (2 * rates["serial"])
        print(
            f"  {label:<8}{rates['serial']:>10.1f}{rates['1 worker']:>11.1f}{rates['2 workers']:>11.1f}"
            f"   {100 * ratio:.0f} %  (target >= 80 %: {'met' if ratio >= 0.8 else 'NOT met'})"
        )

    started = time.perf_counter()
    result = monte_carlo(base, args.monte_carlo, seed=0)
    seconds = time.perf_counter() - started
    print(
        f"{args.monte_carlo}-case rigid Monte Carlo on the default LocalCluster, start-up included: {seconds:.1f} s "
        f"(target <= 60 s: {'met' if seconds <= 60 else 'NOT met'}); captured "
        f"{100 * result.outcomes['captured'].p:.1f} %"
    )

    overhead, per_case, noop_rate = task_overhead(base, max(200, args.cases // 2), args.repeats)
    chunk = math.ceil(overhead / (OVERHEAD_BUDGET * per_case))
    scheduler_chunk = math.ceil(CLUSTER_CORES / (per_case * noop_rate))  # tasks/s the scheduler must hand out
    chunk = max(1, chunk, scheduler_chunk)
    rate = CLUSTER_CORES / (per_case + overhead / chunk)
    print(
        f"per-task overhead {1e3 * overhead:.2f} ms against {1e3 * per_case:.2f} ms per rigid case "
        f"(1 worker); the scheduler here hands one worker {noop_rate:,.0f} empty tasks/s (a round trip each: "
        "a lower bound of what it can schedule)"
    )
    print(
        f"estimate for a {CLUSTER_CORES}-core cluster: chunks of >= {chunk} cases keep the overhead under "
        f"{100 * OVERHEAD_BUDGET:.0f} % and the scheduler under {CLUSTER_CORES / (chunk * per_case):,.0f} tasks/s; "
        f"about {rate:,.0f} rigid cases/s ({3600 * rate / 1e6:.1f} million an hour)"
    )


if __name__ == "__main__":
    main()
