"""`reproduce -o DIR/x.md` keeps the figures already in DIR/figures/ without --force, and says so before any work."""

from __future__ import annotations


def test_an_existing_figure_is_kept_without_force_before_any_computing(cli, tmp_path):
    figure = tmp_path / "figures" / "design-map-jupiter-matched.png"
    figure.parent.mkdir()
    figure.write_bytes(b"keep me")
    done = cli("reproduce", "-o", tmp_path / "report.md", timeout=60)
    assert done.returncode == 2, done.stderr
    assert done.stderr == f"tetherviz reproduce: error: {figure} already exists (use --force to replace it)\n"
    assert figure.read_bytes() == b"keep me" and not (tmp_path / "report.md").exists()


def test_force_lets_it_start_over_existing_figures(interrupt, tmp_path):
    figure = tmp_path / "figures" / "design-map-jupiter-matched.png"
    figure.parent.mkdir()
    figure.write_bytes(b"keep me")
    code, _, err, _ = interrupt("1. Published rigid optima", "reproduce", "-o", tmp_path / "report.md", "--force")
    assert code == 130 and "already exists" not in err  # past the check; Ctrl-C then writes nothing
    assert figure.read_bytes() == b"keep me" and not (tmp_path / "report.md").exists()
