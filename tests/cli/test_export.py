"""`tetherviz export`: one offline HTML file, written whole, with the command line's usual checks."""

from __future__ import annotations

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
