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
