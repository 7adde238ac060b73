"""How long recording takes beyond the simulation (issue 5: <= 1 s for a 20-rod Mars maneuver at 1 s output).

    python benchmarks/recording.py [--runs 5] [--rods 20]

Prints the median simulate time and the median record time (building the .rrd and writing it
atomically), and exits 1 if recording takes longer than the budget.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

from tetherviz import load_preset, simulate

BUDGET_S = 1.0


def timed(function, *args, **kwargs):
    started = time.perf_counter()
    value = function(*args, **kwargs)
    return time.perf_counter() - started, value


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--rods", type=int, default=20)
    args = parser.parse_args()

    maneuver = load_preset("mars-matched").replace(rods=args.rods, spring="unstretched", output_step_s=1.0)
    simulate(maneuver)  # compile the numba kernels once, outside the timings
    import_s, _ = timed(__import__, "tetherviz.recording._writer")
    from tetherviz.recording import write_recording

    simulate_s, record_s = [], []
    with tempfile.TemporaryDirectory() as directory:
        target = Path(directory) / "benchmark.rrd"
        for _ in range(args.runs):
            seconds, result = timed(simulate, maneuver)
            simulate_s.append(seconds)
            record_s.append(timed(write_recording, result, target, force=True)[0])
        size_mb = target.stat().st_size / 1e6

    record = statistics.median(record_s)
    print(
        f"maneuver   mars-matched, {args.rods} rods, {result.history.frames} frames at 1 s output ({size_mb:.1f} MB .rrd)"
    )
    print(f"simulate   median {statistics.median(simulate_s):.3f} s over {args.runs} runs")
    print(f"record     median {record:.3f} s over {args.runs} runs (min {min(record_s):.3f}, max {max(record_s):.3f})")
    print(f"import     rerun and the recorder, once per process: {import_s:.3f} s")
    print(f"budget     {BUDGET_S:.1f} s beyond the simulation: {'met' if record <= BUDGET_S else 'MISSED'}")
    return 0 if record <= BUDGET_S else 1


if __name__ == "__main__":
    sys.exit(main())
