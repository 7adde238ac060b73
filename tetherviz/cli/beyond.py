"""`tetherviz beyond`: the published optima flown beyond the paper's model, as one Markdown report."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ._common import CommandInterrupted, Heartbeat, add_output, write_output


def cmd_beyond(args):
    from ..core.files import check_target
    from ..study.beyond import beyond, figure_path, report_markdown, write_figures
    from ..study.published import CASES

    if args.output and figure_path(Path(args.output).parent).parent.is_dir():  # the figure follows the report's rule
        check_target(figure_path(Path(args.output).parent), force=args.force)
    started = time.perf_counter()
    with Heartbeat("beyond", "starting", every_s=15.0) as heartbeat:
        log = heartbeat.log_stage

        try:
            found = beyond(tuple(args.case or CASES), tuple(args.material or ()) or None, log=log)
        except KeyboardInterrupt:
            raise CommandInterrupted(f"after {time.perf_counter() - started:.0f} s: no report written") from None
    report = report_markdown(found, output=args.output)
    if args.output:
        figures = write_figures(found, Path(args.output).parent)
        write_output(args.output, report)
        print(
            f"report written to {args.output} (and {len(figures)} figure) in {found.elapsed_s:.0f} s", file=sys.stderr
        )
    else:
        print(report)


def register(sub):
    from ..core.environment import materials
    from ..study.published import CASES

    p = sub.add_parser("beyond", help="the published optima with a rotating atmosphere, tables and heating (report)")
    add_output(p, "-o", "--output", metavar="REPORT.md", help="write the report here (default: print it)")
    p.add_argument("--case", action="append", choices=CASES, help="fly only this published case (repeatable)")
    p.add_argument(
        "--material", action="append", choices=list(materials()), help="heat only this material (repeatable)"
    )
    p.set_defaults(func=cmd_beyond)
