"""Speed of the robust design: a rigid `tetherviz robust --probability 0.99` of one published case end to end,
its confirming 10,000-case Monte Carlo on a seed the search never saw, and 1 against 2 workers.

    python benchmarks/robust.py [--preset mars-matched] [--cases 1000] [--confirm 10000] [--repeats 3]
                                [--max-candidates 40] [--output-step 10] [--confirm-only]

- the search, end to end as the command runs it (embedded cluster of 2 workers, start-up included), once:
  target 10 minutes on 2 cores; its design, mass, flights and seconds per flight;
- the confirming Monte Carlo of the design (2 workers, seed + 1), end to end; its lower Wilson bound;
- where a case's time goes, serially (cProfile shares of the CPU seconds of `--cases` cases): the integration
  kernel, the history's recovery, the summary, and the rest (drawing the case, building the maneuver, the row);
- one candidate's Monte Carlo of `--cases` cases on 1 and on 2 workers (cluster start-up not counted), medians of
  `--repeats` runs after a warm-up: 2 workers should be at least 90 % as fast as twice 1 worker;
- the cost of the jettison guidance (`--guidance-cost-only` runs just this): the guided search's first design
  flown serially on the same dispersed cases with guidance off and on, side by side in one run, medians of
  `--repeats` runs of all cases: target at most 5 times the unguided flight.
Flights use 10 s output steps by default (the summary, peaks and final orbit, does not depend on them; see
tests/test_summary.py); the confirming Monte Carlo flies the same preset. The machine may be shared: the ratios
hold better than the seconds. `--confirm-only` measures the confirming Monte Carlo and the split of the preset
itself, without a search (as `tetherviz montecarlo PRESET --cases 10000` flies it).
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import statistics
import sys
import time

from tetherviz import TetherVizError, load_preset, simulate
from tetherviz.core.params import apply_overrides
from tetherviz.study import StudySpec, load_dispersions, monte_carlo, open_engine, robust, run_study
from tetherviz.study._engine import fly_cases
from tetherviz.study._robust import GEOMETRY, start_geometry, trimmed_design

GUIDANCE_COST_CASES = 40
CASE_PARTS = {  # where a case's time goes: the function that spends it (cumulative), by file and name
    "integration kernel": ("core/dynamics.py", "advance"),
    "history recovery": ("core/maneuver.py", "history"),
    "summary": ("core/summary.py", "summarise"),
}


def one_vs_two_workers(design, cases: int, repeats: int) -> dict[int, float]:
    """Cases per second of one candidate's Monte Carlo on 1 and 2 workers: medians after a warm-up run."""
    spec = StudySpec.random(design, load_dispersions(), cases, seed=0)
    rates = {}
    for workers in (1, 2):
        with open_engine(workers=workers) as engine:
            run_study(spec, engine=engine)
            seconds = []
            for _ in range(repeats):
                started = time.perf_counter()
                run_study(spec, engine=engine)
                seconds.append(time.perf_counter() - started)
        rates[workers] = cases / statistics.median(seconds)
    return rates


def guidance_cost(base, repeats: int) -> None:
    """Seconds per flight of the guided search's first design, unguided and guided, on the same dispersed cases."""
    guided = base.replace(guidance="jettison")
    design = trimmed_design(guided.replace(**dict(zip(GEOMETRY, start_geometry(guided), strict=True))))
    spec = StudySpec.random(design, load_dispersions(), GUIDANCE_COST_CASES, seed=0)
    cases = [design.replace(**spec.case_inputs(i)) for i in range(GUIDANCE_COST_CASES)]
    per_flight, predictions = {}, 0
    for mode in ("off", "jettison"):
        flights = [case.replace(guidance=mode) for case in cases]
        simulate(flights[0])  # warm-up: loads the kernels
        seconds = []
        for _ in range(repeats):
            started = time.perf_counter()
            results = [simulate(flight) for flight in flights]
            seconds.append(time.perf_counter() - started)
        per_flight[mode] = statistics.median(seconds) / len(flights)
        predictions = sum(r.summary.guidance_predictions or 0 for r in results) / len(flights)
    ratio = per_flight["jettison"] / per_flight["off"]
    print(f"guidance cost, {base.name}: {GUIDANCE_COST_CASES} dispersed cases serially, median of {repeats}")
    print(f"  unguided            {per_flight['off'] * 1e3:.2f} ms a flight")
    print(f"  guided              {per_flight['jettison'] * 1e3:.2f} ms a flight, {predictions:.1f} predictions a flight: "
          f"{ratio:.2f} x unguided (target at most 5 x)")  # fmt: skip


def case_split(design, cases: int) -> tuple[float, dict[str, float]]:
    """CPU seconds a case costs serially, and the shares of CASE_PARTS in it (the rest: drawing, building, rows)."""
    spec = StudySpec.random(design, load_dispersions(), cases, seed=0)
    fly_cases(spec, 0, min(cases, 10))  # warm: the kernels loaded
    started = time.process_time()
    fly_cases(spec, 0, cases)
    per_case = (time.process_time() - started) / cases  # without the profiler, which slows the Python parts
    profile = cProfile.Profile()
    profile.runcall(fly_cases, spec, 0, cases)
    stats = pstats.Stats(profile).stats  # type: ignore[attr-defined]  # (file, line, name) -> (.., .., tt, ct, ..)
    total = sum(ct for (_, _, name), (_, _, _, ct, _) in stats.items() if name == "fly_cases")
    shares = {
        part: sum(ct for (f, _, n), (_, _, _, ct, _) in stats.items() if f.endswith(file) and n == name) / total
        for part, (file, name) in CASE_PARTS.items()
    }
    return per_case, shares | {"the rest": 1.0 - sum(shares.values())}


def print_split(design, cases: int) -> None:
    per_case, shares = case_split(design, cases)
    parts = ", ".join(f"{part} {share:.0%}" for part, share in shares.items())
    print(f"  a case, serially    {per_case * 1e3:.1f} ms CPU ({cases} cases): {parts}")


def confirm(design, cases: int, seed: int) -> None:
    started = time.perf_counter()
    result = monte_carlo(design, cases, seed, workers=2)
    seconds = time.perf_counter() - started
    s = result.success
    print(f"  confirming MC       {cases:,} cases seed {seed}: {seconds:.1f} s end to end (target 20 s); success "
          f"{s.count} ({s.p:.4f}), 95 % Wilson [{s.ci95[0]:.4f}, {s.ci95[1]:.4f}]")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="mars-matched")
    parser.add_argument("--probability", type=float, default=0.99)
    parser.add_argument("--cases", type=int, default=1000, help="common cases of the search")
    parser.add_argument("--confirm", type=int, default=10_000, help="cases of the confirming Monte Carlo")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--max-candidates", type=int, default=40)
    parser.add_argument("--output-step", type=float, default=10.0, help="s; the summary does not depend on it")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="start elsewhere")
    parser.add_argument("--guidance-cost-only", action="store_true", help="only the guidance's cost")
    parser.add_argument("--confirm-only", action="store_true", help="the preset's confirming MC and split, no search")
    args = parser.parse_args()
    base = apply_overrides(load_preset(args.preset).replace(output_step_s=args.output_step), args.set)
    if args.confirm_only:
        print(f"confirming Monte Carlo of {args.preset} (output step {args.output_step:g} s, 2 workers)")
        confirm(base, args.confirm, args.seed + 1)
        print_split(base, args.cases)
        return
    guidance_cost(base, args.repeats)
    if args.guidance_cost_only:
        return

    def progress(p) -> None:
        if p.study is None:
            print(f"  candidate {p.candidates}, {p.flights} flights, best {p.best_mass_kg}, {p.elapsed_s:.0f} s",
                  file=sys.stderr, flush=True)  # fmt: skip

    started = time.perf_counter()
    result = robust(base, args.probability, cases=args.cases, seed=args.seed, workers=2,
                    max_candidates=args.max_candidates, progress=progress)  # fmt: skip
    search_s = time.perf_counter() - started
    b, m = result.best, result.maneuver
    print(f"robust {args.preset} p {args.probability} ({args.cases} cases, seed {args.seed}, 2 workers)")
    print(f"  search end to end   {search_s:.0f} s ({search_s / 60:.1f} min; target 10 min), {result.message}")
    print(
        f"  candidates, flights {len(result.candidates)}, {result.flights:,} ({search_s / result.flights * 1e3:.1f} ms a flight, all in)"
    )
    print(f"  design              {b.tether_mass_kg:.1f} kg, d {b.diameter_m * 1e3:.4f} mm, l {m.tether_length_m:.0f} m, "
          f"spin {m.spin_rate_rad_s:.5f}, R_p {m.periapsis_radius_m / 1e3:.3f} km, e_t {m.target_eccentricity:.4f}, "
          f"bound {b.lower_bound:.4f} ({b.successes}/{b.cases})")  # fmt: skip
    print(
        f"  propellant          {result.propellant[1]:.0f} kg (capture into e_t), raise burn {result.raise_burn[1]:.1f} m/s"
    )

    confirm(m, args.confirm, args.seed + 1)
    print_split(m, args.cases)

    rates = one_vs_two_workers(m, args.cases, args.repeats)
    print(f"  1 worker            {rates[1]:.0f} cases/s (median of {args.repeats})")
    print(
        f"  2 workers           {rates[2]:.0f} cases/s: {rates[2] / (2 * rates[1]):.0%} of twice 1 worker (target 90 %)"
    )


if __name__ == "__main__":
    try:
        main()
    except TetherVizError as exc:  # a bad argument: one line naming the field, not a traceback
        sys.exit(f"robust.py: {exc}")
    except KeyboardInterrupt:
        print("robust.py: interrupted (it writes nothing)", file=sys.stderr, flush=True)
        os._exit(1)  # not sys.exit: dask's exit hook would close a half-started cluster again, and assert
