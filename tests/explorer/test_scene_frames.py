"""Every playback frame reaches the browser whole: in one of viser's message windows."""

from __future__ import annotations

import numpy as np
import pytest
from viser.infra._async_message_buffer import AsyncMessageBuffer


@pytest.mark.parametrize("preset", ["mars-matched", "compare: rigid vs flexible"])
def test_a_playback_frame_fits_in_one_message_window(fresh, monkeypatch, preset):
    """viser sends at most `max_window_size` messages at a time: a frame of more is split, and the
    browser may draw its first part (the balls moved, the tether not yet) as a frame of its own."""
    fresh.load_preset(preset)
    assert fresh.wait_until_idle(60)
    pushed = []
    push = AsyncMessageBuffer.push
    monkeypatch.setattr(
        AsyncMessageBuffer, "push", lambda buffer, message: (pushed.append(message), push(buffer, message))
    )
    counts = []
    for time_s in np.linspace(0.0, float(fresh.history.time_s[-1]), 40):
        pushed.clear()
        fresh.seek(float(time_s))
        counts.append(len(pushed))
    assert 0 < max(counts) < AsyncMessageBuffer.max_window_size, counts
