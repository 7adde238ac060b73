"""What every command shares: the maneuver arguments, one-line errors, JSON output, output files
(checked before the work, one overwrite rule), Ctrl-C, progress, and exit codes.

Exit codes: 0 ran; 2 bad input (nothing flown, nothing written); 3 with --check, when the
outcome is not a capture; 4 the work could not be finished: a flight over its budget or failed by
the integrator (nothing written), or a study whose cluster was lost (its finished rows written,
marked incomplete); 130 interrupted (what was kept is said, and marked partial).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import threading
import time
from pathlib import Path

from ..core.errors import ParameterError, TetherVizError
from ..core.files import atomic_write, check_target
from ..core.params import MODELS, Maneuver, apply_overrides, with_model, with_rods
from ..core.presets import load_preset
from ..core.result import BREAK_TOLERANCE, HEATING_FIELDS, describe_model, format_summary
from ..design import fly

EXIT_OK, EXIT_BAD_INPUT, EXIT_NOT_CAPTURED, EXIT_NOT_FINISHED, EXIT_INTERRUPTED = 0, 2, 3, 4, 130
STDOUT = "-"
FAST_START_TIMEOUT_S = 600.0  # building the kernels ahead of time, numba compiling them all on a cold cache

JSON_KEYS = (
    "outcome",
    "captured",
    "e_final",
    "max_tension_N",
    "min_tension_N",
    "breaking_load_N",
    "clearance_m",
    "alpha_min_deg",
    "min_probe_altitude_m",
    "tether_mass_kg",
    "tether_diameter_m",
    "delta_v_m_s",
    "propellant_mass_kg",
    "apoapsis_radius_m",
    "peak_dynamic_pressure_Pa",
    "spin_tension_before_N",
    "spin_tension_after_N",
    "max_normal_at_orbiter_N",
    "max_normal_at_probe_N",
    "model",
    "rods",
    "spring",
    "compute_time_s",
)


class CommandError(TetherVizError):
    """An error to print as one line (no traceback)."""


class CommandInterrupted(KeyboardInterrupt):
    """Ctrl-C, caught by a command that says what it kept (`kept`); main() prints it and exits 130."""

    def __init__(self, kept: str):
        super().__init__(kept)
        self.kept = kept


# --- arguments --------------------------------------------------------------------------------------------------


def add_maneuver_arguments(parser, check: bool = True, preset_optional: bool = False) -> None:
    """PRESET, --model, --rods N, --set KEY=VALUE, --json and --check: the arguments of every command that flies a maneuver
    (`preset_optional`: the command has another way to name what it flies)."""
    parser.add_argument(
        "preset", nargs="?" if preset_optional else None, help="preset file or name (`tetherviz presets` lists them)"
    )
    add_model_arguments(parser)
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a preset field (repeatable)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    if check:
        add_check_argument(parser)


def add_model_arguments(parser) -> None:
    parser.add_argument(
        "--model",
        choices=MODELS,
        help="rigid (1 rod), flexible (rods and the tether's spring) or pinned-chain (rods, no spring); "
        "default: the preset's",
    )
    parser.add_argument("--rods", type=int, help="number of rods (more than 1 on a rigid preset: the flexible model)")


def add_check_argument(parser) -> None:
    parser.add_argument(
        "--check", action="store_true", help="exit with status 3 when the outcome is not a capture (for scripts)"
    )


def add_output(parser, *flags: str, metavar: str, help: str, stdout: bool = False, **options) -> None:
    """An argument naming a file the command writes. Every such file is checked before the work starts
    (folder exists and is writable; an existing file only with --force), by main() for every command."""
    action = parser.add_argument(
        *flags, metavar=metavar, help=help + (" ('-': standard output)" if stdout else ""), **options
    )
    parser.set_defaults(
        _outputs=[*(parser.get_default("_outputs") or []), (action.option_strings[0], action.dest, stdout)]
    )
    if not any(a.dest == "force" for a in parser._actions):
        parser.add_argument("--force", action="store_true", help="replace output files that already exist")


def check_outputs(args) -> None:
    """Fail before any work when a result could not be written (the same words for every command)."""
    seen: dict[str, str] = {}
    for flag, dest, stdout in getattr(args, "_outputs", ()):
        path = getattr(args, dest, None)
        if path is None:
            continue
        if path == STDOUT:
            if not stdout:
                raise CommandError(f"{flag}: cannot write this file to standard output; give a file name")
            if getattr(args, "json", False):
                raise CommandError(f"{flag} - and --json both write to standard output; give {flag} a file name")
        else:
            check_target(path, force=getattr(args, "force", False))
        key = path if path == STDOUT else str(Path(path).resolve())
        if key in seen:
            raise CommandError(f"{seen[key]} and {flag} name the same file {path!r}")
        seen[key] = flag


def write_output(path: str, text: str) -> str:
    """Write a checked output: whole or not at all, or to standard output for '-'. Returns where it went."""
    if path == STDOUT:
        sys.stdout.write(text)
        sys.stdout.flush()
        return "standard output"
    atomic_write(path, text)
    return str(path)


def check_count(flag: str, value, least: float = 1, whole: bool = True) -> None:
    """An option that counts or measures something: checked like a preset field, before any work."""
    if value is None:
        return
    if whole:
        if value < least:
            raise ParameterError(
                flag, f"{value} is outside the allowed range: expected a whole number of at least {least}"
            )
    elif not (math.isfinite(value) and value > least):
        raise ParameterError(flag, f"{value:g} is outside the allowed range: expected more than {least:g}")


# --- what happens while a command works -------------------------------------------------------------------------


def say(command: str, text: str) -> None:
    """A progress line on stderr (stdout is for results)."""
    print(f"tetherviz {command}: {text}", file=sys.stderr, flush=True)


def prepare_fast_start(command: str, on_workers: bool = False) -> None:
    """After a command that had to load numba's JIT kernels (here, or `on_workers` of a study, which
    load them when this finds no built module): build them ahead of time, in a child process, so
    that later commands start without numba (once after an install or a change of the kernels; a
    failed build is recorded and not tried again, and commands keep using the JIT)."""
    from ..core import _ahead_of_time, _compiled

    used_jit = _compiled.jit_loaded() or on_workers
    if not used_jit or _compiled.forced_jit() or not _ahead_of_time.worth_building():
        return
    try:
        _ahead_of_time.cache_dir().mkdir(parents=True, exist_ok=True)
    except OSError as exc:  # nowhere to keep it: no child process for a build that cannot be kept
        say(command, f"no fast start: cannot write {exc.filename} (set TETHERVIZ_CACHE_DIR to a writable folder)")
        return
    say(command, "preparing a fast start for later commands (once after an install, about 10 s) ...")
    try:
        done = subprocess.run(
            _ahead_of_time.build_command(), capture_output=True, text=True, timeout=FAST_START_TIMEOUT_S
        )
    except KeyboardInterrupt:
        say(command, "fast start not prepared (interrupted); it is tried again after the next command")
        return
    except (OSError, subprocess.TimeoutExpired) as exc:
        say(command, f"fast start not prepared ({exc}); commands work as before, loading numba each time")
        return
    if done.returncode != 0:
        reason = (done.stderr.strip().splitlines() or ["no reason given"])[-1]
        say(command, f"fast start not prepared ({reason}); commands work as before, loading numba each time")


class Heartbeat:
    """While a command works: a line saying so every `every_s` when nothing else was said (`touch()`
    after other progress output), and the first run's line once, when numba starts compiling the
    kernels (never when they load from its cache or were built ahead of time)."""

    def __init__(self, command: str, doing: str, every_s: float = 10.0, first_s: float = 2.0):
        self.command, self.doing, self.every_s, self.first_s = command, doing, every_s, first_s
        self.fraction: float | None = None  # of the work done, when the work reports it
        self.started = self.last = time.monotonic()
        self.done = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)

    def touch(self, doing: str | None = None) -> None:
        self.last = time.monotonic()
        if doing is not None:
            self.doing = doing

    def log_stage(self, text: str) -> None:
        """A long command's stage line ("COMMAND: stage ..."), to stderr; the heartbeat then names the stage."""
        print(text, file=sys.stderr, flush=True)
        self.touch(text.removeprefix(f"{self.command}: ").removesuffix(" ..."))

    def __enter__(self):
        from ..core import _compiled

        _compiled.when_compiling(self._say_compiling)
        self.thread.start()
        return self

    def _say_compiling(self) -> None:
        from ..core._compiled import COMPILING

        say(self.command, f"{COMPILING} (about 10 s) ...")
        self.touch()

    def __exit__(self, *exc):
        self.done.set()

    def _run(self):
        wait = self.first_s
        while not self.done.wait(max(0.05, self.last + wait - time.monotonic())):
            if time.monotonic() - self.last >= wait:
                done = f", {self.fraction:.0%} of the maneuver flown" if self.fraction is not None else ""
                say(self.command, f"{self.doing} ... {time.monotonic() - self.started:.0f} s{done}")
                self.last, wait = time.monotonic(), self.every_s


def flying(m: Maneuver) -> str:
    return f"flying {m.name} ({describe_model(m.model, m.rods, m.spring)})"


def fly_with_progress(command: str, maneuver: Maneuver):
    """`design.fly`, saying on stderr what is flying and, past 2 s, how much of the maneuver is flown."""
    with Heartbeat(command, flying(maneuver), every_s=5.0) as heartbeat:
        return fly(maneuver, on_progress=lambda fraction: setattr(heartbeat, "fraction", fraction))


def print_result(args, result, file_line: str, **json_extra) -> None:
    """The summary (or, with --json, its JSON with `json_extra`), then a line about the file written."""
    if args.json:
        print_json({**summary_dict(result), **json_extra})
    else:
        print(format_summary(result))
        print(f"  {file_line}")


# --- results and exit codes -------------------------------------------------------------------------------------


def outcome_status(command: str, args, result) -> int:
    """0, or 3 with --check when the maneuver did not end in a capture (said on stderr)."""
    s = result.summary
    if getattr(args, "check", False) and s.outcome != "captured":
        say(command, f"--check: the outcome is {s.outcome}, not a capture (exit status {EXIT_NOT_CAPTURED})")
        return EXIT_NOT_CAPTURED
    return EXIT_OK


def breaks(summary) -> bool:
    """F_max above the breaking load (beyond the tolerance a tether sized to its load has)."""
    return summary.max_tension_N > summary.breaking_load_N * (1.0 + BREAK_TOLERANCE)


def maneuver_from_args(args) -> Maneuver:
    maneuver = load_preset(args.preset)
    overrides = list(getattr(args, "set", None) or [])
    if overrides:
        maneuver = apply_overrides(maneuver, overrides)
    model, rods = getattr(args, "model", None), getattr(args, "rods", None)
    if model == "rigid" and rods not in (None, 1):
        raise ParameterError("--rods", f"the rigid model has 1 rod, got --rods {rods}; use --model flexible")
    if model is not None:
        return with_model(maneuver, model, rods)
    if rods is not None and any(o.strip().startswith("spring") for o in overrides):
        return maneuver.replace(rods=rods)  # the spring was chosen explicitly: keep it
    return with_rods(maneuver, rods) if rods is not None else maneuver


def summary_dict(result) -> dict:
    data = result.summary.as_dict()
    out = {k: data[k] for k in (*JSON_KEYS, *HEATING_FIELDS)}  # the heating's null with heating off
    out["breaks"] = breaks(result.summary)
    out["name"] = result.maneuver.name
    out["tolerance"] = result.maneuver.tolerance
    return out


def _finite(obj):
    """JSON has no inf/nan: write them as null."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_finite(v) for v in obj]
    return obj


def print_json(data: dict) -> None:
    print(json.dumps(_finite(data), indent=2))
