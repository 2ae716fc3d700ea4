"""Small-amplitude frequencies of the Galerkin model against closed forms and an
independent eigen-solve of the continuous tether.

The model's frequencies come from the eigenvalues of its right-hand side
linearised (central differences) about the static state. The references:

- rigid libration: sqrt(3) Omega in plane, 2 Omega out of plane;
- the out-of-plane string under the static tension T_s(y) of Eq. (10), with the
  end mass and the -Omega^2 X term, by shooting:
  (T_s X')' = rho (Omega^2 - w^2) X, X(0) = 0, T_s X'(l) = m (w^2 - Omega^2) X(l);
- the in-plane string, (T_s Z')' = -rho w^2 Z, T_s Z'(l) = m w^2 Z(l), by shooting;
- the longitudinal bar with end mass, closed form: with k^2 = rho (w^2 + 3 Omega^2) / EA,
  EA k cos(k l) = m (w^2 + 3 Omega^2) sin(k l).

Tolerances. Galerkin is Rayleigh-Ritz here, so frequencies decrease as modes are
added; the truncation error at n modes is bounded by the change from n - 2 to n.
Two model-form differences are allowed on top, and only those:
- Eq. (5) takes the tension direction as (u', 1, w') instead of
  (u', 1 + v', w') / (1 + eps): an O(eps_s) non-invariance under rotation,
  eps_s = T_s(0) / EA the static strain;
- the in-plane references leave out the Coriolis coupling of the lateral and
  longitudinal motions, a relative shift O((2 Omega / w_bar)^2), w_bar the first
  bar frequency.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from tethersim.models.galerkin import GalerkinModel
from tethersim.system import System, static_tension

SYS = System()
OM = SYS.omega
RHO, MASS, EA = SYS.tether_density, SYS.subsatellite_mass, SYS.axial_stiffness
LENGTH = 2e3
# relative accuracy of eigenvalues from the central-difference Jacobian: round-off
# EPS |rhs| / step with steps ~1e-6 of the coordinates' scale, ~1e-10; 1e-9 with margin
FD_REL = 1e-9


def linear_frequencies(model):
    """(out-of-plane, in-plane) frequencies, sorted, from the linearised right-hand side."""
    y0 = model.initial_state()
    N, n, nl = model.n_coordinates, model.basis.n, model.basis.nl
    step = np.r_[1e-6, 1e-6, [1e-3] * n, [1e-4] * nl, [1e-3] * n]
    step = np.r_[step, 1e-2 * step]
    jac = np.empty((2 * N, 2 * N))
    for k in range(2 * N):
        e = np.zeros_like(y0)
        e[k] = step[k]
        jac[:, k] = (model.rhs(0.0, y0 + e) - model.rhs(0.0, y0 - e))[:2 * N] / (2 * step[k])
    out_idx = [1] + list(range(2, 2 + n))
    in_idx = [0] + list(range(2 + n, 2 + 2 * n + nl))
    result = []
    for idx in (out_idx, in_idx):
        full = idx + [i + N for i in idx]
        ev = np.linalg.eigvals(jac[np.ix_(full, full)])
        result.append(np.sort(ev.imag[ev.imag > 0]))
    return result


def _roots(fun, lo, hi, count):
    grid = np.linspace(lo, hi, count)
    vals = [fun(w) for w in grid]
    return np.array([brentq(fun, grid[i], grid[i + 1], xtol=1e-14 * OM)
                     for i in range(count - 1) if np.sign(vals[i]) != np.sign(vals[i + 1])])


def _shoot(length, w, out_of_plane):
    w2 = w * w
    def f(y, s):
        t = float(static_tension(SYS, y, length))
        return [s[1] / t, RHO * ((OM**2 if out_of_plane else 0.0) - w2) * s[0]]
    sol = solve_ivp(f, (0.0, length), [0.0, 1.0], method="DOP853", rtol=1e-12, atol=1e-14)
    x, p = sol.y[:, -1]
    return p - MASS * (w2 - (OM**2 if out_of_plane else 0.0)) * x


def string_frequencies(length, out_of_plane, w_max):
    return _roots(lambda w: _shoot(length, w, out_of_plane), 0.5 * OM, w_max, 50)


def bar_frequencies(length, w_max):
    def f(w):
        k = np.sqrt(RHO * (w * w + 3 * OM**2) / EA)
        return EA * k * np.cos(k * length) - MASS * (w * w + 3 * OM**2) * np.sin(k * length)
    return _roots(f, 10 * OM, w_max, 4000)


def _eps_static(length):
    return float(static_tension(SYS, 0.0, length)) / EA


@pytest.mark.parametrize("length", [1e3, 2e3])
def test_libration_frequencies_closed_form(length):
    out, inp = linear_frequencies(GalerkinModel(SYS, 3, 3, length=length))
    assert inp[0] == pytest.approx(np.sqrt(3.0) * OM, rel=5e-3)
    assert out[0] == pytest.approx(2.0 * OM, rel=5e-3)
    # and much closer than 0.5 %: within the two model-form effects
    w_bar = bar_frequencies(length, 400 * OM * 2e3 / length)[0]
    floor = _eps_static(length) + (2 * OM / w_bar) ** 2
    assert abs(inp[0] / (np.sqrt(3.0) * OM) - 1) < floor
    assert abs(out[0] / (2.0 * OM) - 1) < floor


def test_out_of_plane_string_modes_converge_to_continuum():
    ref = string_frequencies(LENGTH, True, 100 * OM)  # 2 Omega, then string modes
    assert ref[0] == pytest.approx(2 * OM, rel=_eps_static(LENGTH) * 2)
    freqs = {n: linear_frequencies(GalerkinModel(SYS, n, 1, length=LENGTH))[0]
             for n in (1, 3, 5, 7)}
    for k in (1, 2, 3):  # first three string modes (index 0 is the libration)
        ns = [n for n in (1, 3, 5, 7) if n >= k]
        w = np.array([freqs[n][k] for n in ns])
        assert np.all(np.diff(w) <= FD_REL * w[0])  # Ritz: decreasing as modes are added
        truncation = abs(w[-2] - w[-1]) if len(w) > 1 else np.inf
        assert abs(w[-1] - ref[k]) <= truncation + _eps_static(LENGTH) * ref[k]


def test_in_plane_string_modes_converge_to_continuum():
    ref = string_frequencies(LENGTH, False, 100 * OM)  # sqrt(3) Omega, then string modes
    w_bar = bar_frequencies(LENGTH, 400 * OM)[0]
    floor = _eps_static(LENGTH) + (2 * OM / w_bar) ** 2
    freqs = {n: linear_frequencies(GalerkinModel(SYS, n, 2, length=LENGTH))[1]
             for n in (1, 3, 5, 7)}
    for k in (1, 2, 3):
        ns = [n for n in (1, 3, 5, 7) if n >= k]
        w = np.array([freqs[n][k] for n in ns])
        assert np.all(np.diff(w) <= FD_REL * w[0])
        truncation = abs(w[-2] - w[-1]) if len(w) > 1 else np.inf
        assert abs(w[-1] - ref[k]) <= truncation + floor * ref[k]


def test_longitudinal_modes_converge_to_bar():
    ref = bar_frequencies(LENGTH, 12000 * OM)
    assert len(ref) >= 3
    floor = _eps_static(LENGTH) + (2 * OM / ref[0]) ** 2
    freqs = {nl: linear_frequencies(GalerkinModel(SYS, 1, nl, length=LENGTH))[1]
             for nl in (1, 3, 5, 7)}
    # in-plane list with one lateral mode: libration, string, then the bar modes
    for k in (0, 1, 2):
        ns = [nl for nl in (1, 3, 5, 7) if nl >= k + 1]
        w = np.array([freqs[nl][2 + k] for nl in ns])
        assert np.all(np.diff(w) <= FD_REL * w[0])
        truncation = abs(w[-2] - w[-1]) if len(w) > 1 else np.inf
        assert abs(w[-1] - ref[k]) <= truncation + floor * ref[k]
    # the first bar mode is well converged by nl = 3
    assert abs(freqs[7][2] / ref[0] - 1) < floor


def _period_from_crossings(t, x):
    s = np.sign(x)
    idx = np.nonzero(s[:-1] * s[1:] < 0)[0]
    tc = t[idx] - x[idx] * (t[idx + 1] - t[idx]) / (x[idx + 1] - x[idx])
    return 2 * np.mean(np.diff(tc))


def test_libration_in_time_domain():
    """A small libration integrated over 1.2 orbits: periods 2 pi / (sqrt(3) Omega), pi / Omega."""
    model = GalerkinModel(SYS, 1, 1, length=1e3, theta=0.01, phi=0.01)
    t_end = 1.2 * SYS.orbit_period
    t_eval = np.linspace(0.0, t_end, 3001)
    sol = solve_ivp(model.rhs, (0.0, t_end), model.initial_state(), method="DOP853",
                    rtol=1e-9, atol=1e-12, t_eval=t_eval)
    assert sol.success
    # linear interpolation of crossings on a grid of T/2500: error << 0.5 %
    w_in = 2 * np.pi / _period_from_crossings(sol.t, sol.y[0])
    w_out = 2 * np.pi / _period_from_crossings(sol.t, sol.y[1])
    assert w_in == pytest.approx(np.sqrt(3) * OM, rel=5e-3)
    assert w_out == pytest.approx(2 * OM, rel=5e-3)
