"""The summary's peaks are read from the integrator's own steps: the output step does not move them."""

import numpy as np
import pytest

from tetherviz import load_preset, simulate, with_model

PUBLISHED = ("mars-matched", "mars-unmatched", "jupiter-matched", "jupiter-unmatched")
OUTPUT_STEPS_S = (0.5, 1.0, 10.0, 25.0)


@pytest.mark.parametrize("model", ["rigid", "flexible"])
@pytest.mark.parametrize("preset", PUBLISHED)
def test_peaks_do_not_depend_on_the_output_step(preset, model):
    maneuver = with_model(load_preset(preset), model, rods=3)
    summaries = [simulate(maneuver.replace(output_step_s=step)).summary for step in OUTPUT_STEPS_S]
    for name in ("max_tension_N", "min_tension_N", "peak_dynamic_pressure_Pa", "min_probe_altitude_m"):
        values = [getattr(s, name) for s in summaries]
        spread = (max(values) - min(values)) / abs(values[1])
        assert spread < 1e-3, f"{name} over output steps {OUTPUT_STEPS_S}: {values}"
    alphas = [s.alpha_min_deg for s in summaries]
    assert max(alphas) - min(alphas) < 1e-2, alphas


def test_integrator_counts_its_work():
    result = simulate(load_preset("mars-matched"))
    counts = result.extras["integrator"]
    assert counts["accepted"] > 10  # DOP853 steps follow the accuracy demand, not the 1 s output grid
    assert counts["rhs"] >= 6 * (counts["accepted"] + counts["rejected"])


def test_dense_output_between_steps_matches_a_tight_integration():
    """The samples inside a long step come from the step's dense output: check it against the truth."""
    from tetherviz.core import _kernels as kernels
    from tetherviz.core.dynamics import build_system, initial_state

    system = build_system(load_preset("mars-matched"))
    y0 = initial_state(system)
    h = 20.0
    n = len(y0)
    chain, rhs, step = system.chain, kernels.rhs_scratch(system.n_rods), kernels.step_scratch(n)
    k, _, ynew, coefficients = step
    kernels.derivative(y0, chain, rhs, k[0])
    kernels.dop853_step(y0, h, chain, rhs, step)
    kernels.prepare_dense_output(y0, h, chain, rhs, step)
    dense = np.empty(n)
    kernels.dense_output(y0, coefficients, 1.0, dense)
    np.testing.assert_allclose(dense, ynew, rtol=1e-12, atol=1e-9)
    kernels.dense_output(y0, coefficients, 0.5, dense)
    truth = system.integrate(y0, np.array([0.0, h / 2]), 1e-12)[-1]
    position_error = np.abs(dense[:2] - truth[:2]).max()
    assert position_error < 1e-3 * system.maneuver.tether_length_m * 1e-3, position_error
