"""`tetherviz export`: one offline HTML file, written whole, with the command line's usual checks."""

from __future__ import annotations

import html

import pytest

FAST = ["--set", "output_step_s=10"]


def test_export_writes_one_self_contained_html_file(cli, tmp_path):
    done = cli("export", "mars-matched", *FAST, "-o", "scene.html", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    page = (tmp_path / "scene.html").read_text()
    assert "window.__VISER_EMBED_DATA__" in page and "<script" in page
    assert "scene written to scene.html" in done.stdout
    assert [p.name for p in tmp_path.iterdir()] == ["scene.html"]  # no temporary file left beside it


def test_export_refuses_bad_input_in_one_line_before_any_work(cli, tmp_path):
    done = cli("export", "mars-matched", "--bending", "0.5", "-o", "scene.html", cwd=tmp_path)
    assert done.returncode == 2 and "--bending: 0.5 is outside the allowed range [1, 100]" in done.stderr
    (tmp_path / "scene.html").write_text("kept")
    done = cli("export", "mars-matched", "-o", "scene.html", cwd=tmp_path)
    assert done.returncode == 2 and "already exists (use --force to replace it)" in done.stderr
    assert (tmp_path / "scene.html").read_text() == "kept"


ROUNDED = "a published diameter is rounded"


def test_the_rounded_diameter_note_only_when_rounding_explains_the_break(cli, tmp_path):
    done = cli("export", "teach-jupiter-bending", *FAST, "-o", "scene.html", cwd=tmp_path)
    assert (
        done.returncode == 0
        and "% of the breaking load: at this load the tether would fail" in done.stdout
        and ROUNDED not in done.stdout
    )
    # 1.5 mm is written to 2 digits: up to 1.55 mm carries 1.068 of its breaking load, and this one needs 1.040
    done = cli("simulate", "mars-matched", *FAST, "--set", "tether_diameter_m=0.0015")
    assert done.returncode == 0 and "F_max is 104.0 %" in done.stdout and ROUNDED in done.stdout


@pytest.mark.browser
def test_export_lesson_writes_every_step_in_one_file_that_opens_offline(cli, tmp_path, browser):
    from tetherviz.study.lessons import load_lesson

    lesson = load_lesson("bending")
    done = cli("export", "--lesson", "bending", "-o", "lesson.html", cwd=tmp_path, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"lesson written to lesson.html: {len(lesson.steps)} steps" in done.stdout
    page_text = (tmp_path / "lesson.html").read_text()
    for number, step in enumerate(lesson.steps, 1):
        assert f"Step {number} of {len(lesson.steps)}: {html.escape(step.title)}" in page_text
    assert page_text.count("window.__VISER_EMBED_DATA__") == 0  # the scenes are inside, encoded, one per step
    page = browser.new_page(viewport={"width": 1280, "height": 720})
    page.set_default_timeout(120_000)  # the player renders WebGL in software, on a loaded machine
    errors, requests = [], []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.on("request", lambda request: requests.append(request.url))
    page.goto(f"file://{tmp_path / 'lesson.html'}")
    page.frame_locator("#scene").locator("canvas").first.wait_for(timeout=60_000)
    assert page.locator("#step-1").is_visible() and not page.locator("#step-2").is_visible()
    page.get_by_role("button", name="Next").click()
    page.locator("#step-2").wait_for(state="visible")
    page.frame_locator("#scene").locator("canvas").first.wait_for(timeout=60_000)
    page.get_by_role("button", name="Back").click()
    page.locator("#step-1").wait_for(state="visible")
    page.close()
    assert errors == []
    assert all(url.startswith(("file:", "data:", "blob:", "about:")) for url in requests), requests  # no network


def test_export_needs_a_preset_or_a_lesson_and_not_both(cli, tmp_path):
    done = cli("export", "-o", "x.html", cwd=tmp_path)
    assert done.returncode == 2 and "give the PRESET to export, or --lesson LESSON" in done.stderr
    done = cli("export", "mars-matched", "--lesson", "bending", "-o", "x.html", cwd=tmp_path)
    assert done.returncode == 2 and "give --lesson alone" in done.stderr
    done = cli("export", "--lesson", "bendin", "-o", "x.html", cwd=tmp_path)
    assert done.returncode == 2 and "did you mean 'bending'" in done.stderr and len(done.stderr.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []
