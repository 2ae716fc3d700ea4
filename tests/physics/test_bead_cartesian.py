"""The bead model against an independent Cartesian formulation of the same chain.

The reference below shares no code with tethersim.models: it writes every bead's
equation in LVLH Cartesian coordinates,

    m_j R_j'' = -T_j + T_{j-1} + m_j [Omega^2 (-X, 3Y, 0) - 2 Omega X_hat x R_j'],

with r_j = R_j - R_{j+1} (R_{N+1} = O = 0, fixed), T_j = k_j (|r_j| - rest_j) r_j/|r_j|,
k_j = EA / rest_j, T_0 = 0, and the paper's lumped masses. The frame terms are those
of free relative motion in the paper's LVLH frame (X orbit normal, Y to the Earth's
centre, Z = X x Y, rotating at +Omega about X):
    X'' = -Omega^2 X,  Y'' - 2 Omega Z' = 3 Omega^2 Y,  Z'' + 2 Omega Y' = 0,
i.e. Hill's equations x'' - 2n y' - 3n^2 x = 0, y'' + 2n x' = 0, z'' = -n^2 z with
x = -Y (radial out), y = -Z (along the velocity), z = X (orbit normal).
The bead model integrates link coordinates (alpha, beta, L) with the differenced,
projected equations (Eqs. 15-16); both must give the same bead trajectories.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tethersim.models.bead.chain import BeadChain
from tethersim.models.bead.initial import paper_state
from tethersim.models.bead.model import BeadModel

# all terms exercised: lateral and longitudinal vibration, libration angles and rates
ANGLES = dict(theta=0.1, phi=0.05)
RATES = dict(theta_rate=0.1, phi_rate=-0.1)  # in units of Omega

# Agreement bound on bead positions, as a fraction of the tether length, over 0.1
# orbit at rtol = 1e-11. Each solver's global error is ~ rtol times the number of
# periods of the fastest mode in the span (~ 2.7 rad/s * 540 s / 2 pi ~ 230 for 10
# beads) times the position scale: ~ 2e-9 l. 1e-7 l leaves a factor ~50 for the
# error constants while being ~1e5 below the effect of any wrong term (a flipped
# Coriolis sign moves the beads by up to ~ Omega v t^2 ~ 1e2 m ~ 1e-3..1e-2 l; checked
# below).
AGREEMENT = 1e-7
RTOL = 1e-11


def cartesian_chain(length, n_beads, sub_mass, rho, ea, omega, slack, coriolis=1.0):
    """Masses and right-hand side of the N-bead chain in LVLH Cartesian coordinates.

    State z = [R_1..R_N (3N), R_1'..R_N' (3N)], bead 1 the subsatellite. Uniform
    links of rest l/N, no anchor segment (b = 0). `coriolis` = -1 flips the Coriolis
    sign (the control case showing the comparison resolves it).
    """
    h = length / n_beads
    rest = np.full(n_beads, h)
    stiffness = ea / rest
    # the paper: m_1 = m + rho l_1/2, m_i = rho (l_{i-1} + l_i)/2, m_N = rho (l_{N-1}/2 + l_N + b)
    mass = np.full(n_beads, rho * h)
    mass[0] = sub_mass + 0.5 * rho * h
    mass[-1] = rho * (0.5 * h + h)
    w2 = omega * omega

    def rhs(t, z):
        pos = z[:3 * n_beads].reshape(n_beads, 3)
        vel = z[3 * n_beads:].reshape(n_beads, 3)
        link = pos - np.vstack([pos[1:], np.zeros((1, 3))])
        dist = np.sqrt(np.sum(link * link, axis=1))
        stretch = dist - rest
        if slack:
            stretch = np.maximum(stretch, 0.0)
        tension = (stiffness * stretch / dist)[:, None] * link
        force = -tension + np.vstack([np.zeros((1, 3)), tension[:-1]])
        acc = force / mass[:, None]
        acc[:, 0] += -w2 * pos[:, 0]
        # -2 Omega X_hat x R' = -2 Omega (0, -Z', Y') = (0, 2 Omega Z', -2 Omega Y')
        acc[:, 1] += 3.0 * w2 * pos[:, 1] + coriolis * 2.0 * omega * vel[:, 2]
        acc[:, 2] += -coriolis * 2.0 * omega * vel[:, 1]
        return np.concatenate([vel.ravel(), acc.ravel()])

    return mass, rest, rhs


def run_both(system, bead_atol, length, n_beads, amplitude, slack, t_end, samples=101,
             coriolis=1.0):
    om = system.omega
    chain = BeadChain.uniform(length, n_beads, 500.0, 8.35e-3)
    rates = {k: v * om for k, v in RATES.items()}
    y0 = paper_state(system, chain, amplitude=amplitude, **ANGLES, **rates)
    model = BeadModel(system, chain, y0, slack=slack)
    mass, rest, crhs = cartesian_chain(length, n_beads, system.subsatellite_mass,
                                       system.tether_density, system.axial_stiffness, om,
                                       slack, coriolis)
    # the reference's masses are the paper's; so must the model's be
    np.testing.assert_allclose(mass, chain.masses(), rtol=1e-14)
    assert mass.sum() == pytest.approx(system.subsatellite_mass + system.tether_density * length,
                                       rel=1e-14)
    pos0, vel0 = model.bead_states(y0)
    z0 = np.concatenate([pos0.ravel(), vel0.ravel()])
    t_eval = np.linspace(0.0, t_end, samples)
    h = length / n_beads
    a = solve_ivp(model.rhs, (0.0, t_end), y0, method="DOP853", rtol=RTOL,
                  atol=bead_atol(n_beads, h, om, RTOL), t_eval=t_eval)
    z_atol = RTOL * np.concatenate([np.full(3 * n_beads, h), np.full(3 * n_beads, om * h)])
    b = solve_ivp(crhs, (0.0, t_end), z0, method="DOP853", rtol=RTOL, atol=z_atol,
                  t_eval=t_eval)
    assert a.success and b.success
    pos_model = np.array([model.bead_states(y)[0] for y in a.y.T])
    pos_ref = b.y[:3 * n_beads].T.reshape(-1, n_beads, 3)
    stretch = a.y[2 * n_beads:3 * n_beads].T - rest
    return np.max(np.abs(pos_model - pos_ref)) / length, stretch


def test_cartesian_agreement_constant_length(system, bead_atol):
    """10 beads, 20 km, Amp = (100, 1, 100) m, theta 0.1, phi 0.05, rates +-0.1 Omega."""
    err, stretch = run_both(system, bead_atol, 20e3, 10, (100.0, 1.0, 100.0), False,
                            0.1 * system.orbit_period)
    print(f"\nconstant length: max |R_model - R_cart| / l = {err:.3e}")
    assert np.all(stretch > 0.0)  # taut throughout: the linear springs are exercised
    assert err < AGREEMENT


def test_cartesian_comparison_resolves_coriolis(system, bead_atol):
    """Control: with the reference's Coriolis sign flipped, the two must disagree.

    The libration rates give bead velocities ~ 0.1 Omega l ~ 2 m/s, so a wrong
    Coriolis term displaces the beads by up to ~ 2 Omega v t^2 / 2 ~ 1e2 m over 0.1
    orbit (less, as v turns): far above 1e-4 l = 2 m, itself 1e3 times the bound.
    """
    err, _ = run_both(system, bead_atol, 20e3, 10, (100.0, 1.0, 100.0), False,
                      0.1 * system.orbit_period, samples=11, coriolis=-1.0)
    print(f"\nflipped Coriolis in the reference: max difference / l = {err:.3e}")
    assert err > 1e3 * AGREEMENT


def test_cartesian_agreement_slack(system, bead_atol):
    """Tension-only links: 4 beads, 20 km, Amp_y = -20 m compresses every link.

    The static strain of the 20 km tether is 6.5e-4 to 7.6e-4, so Amp_y/l = -1e-3
    leaves every link slack by ~1.5 m; the gravity gradient pulls the chain taut
    again and the links keep snapping slack and taut. (At 1 km with 250 m links the
    same start snaps at ~15 rad/s and is a poor test: stiff and very sensitive.)
    The tension is then continuous with a kink where a link changes state; DOP853's
    error estimate sees the kink and shrinks the step until the local error is
    back at the tolerance, so the same bound holds, with a larger error constant.
    """
    err, stretch = run_both(system, bead_atol, 20e3, 4, (100.0, -20.0, 100.0), True,
                            0.1 * system.orbit_period, samples=201)
    slack_fraction = np.mean(stretch < 0.0, axis=0)
    print(f"\nslack: max |R_model - R_cart| / l = {err:.3e}; fraction of samples slack "
          f"per link {np.round(slack_fraction, 3)}")
    # every link goes slack at some sample and is taut at others: both branches used
    assert np.all(slack_fraction > 0.0) and np.all(slack_fraction < 1.0)
    assert err < AGREEMENT
