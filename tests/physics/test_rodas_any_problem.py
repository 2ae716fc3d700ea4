"""RODAS4 on any compiled problem: the integrator's dense linear algebra (dense_linalg.py).

A problem without a linear algebra of its own (CompiledProblem.linear_algebra
None) gets J by forward differences column by column and an LU with partial
pivoting.

1. jacobian is the Jacobian (to the round-off of its differences), factor/solve
   equal numpy's dense solve of (I - c J) x = c r to round-off (1e-12 relative:
   well-conditioned matrices), pivoting where the diagonal vanishes, and a
   singular I - c J is refused.
2. A stiff problem (Prothero-Robinson, y' = -L (y - g) + g', exact y = g, L = 1e4):
   DOP853 is held to its stability limit (|h L| < ~6, at least L T / 10 steps);
   RODAS4 is not (under 1 % of those), and its end state is within 10 tol of g
   (the stiff component forgets earlier errors, so they do not accumulate).
3. Events and outputs on its cubic Hermite interpolant: y'' = -y, the zero of
   cos t at pi/2 within 10 tol (|g'| = 1 there: time error = value error).
4. The bead chain with the dense default instead of its own O(N) algebra takes
   the same steps and gives the same outputs to far below the tolerance: the
   two differ only in round-off (the position rows X' = V, exact in the chain's
   Jacobian, are a finite difference of the identity in the dense one).
"""
import dataclasses
import math

import numpy as np
from numba import njit

from tethersim.control import build_control
from tethersim.integrate import dense_linalg as dl
from tethersim.integrate import integrate_segment
from tethersim.integrate.problem import PROBLEM_SIG, CompiledProblem
from tethersim.models import build_model
from tethersim.models.base import Event
from tethersim.scenario import scenario_from_dict


@njit(PROBLEM_SIG, cache=True)
def prothero_robinson(t, y, p, out):
    s, c = math.sin(t), math.cos(t)
    out[0] = -p[0] * (y[0] - s) + c
    out[1] = -p[0] * (y[1] - c) - s + (y[0] - s)  # a coupling that vanishes on y = g


@njit(PROBLEM_SIG, cache=True)
def oscillator(t, y, p, out):
    out[0] = y[1]
    out[1] = -y[0]


@njit(PROBLEM_SIG, cache=True)
def position(t, y, p, out):
    out[0] = y[0]


@njit
def stored_jacobian(ws, m):
    return dl._parts(ws, m)[0].copy()  # a copy: the workspace's views stay inside numba


def test_dense_factor_and_solve_are_numpy_solve():
    prob = CompiledProblem(prothero_robinson, np.array([1e4]))
    rng = np.random.default_rng(1)
    m = 2
    y = rng.standard_normal(m)
    f = np.empty(m)
    prob.rhs(0.3, y, prob.params, f)
    ws = np.zeros(dl.workspace_size(m))
    assert dl.jacobian(prob.rhs, prob.params, 0.3, y, f, ws) == m
    jac = stored_jacobian(ws, m)
    # forward differences of a linear map: exact but for round-off, eps |f| / delta
    np.testing.assert_allclose(jac, [[-1e4, 0.0], [1.0, -1e4]], rtol=0, atol=1e-3)
    for c in (1e-5, 1e-3, 0.1):
        assert dl.factor(m, c, ws)
        r = rng.standard_normal(m)
        out = np.empty(m)
        dl.solve(c, r, out, ws)
        ref = np.linalg.solve(np.eye(m) - c * jac, c * r)
        assert np.max(np.abs(out - ref)) <= 1e-12 * np.max(np.abs(ref))


def test_dense_lu_pivots_and_refuses_singular():
    @njit(PROBLEM_SIG)
    def linear(t, y, p, out):  # J = p reshaped (3 x 3)
        for i in range(3):
            out[i] = p[3 * i] * y[0] + p[3 * i + 1] * y[1] + p[3 * i + 2] * y[2]

    jac = np.array([[1.0, 2.0, 0.0], [4.0, 3.0, 3.0], [0.0, 5.0, 2.0]])
    y, f = np.zeros(3), np.zeros(3)
    ws = np.zeros(dl.workspace_size(3))
    dl.jacobian(linear, jac.ravel().copy(), 0.0, y, f, ws)
    assert dl.factor(3, 1.0, ws)  # I - J: 0 in its corner, a row exchange needed
    r, out = np.array([1.0, -2.0, 0.5]), np.empty(3)
    dl.solve(1.0, r, out, ws)
    np.testing.assert_allclose(out, np.linalg.solve(np.eye(3) - jac, r), rtol=1e-10)
    dl.jacobian(linear, np.diag([2.0, 1.0, 1.0]).ravel().copy(), 0.0, y, f, ws)
    assert not dl.factor(3, 1.0, ws)  # I - J singular


def test_stiff_problem_steps_set_by_accuracy():
    prob = CompiledProblem(prothero_robinson, np.array([1e4]))
    lam, t_end, tol = prob.params[0], 10.0, 1e-6
    seg = integrate_segment(prob, 0.0, [0.0, 1.0], t_end, [], (), "RODAS4-compiled", tol, tol)
    assert seg.status == "completed"
    assert np.max(np.abs(seg.y_end - [np.sin(t_end), np.cos(t_end)])) < 10 * tol
    explicit = integrate_segment(prob, 0.0, [0.0, 1.0], t_end, [], (), "DOP853-compiled",
                                 tol, tol)
    assert explicit.n_steps > lam * t_end / 10
    assert seg.n_steps < 0.01 * explicit.n_steps


def test_event_and_outputs_on_the_interpolant():
    tol = 1e-8
    prob = CompiledProblem(oscillator, np.zeros(1), position, ("zero",), (0.0,))
    t_out = np.arange(0.0, 10.0, 0.25)
    seg = integrate_segment(prob, 0.0, [1.0, 0.0], 10.0, t_out,
                            [Event("zero", lambda t, y: np.nan, True, 0.0)], "RODAS4-compiled",
                            tol, tol)
    assert seg.status == "event" and seg.event == "zero"
    assert abs(seg.t_end - np.pi / 2) < 10 * tol
    assert np.array_equal(seg.t, t_out[t_out <= seg.t_end])
    assert np.max(np.abs(np.array(seg.y)[:, 0] - np.cos(seg.t))) < 10 * tol


def test_bead_chain_dense_default_is_its_own_algebra():
    data = {"system": {"kind": "orbiting"},
            "model": {"kind": "bead", "beads": 12, "retrieval_method": "anchor"},
            "initial": {"length": "2 km", "amplitude": ["20 m", "1 m", "20 m"],
                        "theta": "2 deg", "phi": "1 deg"},
            "control": {"law": "lyapunov", "final_length": "0.5 km"}}
    sc = scenario_from_dict(data)
    model = build_model(sc, build_control(sc))
    own = model.compiled_problem("cartesian")
    assert own.linear_algebra is not None
    dense = dataclasses.replace(own, linear_algebra=None)
    tol, t_out = 1e-5, np.linspace(0.0, 200.0, 21)
    a, b = (integrate_segment(prob, 0.0, model.initial_state(), 200.0, t_out, (),
                              "RODAS4-compiled-cartesian", tol, tol) for prob in (own, dense))
    assert a.status == b.status == "completed"
    assert abs(a.n_steps - b.n_steps) <= 2
    za = np.array([own.to_internal(y) for y in a.y])
    zb = np.array([own.to_internal(y) for y in b.y])
    reach = np.max(np.abs(za[:, :3 * model.n_beads]))  # the chain's size (positions)
    assert np.max(np.abs(za - zb)) < 0.01 * tol * reach
