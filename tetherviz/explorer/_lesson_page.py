"""A lesson as one offline HTML file: every step's words and its scene, Back/Next between them; no Python, no network.

Each step's scene is the offline scene of `_offline` (from the step's moment to the end of the flight); the file
holds viser's player once and every step's scene, and hands the player the scene of the step shown.
"""

from __future__ import annotations

import base64
import html
import json
import string

from ..core.files import atomic_write
from ..core.result import ManeuverResult
from ._lesson import outcome_words
from ._offline import scene_html
from ._viser_gate import split_offline_page

PAGE = string.Template("""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>$title</title>
<style>
body { margin: 0; display: flex; height: 100vh; font: 20px/1.4 system-ui, sans-serif; background: #1b1b1f; color: #eee; }
aside { width: 400px; padding: 16px 20px; overflow-y: auto; box-sizing: border-box; }
h1 { font-size: 22px; color: #ffaa28; margin: 0 0 8px; } h2 { font-size: 26px; margin: 8px 0; }
nav { display: flex; gap: 12px; margin: 16px 0; }
button { flex: 1; font-size: 20px; padding: 10px; border-radius: 6px; border: 1px solid #ffaa28; background: #26262c;
  color: #ffaa28; cursor: pointer; }
iframe { flex: 1; border: 0; background: #fff; }
.step[hidden] { display: none; }
</style></head>
<body><aside><h1>$title</h1>
<nav><button id="back">&#9664; Back</button><button id="next">Next &#9654;</button></nav>
$steps
</aside><iframe id="scene" title="the step's scene"></iframe>
<script>
const text = (b64) => new TextDecoder().decode(Uint8Array.from(atob(b64), (c) => c.charCodeAt(0)));
const player = text("$player");
const scenes = $scenes;
const steps = document.querySelectorAll(".step");
let shown = 0;
function show(index) {
  shown = Math.max(0, Math.min(steps.length - 1, index));
  steps.forEach((step, i) => { step.hidden = i !== shown; });
  document.getElementById("scene").srcdoc = player.replace("</head>", text(scenes[shown]) + "</head>");
}
document.getElementById("back").onclick = () => show(shown - 1);
document.getElementById("next").onclick = () => show(shown + 1);
show(0);
</script></body></html>
""")


def lesson_html(lesson, results: list[ManeuverResult], view: str = "follow", exaggeration: float = 1.0) -> str:
    """`lesson` as one page; `results[i]` is the flight of step i's preset."""
    pages = [
        scene_html(result, view=view, exaggeration=exaggeration, start_s=step.opening_time_s(result))
        for step, result in zip(lesson.steps, results, strict=True)
    ]
    player = split_offline_page(pages[0])[0]
    scripts = [split_offline_page(page)[1] for page in pages]
    return PAGE.substitute(
        title=html.escape(lesson.title),
        steps="\n".join(_step_html(lesson, index, result) for index, result in enumerate(results)),
        player=_base64(player),
        scenes=json.dumps([_base64(script) for script in scripts]),
    )


def _step_html(lesson, index: int, result: ManeuverResult) -> str:
    step, e = lesson.steps[index], html.escape
    opens = step.opening_time_s(result)
    return (
        f'<section class="step" id="step-{index + 1}"><h2>Step {index + 1} of {len(lesson.steps)}: {e(step.title)}</h2>'
        f"<p><b>Watch</b>: {e(step.watch)}</p><p><b>Ask the class</b>: {e(step.ask)}</p>"
        f"<p><i>The preset {e(step.preset)}, from t = {opens:.0f} s to the end of the flight.</i></p>"
        f"<p><b>Outcome</b>: {e(outcome_words(result))}</p></section>"
    )


def _base64(text: str) -> str:
    return base64.b64encode(text.encode()).decode("ascii")


def save_lesson_html(lesson, results: list[ManeuverResult], path, **options) -> str:
    """Write `lesson_html` to `path` whole or not at all; returns the path written."""
    return str(atomic_write(path, lesson_html(lesson, results, **options)))
