"""`tetherviz beyond` on one case and one material writes its report and figure; an existing figure is kept."""

from __future__ import annotations


def test_one_case_writes_the_report_and_its_figure(cli, tmp_path):
    done = cli("beyond", "--case", "mars-unmatched", "--material", "graphite", "-o", tmp_path / "r.md", timeout=300)
    assert done.returncode == 0, done.stderr
    text = (tmp_path / "r.md").read_text()
    assert "| Mars, unmatched probe | graphite |" in text and "rotating retrograde" in text
    assert (tmp_path / "figures" / "beyond-peak-temperature.png").stat().st_size > 10_000


def test_an_existing_figure_is_kept_without_force(cli, tmp_path):
    figure = tmp_path / "figures" / "beyond-peak-temperature.png"
    figure.parent.mkdir()
    figure.write_bytes(b"keep me")
    done = cli("beyond", "--case", "mars-unmatched", "-o", tmp_path / "r.md", timeout=60)
    assert done.returncode == 2 and "already exists (use --force" in done.stderr
    assert figure.read_bytes() == b"keep me" and not (tmp_path / "r.md").exists()
