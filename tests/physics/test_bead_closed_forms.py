"""Closed forms: libration frequencies, the static stretch of Eq. (10), the rest state.

- A rigid tether hanging along the local vertical librates at sqrt(3) Omega in
  plane and 2 Omega out of plane, whatever its mass distribution along the line
  (all mass on one line through O: gravity-gradient moment and inertia carry the
  same sum m_j Y_j^2). The flexible chain shifts these only through elasticity.
- The exact static equilibrium of the discrete chain converges to the continuous
  stretch v_s(l, l) of Eq. (10) (k_1 = Omega sqrt(3 rho / EA)) as N grows.
- That equilibrium is a rest point of the right-hand side, to round-off.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tethersim.models.bead.chain import BeadChain
from tethersim.models.bead.initial import equilibrium_state, paper_state
from tethersim.models.bead.model import BeadModel
from tethersim.system import static_stretch, static_tension

LENGTH = 20e3


def zero_crossings(t, x):
    """Times of the sign changes of x(t), by linear interpolation between samples."""
    i = np.nonzero(np.sign(x[:-1]) * np.sign(x[1:]) < 0)[0]
    return t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])


@pytest.mark.parametrize("angle, expected", [("theta", np.sqrt(3.0)), ("phi", 2.0)])
def test_small_libration_frequency(system, bead_atol, angle, expected):
    """theta(0) or phi(0) = 0.01 rad, 4 beads at 20 km, two orbits, zero crossings.

    Tolerance 0.5 % (the brief's). What separates the chain from the rigid rod:
    - elasticity: Coriolis forces along the tether (in plane) stretch it; with
      the longitudinal frequency omega_L ~ 64 Omega the shift is ~ -2 (Omega /
      omega_L)^2 ~ -4.8e-4 (derived and checked against the linearised chain in
      tests/physics/test_bead_string_modes.py); out of plane the rotated
      equilibrium is an exact mode at 2 Omega;
    - amplitude: the libration is a pendulum, shift ~ theta0^2 / 16 ~ 1e-5;
    - measurement: crossings interpolated on a 4001-sample grid of the dense output
      (period/600 spacing), error << 1e-4 since the higher modes excited by the
      start (from the continuous stretch, not the discrete equilibrium) are tiny.
    All are 10-100 times below 0.5 %, while a wrong gravity-gradient coefficient
    or frame term moves the frequencies by tens of per cent.
    """
    om = system.omega
    n = 4
    chain = BeadChain.uniform(LENGTH, n, 500.0, 8.35e-3)
    y0 = paper_state(system, chain, **{angle: 0.01})
    model = BeadModel(system, chain, y0)
    t_end = 2.0 * system.orbit_period
    rtol = 1e-9  # period error ~ rtol * periods << 1e-4
    sol = solve_ivp(model.rhs, (0.0, t_end), y0, method="DOP853", rtol=rtol,
                    atol=bead_atol(n, LENGTH / n, om, rtol), dense_output=True)
    assert sol.success
    t = np.linspace(0.0, t_end, 4001)
    x = np.array([model.observables(tt, sol.sol(tt))[angle] for tt in t])
    zc = zero_crossings(t, x)
    half = np.diff(zc)
    omega_measured = np.pi / half.mean()
    ratio = omega_measured / om
    print(f"\n{angle}: {zc.size} zero crossings, omega = {ratio:.6f} Omega "
          f"(closed form {expected:.6f}), relative {ratio / expected - 1:+.2e}; "
          f"half periods spread {half.max() / half.min() - 1:.1e}")
    # at least 3 full periods in two orbits (sqrt(3) Omega: 3.46; 2 Omega: 4)
    assert zc.size >= 7
    # every half period alike: no spurious crossing from a faster mode
    assert half.max() / half.min() - 1.0 < 1e-2
    assert abs(ratio / expected - 1.0) < 5e-3


def test_static_stretch_converges_at_second_order(system):
    """v_end of the discrete equilibrium -> v_s(l, l) of Eq. (10), error ~ N^-2.

    The chain lumps the distributed gravity-gradient load 3 Omega^2 rho Y ds at the
    beads (a midpoint/trapezoid-like rule: the tension of link i is the continuous
    tension at the link's middle up to O(h^2)), and the stretch is sum T_i l_i / EA,
    a midpoint rule for int T ds / EA: both errors O(h^2). The ends are lumped
    asymmetrically (bead 1 carries rho l_1/2 at the subsatellite, bead N carries
    the whole link N as well, rho (l_{N-1}/2 + l_N)), which adds an O(h^3) term:
    e(N) = C N^-2 (1 + a/N). The observed order between N and 2N is then
    p = 2 + log2((1 + a/N)/(1 + a/(2N))) ~ 2 + a/(2N ln 2): within 2 +- 0.3 for
    |a| <~ 4 already at N = 10, and approaching 2 (|p - 2| halving as N doubles).
    """
    length = LENGTH
    exact = float(static_stretch(system, length, length))
    ns = [10, 20, 40, 80]
    err = []
    for n in ns:
        chain = BeadChain.uniform(length, n, 500.0, 8.35e-3)
        y = equilibrium_state(system, chain)
        v_end = BeadModel(system, chain, y).observables(0.0, y)["v_end"]
        err.append(v_end - exact)
    err = np.array(err)
    order = np.log2(np.abs(err[:-1] / err[1:]))
    print(f"\nv_s(l, l) = {exact:.9f} m; v_end - v_s = {err}; observed orders {order}")
    assert np.all(np.abs(err[1:]) < np.abs(err[:-1]))
    assert np.all(np.abs(order - 2.0) < 0.3)
    # approaching 2 like 1/N
    assert np.all(np.abs(order[1:] - 2.0) < 0.75 * np.abs(order[:-1] - 2.0))


def test_eq10_solves_the_static_problem(system):
    """Eq. (10) as coded (k_1 = Omega sqrt(3 rho/EA), the printed "t" dropped) solves
    EA v'' = -3 rho Omega^2 (y + v), v(0) = 0, EA v'(l) = 3 m Omega^2 (l + v(l)),
    so it is the right limit for the chain above.

    Second differences on a 1 km grid: the truncation is h^2 v''''/12, relative
    k_1^2 h^2 / 12 ~ 5e-8 of v'' ~ 1e-8 /m; the round-off is eps l / h^2 ~ 4e-18
    (v = B sin(k_1 y) - y cancels two numbers of size y). A relative residual of
    1e-6 is then safe, while a wrong k_1 (e.g. with the stray factor l) fails by
    orders of magnitude. The end condition uses static_tension = EA v'.
    """
    l, ea, rho, om = LENGTH, system.axial_stiffness, system.tether_density, system.omega
    dy = 1000.0
    y = np.arange(dy, l, dy)

    def v(s):
        return static_stretch(system, s, l)

    vpp = (v(y + dy) - 2.0 * v(y) + v(y - dy)) / dy**2
    load = -3.0 * rho * om**2 * (y + v(y)) / ea
    assert float(v(0.0)) == 0.0
    assert np.max(np.abs(vpp - load)) < 1e-6 * np.max(np.abs(load))
    t_end = float(static_tension(system, l, l))
    assert t_end == pytest.approx(3.0 * system.subsatellite_mass * om**2 * (l + float(v(l))),
                                  rel=1e-12)


@pytest.mark.parametrize("n_beads", [10, 40, 160])
def test_equilibrium_is_a_rest_point(system, n_beads):
    """rhs(equilibrium_state) = 0 to round-off.

    On the vertical alpha = beta = 0, so the lateral components of every term are
    products with sin 0 = 0: the angle accelerations are exactly zero. L'' is a
    sum of tension terms T/m ~ 1..40 m/s^2 that cancel; its round-off is set by the
    stretch L - rest (both ~ h, so an absolute error ~ eps h, a tension error
    ~ EA/h * eps h = eps EA) spread by the coefficients 1/m_i, 1/m_i + 1/m_{i+1},
    1/m_{i+1}: |L''| <~ 2 eps EA max(1/m_i + 1/m_{i+1}). Allow 8 times that. The
    equilibrium's own fixed-point error (tol 1e-15 of l, contracting by 1e-3 per
    pass) is below this.
    """
    chain = BeadChain.uniform(LENGTH, n_beads, 500.0, 8.35e-3)
    y = equilibrium_state(system, chain)
    model = BeadModel(system, chain, y)
    f = model.rhs(0.0, y)
    n = n_beads
    inv = chain.inverse_masses()
    bound = 8 * 2 * np.finfo(float).eps * system.axial_stiffness * np.max(inv[:-1] + inv[1:])
    tension_scale = np.max(model.tensions(y) * (inv[:-1] + inv[1:]))
    print(f"\nN = {n}: max |L''| = {np.max(np.abs(f[5 * n:6 * n])):.2e} m/s^2 "
          f"(bound {bound:.1e}, terms ~{tension_scale:.1f}); "
          f"max |alpha''|, |beta''| = {np.max(np.abs(f[3 * n:5 * n])):.1e}")
    assert np.all(f[:3 * n] == 0.0)  # at rest
    assert np.max(np.abs(f[3 * n:5 * n])) <= bound / chain.segment.min()
    assert np.max(np.abs(f[5 * n:6 * n])) <= bound
    assert f[-1] == 0.0
