"""`tetherviz robust`: the lightest tether that succeeds with an asked probability under dispersions.

One probability writes its design as a preset (-o design.toml) that `tetherviz montecarlo` confirms on fresh
seeds; several (`--probability 0.9,0.99`) give the trade curve of mass against probability (printed, --curve
Parquet, --plot PNG), with `--compare-rods N` the flexible model's beside it. Every Monte Carlo runs on the study
engine; Ctrl-C writes the best design so far, marked PARTIAL, and exits with status 130.
"""

from __future__ import annotations

import logging
import math
import sys
import time
from pathlib import Path

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

from .. import study as studies
from ..core.errors import NotFinishedError, ParameterError
from ..core.params import with_model
from ..core.presets import to_toml
from ..core.result import describe_model
from ..study.published import CASES
from ._common import (
    CommandError,
    CommandInterrupted,
    add_maneuver_arguments,
    add_output,
    maneuver_from_args,
    print_json,
    write_output,
)
from .study import PLAIN_PROGRESS_EVERY_S, QUIET_LOGGERS, _study_command

SUFFIXES = {"-o": (".toml", "output"), "--curve": (".parquet", "curve"), "--plot": (".png", "plot")}


class _SearchDisplay:
    """The search on stderr: candidates done, flights, the best mass so far, and a bar of the Monte Carlo in
    flight (plain lines every few seconds when stderr is no terminal)."""

    def __init__(self, label: str):
        self.label, self.console = label, Console(stderr=True)
        self.bar, self.last_line = None, -math.inf

    def __enter__(self):
        if self.console.is_terminal:
            self.bar = Progress(
                TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TextColumn("cases"),
                console=self.console,
            )  # fmt: skip
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=None)
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.stop()

    def __call__(self, p) -> None:
        best = f"best {p.best_mass_kg:.1f} kg" if p.best_mass_kg is not None else "none reaches the bound yet"
        text = f"{self.label}: candidate {p.candidates + 1}/{p.max_candidates}, {p.flights:,} flights, {best}"
        done, total = (p.study.done, p.study.total) if p.study is not None else (0, None)
        if self.bar is not None:
            self.bar.update(self.task, description=text, completed=done, total=total)
        elif time.monotonic() - self.last_line >= PLAIN_PROGRESS_EVERY_S:
            self.last_line = time.monotonic()
            print(f"{text}, {p.elapsed_s:.0f} s", file=sys.stderr, flush=True)


def _probabilities(text: str) -> list[float]:
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise ParameterError("--probability", f"expected numbers in (0, 1), comma separated, got {text!r}") from None
    for value in values:
        studies.check_fraction("--probability", value)
    if len(set(values)) != len(values):
        raise ParameterError("--probability", f"each probability once, got {text!r}")
    return sorted(values)


def _check(args, probabilities: list[float]) -> int:
    """Everything checked before the cluster starts; the common cases' count."""
    for flag, (suffix, dest) in SUFFIXES.items():
        path = getattr(args, dest)
        if path and Path(path).suffix.lower() != suffix:
            raise CommandError(f"{flag}: expected a file name ending in {suffix}, got {path!r}")
    if args.output and len(probabilities) > 1:
        raise CommandError("-o: writes one design; with several probabilities use --curve FILE.parquet and --plot")
    if args.compare_rods is not None and len(probabilities) == 1:
        raise CommandError("--compare-rods: draws a second trade curve; give several --probability values")
    if args.compare_rods is not None and not 2 <= args.compare_rods <= 100:
        raise ParameterError("--compare-rods", f"expected 2 to 100 rods, got {args.compare_rods}")
    if args.max_candidates < 1:
        raise ParameterError("--max-candidates", f"expected at least 1 candidate, got {args.max_candidates}")
    studies.check_fraction("--confidence", args.confidence)
    cases = args.cases if args.cases is not None else studies.default_cases(probabilities[-1], args.confidence)
    for p in probabilities:
        studies.check_request(p, args.confidence, cases, args.seed)
    return cases


def _label(m) -> str:
    return describe_model(m.model, m.rods, m.spring)


@_study_command
def cmd_robust(args, interrupts):
    base = maneuver_from_args(args)
    probabilities = _probabilities(args.probability)
    cases = _check(args, probabilities)
    studies.load_dispersions(args.dispersions)  # a bad file is said before the cluster starts
    models = [base] + ([with_model(base, "flexible", args.compare_rods)] if args.compare_rods else [])
    curves: dict[str, list] = {}
    with studies.open_engine(args.scheduler, args.workers) as engine:
        for name in QUIET_LOGGERS:
            logging.getLogger(name).setLevel(logging.CRITICAL)
        for model in models:
            with _SearchDisplay(f"robust ({_label(model)})") as display:
                curves[_label(model)] = results = studies.robust_curve(
                    model, probabilities, args.confidence, cases, args.seed, args.dispersions,
                    max_candidates=args.max_candidates, chunk_size=args.chunk_size, progress=display, engine=engine,
                    guidance=args.guidance,
                )  # fmt: skip
            if results[-1].stopped:
                break
        interrupts.hold()  # from here a Ctrl-C waits: the files are written whole
    last = list(curves.values())[-1][-1]
    _write(args, curves, last)
    if args.json:
        print_json({label: [r.to_dict() for r in results] for label, results in curves.items()})
    else:
        for line in _text(curves, args):
            print(line)
    if last.stopped == "interrupted":
        raise CommandInterrupted(f"after {len(last.candidates)} candidates: {_kept(args, last)}")
    if last.stopped:
        raise NotFinishedError(f"{last.stopped}; {_kept(args, last)}")


def _write(args, curves: dict, last) -> None:
    if args.output and last.maneuver is not None:
        write_output(args.output, to_toml(last.maneuver))
    if args.curve:
        studies.write_curve([r for results in curves.values() for r in results], args.curve)
    if args.plot:
        studies.plot_robust_curve(curves, args.plot)


def _kept(args, last) -> str:
    curve = [f"the curve so far to {path}" for path in (args.curve, args.plot) if path]
    if not args.output:
        return ", ".join(curve) + " written" if curve else "nothing written (no -o)"
    if last.maneuver is None:
        return "no design flown yet; nothing written"
    return f"the best design so far written to {args.output}, marked PARTIAL"


def _text(curves: dict, args) -> list[str]:
    first = next(iter(curves.values()))[0]
    note = f" ({studies.ILLUSTRATIVE})" if first.dispersion_source == str(studies.DEFAULT_DISPERSIONS) else ""
    lines = [
        f"robust minimum mass of {args.preset}: success (captured intact, apoapsis within the limit) with lower "
        f"Wilson bound at {first.confidence:g} confidence >= the asked probability",
        f"  common cases  {first.cases:,} dispersed flights for every candidate, seed {first.seed}, "
        f"dispersions from {first.dispersion_source}{note}",
    ]
    for label, results in curves.items():
        lines.append(f" {label} model")
        lines += _design_lines(results[0], args) if len(results) == 1 and len(curves) == 1 else _curve_lines(results)
    return lines


def _design_lines(r, args) -> list[str]:
    start = r.start
    lines = [
        f"  search        {r.message}; {len(r.candidates)} Monte Carlo studies, {r.flights:,} flights in "
        f"{r.elapsed_s:.0f} s",
        f"  started at    l {start['tether_length_m'] / 1e3:.3f} km, spin {start['spin_rate_rad_s']:.4e} rad/s, "
        f"R_p {start['periapsis_radius_m'] / 1e3:,.3f} km, e_t {start['target_eccentricity']:.4f}, "
        f"d {start['tether_diameter_m'] * 1e3:.3f} mm",
    ]
    if r.best is None:
        return [*lines, "  design        none flown"]
    b, m = r.best, r.maneuver
    label = "design" if r.final and b.meets else "best so far" if b.meets else "closest"
    delta_v, propellant = r.propellant
    raised, raise_dv, raise_propellant = r.raise_burn
    lines += [
        f"  {label:<13} {b.tether_mass_kg:.1f} kg: l {m.tether_length_m / 1e3:.3f} km, d {b.diameter_m * 1e3:.4f} mm, "
        f"spin {m.spin_rate_rad_s:.4e} rad/s, R_p {m.periapsis_radius_m / 1e3:,.3f} km, "
        f"e_t {m.target_eccentricity:.4f}, alpha0 {m.alpha0_deg:.3f} deg"
        + (f", guided (jettison {m.jettison_area_fraction:g} of the probe's area)" if m.guidance != "off" else ""),
        f"  success       {b.successes} of {b.cases} ({b.successes / b.cases:.4f}), lower bound {b.lower_bound:.4f} "
        f"{'>=' if b.meets else '<'} {r.probability:g}" + (f"; {b.note}" if b.note else ""),
        f"  propellant    a propulsive capture into the same orbit (e_t {m.target_eccentricity:.4f}): "
        f"{propellant:.0f} kg (dV {delta_v / 1e3:.3f} km/s); the tether is {b.tether_mass_kg / propellant:.0%} of it",
        f"  later burn    the periapsis raised at apoapsis to {raised / 1e3:,.0f} km (out of the atmosphere): "
        f"dV {raise_dv:.1f} m/s, {raise_propellant:.1f} kg, as for a propulsive capture into that orbit",
    ]
    if args.output:
        lines.append(f"  written to    {args.output}" + ("" if r.final and b.meets else " (PARTIAL)"))
        lines.append(f"  confirm with  tetherviz montecarlo {args.output} --cases 10000 --seed {r.seed + 1}")
    return lines


def _curve_lines(results: list) -> list[str]:
    header = (
        f"  {'asked p':>8}{'mass kg':>9}{'d mm':>8}{'l km':>8}{'spin rad/s':>12}{'R_p km':>11}{'e_t':>8}"
        f"{'success':>9}{'bound':>8}{'propellant kg':>15}  search"
    )
    lines = [header]
    for r in results:
        b = r.best
        if b is None or not b.meets:
            closest = f"closest {b.successes} of {b.cases}, bound {b.lower_bound:.4f}" if b else r.message
            note = f"; {b.note}" if b is not None and b.note else ""
            lines.append(
                f"  {r.probability:>8g}   no design reaches the bound in {len(r.candidates)} flights ({closest}{note})"
            )
            continue
        length, spin, periapsis, eccentricity = b.geometry
        lines.append(
            f"  {r.probability:>8g}{b.tether_mass_kg:>9.1f}{b.diameter_m * 1e3:>8.3f}{length / 1e3:>8.2f}"
            f"{spin:>12.4e}{periapsis / 1e3:>11.3f}{eccentricity:>8.4f}{b.successes:>9d}{b.lower_bound:>8.4f}"
            f"{r.propellant[1]:>15.0f}  {r.message if r.final else 'PARTIAL: ' + r.stopped}"
        )
    return lines


def _rods(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(part) for part in text.split(","))
    except ValueError:
        raise ParameterError("--rods", f"expected 0 (rigid) or rod counts, comma separated, got {text!r}") from None


def _variants(text: str) -> tuple:
    from ..study.robust_report import VARIANTS

    modes = text.split(",")
    if not modes or any(mode not in VARIANTS for mode in modes) or len(set(modes)) < len(modes):
        allowed = ", ".join(VARIANTS)
        raise ParameterError("--guidance", f"expected some of {allowed}, comma separated, each once, got {text!r}")
    return tuple(VARIANTS[mode] for mode in modes)


def _report_command(size, output: str | None) -> str:
    """The command line that makes this report, with every size stated."""
    from ..study.robust_report import VARIANTS

    cases = "".join(f" --case {c}" for c in size.cases) if size.cases != CASES else ""
    modes = ",".join(mode for variant in size.variants for mode, v in VARIANTS.items() if v == variant)
    return (
        f"tetherviz robust-report --cases {size.search_cases} --monte-carlo-cases {size.monte_carlo_cases} "
        f"--samples {size.samples} --rods {','.join(map(str, size.rods))} --max-candidates {size.max_candidates} "
        f"--seed {size.seed}{cases} --guidance {modes}" + (f" -o {output}" if output else "")
    )


REPORT_SIZES = {  # option -> field of RobustReportSize; an option not given keeps the field's default
    "probability": "probability", "confidence": "confidence", "cases": "search_cases",
    "monte_carlo_cases": "monte_carlo_cases", "samples": "samples", "max_candidates": "max_candidates",
    "seed": "seed", "workers": "workers",
}  # fmt: skip


def cmd_robust_report(args):
    from ..core.files import check_target
    from ..study import robust_report as report_of

    given = {
        field: getattr(args, option) for option, field in REPORT_SIZES.items() if getattr(args, option) is not None
    }
    size = report_of.RobustReportSize(tuple(args.case or CASES), _rods(args.rods), _variants(args.guidance), **given)
    size.check()
    folder = Path(args.output).parent if args.output else None
    for name in report_of.figure_names(size.cases).values() if folder is not None else ():
        if (folder / name).parent.is_dir():  # the figures beside the report follow its overwrite rule, checked first
            check_target(folder / name, force=args.force)
    command = _report_command(size, args.output)

    def written(report) -> None:
        if folder is not None:
            report_of.write_robust_figures(report, folder)
            write_output(args.output, report_of.report_markdown(report, command))
            print(f"robust report: {'; '.join(report.parts_done)} written to {args.output}", file=sys.stderr)

    def log(text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    try:
        report = report_of.robust_report(size, log=log, on_part=written)
    except KeyboardInterrupt:
        raise CommandInterrupted("the parts finished before it stay written; the one running is not") from None
    if folder is None:
        print(report_of.report_markdown(report, command))


def register(sub) -> None:
    p = sub.add_parser("robust", help="the lightest tether that succeeds with an asked probability (dispersions)")
    add_maneuver_arguments(p, check=False)
    p.add_argument(
        "--probability", default="0.99", metavar="P[,P...]",
        help="asked success probability in (0, 1); several, comma separated, give the trade curve (default 0.99)",
    )  # fmt: skip
    p.add_argument("--confidence", type=float, default=0.95, help="of the lower Wilson bound, in (0, 1) (0.95)")
    p.add_argument(
        "--cases", type=int, metavar="N",
        help="common dispersed cases per candidate (default: 1000, or twice the fewest that can reach the bound)",
    )  # fmt: skip
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the common cases (default: 0)")
    p.add_argument("--dispersions", metavar="FILE.toml", help="default: presets/dispersions/default.toml")
    p.add_argument(
        "--max-candidates", type=int, default=studies.DEFAULT_MAX_CANDIDATES, metavar="N",
        help=f"geometries flown at most, per probability (default {studies.DEFAULT_MAX_CANDIDATES})",
    )  # fmt: skip
    p.add_argument("--compare-rods", type=int, metavar="N", help="with several probabilities: also the flexible model")
    p.add_argument(
        "--guidance", action="store_true",
        help='design with the jettison guidance (guidance = "jettison" in every case and in the design)',
    )  # fmt: skip
    add_output(p, "-o", "--output", metavar="DESIGN.toml", help="write the design as a preset")
    add_output(p, "--curve", metavar="FILE.parquet", help="write the trade curve as Parquet")
    add_output(p, "--plot", metavar="FILE.png", help="draw the trade curve")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on an existing Dask cluster (e.g. tcp://127.0.0.1:8786)")
    p.add_argument("--workers", type=int, metavar="N", help="worker processes of the embedded cluster (0: here)")
    p.add_argument("--chunk-size", type=int, metavar="N", help="cases per task (default: 8 tasks per worker, <= 50)")
    p.set_defaults(func=cmd_robust, simulates_on_workers=True)

    p = sub.add_parser("robust-report", help="docs/robust-design.md: the published cases designed for dispersions")
    p.add_argument("--case", action="append", choices=CASES, help="one published case (repeatable; default all)")
    p.add_argument("--rods", default="0,3", help="models: 0 rigid, N the flexible model's rods (default 0,3)")
    p.add_argument("--probability", type=float, help="asked success probability (default 0.99)")
    p.add_argument("--confidence", type=float, help="of the lower Wilson bound (default 0.95)")
    p.add_argument("--cases", type=int, metavar="N", help="common cases per candidate of a search (default 1000)")
    p.add_argument("--monte-carlo-cases", type=int, metavar="N", help="of each published optimum (default 4000)")
    p.add_argument("--samples", type=int, metavar="N", help="Sobol' base samples, a power of 2 (default 64)")
    p.add_argument(
        "--max-candidates",
        type=int,
        metavar="N",
        help=f"geometries flown at most, per search ({studies.DEFAULT_MAX_CANDIDATES})",
    )
    p.add_argument("--seed", type=int, metavar="S", help="seed of every study (default: 0)")
    p.add_argument(
        "--guidance", default="off,jettison", metavar="MODE[,MODE]",
        help="design unguided (off), guided (jettison), or both side by side (default off,jettison)",
    )  # fmt: skip
    p.add_argument("--workers", type=int, metavar="N", help="worker processes of the embedded cluster (0: here)")
    add_output(p, "-o", "--output", metavar="REPORT.md", help="write the report and its figures (default: print)")
    p.set_defaults(func=cmd_robust_report, simulates_on_workers=True)
