"""An output row's link vectors, reel state and law angles are computed once
(models/bead/model.py, `_memo`): the row must be what the model's methods give
when each is asked on its own, and nothing may outlive the row."""
from pathlib import Path

import numpy as np
import pytest

import tethersim
from tethersim.control import build_control
from tethersim.models import build_model

SCENARIOS = Path(__file__).parents[2] / "scenarios"
# a tension law on the orbiting system, the same on the simplified system, a
# length-rate law (each reads the link vectors through its own path)
CASES = {
    "tension": ("fig7_retrieval.toml", {"model.beads": 12}),
    "simplified": ("fig8_simplified_retrieval.toml", {"model.kind": "bead", "model.beads": 12}),
    "length_rate": ("exponential_retrieval.toml", {"model.beads": 12}),
}


def model_and_state(name):
    scenario, changes = CASES[name]
    sc = tethersim.load_scenario(SCENARIOS / scenario, changes)
    model = build_model(sc, build_control(sc))
    y = model.initial_state()
    n = model.n_beads
    rng = np.random.default_rng(7)
    y[: 2 * n] += 1e-3 * rng.standard_normal(2 * n)  # angles off the straight line
    y[3 * n: 5 * n] += 1e-5 * rng.standard_normal(2 * n)  # and turning
    return model, y


def same(a, b):
    return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_row_is_what_each_method_gives_alone(name):
    model, y = model_and_state(name)
    t = 123.0
    row = model.observables(t, y)
    reel, length, rate = model.reel_state(t, y)
    pos, vel = model.bead_states(y)
    assert row["length"] == length and row["length_rate"] == rate
    assert same(row["bead_position"], pos) and same(row["bead_velocity"], vel)
    assert same(row["reel_rate_command"], model.rate_command(t, y))
    assert same(row["reel_tension_command"], model.tension_command(t, y))
    assert same(row["link_rest_length"], model._layout(reel)[0])
    # the law under test reads a state that moves: the row is not the initial one's
    assert not same(row["bead_position"], model.bead_states(model.initial_state())[0])


@pytest.mark.parametrize("name", sorted(CASES))
def test_nothing_outlives_the_row(name):
    model, y = model_and_state(name)
    first = model.observables(10.0, y)
    assert model._instant is None
    y[: model.n_beads] += 1e-3  # the same array, changed in place: a new instant
    second = model.observables(10.0, y)
    assert not same(first["bead_position"], second["bead_position"])
    assert same(second["bead_position"], model.bead_states(y)[0])
    assert second["length"] == model.reel_state(10.0, y)[1]
    # another time with the same state: the reel state is asked again, not remembered
    assert model.observables(20.0, y)["length"] == model.reel_state(20.0, y)[1]


def test_a_failing_row_leaves_no_memo():
    model, y = model_and_state("tension")

    def broken(inp):
        raise RuntimeError("law failed")

    model.control.tension = broken
    with pytest.raises(RuntimeError, match="law failed"):
        model.observables(0.0, y)
    assert model._instant is None
