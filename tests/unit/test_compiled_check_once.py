"""The check of a compiled problem against its model runs once per kind of problem in a
process (models/compiled_check.py), and still refuses a compiled form that disagrees."""
from pathlib import Path

import numpy as np
import pytest

from tethersim import load_scenario
from tethersim.control import build_control
from tethersim.integrate.jit import njit
from tethersim.integrate.problem import PROBLEM_SIG
from tethersim.models import build_model
from tethersim.models import compiled_check as cc
from tethersim.models.bead import problem as bp

FIG7 = Path(__file__).parents[2] / "scenarios" / "fig7_retrieval.toml"


@njit(PROBLEM_SIG)
def _wrong_rhs(t, y, p, out):
    """The bead rhs off by 1e-9 of the first derivative: a change not carried over."""
    bp.bead_rhs(t, y, p, out)
    out[0] += 1e-9 * (1.0 + abs(out[0]))


def _model(beads=6):
    sc = load_scenario(FIG7, {"model.beads": beads})
    return build_model(sc, build_control(sc))


@pytest.fixture
def counted(monkeypatch):
    """The number of full checks run (cc._check calls), from a process with none passed."""
    monkeypatch.setattr(cc, "_PASSED", set())
    runs = []
    real = cc._check
    monkeypatch.setattr(cc, "_check", lambda *a, **k: (runs.append(1), real(*a, **k))[1])
    return runs


def test_a_problem_is_checked_once_and_again_when_its_kind_changes(counted):
    model = _model()
    bp.compiled_problem(model, "native")
    bp.compiled_problem(model, "native")
    assert len(counted) == 1
    # the same model with another chain (as after a bead removal): the same kind
    before = model.n_beads
    model.chain = _model(beads=5).chain
    assert model.n_beads < before
    bp.compiled_problem(model, "native")
    bp.compiled_problem(_model(), "native")  # another model of the same scenario
    assert len(counted) == 1
    bp.compiled_problem(_model(beads=5), "native")  # another scenario (min_beads)
    assert len(counted) == 2
    bp.compiled_problem(model, "cartesian")  # other compiled functions: checked
    assert len(counted) == 3
    model.slack = not model.slack  # a setting that selects branches: checked
    bp.compiled_problem(model, "native")
    assert len(counted) == 4
    cc.forget_checks()
    bp.compiled_problem(_model(), "native")
    assert len(counted) == 5


def test_a_wrong_compiled_form_is_refused_after_the_right_one_passed(counted):
    model = _model()
    prob = bp.compiled_problem(model, "native")  # passes, and is remembered
    assert len(counted) == 1
    prob.rhs = _wrong_rhs
    with pytest.raises(RuntimeError, match="disagrees with BeadModel.rhs"):
        bp.check_against_model(model, prob)
    with pytest.raises(RuntimeError, match="disagrees with BeadModel.rhs"):
        bp.check_against_model(model, prob)  # a failure is not remembered
    # the right form still passes without a new check
    bp.check_against_model(model, bp.compiled_problem(model, "native", check=False))
    assert len(counted) == 3


def test_a_changed_model_is_checked_again_and_refused(counted):
    model = _model()
    bp.compiled_problem(model, "native")

    class Changed(type(model)):
        def rhs(self, t, y):  # the model's equations changed, the compiled form did not
            d = np.array(super().rhs(t, y), float)
            d[0] += 1e-6 * (1.0 + abs(d[0]))
            return d

    model.__class__ = Changed
    with pytest.raises(RuntimeError, match="disagrees with Changed.rhs"):
        bp.compiled_problem(model, "native")
    assert len(counted) == 2
