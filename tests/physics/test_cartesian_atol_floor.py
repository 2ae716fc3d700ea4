"""The least atol of the bead chain's Cartesian form (docs/integrators.md, "The least atol
of the Cartesian form"; models/bead/problem.py, velocity_atol_floor).

Below the round-off its velocities' error estimate carries (~eps n c), a tighter atol
only shrinks DOP853's steps. On the Fig. 5 chain (80 beads) at rtol 1e-12, atol 1e-15:
with the floor the run takes a small fraction of the steps it takes without it, and its
bead positions are as close to a tight run of the link coordinates (rtol 1e-13, which
carry no such round-off) as the run without the floor, within the round-off of
positions of the chain's size (a few eps L).
"""
import sys
from pathlib import Path

import numpy as np
import pytest

from tethersim.integrate import integrate_segment
from tethersim.models.bead import problem as bp

sys.path.insert(0, str(Path(__file__).parents[2] / "benchmarks"))
import reference_bead  # noqa: E402  (the Fig. 5 chain from tethersim's set-up)

EPS = np.finfo(float).eps
T_END = 10.0  # s: long enough for ~10^4 steps without the floor


@pytest.fixture(scope="module")
def chain():
    model, _, _ = reference_bead.fig5_chain(80)
    return model


def positions(model, ys):
    n = model.n_beads
    return np.array([bp.links_to_beads(y, n)[:3 * n] for y in ys])


def test_floor_is_the_velocities_round_off_scale(chain):
    n, s = chain.n_beads, chain.system
    floor = bp.compiled_problem(chain, "cartesian").atol_floor
    wave_speed = np.sqrt(s.axial_stiffness / s.tether_density)
    assert floor.shape == (6 * n,)
    assert np.all(floor[:3 * n] == 0.0)  # positions keep the atol given
    assert np.allclose(floor[3 * n:], bp.VELOCITY_NOISE * EPS * n * wave_speed, rtol=1e-15)
    # on the paper's tether it stays below the scenarios' atol (1e-11): their runs unchanged
    assert floor.max() < 1e-11


def test_floor_saves_steps_without_losing_accuracy(chain, monkeypatch):
    y0 = chain.initial_state()
    t_out = np.linspace(0.0, T_END, 11)
    ref = integrate_segment(chain.rhs, 0.0, y0, T_END, t_out, (), "DOP853-compiled", 1e-13, 1e-16)
    floored = integrate_segment(chain.rhs, 0.0, y0, T_END, t_out, (),
                                "DOP853-compiled-cartesian", 1e-12, 1e-15)
    build = bp.compiled_problem

    def without_floor(model, coordinates="native", check=True):
        prob = build(model, coordinates, check)
        prob.atol_floor = None
        return prob
    monkeypatch.setattr(type(chain), "compiled_problem",
                        lambda self, coordinates="native": without_floor(self, coordinates))
    bare = integrate_segment(chain.rhs, 0.0, y0, T_END, t_out, (),
                             "DOP853-compiled-cartesian", 1e-12, 1e-15)
    assert floored.status == bare.status == ref.status
    assert floored.n_steps < 0.2 * bare.n_steps
    r_ref = positions(chain, ref.y)
    length = np.abs(r_ref).max()
    err_floored = np.abs(positions(chain, floored.y) - r_ref).max()
    err_bare = np.abs(positions(chain, bare.y) - r_ref).max()
    assert err_floored <= max(2.0 * err_bare, 8 * EPS * length)
