"""Record a flexible maneuver to a rerun `.rrd`, read it back, and check nothing was lost.

Flies the Mars unmatched optimum with 10 rods (the case that bends visibly during the pass
and straightens afterwards), first re-trimmed for the flexible tether (the rigid design's
alpha0 leaves a flexible tether escaping), writes the recording to a temporary folder, loads
it again without re-simulating, and compares the summary and the full time history. A file written
this way replays offline with `rerun FILE.rrd`, or in the explorer with
`tetherviz serve --replay FILE.rrd`; `tetherviz record` writes one from the command line.
"""

import tempfile
from pathlib import Path

import numpy as np

from tetherviz import load_preset, trim_alpha0
from tetherviz.core.result import summary_rows
from tetherviz.recording import load_recording, write_recording

result = trim_alpha0(load_preset("mars-unmatched").replace(rods=10, spring="unstretched")).result
print(f"outcome: {dict(summary_rows(result))['outcome']}")
with tempfile.TemporaryDirectory() as folder:
    path = write_recording(result, Path(folder) / "mars-unmatched-10-rods.rrd")
    print(f"wrote {path.name}: {path.stat().st_size / 1e6:.1f} MB, {result.history.frames} frames")
    replay = load_recording(path)

print(
    f"recorded by tetherviz {replay.software_version}; maneuver {replay.maneuver.name!r}, {replay.maneuver.rods} rods"
)
print(
    f"e_f {result.summary.e_final:.7f} -> {replay.summary.e_final:.7f}, "
    f"F_max {result.summary.max_tension_N:.1f} N -> {replay.summary.max_tension_N:.1f} N"
)
largest_change = max(
    float(
        np.max(
            np.abs(np.asarray(getattr(replay.history, name), float) - np.asarray(getattr(result.history, name), float))
        )
    )
    for name in ("time_s", "tension_at_orbiter_N", "rod_angles_deg", "joint_positions_m")
)
print(f"largest change in the time history after the round trip: {largest_change:.3g}")
