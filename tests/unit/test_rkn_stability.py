"""The Nystrom pairs' stability bounds and the step cap built on them (integrate/rkn.py).

Each pair's STABILITY is checked against its own tableau: the step matrix of
y'' = -omega^2 y, computed from the coefficients, has no eigenvalue beyond the unit
circle up to h omega = STABILITY and has one just past it. The cap is checked on a
stiff oscillator whose slow part sets nothing at a loose tolerance: the steps sit
at SAFETY times the bound, with no rejected step, where without the cap a quarter
of the steps tried were rejected (the bead chain, benchmarks/RESULTS.md).
"""
import numpy as np
import pytest
from numba import njit

from tethersim.integrate import integrate_segment, rkn, rkn4, rkn12
from tethersim.integrate.problem import PROBLEM_SIG, CompiledProblem

PAIRS = [rkn12, rkn4]


def spectral_radius(module, z):
    """The largest |eigenvalue| of the pair's step on y'' = -y with h = z."""
    s = module.N_STAGES
    a, c = module.A_BAR, module.C
    bbar, b = module.ENDS[0], module.ENDS[1]
    stage = np.eye(s) + z * z * a  # q_i = q + c_i (h u) - z^2 sum a_ij q_j
    alpha, beta = np.linalg.solve(stage, np.ones(s)), np.linalg.solve(stage, c)
    step = np.array([[1 - z * z * bbar @ alpha, 1 - z * z * bbar @ beta],
                     [-z * z * b @ alpha, 1 - z * z * b @ beta]])
    return max(abs(np.linalg.eigvals(step)))


@pytest.mark.parametrize("module", PAIRS, ids=lambda m: m.__name__.rsplit(".", 1)[1])
def test_stability_bound_of_the_tableau(module):
    zs = np.linspace(1e-3, module.STABILITY, 4000)
    assert max(spectral_radius(module, z) for z in zs) < 1 + 1e-9
    assert spectral_radius(module, module.STABILITY * 1.01) > 1 + 1e-9


FAST, SLOW = 100.0, 1.0


@njit(PROBLEM_SIG, cache=True)
def two_oscillators(t, y, p, out):
    out[0] = y[2]
    out[1] = y[3]
    out[2] = -FAST * FAST * y[0]
    out[3] = -SLOW * SLOW * y[1]


@pytest.mark.parametrize("module", PAIRS, ids=lambda m: m.__name__.rsplit(".", 1)[1])
def test_fastest_frequency_found(module):
    prob = CompiledProblem(two_oscillators, np.zeros(1), second_order=True)
    y = np.array([1e-6, 1.0, 0.0, 0.0])
    f = np.empty(4)
    two_oscillators(0.0, y, prob.params, f)
    from tethersim.integrate.workspace import aligned_zeros
    ws = aligned_zeros(module.workspace_size(4))
    omega = rkn.fastest_frequency(two_oscillators, prob.params, 0.0, y, f, ws,
                                  module.N_STAGES)
    assert abs(omega / FAST - 1) < 1e-6


@pytest.mark.parametrize("module", PAIRS, ids=lambda m: m.__name__.rsplit(".", 1)[1])
def test_steps_held_at_the_stability_cap(module):
    """rtol 1e-2 asks for nothing of the fast part (amplitude 1e-9): the steps are the
    cap's, 0.9 STABILITY / FAST, none rejected, and the fast part stays bounded."""
    prob = CompiledProblem(two_oscillators, np.zeros(1), second_order=True)
    t_end = 20.0
    method = {rkn12: "RKN12-compiled", rkn4: "RKN4-compiled"}[module]
    seg = integrate_segment(prob, 0.0, [1e-9, 1.0, 0.0, 0.0], t_end, [t_end], (), method,
                            1e-2, 1e-4)
    cap = rkn.SAFETY * module.STABILITY / FAST
    assert seg.status == "completed"
    # (the first steps, from scipy's initial step, grow to the cap 10x a step at most:
    # a dozen of them at the most from h0 >= 1e-12 of the span)
    assert np.ceil(t_end / cap) <= seg.n_steps <= np.ceil(t_end / cap) + 12
    per_try = module.N_STAGES - 1 if module.FSAL else module.N_STAGES
    tried = (seg.n_rhs - 2 - rkn.POWER_STEPS) / per_try
    assert tried == seg.n_steps  # no step rejected
    assert abs(seg.y_end[0]) < 2e-9
    assert abs(seg.y_end[1] - np.cos(SLOW * t_end)) < 1e-2
