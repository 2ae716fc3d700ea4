"""The bead chain's maps back from its integrated forms take a window of outputs at once
(CompiledProblem.rows_from_internal, problem.py rule 5): row for row the same bits as
one state at a time, in every form that declares it."""
from pathlib import Path

import numpy as np
import pytest

import tethersim
from tethersim.control import build_control
from tethersim.models import build_model

FIG5 = Path(__file__).parents[2] / "scenarios" / "fig5_constant_length.toml"


@pytest.mark.parametrize("coordinates", ["cartesian", "vectors", "inertial"])
def test_rows_map_as_each_row_does(coordinates):
    sc = tethersim.load_scenario(FIG5, {"model.beads": 7})
    model = build_model(sc, build_control(sc))
    prob = model.compiled_problem(coordinates)
    assert prob.rows_from_internal
    rng = np.random.default_rng(11)
    z0 = prob.to_internal(model.initial_state())
    rows = z0 * (1.0 + 1e-3 * rng.standard_normal((5, z0.size)))
    if coordinates == "inertial":  # tau, the time of each output, and its rate 1
        n = model.n_beads
        rows[:, 3 * n] = np.linspace(0.0, 900.0, 5)
        rows[:, -1] = 1.0
    together = prob.from_internal(rows)
    assert together.shape == (5, model.initial_state().size)
    for row, mapped in zip(rows, together):
        assert np.array_equal(prob.from_internal(row), mapped)
