"""`tetherviz sweep`, `corridor`, `montecarlo` and `sensitivity`: studies of many maneuvers, flown on Dask.

Each writes its table with -o FILE.parquet (and --csv FILE.csv), a figure with --plot FILE.png, and
shows a progress bar on stderr. Ctrl-C stops the study, writes the finished rows marked
incomplete, and exits with status 130 (a second Ctrl-C waits for the write). A cluster lost
mid-study writes the finished rows marked incomplete too, and exits with status 4, saying so.
"""

from __future__ import annotations

import functools
import logging
import math
import signal
import sys
import threading
import time
from pathlib import Path

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

from .. import study as studies  # its parts load on first use (matplotlib, dask)
from ..core.errors import NotFinishedError, ParameterError
from ._common import (
    CommandError,
    CommandInterrupted,
    add_maneuver_arguments,
    add_output,
    maneuver_from_args,
    print_json,
)

# The file name each table flag writes (one format each: -o Parquet, --csv CSV, --plot PNG).
SUFFIXES = {"-o": (".parquet", "output"), "--csv": (".csv", "csv"), "--plot": (".png", "plot")}
# dask's loggers (its config gives the client a level of its own): a lost scheduler logs tracebacks there
QUIET_LOGGERS = ("distributed", "distributed.client")
PLAIN_PROGRESS_EVERY_S = 5.0  # without a terminal (CI logs, pipes), one progress line this often
TEXT_ROWS = 30  # rows of a sweep printed as text; the table file has them all


class _ProgressDisplay:
    """A rich progress bar on stderr (cases done, rate, time left); plain lines when stderr is no terminal."""

    def __init__(self, label: str):
        self.label = label
        self.console = Console(stderr=True)
        self.bar = None
        self.last_line = -math.inf

    def __enter__(self):
        if self.console.is_terminal:
            self.bar = Progress(
                TextColumn(f"{self.label}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("cases"),
                TextColumn("{task.fields[rate]}"),
                TextColumn("{task.fields[eta]}"),
                console=self.console,
            )
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=None, rate="", eta="")
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.stop()

    def __call__(self, progress) -> None:
        rate = f"{progress.rate_per_s:,.1f} cases/s" if progress.done else ""
        eta = f"{_duration(progress.eta_s)} left" if progress.done and progress.done < progress.total else ""
        if self.bar is not None:
            self.bar.update(self.task, completed=progress.done, total=progress.total, rate=rate, eta=eta)
        elif time.monotonic() - self.last_line >= PLAIN_PROGRESS_EVERY_S or progress.done == progress.total:
            self.last_line = time.monotonic()
            print(f"{self.label}: {progress.done}/{progress.total} cases  {rate}  {eta}".rstrip(), file=sys.stderr)


def _duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    minutes, secs = divmod(int(round(seconds)), 60)
    return f"{minutes}:{secs:02d}" if minutes else f"{secs} s"


def _check_outputs(args) -> None:
    """Fail before flying anything when a result could not be written (folders and --force: main())."""
    for flag, (suffix, dest) in SUFFIXES.items():
        path = getattr(args, dest)
        if path and Path(path).suffix.lower() != suffix:
            raise CommandError(f"{flag}: expected a file name ending in {suffix}, got {path!r}")
    if args.chunk_size is not None and args.chunk_size < 1:
        raise ParameterError("--chunk-size", f"expected at least 1 case per task, got {args.chunk_size}")


class _StudyInterrupts:
    """Ctrl-C during a study command: the first one stops the cases flying (KeyboardInterrupt, which the
    engine turns into the finished rows, marked incomplete); a later one, or any once the study is over,
    waits: the rows are written, and then the cluster shuts down, whatever is pressed."""

    def __init__(self):
        self.holding = False
        self.previous = None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self.previous = signal.signal(signal.SIGINT, self._pressed)
        return self

    def __exit__(self, *exc):
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)

    def _pressed(self, signum, frame):
        if not self.holding:
            self.holding = True
            raise KeyboardInterrupt

    def hold(self) -> None:
        self.holding = True


def _study_command(command):
    """The command run with Ctrl-C taken as `_StudyInterrupts` says."""

    @functools.wraps(command)
    def run(args):
        with _StudyInterrupts() as interrupts:
            return command(args, interrupts)

    return run


def _fly(args, interrupts: _StudyInterrupts, label: str, study, table_of=lambda result: result.table):
    """`study(engine, progress)` on the engine the arguments ask for; its table written before the
    cluster shuts down (a slow shutdown, or a Ctrl-C during it, never costs the rows)."""
    with studies.open_engine(args.scheduler, args.workers, args.dashboard) as engine:
        for name in QUIET_LOGGERS:  # once dask has configured them: what matters is said, by the bar and by us
            logging.getLogger(name).setLevel(logging.CRITICAL)
        with _ProgressDisplay(label) as display:
            result = study(engine, display)
            interrupts.hold()
        table = table_of(result)
        if args.output:
            table.to_parquet(args.output)
        if args.csv:
            table.to_csv(args.csv)
    return result


def _finish(table, args) -> None:
    """After a study that stopped early: say what was kept, then leave with status 130 (Ctrl-C) or 4 (lost cluster)."""
    if table.stopped == "interrupted":
        raise CommandInterrupted(f"{len(table)} of {table.cases_total} cases {_kept(args)}")
    if table.engine_lost:
        raise NotFinishedError(f"{table.stopped}; the finished rows {_kept(args)}")


def _kept(args) -> str:
    """Where the rows of a study that stopped early went: only the Parquet file can say that it is incomplete."""
    written = [f"to {args.output}, marked incomplete"] if args.output else []
    if args.csv:  # a plain table: a comment line or a column repeating the file's completeness would surprise readers
        written.append(f"to {args.csv}, not marked (CSV has no metadata)")
    return f"written {', and '.join(written)}" if written else "not written (no -o)"


def _footer(table, args) -> list[str]:
    lines = []
    if not table.complete:
        lines.append(f"INCOMPLETE: {len(table)} of {table.cases_total} cases ({table.stopped})")
    for flag, path in (("table", args.output), ("CSV", args.csv), ("figure", args.plot)):
        if path:
            lines.append(f"{flag} written to {path}")
    return lines


def _limit_text(base) -> str:
    """The apoapsis limit of a success, in words."""
    limit = base.effective_apoapsis_limit_m
    where = "apoapsis_limit_m" if base.apoapsis_limit_m > 0 else f"{base.planet}'s sphere of influence"
    return f"{limit / 1e3:,.0f} km ({where})"


def _counts_text(counts: dict) -> str:
    return ", ".join(f"{name} {n}" for name, n in counts.items() if n) or "none"


@_study_command
def cmd_sweep(args, interrupts):
    base = maneuver_from_args(args)
    spec = studies.StudySpec.grid(
        base, [studies.parse_axis(text) for text in args.vary], trim=args.trim, size=args.size
    )
    if args.plot:
        studies.check_sweep_plot(spec.input_keys)
    _check_outputs(args)
    table = _fly(
        args,
        interrupts,
        "sweep",
        lambda engine, display: studies.run_study(spec, chunk_size=args.chunk_size, progress=display, engine=engine),
        table_of=lambda table: table,
    )
    if args.plot and len(table) == table.cases_total:
        studies.plot_sweep(table, args.plot)
    if args.json:
        print_json(
            {
                "cases": len(table),
                "cases_requested": table.cases_total,
                "complete": table.complete,
                "keys": list(spec.input_keys),
                "outcomes": table.outcome_counts(),
                "success": table.successes,
                "rows": table.rows(),
            }
        )
    else:
        keys = list(spec.input_keys)
        print(
            f"sweep of {base.name}: {len(table)} cases over {' x '.join(keys)}"
            + (", each trimmed" if args.trim else "")
            + (", each sized" if args.size else "")
        )
        columns = f"  {'outcome':<15}{'e_f':>11}{'F_max/break':>12}{'T_min kN':>10}{'mass kg':>9}"
        print("".join(f"{k:>22}" for k in keys) + columns)
        for row in table.rows()[:TEXT_ROWS]:
            values = "".join(f"{row[k]:>22.6g}" for k in keys)
            if row["error"]:
                print(f"{values}  {'error':<15}{row['error']}")
                continue
            print(
                f"{values}  {row['outcome']:<15}{row['e_final']:>11.6f}{row['max_tension_over_breaking_load']:>12.4f}"
                f"{row['min_tension_N'] / 1e3:>10.3f}{row['tether_mass_kg']:>9.2f}"
            )
        if len(table) > TEXT_ROWS:
            print(f"... {len(table) - TEXT_ROWS} more rows in the table (-o FILE.parquet, --csv FILE or --json)")
        print(f"outcomes: {_counts_text(table.outcome_counts())}")
        print(
            f"success: {table.successes} of {len(table)} (captured intact, apoapsis radius within {_limit_text(base)})"
        )
        for line in _footer(table, args):
            print(line)
    _finish(table, args)


def _corridor_text(c) -> list[str]:
    if c.lower_edge_m is None:
        return [
            f"  no corridor: the base radius {c.maneuver.periapsis_radius_m / 1e3:,.3f} km gives {c.lower_cause}, "
            "and so does every radius scanned"
        ]
    return [
        f"  lower edge {c.lower_edge_m / 1e3:,.3f} km   (below: {c.lower_cause})",
        f"  upper edge {c.upper_edge_m / 1e3:,.3f} km   (above: {c.upper_cause})",
        f"  width      {c.width_m / 1e3:,.3f} km      (edges to within {c.tolerance_m:g} m; "
        f"base radius {c.maneuver.periapsis_radius_m / 1e3:,.3f} km)",
    ]


@_study_command
def cmd_corridor(args, interrupts):
    base = maneuver_from_args(args)
    axis = studies.parse_axis(args.vary) if args.vary else None
    _check_outputs(args)
    options = dict(span_m=args.span_m, scan_points=args.scan_points, tolerance_m=args.tolerance_m)

    def study(engine, display):
        if axis is None:
            return studies.corridor(base, **options, progress=display, engine=engine)
        return studies.corridor_sweep(base, axis, **options, progress=display, engine=engine)

    result = _fly(args, interrupts, "corridor", study)
    table = result.table
    if args.plot:
        (studies.plot_corridor if axis is None else studies.plot_corridor_sweep)(result, args.plot)
    if args.json:
        print_json(result.to_dict())
    else:
        model = f"{result.maneuver.model} model" if axis is None else f"{base.model} model"
        print(f"capture corridor of {base.name} ({model}): {len(table)} maneuvers flown")
        if axis is None:
            lines = _corridor_text(result)
        else:
            lines = []
            for value, c in zip(result.values, result.corridors, strict=True):
                lines += [f" {axis.key} = {value:g}", *_corridor_text(c)]
        for line in lines + _footer(table, args):
            print(line)
    _finish(table, args)


@_study_command
def cmd_montecarlo(args, interrupts):
    base = maneuver_from_args(args)
    dispersions = studies.load_dispersions(args.dispersions)
    studies.StudySpec.random(base, dispersions, args.cases, args.seed)  # bad --cases or --seed: say so before flying
    _check_outputs(args)
    result = _fly(
        args,
        interrupts,
        "montecarlo",
        lambda engine, display: studies.monte_carlo(
            base, args.cases, args.seed, dispersions, chunk_size=args.chunk_size, progress=display, engine=engine
        ),
    )
    if args.plot and len(result.table):
        studies.plot_monte_carlo(result, args.plot)
    if args.json:
        print_json(result.to_dict())
    else:
        source = args.dispersions or studies.DEFAULT_DISPERSIONS
        print(f"Monte Carlo of {base.name}: {result.cases} cases, seed {args.seed}, dispersions from {source}")
        print(f"  {'outcome':<16}{'count':>7}{'p':>9}   95 % Wilson interval")
        for name, share in {**result.outcomes, "success": result.success}.items():
            print(f"  {name:<16}{share.count:>7}{share.p:>9.4f}   [{share.ci95[0]:.4f}, {share.ci95[1]:.4f}]")
        print(f"  success: captured intact with the apoapsis radius within {_limit_text(base)}")
        print(f"  {'percentiles':<34}" + "".join(f"{q:>14}" for q in next(iter(result.percentiles.values()))))
        for column, values in result.percentiles.items():
            cells = ("-" if v is None else f"{v:.6g}" for v in values.values())
            print(f"  {column:<34}" + "".join(f"{cell:>14}" for cell in cells))
        for line in _footer(result.table, args):
            print(line)
    _finish(result.table, args)


def _share_text(share) -> str:
    return f"{share.count} ({share.p:.4f}, 95 % Wilson interval [{share.ci95[0]:.4f}, {share.ci95[1]:.4f}])"


def _sensitivity_text(result) -> list[str]:
    """The Sobol' indices as a table: one row per input, S1 and ST (with their 95 % half-widths) per output."""
    shown = list(result.indices)
    header = "".join(f"{studies.OUTPUT_LABELS[o]:>30}" for o in shown)
    lines = [f"  {'':<24}{header}", f"  {'input':<24}" + f"{'S1':>15}{'ST':>15}" * len(shown)]
    for name in result.inputs:
        cells = ""
        for output in shown:
            index = result.indices[output][name]
            cells += f"{index.first_order:>8.3f} ±{index.first_order_ci95:<5.3f}{index.total:>8.3f} ±{index.total_ci95:<5.3f}"
        lines.append(f"  {name:<24}{cells}")
    lines += [f"  {studies.OUTPUT_LABELS[o]}: no indices: {why}" for o, why in result.missing.items()]
    return lines


@_study_command
def cmd_sensitivity(args, interrupts):
    base = maneuver_from_args(args)
    dispersions = studies.load_dispersions(args.dispersions)
    studies.check_samples(args.samples)  # bad --samples or --seed: say so before flying
    studies.StudySpec.random(base, dispersions, 1, args.seed)
    _check_outputs(args)
    result = _fly(
        args,
        interrupts,
        "sensitivity",
        lambda engine, display: studies.sensitivity(
            base, args.samples, args.seed, dispersions, chunk_size=args.chunk_size, progress=display, engine=engine
        ),
    )
    if args.plot and len(result.table):
        studies.plot_sensitivity(result, args.plot)
    if args.json:
        print_json(result.to_dict())
    else:
        source = args.dispersions or studies.DEFAULT_DISPERSIONS
        print(
            f"Sobol' sensitivity of {base.name}: {len(result.table)} flights ({args.samples} samples x "
            f"{len(result.inputs) + 2}), seed {args.seed}, dispersions from {source}"
        )
        print(f"  success {_share_text(result.success)}: captured intact, apoapsis radius within {_limit_text(base)}")
        print("  first-order (S1) and total (ST) indices, each ± its 95 % bootstrap half-width")
        for line in _sensitivity_text(result) + _footer(result.table, args):
            print(line)
    _finish(result.table, args)


def _add_study_arguments(p) -> None:
    add_output(
        p,
        "-o",
        "--output",
        metavar="FILE.parquet",
        help="write the table as Parquet (base preset, spec, seed and version in its metadata)",
    )
    add_output(p, "--csv", metavar="FILE.csv", help="write the table as CSV too")
    add_output(p, "--plot", metavar="FILE.png", help="draw the study's figure")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on an existing Dask cluster (e.g. tcp://127.0.0.1:8786)")
    p.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes of the embedded cluster (default: one per core; 0: serially, here)",
    )
    p.add_argument("--chunk-size", type=int, metavar="N", help="cases per task (default: 8 tasks per worker, <= 50)")
    p.add_argument("--dashboard", action="store_true", help="serve the Dask dashboard on 127.0.0.1")


def register(sub) -> None:
    p = sub.add_parser("sweep", help="fly a full-factorial grid of varied keys")
    add_maneuver_arguments(p, check=False)
    p.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="KEY=START:STOP:COUNT",
        help="a varied key and its evenly spaced values (repeatable: the grid is every combination)",
    )
    p.add_argument("--trim", action="store_true", help="trim each case (alpha0 so that e_f = e_t)")
    p.add_argument("--size", action="store_true", help="size each case (F_max = sigma_u A / safety_factor)")
    _add_study_arguments(p)
    p.set_defaults(func=cmd_sweep, simulates_on_workers=True)

    p = sub.add_parser("corridor", help="the band of periapsis radii in which the design captures intact")
    add_maneuver_arguments(p, check=False)
    p.add_argument("--vary", metavar="KEY=START:STOP:COUNT", help="draw the corridor against a second key")
    p.add_argument("--span-m", type=float, metavar="M", help="half-width of the first scan (default: 5 scale heights)")
    p.add_argument("--scan-points", type=int, default=41, metavar="N", help="radii in the first scan (default: 41)")
    p.add_argument(
        "--tolerance-m", type=float, default=10.0, metavar="M", help="edges found to within this (default: 10 m)"
    )
    _add_study_arguments(p)
    p.set_defaults(func=cmd_corridor, simulates_on_workers=True)

    p = sub.add_parser("montecarlo", help="odds of each outcome under dispersions of the inputs")
    add_maneuver_arguments(p, check=False)
    p.add_argument("--cases", type=int, default=1000, metavar="N", help="number of random cases (default: 1000)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the random streams (default: 0)")
    p.add_argument(
        "--dispersions",
        metavar="FILE.toml",
        help="what is dispersed and how (default: presets/dispersions/default.toml)",
    )
    _add_study_arguments(p)
    p.set_defaults(func=cmd_montecarlo, simulates_on_workers=True)

    p = sub.add_parser("sensitivity", help="which dispersed input drives failure: Sobol' indices")
    add_maneuver_arguments(p, check=False)
    p.add_argument(
        "--samples",
        type=int,
        default=256,
        metavar="N",
        help="Sobol' base samples, a power of 2: N x (inputs + 2) flights (default: 256)",
    )
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the sequence and bootstrap (default: 0)")
    p.add_argument(
        "--dispersions",
        metavar="FILE.toml",
        help="what is dispersed and how (default: presets/dispersions/default.toml)",
    )
    _add_study_arguments(p)
    p.set_defaults(func=cmd_sensitivity, simulates_on_workers=True)
