"""An output row computes what several observables and the law's inputs share once
(models/row_memo.py): the row must be the same bits as without the memo, and nothing
may outlive the row."""
from pathlib import Path

import numpy as np
import pytest

from tethersim.control import build_control
from tethersim.models import build_model
from tethersim.models.row_memo import RowMemo
from tethersim.scenario import load_variants

SCENARIOS = Path(__file__).parents[2] / "scenarios"
# tension laws on the orbiting and the simplified system, a length-rate law, and the
# Galerkin model under a tension law and at a fixed length (each reads its state through
# its own paths)
CASES = {
    "bead tension": ("fig7_retrieval.toml", {"model.beads": 12}),
    "bead simplified": ("fig8_simplified_retrieval.toml",
                        {"model.kind": "bead", "model.beads": 12}),
    "bead length_rate": ("exponential_retrieval.toml", {"model.beads": 12}),
    "galerkin tension": ("fig8_simplified_retrieval.toml",
                         {"model.kind": "galerkin", "model.nonlinear": True}),
    "galerkin fixed": ("fig5_models.toml", {}),
}


def model_and_state(name):
    scenario, changes = CASES[name]
    # fig5_models.toml: its Galerkin variant at a fixed length
    sc = next(s for _, s in load_variants(SCENARIOS / scenario, changes)
              if name.split()[0] == s.model.kind)
    model = build_model(sc, build_control(sc))
    y = model.initial_state()
    rng = np.random.default_rng(7)
    k = y.size // 3
    y[:k] += 1e-3 * rng.standard_normal(k)  # off the initial state, and moving
    y[k: 2 * k] += 1e-5 * rng.standard_normal(k)
    return model, y


def same(a, b):
    return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_row_is_the_same_bits_without_the_memo(name, monkeypatch):
    model, y = model_and_state(name)
    row = model.observables(123.0, y)
    monkeypatch.setattr(RowMemo, "once", lambda self, name, t, y, compute: compute())
    plain = model.observables(123.0, y)
    assert row.keys() == plain.keys()
    differ = [k for k in row if not same(row[k], plain[k])]
    assert not differ, differ
    # the state was moved: the row is not the initial state's
    assert not same(row["theta"], model.observables(0.0, model.initial_state())["theta"])


@pytest.mark.parametrize("name", sorted(CASES))
def test_nothing_outlives_the_row(name):
    model, y = model_and_state(name)
    first = model.observables(10.0, y)
    assert model._instant is None
    y[:3] += 1e-3  # the same array, changed in place: a new instant
    second = model.observables(10.0, y)
    assert not same(first["theta"], second["theta"])
    assert same(model.observables(10.0, y.copy())["theta"], second["theta"])  # afresh


def test_a_failing_row_leaves_no_memo():
    model, y = model_and_state("bead tension")

    def broken(inp):
        raise RuntimeError("law failed")

    model.control.tension = broken
    with pytest.raises(RuntimeError, match="law failed"):
        model.observables(0.0, y)
    assert model._instant is None
