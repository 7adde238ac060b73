"""Whole maneuvers of this checkout against another commit's, side by side in one run.

    python benchmarks/against.py BASELINE_REV [--head REV] [--rounds 5] [--repeats 5] [--preset mars-matched]
                                 [--rods 1 3 20]

The baseline (and `--head`, for two commits, neither of them this checkout) is checked out into a temporary
git worktree. Each round runs one fresh process per
tree, alternating (so a busy spell of the machine falls on both), and each process times every
model: the median of `--repeats` whole `simulate` calls after a warm-up, and one right-hand side
alone (best of a few compiled loops). Both trees use numba's JIT kernels, each with its own cache,
so that both are built by the same compiler. Times are the CPU time of the timing thread, which a
busy machine moves far less than wall time (a shared core only delays the thread). It prints, per model, the median over rounds of each
tree and their ratio, with the range of the per-round ratios: compare the ratios, which a noisy
machine moves less than the times.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, math, statistics, sys, time
import numpy as np
from numba import njit
from tetherviz import load_preset, simulate, with_rods
from tetherviz.core import _kernels
from tetherviz.core.dynamics import build_system, initial_state

@njit
def repeat_rhs(times, y, chain, rhs, dydt):
    for _ in range(times):
        _kernels.derivative(y, chain, rhs, dydt)

@njit
def repeat_rhs_unbundled(times, y, par, n, spring, nodes, weights, work, force, moment, orbiter, probe, dydt):
    for _ in range(times):
        _kernels.derivative(y, par, n, spring, nodes, weights, work, force, moment, orbiter, probe, dydt)

def rhs_seconds(m):
    system = build_system(m)
    y = initial_state(system)
    if hasattr(system, "chain"):
        args = (y, system.chain, _kernels.rhs_scratch(system.n_rods), np.empty(len(y)))
        repeat = repeat_rhs
    else:  # before the kernels' arguments were bundled (issue 24)
        n = system.n_rods
        scratch = (np.empty(4 * n), np.empty((n, 2)), np.empty((n, 2)), np.empty(2), np.empty(2))
        args = (y, system.par, n, system.spring_free, system.nodes, system.weights, *scratch, np.empty(len(y)))
        repeat = repeat_rhs_unbundled
    repeat(1, *args)
    times = max(1, 100_000 // system.n_rods)
    best = math.inf
    for _ in range(5):
        started = time.thread_time()
        repeat(times, *args)
        best = min(best, (time.thread_time() - started) / times)
    return best

preset, repeats, rods = sys.argv[1], int(sys.argv[2]), [int(r) for r in sys.argv[3:]]
out = {}
for n in rods:
    m = with_rods(load_preset(preset), n)
    result = simulate(m)
    seconds = []
    for _ in range(repeats):
        started = time.thread_time()
        result = simulate(m)
        seconds.append(time.thread_time() - started)
    out[n] = {"maneuver_s": statistics.median(seconds), "rhs_s": rhs_seconds(m), "e_final": result.summary.e_final}
print(json.dumps(out))
"""


def worktree(revision: str, into: Path, name: str) -> Path:
    """A worktree of `revision` at `into`/`name` (the caller removes it)."""
    tree = into / name
    subprocess.run(["git", "-C", str(HERE), "worktree", "add", "--detach", "-q", str(tree), revision], check=True)
    return tree


def one_process(tree: Path, cache: Path, preset: str, repeats: int, rods: list[int]) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), TETHERVIZ_KERNELS="jit", NUMBA_CACHE_DIR=str(cache))
    env["TETHERVIZ_CACHE_DIR"] = str(cache / "tetherviz")
    done = subprocess.run(
        [sys.executable, "-c", CHILD, preset, str(repeats), *map(str, rods)],
        env=env,
        cwd=tree,
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        sys.exit(f"the run in {tree} failed:\n{done.stderr[-3000:]}")
    return {int(k): v for k, v in json.loads(done.stdout.strip().splitlines()[-1]).items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("baseline", help="a git revision: commit, tag or branch")
    parser.add_argument("--head", help="a second git revision, timed in place of this checkout")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--preset", default="mars-matched")
    parser.add_argument("--rods", type=int, nargs="+", default=[1, 3, 20])
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="tetherviz-against-") as scratch:
        scratch = Path(scratch)
        trees = {"baseline": worktree(args.baseline, scratch, "baseline")}
        trees["this checkout"] = HERE if args.head is None else worktree(args.head, scratch, "head")
        try:
            runs: dict[str, list[dict]] = {name: [] for name in trees}
            for name, tree in trees.items():  # compiles each tree's kernels into its own cache
                one_process(tree, scratch / f"cache-{name.replace(' ', '-')}", args.preset, 1, args.rods)
            for round_ in range(args.rounds):
                for name, tree in trees.items():
                    cache = scratch / f"cache-{name.replace(' ', '-')}"
                    runs[name].append(one_process(tree, cache, args.preset, args.repeats, args.rods))
                print(f"round {round_ + 1} of {args.rounds} done", file=sys.stderr, flush=True)
            report(args, runs)
        finally:
            for tree in trees.values():
                if tree != HERE:
                    subprocess.run(["git", "-C", str(HERE), "worktree", "remove", "--force", str(tree)])


def report(args, runs: dict[str, list[dict]]) -> None:
    base, head = runs["baseline"], runs["this checkout"]
    print(
        f"{args.preset}: {args.head or 'this checkout'} against {args.baseline}, {args.rounds} alternating rounds, "
        f"each the median of {args.repeats} maneuvers (JIT kernels in both)"
    )
    print(
        f"{'model':>8} {'what':>9} {'baseline':>10} {'this':>10} {'ratio':>6} {'range of rounds':>16} {'e_f diff':>9}"
    )
    for rods in args.rods:
        label = "rigid" if rods == 1 else f"{rods} rods"
        for key, what, unit, scale in (("maneuver_s", "maneuver", "ms", 1e3), ("rhs_s", "rhs", "us", 1e6)):
            ratios = [h[rods][key] / b[rods][key] for b, h in zip(base, head, strict=True)]
            old = statistics.median(b[rods][key] for b in base) * scale
            new = statistics.median(h[rods][key] for h in head) * scale
            diff = abs(head[0][rods]["e_final"] - base[0][rods]["e_final"]) / abs(base[0][rods]["e_final"])
            print(
                f"{label:>8} {what:>9} {old:8.2f}{unit} {new:8.2f}{unit} {new / old:6.3f} "
                f"{min(ratios):7.3f}-{max(ratios):.3f}  {diff:9.1e}"
            )


if __name__ == "__main__":
    main()
