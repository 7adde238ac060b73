"""What a viewer sees during Play: frames read back from the page's canvas (headless Chromium).

The browser applies a node's pose at once and a line's points a drawn frame later, and places a
label by its parent's pose as of the last frame: drawn by different mechanisms, balls would trail
their tether's ends and the km labels their air lines while the scene moves. Each sampled frame
is checked on its own pixels, so whatever frame the browser happened to show must line up.
"""

from __future__ import annotations

import io

import numpy as np
import pytest
from explorer_page import dismiss_notifications, open_explorer
from PIL import Image
from scipy import ndimage

from tetherviz.display import BACKGROUND_COLOUR, ORBITER_COLOUR, PROBE_COLOUR

pytestmark = pytest.mark.browser

SAMPLES = 10  # frames read back during Play
BALL_MATCH = 110  # colour distance (sum over RGB) of an end mass's pixels: lit, or shifted a little by the browser
ALONG_TETHER = np.linspace(0.08, 0.92, 43)  # fractions of the way between the balls, where the tether must be
BACKGROUND_MATCH = 30
LABEL_TO_LINE_PX = 3
AIR_LABELS_X = 0.15  # of the canvas width: the air lines' labels start left of it, every other label right of it
GIZMO_PX = 70  # the bottom-left corner, where viser draws its logo unless hidden (as the explorer hides it)
WIDGETS_OVER_THE_SCENE = "a[title='About Viser']"  # viser's logo, bottom-left: drawn like an axes widget
LABEL_HEIGHT_PX = (10, 24)  # a label's box: one line of text at LABEL_SCALE


def _canvas(page) -> np.ndarray:
    """The scene's pixels as shown: the largest canvas on the page (the plots are canvases too)."""
    canvases = page.locator("canvas").all()
    scene = max(canvases, key=lambda c: (lambda box: box["width"] * box["height"] if box else 0)(c.bounding_box()))
    return np.asarray(Image.open(io.BytesIO(scene.screenshot())).convert("RGB")).astype(int)


def _centre(pixels: np.ndarray, rgb) -> np.ndarray | None:
    """(x, y) of the largest blob of about colour `rgb` that is thicker than any line: an end mass."""
    mask = ndimage.binary_opening(np.abs(pixels - np.asarray(rgb)).sum(axis=2) < BALL_MATCH, np.ones((5, 5)))
    mask[-GIZMO_PX:, :GIZMO_PX] = False
    blobs, count = ndimage.label(mask)
    if count == 0:
        return None
    largest = 1 + int(np.argmax(ndimage.sum(mask, blobs, range(1, count + 1))))
    if (ndimage.binary_dilation(blobs == largest, iterations=4) & _label_grey(pixels)).any():
        return None  # partly under a label: its centre would be off
    y, x = ndimage.center_of_mass(mask, blobs, largest)
    return np.array([x, y])


def _label_grey(pixels: np.ndarray) -> np.ndarray:
    return (pixels.min(axis=2) > 190) & (np.ptp(pixels, axis=2) < 25)


def _off_tether(pixels: np.ndarray, probe: np.ndarray, orbiter: np.ndarray) -> list[float]:
    """The fractions between the balls' centres where no line is drawn: empty when the balls sit on
    the ends of the straight (rigid) tether."""
    background = np.abs(pixels - np.asarray(BACKGROUND_COLOUR)).sum(axis=2) < BACKGROUND_MATCH
    points = probe + ALONG_TETHER[:, None] * (orbiter - probe)
    x, y = np.round(points).astype(int).T
    return [float(f) for f, empty in zip(ALONG_TETHER, background[y, x], strict=True) if empty]


def _trajectory(pixels: np.ndarray) -> np.ndarray:
    """Green over red and blue: the centre of mass's path, flown or still ahead (and a green stretch of tether)."""
    red, green, blue = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return (green > 60) & (green > red + 10) & (green > blue + 15)


def _label_boxes(pixels: np.ndarray) -> list[tuple[slice, slice]]:
    """(rows, columns) of every label drawn in the scene: light grey boxes one line of text high."""
    low, high = LABEL_HEIGHT_PX
    return [
        (rows, cols)
        for rows, cols in ndimage.find_objects(ndimage.label(_label_grey(pixels))[0])
        if low <= rows.stop - rows.start <= high
    ]


def _settled_canvas(page, tries: int = 20) -> np.ndarray:
    """The scene's pixels once two reads in a row agree: the browser has drawn the last frame sent."""
    last = _canvas(page)
    for _ in range(tries):
        page.wait_for_timeout(200)
        pixels = _canvas(page)
        if np.array_equal(pixels, last):
            return pixels
        last = pixels
    return last


def _label_gaps(pixels: np.ndarray) -> list[int]:
    """For each km label on the scene's left edge: pixels from its lower edge to the nearest air line,
    measured in the strip left of the labels, where nothing else is drawn (labels are anchored
    bottom-left on their line)."""
    grey = _label_grey(pixels)
    boxes = [  # a label's size: "181 km" (two that touch, as one blob, are measured by neither)
        (rows, cols)
        for rows, cols in _label_boxes(pixels)
        if cols.stop - cols.start <= 80 and cols.start < AIR_LABELS_X * grey.shape[1]
    ]
    if not boxes:
        return []
    left = min(b[1].start for b in boxes)
    air = (pixels[..., 2] > 80) & (pixels[..., 2] > pixels[..., 0] + 35)  # the blue air lines, thin and dark
    path = _trajectory(pixels)  # drawn over the air lines: running along one, it hides it in the strip
    lines = np.flatnonzero((air | path)[:, 1 : max(2, left - 2)].any(axis=1))
    bottom = len(pixels) - GIZMO_PX
    return [
        int(np.min(np.abs(lines - (rows.stop - 1))))
        for rows, cols in boxes
        if cols.start <= left + 3 and rows.start > 0 and rows.stop < bottom and len(lines)  # an air label, whole
    ]


def test_during_play_balls_sit_on_the_tether_ends_and_labels_on_their_lines(fresh, page, screenshot_dir):
    fresh.view.set_show_forces(False)  # arrows start at the balls: only the tether may meet them
    page.set_viewport_size({"width": 1280, "height": 720})
    open_explorer(page, fresh)
    dismiss_notifications(page)
    fresh.playback.set_speed(50.0)
    fresh.playback.seek(
        fresh.result.summary.time_of_closest_approach_s - 150.0
    )  # in the air: lines and labels on screen
    fresh.playback.toggle_playing()
    failures, labelled, seen = [], 0, 0
    try:
        for sample in range(SAMPLES):
            page.wait_for_timeout(150)
            pixels = _canvas(page)
            probe, orbiter = _centre(pixels, PROBE_COLOUR), _centre(pixels, ORBITER_COLOUR)
            missing = []
            if probe is not None and orbiter is not None:  # else under a label (drawn on top)
                seen += 1
                missing = _off_tether(pixels, probe, orbiter)
            gaps = _label_gaps(pixels)
            labelled += bool(gaps)
            if missing or any(gap > LABEL_TO_LINE_PX for gap in gaps):
                failures.append((sample, missing, gaps))
                Image.fromarray(pixels.astype(np.uint8)).save(screenshot_dir / f"in-motion-{sample}.png")
    finally:
        fresh.playback.toggle_playing()
        fresh.playback.set_speed(20.0)
        fresh.view.set_show_forces(True)
    assert not failures, f"(sample, fractions off the tether, label-to-line pixels): {failures}"
    assert labelled >= SAMPLES // 2 and seen >= SAMPLES // 2, (labelled, seen)  # the frames did show them


@pytest.mark.parametrize("size", [(1280, 720), (1400, 900)])
def test_no_label_lies_under_a_widget_drawn_over_the_scene(fresh, page, size):
    """viser draws its logo (which looks like an axes widget and teaches nothing) over the scene's bottom-left
    corner, where the lowest air line's km label passes: no label's box may meet a widget's box."""
    width, height = size
    page.set_viewport_size({"width": width, "height": height})
    open_explorer(page, fresh)
    scene = max(
        page.locator("canvas").all(), key=lambda c: (lambda b: b["width"] * b["height"] if b else 0)(c.bounding_box())
    )
    origin = scene.bounding_box()
    widgets = [element.bounding_box() for element in page.locator(WIDGETS_OVER_THE_SCENE).all() if element.is_visible()]
    closest = fresh.result.summary.time_of_closest_approach_s
    overlaps, lowest = [], 0.0
    for after_s in (-120.0, -60.0, 0.0, 60.0, 90.0, 120.0):  # the air lines slide: the lowest label passes the corner
        fresh.playback.seek(closest + after_s)
        pixels = _settled_canvas(page)
        for rows, cols in _label_boxes(pixels):
            top, left = origin["y"] + rows.start, origin["x"] + cols.start
            bottom, right = origin["y"] + rows.stop, origin["x"] + cols.stop
            lowest = max(lowest, rows.stop / len(pixels))
            overlaps += [
                (after_s, (left, top, right, bottom), widget)
                for widget in widgets
                if left < widget["x"] + widget["width"]
                and widget["x"] < right
                and top < widget["y"] + widget["height"]
                and widget["y"] < bottom
            ]
    assert not overlaps, f"(seconds after closest approach, label box, widget box): {overlaps}"
    assert lowest > 0.85, lowest  # a label did pass the bottom of the scene, where the logo was drawn
