"""Small vibrations of the bead chain converge to those of the continuous string.

Bead side: the model's rhs linearised about `equilibrium_state` (central
differences), eigenvalues +- i omega.

String side (independent solve, shooting): the 20 km tether of density rho in
its static equilibrium along the local vertical (tension T(s) = EA v_s'(s) from
Eq. 10, strain eps = T/EA, s the unstretched arc length from O), with the
subsatellite m as a point mass on the free end, perturbed in the rotating frame.
The lateral stiffness of a stretched string is the tension over the local stretch,
p = T / (1 + eps) (the transverse force is T X_s / |R_s|).

- Out of plane (X): rho X_tt = (p X_s)_s - rho Omega^2 X, uncoupled (the Coriolis
  force of an X velocity is zero, and X motion feels none):
      (p X_s)_s + rho (w^2 - Omega^2) X = 0,  X(0) = 0,
      p X_s(l) = m (w^2 - Omega^2) X(l).
  X = Y_static(s) solves it exactly at w = 2 Omega: the libration (both for the
  string and, by the same force balance, for any N beads).
- In plane (Z lateral, eta longitudinal), coupled by Coriolis:
      rho z_tt   = (p z_s)_s - 2 Omega rho eta_t,
      rho eta_tt = (EA eta_s)_s + 3 Omega^2 rho eta + 2 Omega rho z_t,
      m z_tt(l)   = -p z_s(l) - 2 Omega m eta_t(l),
      m eta_tt(l) = -EA eta_s(l) + 3 m Omega^2 eta(l) + 2 Omega m z_t(l),
  with z(0) = eta(0) = 0; eta = i H turns w into a real problem in (z, H).

The same physical system in the limit: the chain's masses are rho times the
tether it represents plus m on bead 1, so as N grows it is the string with m on
its end. Convergence (derived for a uniform taut string, ours is nearly one: the
500 kg end is almost a node above 2 Omega and T varies by 15 % along it):
- lumped masses on springs are the second difference of the string: mode k's
  frequency is low by (k pi / N)^2 / 24 (omega_h = (2c/h) sin(k pi h / 2l));
- the paper puts the whole link N on bead N (rho (l_{N-1}/2 + l_N), i.e. rho h/2
  more than the trapezoid) where the mode has amplitude ~ k pi h / l: a relative
  frequency change -(dm X_N^2)/(2 sum m X^2) = -(k pi / N)^2 / (2N).
So e_k(N) = omega_bead / omega_string - 1 ~ -(k pi / N)^2 (1/24 + 1/(2N)),
order 2 with an O(1/N) correction (observed order between 40 and 80 ~ 2.18).
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from tethersim.models.bead.chain import BeadChain
from tethersim.models.bead.initial import equilibrium_state
from tethersim.models.bead.model import BeadModel
from tethersim.system import static_tension

LENGTH = 20e3
NS = [10, 20, 40, 80]
N_STRING = 3  # string modes compared (above the libration)


def error_model(k, n):
    """Predicted relative frequency error of string mode k with n beads."""
    return -(k * np.pi / n) ** 2 * (1.0 / 24.0 + 1.0 / (2.0 * n))


# --- bead side ---------------------------------------------------------------

def linearised(system, n):
    """Jacobian of the model's rhs at the equilibrium, by central differences.

    Steps: 1e-5 rad for the angles, 1e-5 h for L, 1e-5 Omega (h) for the rates.
    The rhs is linear in L and at most quadratic in the rates, so those columns
    are exact up to round-off; in the angles the truncation is (1e-5)^2 / 6
    ~ 2e-11 relative and the round-off eps / 1e-5 ~ 2e-11. The lowest eigenvalue,
    (2 Omega)^2, is ~ 3e4 times below the largest entries (~ T/(m h) for N = 80),
    so its relative error is <~ 1e-6 in the worst case.
    """
    chain = BeadChain.uniform(LENGTH, n, 500.0, 8.35e-3)
    y0 = equilibrium_state(system, chain)
    model = BeadModel(system, chain, y0)
    h, om = LENGTH / n, system.omega
    steps = 1e-5 * np.concatenate([np.ones(2 * n), np.full(n, h), np.full(2 * n, om),
                                   np.full(n, om * h)])
    jac = np.empty((6 * n, 6 * n))
    for k in range(6 * n):
        dy = np.zeros(6 * n + 1)
        dy[k] = steps[k]
        jac[:, k] = (model.rhs(0.0, y0 + dy)[:-1] - model.rhs(0.0, y0 - dy)[:-1]) / (2 * steps[k])
    return jac


def blocks(n):
    """Index sets of the out-of-plane (beta, beta') and in-plane coordinates."""
    out = np.r_[n:2 * n, 4 * n:5 * n]
    inp = np.r_[0:n, 2 * n:3 * n, 3 * n:4 * n, 5 * n:6 * n]
    return out, inp


def bead_frequencies(jac, idx):
    ev = np.linalg.eigvals(jac[np.ix_(idx, idx)])
    # a stable conservative (gyroscopic) system: purely imaginary pairs
    assert np.max(np.abs(ev.real)) <= 1e-6 * np.max(np.abs(ev))
    return np.sort(ev.imag[ev.imag > 0])


# --- string side ---------------------------------------------------------------

def _p_of(system, s):
    t = static_tension(system, s, LENGTH)
    return t / (1.0 + t / system.axial_stiffness)


def out_of_plane_residual(system, w):
    """p X_s(l) - m (w^2 - Omega^2) X(l) for X(0) = 0, p X_s(0) = 1."""
    rho, om = system.tether_density, system.omega

    def f(s, z):
        return [z[1] / _p_of(system, s), -rho * (w * w - om * om) * z[0]]

    sol = solve_ivp(f, (0.0, LENGTH), [0.0, 1.0], method="DOP853", rtol=1e-12, atol=1e-14)
    x, px = sol.y[:, -1]
    return px - system.subsatellite_mass * (w * w - om * om) * x


def in_plane_residual(system, w):
    """det of the end conditions over the two solutions with z = H = 0 at O."""
    rho, om, ea, m = (system.tether_density, system.omega, system.axial_stiffness,
                      system.subsatellite_mass)

    def f(s, u):
        p = _p_of(system, s)
        out = []
        for j in (0, 4):
            z, pz, hh, ph = u[j:j + 4]
            out += [pz / p, -rho * w * w * z - 2.0 * om * rho * w * hh,
                    ph / ea, -rho * w * w * hh - 3.0 * om * om * rho * hh - 2.0 * om * rho * w * z]
        return out

    # unit shear p z_s and unit axial force EA H_s at O; scaled so both columns are O(1)
    sol = solve_ivp(f, (0.0, LENGTH), [0, 1.0, 0, 0, 0, 0, 0, 1.0], method="DOP853",
                    rtol=1e-12, atol=1e-16)
    cols = []
    for j in (0, 4):
        z, pz, hh, ph = sol.y[j:j + 4, -1]
        cols.append([pz - m * w * w * z - 2.0 * om * m * w * hh,
                     ph - m * w * w * hh - 3.0 * m * om * om * hh - 2.0 * om * m * w * z])
    return np.linalg.det(np.array(cols))


def string_frequencies(system, residual, count):
    """The lowest `count` roots above 1.2 Omega: scan by 0.5 Omega, then Brent.

    The modes are ~10 Omega apart, so a 0.5 Omega scan cannot step over a pair;
    the grid avoids 2 Omega, an exact root, and the residual is an entire function
    of w (no poles), so each sign change is a root.
    """
    om = system.omega
    grid = om * np.arange(1.2, 60.0, 0.5)
    roots = []
    prev_w, prev_f = grid[0], residual(system, grid[0])
    for w in grid[1:]:
        fw = residual(system, w)
        if np.sign(fw) != np.sign(prev_f):
            roots.append(brentq(lambda x: residual(system, x), prev_w, w, xtol=1e-15,
                                rtol=1e-13))
            if len(roots) == count:
                return np.array(roots)
        prev_w, prev_f = w, fw
    raise AssertionError(f"found only {len(roots)} string modes")


@pytest.fixture(scope="module")
def jacobians(system):
    return {n: linearised(system, n) for n in NS}


def _fmt(values):
    return "[" + ", ".join(f"{v:+.3e}" for v in values) + "]"


def check_convergence(label, string, beads, libration_tol):
    """Shared assertions; beads[n] are the bead frequencies (libration first)."""
    errors = np.array([beads[n][:N_STRING + 1] / string - 1.0 for n in NS])
    print(f"\n{label}: string w/Omega = {np.round(string, 6)}")
    for n, e in zip(NS, errors):
        predicted = [error_model(k, n) for k in range(1, N_STRING + 1)]
        print(f"  N = {n:3d}: rel. error {_fmt(e)}; model {_fmt(predicted)}")
    order = np.log2(errors[:-1, 1:] / errors[1:, 1:])
    print(f"  observed orders (string modes, N -> 2N): {np.round(order, 3).tolist()}")
    # the libration mode agrees to its own (small) error, see the callers
    assert np.all(np.abs(errors[:, 0]) <= libration_tol)
    # string modes: below the string, and within 25 % of the error model for
    # N >= 20 (the model neglects the 15 % tension variation, the end mass's
    # motion and O((k pi/N)^4); at N = 10 mode 3 has only 3 beads per half wave)
    assert np.all(errors[:, 1:] < 0.0)
    for i, n in enumerate(NS):
        if n < 20:
            continue
        predicted = np.array([error_model(k, n) for k in range(1, N_STRING + 1)])
        assert np.all(np.abs(errors[i, 1:] / predicted - 1.0) < 0.25), (n, errors[i])
    # second order, with the O(1/N) excess of the end lumping (model: 2.18 at 40 -> 80)
    assert np.all((order[-1] > 1.9) & (order[-1] < 2.4))
    # agreement at N = 80 to the tolerance that rate gives: (k pi/80)^2 (1/24 + 1/160),
    # 7e-5 .. 7e-4 for k = 1..3, with the 25 % band
    assert np.all(np.abs(errors[-1, 1:]) < 1.25 * np.abs(
        [error_model(k, 80) for k in range(1, N_STRING + 1)]))
    return errors


def test_out_of_plane_frequencies_converge(system, jacobians):
    om = system.omega
    string = string_frequencies(system, out_of_plane_residual, N_STRING + 1)
    # the libration is exactly 2 Omega for the string (X = Y_static); the shooting
    # error is ~ the ODE's rtol 1e-12
    assert string[0] / om == pytest.approx(2.0, rel=1e-9)
    beads = {}
    for n in NS:
        jac = jacobians[n]
        out, inp = blocks(n)
        # out of plane decoupled from in plane at the vertical equilibrium
        scale = np.max(np.abs(jac))
        assert np.max(np.abs(jac[np.ix_(out, inp)])) <= 1e-12 * scale
        assert np.max(np.abs(jac[np.ix_(inp, out)])) <= 1e-12 * scale
        beads[n] = bead_frequencies(jac, out)
        # the discrete chain's libration is exactly 2 Omega too; Jacobian error <~ 1e-6
        assert beads[n][0] / om == pytest.approx(2.0, rel=1e-6)
    check_convergence("out of plane", string / om, {n: b / om for n, b in beads.items()},
                      libration_tol=1e-6)


def test_in_plane_frequencies_converge(system, jacobians):
    """Coupled to the longitudinal motion by Coriolis, the in-plane libration is not
    exactly sqrt(3) Omega. For a rod on a spring (radial r, angle theta):
        delta'' = 2 Omega r0 theta' - omega_L^2 delta,
        r0 theta'' = -2 Omega delta' - 3 Omega^2 r0 theta,
    so 3 Omega^2 - w^2 = 4 Omega^2 w^2 / (omega_L^2 - w^2), i.e.
    w / (sqrt(3) Omega) - 1 ~ -2 (Omega / omega_L)^2, with omega_L^2 =
    EA / ((m + rho l / 3) l) - 3 Omega^2 (Rayleigh's end mass for the tether's own
    mass, accurate to ~0.1 % at rho l / m = 1/3): -4.8e-4. Within 10 %: the
    lateral string modes and the tether's distributed load change it slightly.
    """
    om = system.omega
    rho, ea, m, l = (system.tether_density, system.axial_stiffness,
                     system.subsatellite_mass, LENGTH)
    string = string_frequencies(system, in_plane_residual, N_STRING + 1)
    shift = string[0] / (np.sqrt(3.0) * om) - 1.0
    omega_l2 = ea / ((m + rho * l / 3.0) * l) - 3.0 * om**2
    predicted = -2.0 * om**2 / omega_l2
    print(f"\nin-plane libration of the string: {string[0] / om:.7f} Omega, "
          f"{shift:+.3e} from sqrt(3) (rod on a spring: {predicted:+.3e})")
    assert shift / predicted == pytest.approx(1.0, abs=0.1)
    beads = {n: bead_frequencies(jacobians[n], blocks(n)[1]) for n in NS}
    # the libration's discretisation error is that of the small elastic shift it
    # carries, so at most ~ |shift| (pi/N)^2: bounded by |shift| (pi/10)^2 ~ 5e-5
    errors = check_convergence("in plane", string / om,
                               {n: b / om for n, b in beads.items()},
                               libration_tol=abs(shift) * (np.pi / 10) ** 2)
    # and it converges too
    assert np.all(np.abs(errors[1:, 0]) < np.abs(errors[:-1, 0]))
