"""Whole maneuvers of this checkout against another commit's, side by side in one process.

    python benchmarks/against.py BASELINE_REV [--rounds 21] [--preset mars-matched] [--rods 1 3 20]

The baseline's package is copied out of git (`git archive`) under another name, `tetherviz_baseline`, so
that both versions load into this one process, each with its own numba kernels (JIT in both, so that
one compiler builds both; the copy's are cached beside it). Rounds alternate one maneuver of each, and every maneuver is timed by
the CPU time of this thread: separate processes on a shared 2-core machine differed by up to 2x from
run to run, two versions interleaved in one process by a few per cent. It prints, per model, the
median maneuver of each version, their ratio, the quartiles of the paired per-round ratios, and the
relative difference of their e_f (rounding, when the change should not move the numbers).
"""

from __future__ import annotations

import argparse
import importlib
import io
import os
import re
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
BASELINE = "tetherviz_baseline"


def baseline_package(revision: str, into: Path) -> None:
    """`revision`'s tetherviz package as `into`/tetherviz_baseline, its absolute imports renamed."""
    archive = subprocess.run(
        ["git", "-C", str(HERE), "archive", "--format=tar", revision, "tetherviz"], capture_output=True, check=True
    ).stdout
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")
    (into / "tetherviz").rename(into / BASELINE)
    for source in (into / BASELINE).rglob("*.py"):
        text = source.read_text()
        source.write_text(re.sub(r"\btetherviz(?=[.\s])", BASELINE, text))


def time_maneuvers(packages: dict, preset: str, rods: int, rounds: int) -> dict:
    """{version: (CPU seconds of each round's maneuver, e_f)} of `preset` with `rods` rods."""
    maneuvers = {name: package.with_rods(package.load_preset(preset), rods) for name, package in packages.items()}
    for name, package in packages.items():
        package.simulate(maneuvers[name])  # compiles (or loads) the kernels
    seconds: dict[str, list[float]] = {name: [] for name in packages}
    for _ in range(rounds):
        for name, package in packages.items():
            started = time.thread_time()
            package.simulate(maneuvers[name])
            seconds[name].append(time.thread_time() - started)
    finals = {name: package.simulate(maneuvers[name]).summary.e_final for name, package in packages.items()}
    return {name: (seconds[name], finals[name]) for name in packages}


def report_line(label: str, runs: dict) -> str:
    (old, old_e), (new, new_e) = runs["baseline"], runs["this checkout"]
    paired = sorted(b / a for a, b in zip(old, new, strict=True))
    quartiles = paired[len(paired) // 4], paired[(3 * len(paired)) // 4]
    ratio = statistics.median(new) / statistics.median(old)
    return (
        f"{label:>8} {statistics.median(old) * 1e3:9.2f} {statistics.median(new) * 1e3:9.2f} {ratio:6.3f} "
        f"{quartiles[0]:6.3f}-{quartiles[1]:.3f} {abs(new_e - old_e) / abs(old_e):9.1e}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("baseline", help="a git revision: commit, tag or branch")
    parser.add_argument("--rounds", type=int, default=21)
    parser.add_argument("--preset", default="mars-matched")
    parser.add_argument("--rods", type=int, nargs="+", default=[1, 3, 20])
    args = parser.parse_args()
    os.environ["TETHERVIZ_KERNELS"] = "jit"
    with tempfile.TemporaryDirectory(prefix="tetherviz-against-") as scratch:
        baseline_package(args.baseline, Path(scratch))
        sys.path[:0] = [str(HERE), scratch]
        packages = {
            "baseline": importlib.import_module(BASELINE),
            "this checkout": importlib.import_module("tetherviz"),
        }
        print(
            f"{args.preset}: this checkout against {args.baseline}, {args.rounds} alternating rounds in one process, "
            "CPU time of the thread (JIT kernels in both)"
        )
        print(f"{'model':>8} {'base ms':>9} {'this ms':>9} {'ratio':>6} {'quartiles':>13} {'e_f diff':>9}")
        for rods in args.rods:
            runs = time_maneuvers(packages, args.preset, rods, args.rounds)
            print(report_line("rigid" if rods == 1 else f"{rods} rods", runs), flush=True)


if __name__ == "__main__":
    main()
