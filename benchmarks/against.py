"""Whole maneuvers of this checkout against another commit's, side by side in one process.

    python benchmarks/against.py BASELINE_REV [--copies 3] [--rounds 15] [--preset mars-matched] [--rods 1 3 20]
        [--read-history]

Both packages are copied under other names (the baseline's out of git), `--copies` times each, and all
the copies load into this one process, each compiling its own numba kernels afresh (JIT in all, so one
compiler builds every copy, and no stale cache of an edited file is loaded). Rounds fly one maneuver of
every copy, in turns of order, and each maneuver is timed by the CPU time of this thread: separate
processes on this shared machine differed by up to 2x from run to run. Where the compiler places a
kernel moves its speed too: two compilations of the same commit differed by up to 30 %, so a version's
time is the median over its copies, and the ratio's range over every pair of copies is the measure's own
noise (run it against this checkout's own commit to see it). e_f range: how far all copies' e_f lie apart.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import io
import os
import re
import shutil
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
VERSIONS = ("tvbaseline", "tvthis")  # package names of the two versions' copies


def package_copy(revision: str | None, into: Path, name: str) -> None:
    """`revision`'s tetherviz package (this checkout's working tree when None) as `into`/`name`, its absolute
    imports renamed."""
    if revision is None:
        shutil.copytree(HERE / "tetherviz", into / name, ignore=shutil.ignore_patterns("__pycache__", "*.so"))
    else:
        archive = subprocess.run(
            ["git", "-C", str(HERE), "archive", "--format=tar", revision, "tetherviz"], capture_output=True, check=True
        ).stdout
        with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
            tar.extractall(into / f"unpacked-{name}", filter="data")
        (into / f"unpacked-{name}" / "tetherviz").rename(into / name)
    for source in (into / name).rglob("*.py"):
        source.write_text(re.sub(r"\btetherviz(?=[.\s])", name, source.read_text()))


def time_maneuvers(packages: dict, preset: str, rods: int, rounds: int, read_history: bool = False) -> dict:
    """{package name: (CPU seconds of each round's maneuver, e_f)} of `preset` with `rods` rods; with `read_history`
    each maneuver's history is read too, as a front end does (recovered on first use since the lazy history)."""
    maneuvers = {name: package.with_rods(package.load_preset(preset), rods) for name, package in packages.items()}
    for name, package in packages.items():
        package.simulate(maneuvers[name])  # compiles the kernels
    seconds: dict[str, list[float]] = {name: [] for name in packages}
    names = list(packages)
    for round_ in range(rounds):
        for name in names if round_ % 2 == 0 else names[::-1]:  # each goes first as often: no order bias
            gc.collect()  # another's garbage is not collected on this one's clock
            started = time.thread_time()
            result = packages[name].simulate(maneuvers[name])
            if read_history:
                result.history  # noqa: B018 (recovered on this read)
            seconds[name].append(time.thread_time() - started)
    finals = {name: package.simulate(maneuvers[name]).summary.e_final for name, package in packages.items()}
    return {name: (seconds[name], finals[name]) for name in packages}


def report_line(label: str, runs: dict) -> str:
    """Per version the median over its copies of each copy's median maneuver, their ratio and its range over
    pairs of copies, and how far apart the versions' e_f are."""
    medians = {
        version: [statistics.median(runs[name][0]) for name in runs if name.startswith(version)] for version in VERSIONS
    }
    old, new = (statistics.median(medians[version]) for version in VERSIONS)
    pairs = [b / a for a in medians[VERSIONS[0]] for b in medians[VERSIONS[1]]]
    finals = [runs[name][1] for name in runs]
    spread = (max(finals) - min(finals)) / abs(finals[0])
    return f"{label:>8} {old * 1e3:9.2f} {new * 1e3:9.2f} {new / old:6.3f} {min(pairs):6.3f}-{max(pairs):.3f} {spread:9.1e}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("baseline", help="a git revision: commit, tag or branch")
    parser.add_argument("--copies", type=int, default=3, help="compilations of each version (default 3)")
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--preset", default="mars-matched")
    parser.add_argument("--rods", type=int, nargs="+", default=[1, 3, 20])
    parser.add_argument("--read-history", action="store_true", help="read each maneuver's history, as a front end does")
    args = parser.parse_args()
    check_arguments(parser, args)
    try:
        compare(args)
    except KeyboardInterrupt:
        sys.exit("against: interrupted (nothing is written; the copies are removed)")


def check_arguments(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """One line naming the field for a bad argument, before anything is copied or compiled."""
    found = subprocess.run(
        ["git", "-C", str(HERE), "rev-parse", "--verify", "--quiet", f"{args.baseline}^{{commit}}"], capture_output=True
    )
    if found.returncode != 0:
        parser.error(f"baseline: {args.baseline!r} is no commit of {HERE}")
    for field, value, low, high in (("--copies", args.copies, 1, 10), ("--rounds", args.rounds, 1, 1000)):
        if not low <= value <= high:
            parser.error(f"{field}: {value} is outside the allowed range [{low}, {high}]")
    from tetherviz.core.presets import preset_names  # numba not yet loaded: its cache is set later

    if args.preset not in preset_names():
        parser.error(f"--preset: {args.preset!r} is none of {', '.join(preset_names())}")
    if any(not 1 <= rods <= 100 for rods in args.rods):
        parser.error(f"--rods: {args.rods} has a count outside the allowed range [1, 100]")


def compare(args: argparse.Namespace) -> None:
    """Copy, load and time both versions, a line per model as each is done."""
    os.environ["TETHERVIZ_KERNELS"] = "jit"
    with tempfile.TemporaryDirectory(prefix="tetherviz-against-") as scratch:
        names = [f"{version}_{copy}" for copy in range(args.copies) for version in VERSIONS]
        for name in names:
            package_copy(args.baseline if name.startswith(VERSIONS[0]) else None, Path(scratch), name)
        os.environ["NUMBA_CACHE_DIR"] = str(Path(scratch) / "numba")  # compiled afresh: no stale cache
        sys.path.insert(0, scratch)
        packages = {name: importlib.import_module(name) for name in names}
        print(
            f"{args.preset}: this checkout against {args.baseline}, {args.copies} compilations of each, "
            f"{args.rounds} rounds in one process, CPU time of the thread (JIT kernels)"
            + (", every history read" if args.read_history else "")
        )
        print(f"{'model':>8} {'base ms':>9} {'this ms':>9} {'ratio':>6} {'range':>13} {'e_f range':>9}")
        for rods in args.rods:
            print(f"  compiling {len(packages)} copies and flying {rods} rods ...", file=sys.stderr, flush=True)
            runs = time_maneuvers(packages, args.preset, rods, args.rounds, args.read_history)
            print(report_line("rigid" if rods == 1 else f"{rods} rods", runs), flush=True)


if __name__ == "__main__":
    main()
