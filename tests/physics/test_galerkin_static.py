"""Galerkin model: the static state, the quadrature and the compiled kernel.

The static stretch v_s of Eq. (10) is the exact static solution of the continuous
tether, so with all modal coordinates zero, theta = phi = 0 and constant length
the weak-form residual (hence every acceleration) vanishes to round-off, even
though v_s is not in the span of the psi_i.
"""
import numpy as np
import pytest

from tethersim.models.galerkin import GalerkinModel
from tethersim.system import System, static_stretch, static_tension

ORBITING = System()
SIMPLIFIED = System(kind="simplified", gravity=3.0e-3)
EPS = np.finfo(float).eps


def _random_state(model, rng, length_rate=0.0):
    n, nl = model.basis.n, model.basis.nl
    N = model.n_coordinates
    y = model.initial_state()
    y[:N] += rng.normal(size=N) * np.r_[0.1, 0.1, [50.0] * n, [1.0] * nl, [50.0] * n]
    y[N:2 * N] += rng.normal(size=N) * np.r_[1e-4, 1e-4, [0.5] * n, [0.01] * nl, [0.5] * n]
    return y


def _accel_scale(system, length):
    return 3.0 * system.omega**2 * length  # static gravity-gradient acceleration at the end


@pytest.mark.parametrize("modes", [(3, 3), (7, 7), (1, 1), (2, 6)])
@pytest.mark.parametrize("system", [ORBITING, SIMPLIFIED], ids=["orbiting", "simplified"])
def test_static_state_is_an_equilibrium(modes, system):
    length = 20e3
    model = GalerkinModel(system, *modes, length=length)
    y = model.initial_state()
    dy = model.rhs(0.0, y)
    N = model.n_coordinates
    n, nl = modes
    z = dy[N:2 * N]
    scale = _accel_scale(ORBITING, length)
    # the acceleration field of the tether, v''(xi) = sum B_i'' xi^i, on a fine grid
    xi = np.linspace(0.0, 1.0, 201)
    v_dd = (xi[:, None] ** np.arange(1, nl + 1)) @ z[2 + n:2 + n + nl]
    # round-off: ~1e3 operations per entry, amplified by cond(M) <= ~4e2 (measured bound
    # of the orthonormalised mass matrix at nl = 7), on an acceleration of size `scale`
    tol = 1e3 * 4e2 * EPS * scale
    assert np.all(dy[:N] == 0.0)
    assert np.max(np.abs(z[:2])) * length < tol  # theta'', phi'' times the arm
    assert np.max(np.abs(z[2:2 + n])) < tol
    assert np.max(np.abs(z[2 + n + nl:])) < tol
    assert np.max(np.abs(v_dd)) < tol


@pytest.mark.parametrize("length", [1e3, 20e3])
def test_static_tension_both_ways(length):
    """tension0 by Eq. (8a) and by EA eps(0) (Eq. 5) both give the static T(0)."""
    model = GalerkinModel(ORBITING, 3, 3, length=length)
    obs = model.observables(0.0, model.initial_state())
    t0 = float(static_tension(ORBITING, 0.0, length))
    # Eq. (8a) carries m times the round-off of the accelerations (same bound as above)
    assert obs["tension0"] == pytest.approx(t0, rel=1e3 * 4e2 * EPS)
    assert obs["tension0_strain"] == pytest.approx(t0, rel=1e-12)
    # v_end = v_s(l), the static stretch of Eq. (10)
    assert obs["v_end"] == pytest.approx(float(static_stretch(ORBITING, length, length)),
                                         rel=1e-12)


def _normalised(model, out, length):
    """Outputs of _modal_solve as one vector in well-conditioned units.

    The B part goes to the orthonormal coordinates (the field's L2 coefficients:
    monomial coefficients are an ill-conditioned representation of the same field)
    and theta'', phi'' are multiplied by the length (accelerations at the end).
    """
    n, nl = model.basis.n, model.basis.nl
    ib = slice(2 + n, 2 + n + nl)
    parts = []
    for z in out[:2]:
        z = np.array(z, dtype=float)
        z[ib] = np.linalg.solve(model.basis.to_tilde, z[ib])
        z[:2] *= length
        parts.append(z)
    return parts + [np.atleast_1d(x) for x in out[2:]]


def _round_off_tolerance(system, length):
    """The strain dv/dy = eta_xi / l - 1 is a small difference (eps_s ~ 1e-4): its
    relative round-off is EPS / eps_s, times ~1e2 for the sums and cond(M)."""
    eps_s = float(static_tension(system, 0.0, length)) / system.axial_stiffness
    return 1e2 * EPS / eps_s


@pytest.mark.parametrize("modes", [(3, 3), (7, 7), (2, 5)])
@pytest.mark.parametrize("system", [ORBITING, SIMPLIFIED], ids=["orbiting", "simplified"])
@pytest.mark.parametrize("nonlinear", [True, False])
def test_doubling_quadrature_changes_nothing(modes, system, nonlinear):
    rng = np.random.default_rng(7)
    length = 20e3
    m1 = GalerkinModel(system, *modes, nonlinear=nonlinear, length=length)
    m2 = GalerkinModel(system, *modes, nonlinear=nonlinear, length=length,
                       quadrature_order=2 * m1.basis.order)
    y = _random_state(m1, rng)
    tol = _round_off_tolerance(ORBITING, length)
    for rate in (0.0, -7.0):
        a1 = _normalised(m1, m1._modal_solve(*m1.split(y)[:3], rate), length)
        a2 = _normalised(m1, m2._modal_solve(*m1.split(y)[:3], rate), length)
        for x1, x2 in zip(a1, a2):
            assert np.max(np.abs(x1 - x2)) <= tol * np.max(np.abs(x2))


@pytest.mark.parametrize("modes", [(3, 3), (7, 7), (4, 2)])
@pytest.mark.parametrize("system", [ORBITING, SIMPLIFIED], ids=["orbiting", "simplified"])
def test_compiled_kernel_equals_numpy_reference(modes, system):
    rng = np.random.default_rng(3)
    length = 12e3
    fast = GalerkinModel(system, *modes, length=length)
    ref = GalerkinModel(system, *modes, length=length, compiled=False)
    y = _random_state(fast, rng)
    tol = _round_off_tolerance(ORBITING, length)
    for rate in (0.0, 3.0, -11.0):
        a = _normalised(fast, fast._modal_solve(*fast.split(y)[:3], rate), length)
        b = _normalised(fast, ref._modal_solve(*fast.split(y)[:3], rate), length)
        for x1, x2 in zip(a, b):
            assert np.max(np.abs(x1 - x2)) <= tol * np.max(np.abs(x2))
