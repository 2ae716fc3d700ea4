"""RKN12-compiled: its coefficients, its order, its outputs and events, its refusal.

The tableau is checked in exact arithmetic against conditions it was not written
from (the quadrature and row-sum conditions of a Nystrom pair of orders 12 and 10);
the integrator against Kepler's equation (eccentricity 0.6, whose solution it does
not contain) and a harmonic oscillator's closed form.
"""
from fractions import Fraction

import numpy as np
import pytest
from numba import njit

from tethersim.integrate import integrate_segment
from tethersim.integrate import rkn12_tableau as tab
from tethersim.integrate.problem import PROBLEM_SIG, CompiledProblem
from tethersim.models.base import Event

def exact_tableau(tab):
    """(S, C, A, B_BAR, B, B_BAR_LOW, B_LOW) of a tableau module in exact rationals: the
    pair's solution and its embedded one."""
    stages = len(tab.A_BAR)

    def row(entries):
        out = [Fraction(0)] * stages
        for j, value in entries:
            out[j] = Fraction(value)
        return out

    b_bar, b = row(tab.B_BAR), row(tab.B)
    return (stages, [Fraction(x) for x in tab.C], [row(r) for r in tab.A_BAR], b_bar, b,
            [x - e for x, e in zip(b_bar, row(tab.B_BAR_ERR))],
            [x - e for x, e in zip(b, row(tab.B_ERR))])


S, C, A, B_BAR, B, B_BAR_LOW, B_LOW = exact_tableau(tab)
TINY = Fraction(1, 10 ** 40)  # the published rationals are rounded near 1e-53


def _close(a, b):
    return abs(a - b) < TINY


def test_tableau_order_conditions():
    assert len(C) == S and all(len(row) == S for row in A)
    for i in range(S):  # explicit, and each row integrates u' = 1 exactly
        assert all(A[i][j] == 0 for j in range(i, S))
        assert _close(sum(A[i]), C[i] ** 2 / 2)
    for k in range(12):  # velocity weights: quadrature of order 12, position order 11
        assert _close(sum(b * c ** k for b, c in zip(B, C)), Fraction(1, k + 1))
    for k in range(11):
        assert _close(sum(b * c ** k for b, c in zip(B_BAR, C)), Fraction(1, (k + 1) * (k + 2)))
    for k in range(10):  # the embedded pair: order 10
        assert _close(sum(b * c ** k for b, c in zip(B_LOW, C)), Fraction(1, k + 1))
    for k in range(9):
        assert _close(sum(b * c ** k for b, c in zip(B_BAR_LOW, C)),
                      Fraction(1, (k + 1) * (k + 2)))
    for k in range(9):  # a tree of the stage matrix: sum b_i abar_ij c_j^k
        value = sum(B[i] * A[i][j] * C[j] ** k for i in range(S) for j in range(S))
        assert _close(value, Fraction(1, (k + 1) * (k + 2) * (k + 3)))
    # the embedded solution differs: the estimate is not zero
    assert any(x != y for x, y in zip(B_LOW, B))


@njit(PROBLEM_SIG, cache=True)
def kepler(t, y, p, out):
    r3 = (y[0] * y[0] + y[1] * y[1]) ** 1.5
    out[0] = y[2]
    out[1] = y[3]
    out[2] = -y[0] / r3
    out[3] = -y[1] / r3


@njit(PROBLEM_SIG, cache=True)
def oscillator(t, y, p, out):
    out[0] = y[1]
    out[1] = -y[0]


@njit(PROBLEM_SIG, cache=True)
def oscillator_events(t, y, p, out):
    out[0] = y[0]


def kepler_exact(t, e):
    """Position on the orbit of semi-major axis 1 (period 2 pi) from perihelion."""
    mean = np.asarray(t, float)
    ecc = mean.copy()
    for _ in range(60):  # Newton on Kepler's equation E - e sin E = M
        ecc = ecc - (ecc - e * np.sin(ecc) - mean) / (1 - e * np.cos(ecc))
    return np.stack([np.cos(ecc) - e, np.sqrt(1 - e * e) * np.sin(ecc)], axis=-1)


E = 0.6
Y0 = [1 - E, 0.0, 0.0, np.sqrt((1 + E) / (1 - E))]


def kepler_problem():
    return CompiledProblem(kepler, np.zeros(1), second_order=True)


def test_kepler_orbit_and_outputs():
    """Two periods at rtol 1e-12: every output (most inside a step, which RKN12 steps
    to on its own) on the exact orbit to 1e-9."""
    t_out = np.linspace(0.0, 4 * np.pi, 53)
    seg = integrate_segment(kepler_problem(), 0.0, Y0, 4 * np.pi, t_out, (), "RKN12-compiled",
                            1e-12, 1e-14)
    y = np.array(seg.y)
    assert seg.status == "completed" and np.array_equal(seg.t, t_out)
    assert np.max(np.abs(y[:, :2] - kepler_exact(t_out, E))) < 1e-9


def test_fewer_evaluations_than_dop853_at_equal_error():
    """The reason for the method: at rtol 1e-12 RKN12 is as accurate as DOP853 at the
    end of two periods (within 3x) with fewer evaluations."""
    got = {}
    for method in ("RKN12-compiled", "DOP853-compiled"):
        seg = integrate_segment(kepler_problem(), 0.0, Y0, 4 * np.pi, [4 * np.pi], (), method,
                                1e-12, 1e-14)
        got[method] = (np.max(np.abs(seg.y_end[:2] - kepler_exact(4 * np.pi, E))), seg.n_rhs)
    (err_rkn, nfev_rkn), (err_dop, nfev_dop) = got["RKN12-compiled"], got["DOP853-compiled"]
    assert err_rkn < 3 * err_dop
    assert nfev_rkn < nfev_dop


def test_error_follows_tolerance():
    """The error at the end falls with rtol at about the method's rate (an error per
    step ~ rtol, and steps ~ rtol^(-1/11)): over 1e-6 .. 1e-12, 1e4-1e7 smaller."""
    err = []
    for tol in (1e-6, 1e-9, 1e-12):
        seg = integrate_segment(kepler_problem(), 0.0, Y0, 2 * np.pi, [2 * np.pi], (),
                                "RKN12-compiled", tol, tol * 1e-2)
        err.append(np.max(np.abs(seg.y_end[:2] - kepler_exact(2 * np.pi, E))))
    assert err[0] > err[1] > err[2]
    assert 1e4 < err[0] / err[2] < 1e8
    assert err[2] < 1e-10


def test_event_located_on_its_own_step():
    """y = cos t crosses zero going down at pi / 2: found to 1e-10 by root-finding
    on steps from the step's start (no interpolant)."""
    prob = CompiledProblem(oscillator, np.zeros(1), oscillator_events, ("zero",), (-1.0,),
                           second_order=True)
    ev = Event("zero", lambda t, y: np.nan, True, -1.0)
    seg = integrate_segment(prob, 0.0, [1.0, 0.0], 10.0, [], [ev], "RKN12-compiled",
                            1e-11, 1e-13)
    assert seg.status == "event" and seg.event == "zero"
    assert abs(seg.t_end - np.pi / 2) < 1e-10
    assert abs(seg.y_end[0]) < 1e-10 and abs(seg.y_end[1] + 1.0) < 1e-10


def test_refuses_a_first_order_problem():
    prob = CompiledProblem(oscillator, np.zeros(1))  # not marked second_order
    with pytest.raises(NotImplementedError, match="second_order"):
        integrate_segment(prob, 0.0, [1.0, 0.0], 1.0, [], (), "RKN12-compiled", 1e-8, 1e-10)
