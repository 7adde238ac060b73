"""`tetherviz export PRESET -o FILE.html`: the explorer's scene of a maneuver as one offline HTML file; with
`--lesson LESSON`, a guided lesson (every step's words and scene) as one."""

from __future__ import annotations

import argparse

from ..core.errors import ParameterError
from ..core.presets import load_preset
from ._common import (
    CommandError,
    add_maneuver_arguments,
    add_output,
    fly_with_progress,
    maneuver_from_args,
    outcome_status,
    print_json,
    print_result,
)

VIEWS = ("follow", "orbit")
MAX_BENDING = 100.0  # the scene caps the drawn factor by geometry anyway


def cmd_export(args: argparse.Namespace) -> int:
    from ..explorer._offline import save_scene_html  # viser loads on first use

    if not 1.0 <= args.bending <= MAX_BENDING:
        raise ParameterError("--bending", f"{args.bending:g} is outside the allowed range [1, {MAX_BENDING:g}]")
    if args.lesson is not None:
        return export_lesson(args)
    if args.preset is None:
        raise CommandError("give the PRESET to export, or --lesson LESSON")
    result = fly_with_progress("export", maneuver_from_args(args))
    path = save_scene_html(result, args.output, view=args.view, exaggeration=args.bending)
    args.kept = f"the scene {path} is complete"  # what a Ctrl-C from here until the process ends says
    print_result(
        args, result, f"scene written to {path}: open it in any browser (no Python, no network needed)", scene=path
    )
    return outcome_status("export", args, result)


def export_lesson(args: argparse.Namespace) -> int:
    """Fly every step's preset (each once) and write the lesson as one offline page."""
    from ..explorer._lesson_page import save_lesson_html  # viser loads on first use
    from ..study.lessons import load_lesson

    if args.preset is not None or args.set or args.model is not None or args.rods is not None or args.check:
        raise CommandError(
            "--lesson exports the presets of its steps: give --lesson alone, not with a PRESET or its options"
        )
    lesson = load_lesson(args.lesson)
    flown = {
        name: fly_with_progress("export", load_preset(name)) for name in dict.fromkeys(s.preset for s in lesson.steps)
    }
    path = save_lesson_html(
        lesson, [flown[step.preset] for step in lesson.steps], args.output, view=args.view, exaggeration=args.bending
    )
    args.kept = f"the lesson {path} is complete"
    if args.json:
        print_json({"lesson": lesson.name, "steps": len(lesson.steps), "file": path})
    else:
        print(
            f"lesson written to {path}: {len(lesson.steps)} steps, open it in any browser (no Python, no network needed)"
        )
    return 0


def register(sub) -> None:
    p = sub.add_parser("export", help="fly one maneuver and save the explorer's scene as one offline HTML file")
    add_maneuver_arguments(p, preset_optional=True)
    p.add_argument(
        "--lesson", metavar="LESSON", help="export a guided lesson (a name or FILE.toml) instead: every step"
    )
    p.add_argument("--view", choices=VIEWS, default="follow", help="follow the tether (default) or the whole orbit")
    p.add_argument("--bending", type=float, default=1.0, metavar="FACTOR", help="bending exaggeration (default 1)")
    add_output(p, "-o", "--output", metavar="FILE.html", required=True, help="HTML file to write")
    p.set_defaults(func=cmd_export)
