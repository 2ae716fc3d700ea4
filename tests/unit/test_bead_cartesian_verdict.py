"""The divergence tests of both forms (problem_kernel._bead_diverged and
_bead_cartesian_diverged) against the model's own Python tests (BeadModel.diverged,
left_regime) at every link: their loops over the links have no exit (the Cartesian
one the last link apart), so each place is checked, and a link both too long and
another compressed (diverged comes first)."""
import numpy as np
import pytest

import tethersim
from tethersim.control import build_control
from tethersim.models import build_model
from tethersim.models.compiled_check import compiled_verdict

FIG5 = "scenarios/fig5_constant_length.toml"
BEADS = 7


def _model(over=None):
    sc = tethersim.load_scenario(FIG5, {"model.beads": BEADS, "initial.state": "equilibrium"}
                                 | (over or {}))
    return build_model(sc, build_control(sc))


def _python_verdict(model, y):
    if model.diverged(y):
        return 1.0
    return -1.0 if model.left_regime(0.0, y) is not None else 0.0


@pytest.mark.parametrize("coords", ["native", "cartesian"])
@pytest.mark.parametrize("slack", [False, True])
def test_verdict_at_every_link(slack, coords):
    model = _model({"model.slack": slack})
    prob = model.compiled_problem(coords)
    y0 = model.initial_state()
    n = model.n_beads
    rest = model.chain.rest_lengths()
    tol = model.compression_tolerance(model.chain.length)
    states = [y0]
    for i in range(n):
        short = y0.copy()
        short[2 * n + i] = rest[i] - 3.0 * tol  # compressed beyond the tolerance
        far = y0.copy()
        far[2 * n + i] = 2.0 * model.divergence_length  # longer than any physical run
        states += [short, far]
        for k in (i, 2 * n + i, 3 * n + i):  # a non-finite number anywhere
            bad = y0.copy()
            bad[k] = np.nan
            states.append(bad)
    both = y0.copy()
    both[2 * n] = rest[0] - 3.0 * tol
    both[3 * n - 1] = 2.0 * model.divergence_length
    states.append(both)
    verdicts = [(_python_verdict(model, y), compiled_verdict(prob, y)) for y in states]
    assert all(a == b for a, b in verdicts), verdicts
    got = {b for _, b in verdicts}
    assert got == ({0.0, 1.0} if slack else {-1.0, 0.0, 1.0})  # every verdict was met
