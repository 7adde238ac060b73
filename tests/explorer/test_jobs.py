"""Background jobs of the explorer, without a browser: cancelling keeps what should be kept."""

from __future__ import annotations

import contextlib

from explorer_page import free_port


@contextlib.contextmanager
def idle_explorer(preset: str):
    """An explorer on its own port, its first maneuver done; stopped afterwards."""
    from tetherviz.explorer import Explorer

    server = Explorer(preset=preset, port=free_port(), shared=True)
    try:
        assert server.wait_until_idle(120)
        yield server.session
    finally:
        server.stop()


def test_cancelled_optimisation_keeps_its_best_point():
    with idle_explorer("jupiter-matched") as app:
        start = app.maneuver
        show_best = app.runs.show_best_so_far

        def cancel_once_a_best_is_shown(job, result, status):  # from inside the search: it cannot have ended
            show_best(job, result, status)
            app.runs.cancel()

        app.runs.show_best_so_far = cancel_once_a_best_is_shown
        app.runs.optimise()
        assert app.wait_until_idle(120)
        assert "Optimise cancelled" in app.view.status.content and "Optimise cancelled" in app.controls.feedback.content
        assert "Minimum-mass maneuver found" not in app.controls.description.content
        assert "Modified" in app.controls.description.content
        shown = app.result.maneuver.replace(name=app.maneuver.name, description=app.maneuver.description)
        assert app.maneuver != start and shown == app.maneuver
        assert app.result.summary.outcome == "captured"


def test_a_newer_change_supersedes_a_running_trim():
    with idle_explorer("mars-matched") as app:
        app.runs.trim()
        trim_run = app.runs.run_number
        app.load_preset("jupiter-matched")
        assert app.runs.run_number == trim_run + 1
        assert app.wait_until_idle(60)
        assert app.maneuver.planet == "Jupiter" and app.result.maneuver.planet == "Jupiter"


def test_long_runs_stream_in_and_short_ones_appear_whole():
    with idle_explorer("mars-matched") as app:
        painted, statuses = [], []
        paint, set_status = app.view.paint, app.view.set_status

        def recording_paint(maneuver, history, frame, complete):
            painted.append((history.frames, complete))
            paint(maneuver, history, frame, complete)

        def recording_status(text, percent):
            statuses.append((text, percent))
            set_status(text, percent)

        app.view.paint, app.view.set_status = recording_paint, recording_status
        app.change(alpha0_deg=app.maneuver.alpha0_deg + 1.0)  # rigid: done in a few ms
        assert app.wait_until_idle(60)
        assert painted == [(app.result.history.frames, True)]
        painted.clear()
        app.change(rods=80, spring="unstretched")  # about half a second
        assert app.wait_until_idle(120)
        partial = [frames for frames, complete in painted if not complete]
        assert partial and partial == sorted(partial) and partial[-1] < app.result.history.frames
        assert painted[-1] == (app.result.history.frames, True)
        progress = [percent for text, percent in statuses if "streaming" in text]
        assert progress and all(0.0 < p < 100.0 for p in progress)


def test_design_changes_update_scene_nodes_in_place():
    """Re-created nodes cost the browser a frame (and a shader link): changes only update them."""
    with idle_explorer("mars-matched") as app:
        app.playback.toggle_playing()
        app.playback.seek(
            app.result.summary.time_of_closest_approach_s
        )  # every arrow drawn once (drag is zero far out)
        added = []
        for method in ("add_line_segments", "add_arrows", "add_mesh_simple", "add_label"):
            original = getattr(app.server.scene, method)

            def recording(name, *args, _original=original, **kwargs):
                added.append(name)
                return _original(name, *args, **kwargs)

            setattr(app.server.scene, method, recording)
        for step in (1.0, -2.0, 1.0):
            app.change(alpha0_deg=app.maneuver.alpha0_deg + step)
            assert app.wait_until_idle(60)
        app.view.set_show_forces(False)
        app.view.set_show_forces(True)
        app.playback.seek(0.0)
        assert added == []
