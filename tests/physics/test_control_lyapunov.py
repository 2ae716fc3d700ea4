"""What docs/control.md proves, checked along simulated retrievals of the massive dumbbell."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tethersim.control.dumbbell import (dumbbell_rhs, law_on_dumbbell, lyapunov_function,
                                        lyapunov_rate)
from tethersim.control.feedback import TensionLaw
from tethersim.system import System

SYSTEM = System()
L = 20e3
EPS = SYSTEM.tether_density * L / SYSTEM.subsatellite_mass
LAM_F = 1e3 / L


def retrieve(gains, x0=(1.0, 0.0, 0.05, 0.0), orbits=2.0, ramp=0.0):
    law = TensionLaw("lyapunov", SYSTEM.subsatellite_mass, SYSTEM.tether_density,
                     SYSTEM.omega, L, 1e3, gains, ramp_time=ramp)
    f = law_on_dumbbell(law, SYSTEM.omega, L)
    s_end = orbits * 2 * np.pi
    sol = solve_ivp(lambda s, x: dumbbell_rhs(s, x, EPS, f), (0, s_end), x0, rtol=1e-12,
                    atol=1e-14, dense_output=True)
    return sol, f


def w_rate_along(sol, f, k1, s):
    """dW/ds by the chain rule: grad W (central differences in state) . rhs."""
    x = sol.sol(s)
    rhs = dumbbell_rhs(s, x, EPS, f)
    grad = np.zeros(4)
    for i in range(4):
        h = 1e-6 * max(1.0, abs(x[i]))
        e = np.zeros(4)
        e[i] = h
        grad[i] = (lyapunov_function(x + e, EPS, k1, LAM_F)
                   - lyapunov_function(x - e, EPS, k1, LAM_F)) / (2 * h)
    return grad @ rhs


@pytest.mark.parametrize("gains", [(1.0, 2.0, 0.0), (1.0, 2.0, 6.0), (0.5, 1.0, 3.0)])
def test_lyapunov_rate_equals_the_proof(gains):
    # dW/ds from the equations of motion equals the proof's expression
    # -k2 lam'^2 + k3 lam theta' lam' + (eps/2) lam'^3 at every instant.
    # Central differences with h ~ 1e-6 are accurate to ~h^2 W''' ~ 1e-12 relative
    # to the terms; their round-off is eps |W| / h * |rhs| ~ 1e-16 * 0.5 / 1e-6 ~ 1e-10
    # absolute, which sets the floor where the terms themselves are small.
    k1, k2, k3 = gains
    sol, f = retrieve(gains)
    for s in np.linspace(0.1, 4 * np.pi, 40):
        x = sol.sol(s)
        got = w_rate_along(sol, f, k1, s)
        want = lyapunov_rate(x, EPS, k2, k3)
        scale = k2 * x[1] ** 2 + abs(k3 * x[0] * x[3] * x[1]) + 1e-12
        assert abs(got - want) <= 1e-8 * scale + 1e-10, (s, got, want)


def test_without_the_libration_term_w_never_increases():
    # With k3 = 0 and k1 constant, dW/ds = -lam'^2 (k2 - eps lam'/2) <= 0 for every
    # lam' < 2 k2 / eps: along a retrieval lam' < 0, so W decreases monotonically.
    sol, _ = retrieve((1.0, 2.0, 0.0))
    s = np.linspace(0, 4 * np.pi, 4001)
    w = lyapunov_function(sol.sol(s), EPS, 1.0, LAM_F)
    # allowed increase: integration error, rtol 1e-12 on W ~ 0.5
    assert np.all(np.diff(w) <= 1e-10)
    assert w[-1] < 0.1 * w[0]
    assert np.all(lyapunov_rate(sol.sol(s), EPS, 2.0, 0.0) <= 0.0)


def test_libration_term_is_not_covered_by_the_proof():
    # The k3 term's contribution k3 lam theta' lam' takes both signs along a retrieval:
    # it is there by design (it bounds the libration), not by the Lyapunov argument.
    sol, _ = retrieve((1.0, 2.0, 6.0))
    s = np.linspace(0, 4 * np.pi, 4001)
    x = sol.sol(s)
    term = 6.0 * x[0] * x[3] * x[1]
    assert term.max() > 0 and term.min() < 0
    # ... and it does bound it: |theta| stays well below what k3 = 0 gives
    sol0, _ = retrieve((1.0, 2.0, 0.0))
    assert np.abs(x[2]).max() < 0.5 * np.abs(sol0.sol(s)[2]).max()
