"""RKN4-compiled: its coefficients, its order, its outputs and events.

The tableau is checked in exact arithmetic against the order conditions of a Nystrom
pair of orders 4 and 3 (quadrature, row sums and the trees of the stage matrix),
which it was not written from; the integrator against Kepler's equation (eccentricity
0.6) and a harmonic oscillator's closed form.
"""
from fractions import Fraction

import numpy as np

from tethersim.integrate import integrate_segment, rkn, rkn4_tableau as tab
from tethersim.integrate.problem import CompiledProblem
from tethersim.models.base import Event

from test_rkn12 import (E, Y0, exact_tableau, kepler_exact, kepler_problem, oscillator,
                        oscillator_events)

S, C, A, B_BAR, B, B_BAR_LOW, B_LOW = exact_tableau(tab)


def _conditions(b, bbar, order):
    """The Nystrom order conditions of y'' = f(y) up to `order` (Hairer, Norsett and
    Wanner, II.14): True where each holds exactly."""
    ab = [sum(b[i] * A[i][j] for i in range(S)) for j in range(S)]  # (b^T A)_j
    held = [sum(b) == 1, sum(bbar) == Fraction(1, 2)]
    if order >= 2:
        held += [sum(x * c for x, c in zip(b, C)) == Fraction(1, 2)]
    if order >= 3:
        held += [sum(x * c ** 2 for x, c in zip(b, C)) == Fraction(1, 3),
                 sum(x * c for x, c in zip(bbar, C)) == Fraction(1, 6),
                 sum(ab) == Fraction(1, 6)]
    if order >= 4:
        held += [sum(x * c ** 3 for x, c in zip(b, C)) == Fraction(1, 4),
                 sum(x * c ** 2 for x, c in zip(bbar, C)) == Fraction(1, 12),
                 sum(b[i] * C[i] * A[i][j] for i in range(S) for j in range(S))
                 == Fraction(1, 8),
                 sum(ab[j] * C[j] for j in range(S)) == Fraction(1, 24),
                 sum(bbar[i] * A[i][j] for i in range(S) for j in range(S))
                 == Fraction(1, 24)]
    return held


def test_tableau_order_conditions():
    assert len(C) == S and all(len(row) == S for row in A)
    for i in range(S):  # explicit, and each row integrates u' = 1 exactly
        assert all(A[i][j] == 0 for j in range(i, S))
        assert sum(A[i]) == C[i] ** 2 / 2
    assert all(_conditions(B, B_BAR, 4))
    assert all(_conditions(B_LOW, B_BAR_LOW, 3))
    assert not all(_conditions(B_LOW, B_BAR_LOW, 4))  # the estimate is of order 3
    # the last stage is the new state's: evaluated once, as the next step's first
    assert C[-1] == 1 and A[-1] == B_BAR and rkn.tableau(tab).fsal


def test_kepler_orbit_and_outputs():
    """Two periods at rtol 1e-10: every output (most inside a step, which RKN4 steps to
    on its own) on the exact orbit to 1e-6."""
    t_out = np.linspace(0.0, 4 * np.pi, 53)
    seg = integrate_segment(kepler_problem(), 0.0, Y0, 4 * np.pi, t_out, (), "RKN4-compiled",
                            1e-10, 1e-12)
    y = np.array(seg.y)
    assert seg.status == "completed" and np.array_equal(seg.t, t_out)
    assert np.max(np.abs(y[:, :2] - kepler_exact(t_out, E))) < 1e-6


def test_error_follows_tolerance():
    """The error at the end falls with rtol at about the method's rate (an error per
    step ~ rtol, steps ~ rtol^(-1/4): the global error ~ rtol^(3/4)): over 1e-5 ..
    1e-9, 1e2-1e4 smaller."""
    err = []
    for tol in (1e-5, 1e-7, 1e-9):
        seg = integrate_segment(kepler_problem(), 0.0, Y0, 2 * np.pi, [2 * np.pi], (),
                                "RKN4-compiled", tol, tol * 1e-2)
        err.append(np.max(np.abs(seg.y_end[:2] - kepler_exact(2 * np.pi, E))))
    assert err[0] > err[1] > err[2]
    assert 1e2 < err[0] / err[2] < 1e4


def test_event_located_on_its_own_step():
    """y = cos t crosses zero going down at pi / 2: found to 1e-10."""
    prob = CompiledProblem(oscillator, np.zeros(1), oscillator_events, ("zero",), (-1.0,),
                           second_order=True)
    ev = Event("zero", lambda t, y: np.nan, True, -1.0)
    seg = integrate_segment(prob, 0.0, [1.0, 0.0], 10.0, [], [ev], "RKN4-compiled",
                            1e-11, 1e-13)
    assert seg.status == "event" and seg.event == "zero"
    assert abs(seg.t_end - np.pi / 2) < 1e-10
    assert abs(seg.y_end[0]) < 1e-9 and abs(seg.y_end[1] + 1.0) < 1e-9
