"""The design map (issue 10): the lightest design per spin and length, the scan an optimum is checked against."""

from __future__ import annotations

import numpy as np
import pytest

from tetherviz.core.errors import ParameterError
from tetherviz.core.presets import load_preset
from tetherviz.study import DesignMap, DesignPoint, design_map, plot_design_map


@pytest.fixture
def synthetic():
    """Two spins x three lengths, lengths varying fastest; the middle of the second column is the lightest."""
    centre = load_preset("mars-matched")
    spins, lengths = np.array([0.017, 0.019]), np.array([17e3, 18e3, 19e3])
    masses = [70.0, 65.0, 72.0, 66.0, 60.0, 99.0]
    feasible = [True, True, False, True, True, False]
    points = [
        DesignPoint(spin, length, mass_kg=mass, feasible=ok)
        for (spin, length), mass, ok in zip(
            [(s, length) for s in spins for length in lengths], masses, feasible, strict=True
        )
    ]
    return DesignMap(centre, spins, lengths, points, elapsed_s=0.0)


def test_grid_is_lengths_by_spins(synthetic):
    mass = synthetic.grid("mass_kg")
    assert mass.shape == (3, 2)
    assert mass[1, 1] == 60.0 and mass[2, 0] == 72.0  # (length 18 km, spin 0.019) and (19 km, 0.017)


def test_lightest_feasible_and_lighter_than(synthetic):
    assert synthetic.lightest_feasible().mass_kg == 60.0
    assert [p.mass_kg for p in synthetic.lighter_than(62.0)] == [60.0]
    assert synthetic.lighter_than(60.2, tolerance=0.005) == []  # 60 is within 0.5 % of 60.2
    assert synthetic.to_dict()["lightest_feasible"]["mass_kg"] == 60.0


def test_plot_writes_a_png(synthetic, tmp_path):
    path = plot_design_map(synthetic, tmp_path / "map.png", optimum_mass_kg=60.5)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_rejects_a_bad_grid():
    with pytest.raises(ParameterError, match="span"):
        design_map(load_preset("mars-matched"), span=1.5, workers=0)
    with pytest.raises(ParameterError, match="points"):
        design_map(load_preset("mars-matched"), points=1, workers=0)


@pytest.mark.slow
def test_points_run_on_a_dask_cluster_as_serially():
    """Two points on an embedded two-worker cluster, the same as flown in this process."""
    centre = load_preset("mars-matched")
    grid = {
        "spins_rad_s": [centre.spin_rate_rad_s],
        "lengths_m": [centre.tether_length_m, 1.05 * centre.tether_length_m],
    }
    on_cluster = design_map(centre, workers=2, **grid)
    serial = design_map(centre, workers=0, **grid)
    assert [p.mass_kg for p in on_cluster.points] == pytest.approx([p.mass_kg for p in serial.points], rel=1e-12)
    assert all(p.feasible and p.designs >= 1 for p in serial.points)
    assert all(p.tether_length_m == length for p, length in zip(serial.points, grid["lengths_m"], strict=True))


def test_an_incomplete_map_leaves_its_missing_points_blank(synthetic, tmp_path):
    """A map whose cluster was lost keeps the points gathered: the others are no design, not an infeasible one."""
    lost = DesignMap(
        synthetic.centre,
        synthetic.spins_rad_s,
        synthetic.lengths_m,
        synthetic.points[:4],
        elapsed_s=0.0,
        complete=False,
        stopped="engine lost: scheduler connection lost after 4 of 6 points",
    )
    assert np.isnan(lost.grid("mass_kg")[1:, 1]).all() and lost.grid("mass_kg")[0, 1] == 66.0
    assert lost.to_dict()["complete"] is False and lost.lightest_feasible().mass_kg == 65.0
    assert plot_design_map(lost, tmp_path / "map.png").read_bytes()[:4] == b"\x89PNG"
