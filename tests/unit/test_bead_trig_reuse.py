"""The link form's events and divergence test reuse the links' sines and cosines of the
last right-hand side when their angles are the same bits (problem_kernel.link_trig_of):
their outputs must be those of a fresh parameter vector, which has none to reuse, at
the state the right-hand side saw, at another one, and at angles that differ only in
the sign of a zero (whose sines differ)."""
import numpy as np
import pytest

import tethersim
from tethersim.control import build_control
from tethersim.models import build_model
from tethersim.models.bead import problem_kernel as pk

FIG7 = "scenarios/fig7_retrieval.toml"  # a tension law: its theta' reads the links' angles


def _problem(beads=9):
    sc = tethersim.load_scenario(FIG7, {"model.beads": beads})
    model = build_model(sc, build_control(sc))
    return model, model.compiled_problem("native")


def _outputs(prob, p, t, y):
    g = np.full(8, 7.0)
    d = np.zeros(1)
    prob.events(t, y, p, g)
    prob.diverged(t, y, p, d)
    return g.tobytes() + d.tobytes()


def test_the_law_needs_the_angles():
    _, prob = _problem()
    assert prob.params[pk.REEL] == pk.TENSION  # (else nothing here is reused)


@pytest.mark.parametrize("change", ["none", "rate", "angle", "zero sign"])
def test_reused_trig_gives_the_fresh_outputs(change):
    model, prob = _problem()
    n = model.n_beads
    y = np.array(model.initial_state())
    y[0] = 0.0  # a zero angle: sin(+0) = +0, sin(-0) = -0
    t = 12.5
    fresh = prob.params.copy()  # packed: its trig scratch is of no angles
    assert np.isnan(fresh[pk.trig_keys(n)]).all()
    p = prob.params.copy()
    prob.rhs(t, y, p, np.empty_like(y))  # keeps y's angles and their sines and cosines
    z = y.copy()
    if change == "rate":  # the angles the same, a rate not: theta' is computed again
        z[3 * n + 2] += 1e-6
    elif change == "angle":
        z[n + 1] += 1e-9
    elif change == "zero sign":
        z[0] = -0.0
    assert _outputs(prob, p, t, z) == _outputs(prob, fresh.copy(), t, z)
    # the sines and cosines now held are z's own
    trig = pk.link_trig_of(z, p, n)
    assert np.array_equal(trig, pk.link_trig(z, fresh.copy(), n))
    assert np.signbit(trig[0, 0]) == np.signbit(z[0])


def test_unkept_angles_are_never_reused():
    model, prob = _problem()
    n = model.n_beads
    y = np.array(model.initial_state())
    p = prob.params.copy()
    pk.link_trig(y, p, n)  # kept ...
    other = y.copy()
    other[:2 * n] += 1e-3
    pk.link_trig(other, p, n, False)  # ... then overwritten by sines of other angles
    assert np.array_equal(pk.link_trig_of(y, p, n), pk.link_trig(y, prob.params.copy(), n))
