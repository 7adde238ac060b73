"""`tetherviz optimize` and `tetherviz reproduce`: minimum-mass design and the published study."""

from __future__ import annotations

import sys
import time

from ..core.presets import to_toml
from ..core.result import describe_model
from ..design.optimize import METHOD, OptimizationInterrupted, optimize
from ._common import (
    CommandInterrupted,
    Heartbeat,
    add_check_argument,
    add_model_arguments,
    add_output,
    check_count,
    maneuver_from_args,
    outcome_status,
    print_json,
    say,
    summary_dict,
    write_output,
)

OPTIMUM_KEYS = (
    "tether_mass_kg",
    "tether_length_m",
    "tether_diameter_m",
    "spin_rate_rad_s",
    "periapsis_radius_m",
    "alpha0_deg",
    "alpha_min_deg",
    "e_final",
    "clearance_m",
    "min_tension_N",
    "max_tension_N",
    "evaluations",
    "converged",
)


class _TerminalProgress:
    """One status line, rewritten in place on a terminal, every 10th evaluation otherwise."""

    def __init__(self, stream=None, heartbeat=None):
        self.stream = stream or sys.stderr  # looked up per run: sys.stderr may be replaced after import
        self.live = self.stream.isatty()
        self.heartbeat = heartbeat

    def __call__(self, info):
        if self.heartbeat is not None:
            self.heartbeat.touch(f"optimising: start {info.start}/{info.starts}, {info.evaluations} points")
        if not self.live and info.evaluations % 10:
            return
        v = info.violations
        if "failed" in v:
            violations = f"point failed: {v['failed']}"
        else:
            violations = f"clearance short {v['clearance_m']:.0f} m, compression {v['compression_N']:.1f} N"
        best = f"{info.best_mass_kg:.3f} kg" if info.best_mass_kg is not None else "none feasible yet"
        line = (
            f"start {info.start}/{info.starts}  evaluation {info.evaluations:4d} ({info.simulations} maneuvers)  "
            f"best {best}  [{violations}]  {info.elapsed_s:.1f} s"
        )
        self.stream.write(("\r\033[K" + line) if self.live else line + "\n")
        self.stream.flush()

    def finish(self):
        if self.live:
            self.stream.write("\n")


def optimum_dict(opt) -> dict:
    data = summary_dict(opt.result)
    m = opt.maneuver
    data.update(
        tether_length_m=m.tether_length_m,
        spin_rate_rad_s=m.spin_rate_rad_s,
        periapsis_radius_m=m.periapsis_radius_m,
        alpha0_deg=m.alpha0_deg,
        evaluations=opt.evaluations,
        converged=opt.converged,
    )
    ordered = {k: data[k] for k in OPTIMUM_KEYS}
    ordered.update(
        message=opt.message,
        method=opt.method,
        kind=opt.kind,
        model=opt.model,
        rods=m.rods,
        spring=m.spring,
        simulations=opt.simulations,
        elapsed_s=opt.elapsed_s,
        timings_s=opt.timings_s,
        start={
            "tether_length_m": opt.start.tether_length_m,
            "spin_rate_rad_s": opt.start.spin_rate_rad_s,
            "periapsis_radius_m": opt.start.periapsis_radius_m,
            "alpha0_deg": opt.start.alpha0_deg,
        },
        starts=[
            {
                "alpha0_deg": r.alpha0_deg,
                "alpha_min_deg": r.alpha_min_deg,
                "kind": r.kind,
                "evaluations": r.evaluations,
                "message": r.message,
                "best_mass_kg": r.best.mass_kg if r.best is not None else None,
            }
            for r in opt.runs
        ],
    )
    return ordered


def _partial(opt):
    """The best point of an interrupted optimisation, named so that nobody takes it for an optimum."""
    return opt.maneuver.replace(
        name=f"{opt.start.name} (PARTIAL: optimisation interrupted after {opt.evaluations} points)",
        description=f"PARTIAL, not an optimum: the best point when tetherviz optimize was interrupted. {opt.maneuver.description}",
    )


def cmd_optimize(args):
    check_count("--max-evaluations", args.max_evaluations)
    check_count("--time-budget", args.time_budget, least=0, whole=False)
    maneuver = maneuver_from_args(args)
    model, rods = maneuver.model, maneuver.rods
    say("optimize", f"{METHOD}; model {describe_model(model, rods, maneuver.spring)}")
    with Heartbeat("optimize", "looking for start points (trimming alpha0 near the preset)") as heartbeat:
        reporter = _TerminalProgress(heartbeat=heartbeat)
        try:
            opt = optimize(
                maneuver,
                model=model,
                rods=rods,
                progress=reporter,
                max_evaluations=args.max_evaluations,
                time_budget_s=args.time_budget,
            )
        finally:
            reporter.finish()
    interrupted = opt.message.startswith("interrupted")
    written = _partial(opt) if interrupted else opt.maneuver
    if args.output:
        write_output(args.output, to_toml(written))
    if args.json:
        print_json({**optimum_dict(opt), "partial": interrupted, "name": written.name})
    else:
        _print_optimum(opt, args)
    if interrupted:
        where = f"its best point written to {args.output}, marked PARTIAL" if args.output else "nothing written"
        raise CommandInterrupted(f"after {opt.evaluations} points: {where}")
    return outcome_status("optimize", args, opt.result)


def _print_optimum(opt, args) -> None:
    s, m = opt.result.summary, opt.maneuver
    print(f"{opt.message}: {opt.evaluations} points, {opt.simulations} maneuvers flown in {opt.elapsed_s:.1f} s")
    print(
        f"  started from       l {opt.start.tether_length_m / 1e3:.2f} km, "
        f"spin {opt.start.spin_rate_rad_s:.4e} rad/s, "
        f"R_p {opt.start.periapsis_radius_m / 1e3:,.2f} km; starts tried:"
    )
    for run in opt.runs:
        best = f"{run.best.mass_kg:.3f} kg" if run.best is not None else "no feasible point"
        print(
            f"    alpha0 {run.alpha0_deg:8.3f} deg ({run.kind}, alpha_min {run.alpha_min_deg:.1f} deg): "
            f"{best} after {run.evaluations} points, {run.message}"
        )
    label = "best so far" if opt.message.startswith("interrupted") else "optimum"
    print(f"  {label.ljust(18)} {s.tether_mass_kg:.3f} kg, {opt.kind} (alpha_min {s.alpha_min_deg:.2f} deg)")
    print(f"  tether             l {m.tether_length_m / 1e3:.3f} km, d {m.tether_diameter_m * 1e3:.4f} mm")
    print(
        f"  spin, periapsis    {m.spin_rate_rad_s:.5e} rad/s, R_p {m.periapsis_radius_m / 1e3:,.3f} km, "
        f"alpha0 {m.alpha0_deg:.4f} deg"
    )
    print(
        f"  constraints        e_f {s.e_final:.8f} (target {m.target_eccentricity}), clearance "
        f"{s.clearance_m / 1e3:.3f} km (target {m.clearance_target_m / 1e3:.3f}), T_min {s.min_tension_N:.1f} N"
    )
    if args.output:
        print(f"  written to         {args.output}")


def cmd_reproduce(args):
    from pathlib import Path

    from ..core.files import check_target
    from ..study.reproduce import design_map_figure_paths, report_markdown, reproduce, write_design_map_figures

    if args.output:  # the figures beside the report follow its overwrite rule, checked before the long run
        for figure in design_map_figure_paths(Path(args.output).parent):
            if figure.parent.is_dir():
                check_target(figure, force=args.force)
    started = time.perf_counter()
    with Heartbeat("reproduce", "starting", every_s=15.0) as heartbeat:
        log = heartbeat.log_stage

        try:
            reproduction = reproduce(log=log)
        except (KeyboardInterrupt, OptimizationInterrupted):
            raise CommandInterrupted(
                f"after {time.perf_counter() - started:.0f} s, during {heartbeat.doing}: no report written "
                "(it needs every part)"
            ) from None
    report = report_markdown(reproduction, output=args.output)
    if args.output:
        figures = write_design_map_figures(reproduction, Path(args.output).parent)
        write_output(args.output, report)
        print(
            f"report written to {args.output} (and {len(figures)} figures) in {time.perf_counter() - started:.0f} s",
            file=sys.stderr,
        )
    else:
        print(report)


def register(sub):
    p = sub.add_parser("optimize", help="find the minimum-mass maneuver near a preset (docs/model.md, optimisation)")
    p.add_argument("preset", help="preset file or name (see presets/); its spin, periapsis and length start the search")
    add_model_arguments(p)
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a preset field (repeatable)")
    p.add_argument("--max-evaluations", type=int, default=200, help="points per start, at least 1 (default 200)")
    p.add_argument("--time-budget", type=float, metavar="SECONDS", help="stop with the best point after this long")
    p.add_argument("--json", action="store_true", help="print the optimum as JSON")
    add_check_argument(p)
    add_output(p, "-o", "--output", metavar="OUT.toml", help="write the optimum as a preset")
    p.set_defaults(func=cmd_optimize)

    from ..study.published import TITLE

    p = sub.add_parser("reproduce", help=f"reproduce the published study ({TITLE}) as one Markdown report")
    add_output(p, "-o", "--output", metavar="REPORT.md", help="write the report here (default: print it)")
    p.set_defaults(func=cmd_reproduce)
