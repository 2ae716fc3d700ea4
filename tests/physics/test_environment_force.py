"""An along-track force tilts the tether: both models against the closed forms.

Sign. Z = X x Y points against the orbital velocity. The subsatellite at
r = l (0, cos theta, sin theta) feels the gravity gradient 3 m Omega^2 Y along Y
and the force F along +Z; their torques about X (r x F)_X = Y F_Z - Z F_Y are
l F cos(theta) and -3 m Omega^2 l^2 sin(theta) cos(theta). They balance at

    sin(theta) = F / (3 m Omega^2 l)                                    (massless tether)

so F along +Z (a drag-like push against the flight direction) gives theta > 0: the
subsatellite trails. For a massless tether this is exact at every angle (its Z offset
is exactly F / (3 m Omega^2), and the stretch is that of the vertical).

A massive tether adds its own gravity-gradient torque and bends (docs/environment.md):
to first order in F the Z force is the same along the tether, each element tilts by
F / T_s(y) with T_s the static tension of the vertical, so

    sin(theta) = F c1,  c1 = int_0^l (1 / T_s + 1 / EA) dy / Y_l        (continuum, Eq. 10)
                        c1 = sum_j L_j / T_j / sum_j L_j               (bead chain)

exact at first order in F for any mass, exact at every angle for a massless tether and,
at first order in rho l / m, for every angle (the rigid rod, sin(theta) = F / (3 Omega^2
l (m + rho l / 3))). The neglected term is O(mu^2 theta^2), mu = rho l / m, bounded by
FINITE_ANGLE mu^2 theta^2 (checked against the exact static equilibrium of the
continuous tether, test_first_order_closed_form_against_continuum_statics). For the
paper's tether (mu = 0.33) the flexible c1 differs from the rigid rod's by 1.3e-3: the
tests resolve it.

A force per unit length f along Z is checked against the massless tether's exact
equilibrium (a closed form: the tether takes a catenary-like shape); the tether's mass is
then a neglected term, its gravity-gradient torque mu/3 of the subsatellite's on a
straight tether, 5 mu / 12 on the shape a distributed load bends it to: below mu / 2.

How the equilibrium is measured. Each run starts near the closed form (the first-order
shape, at sin(theta) = F c1) and librates about the model's own equilibrium; a fit of c + a cos(w t) +
b sin(w t) (w free) over two libration periods 2 pi / (sqrt(3) Omega cos(theta)) gives
its centre c. The mean of an anharmonic libration of amplitude A is offset from the
equilibrium by (3/4) tan(theta) A^2 (the pendulum theta'' = -3 Omega^2 sin theta cos
theta + F cos theta / (m l) expanded to second order about its equilibrium), and what
the fit leaves (the tether's string and axial modes) moves c by at most about its rms:
both are measured terms of the tolerance. The equilibrium of each right-hand side is
also found directly by solving rhs = 0 (test_static_equilibrium_of_every_rhs).
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid, quad, solve_ivp
from scipy.optimize import fsolve, minimize_scalar

from tethersim.environment import ConstantForce
from tethersim.integrate import integrate_segment
from tethersim.models.bead import BeadChain, BeadModel
from tethersim.models.bead.problem import compiled_problem as bead_problem
from tethersim.models.bead.problem import beads_to_links, links_to_beads
from tethersim.models.bead.initial import equilibrium_lengths
from tethersim.models.bead.kinematics import cartesian_to_links, positions_to_links
from tethersim.models.bead.reference import lumped_lengths
from tethersim.models.galerkin import GalerkinModel
from tethersim.models.galerkin.problem import compiled_problem as galerkin_problem
from tethersim.system import System, static_stretch_constants

LENGTH = 20e3
PAPER = System()  # rho = 8.35 kg/km: mu = rho l / m = 0.33
LIGHT = System(tether_density=PAPER.tether_density / 100)  # mu = 3.3e-3
FINITE_ANGLE = 1.0 / 20.0  # |sin(theta) / (F c1) - 1| <= FINITE_ANGLE mu^2 theta^2
RTOL = 1e-10


def mu(system):
    return system.tether_density * LENGTH / system.subsatellite_mass


def mu_chain(system, chain):
    """mu of the bead chain's lumped masses: 3 sum_j rho lumped_j s_j^2 / (m l^2) with
    s_j bead j's arc length from O (the continuum's int rho s^2 ds = mu m l^2 / 3); a
    little above mu (by ~1/N^2: bead N carries all of link N)."""
    s = chain.material_coordinates()
    lumped = lumped_lengths(chain.rest_lengths())
    return 3 * np.sum(system.tether_density * lumped * s ** 2) / (
        system.subsatellite_mass * chain.length ** 2)


# -- closed forms ---------------------------------------------------------------------
def c1_chain(system, chain):
    """c1 of the bead chain (module doc): its exact static tensions on the vertical."""
    lengths = equilibrium_lengths(system, chain)
    tension = system.axial_stiffness * (lengths / chain.rest_lengths() - 1.0)
    return np.sum(lengths / tension) / np.sum(lengths)


def static_tension_continuum(system, length):
    k1, _, b = static_stretch_constants(system, length)
    return lambda y: system.axial_stiffness * (b * k1 * np.cos(k1 * y) - 1.0)


def c1_continuum(system, length=LENGTH):
    """c1 of the continuous tether (module doc), T_s and Y_l of Eq. (10)."""
    k1, _, b = static_stretch_constants(system, length)
    ts = static_tension_continuum(system, length)
    ea = system.axial_stiffness
    integral = quad(lambda y: 1.0 / ts(y) + 1.0 / ea, 0.0, length, epsabs=0, epsrel=1e-13)[0]
    return integral / (b * np.sin(k1 * length))


def rigid_rod(system, force, length=LENGTH):
    m, rho = system.subsatellite_mass, system.tether_density
    return force / (3 * system.omega ** 2 * length * (m + rho * length / 3))


def massless_continuum(system, force, per_length, length=LENGTH):
    """theta of a massless extensible tether with F on the subsatellite and f per unit
    length, both along Z: the Y tension T0 = 3 m Omega^2 Y_l is the same everywhere, the
    Z tension F + f (l - y) grows linearly, so with sigma = T_Z / T0 the tether's
    ends are Z_l = [sqrt(1 + sigma^2)] / k, Y_l = [asinh(sigma)] / k (k = f / T0) plus
    the stretch int T_Z / EA dy, int T0 / EA dy."""
    om2, m, ea = system.omega ** 2, system.subsatellite_mass, system.axial_stiffness
    y_end = length
    for _ in range(60):
        t0 = 3 * m * om2 * y_end
        b, k = force / t0, per_length / t0
        s0 = b + k * length
        if k == 0.0:  # straight
            z, y = length * b / np.sqrt(1 + b * b), length / np.sqrt(1 + b * b)
        else:
            z = (np.sqrt(1 + s0 * s0) - np.sqrt(1 + b * b)) / k
            y = (np.arcsinh(s0) - np.arcsinh(b)) / k
        z += (force * length + per_length * length ** 2 / 2) / ea
        y_end = y + t0 * length / ea
    return np.arctan2(z, y_end)


def massless_chain(system, chain, force, per_length):
    """The same for the bead chain: bead j carries f lumped_j (and bead 1 F), so link j
    carries T_Z = F + f sum_{k <= j} lumped_k and T_Y = 3 m Omega^2 Y_1, and lies along
    (T_Y, T_Z) at rest_j (1 + |T| / EA)."""
    om2, m, ea = system.omega ** 2, system.subsatellite_mass, system.axial_stiffness
    rest = chain.rest_lengths()
    tz = force + per_length * np.cumsum(lumped_lengths(rest))
    y_end = chain.length
    for _ in range(60):
        ty = 3 * m * om2 * y_end
        tension = np.hypot(ty, tz)
        link = rest * (1 + tension / ea) / tension
        y_end, z_end = np.sum(link * ty), np.sum(link * tz)
    return np.arctan2(z_end, y_end)


# -- models near the closed form ------------------------------------------------------
def bead_model(system, n, force, per_length=0.0):
    """n equal links at rest, each tilted by asin(T_Z / T_j): the first-order shape
    (exact for a massless chain, whose links lie along (T_Y, T_Z) with |T| = T_j)."""
    chain = BeadChain.uniform(LENGTH, n, system.subsatellite_mass, system.tether_density)
    lengths = equilibrium_lengths(system, chain)
    tension = system.axial_stiffness * (lengths / chain.rest_lengths() - 1.0)
    tz = force + per_length * np.cumsum(lumped_lengths(chain.rest_lengths()))
    tilt = np.arcsin(tz / tension)
    r = np.stack([0 * lengths, lengths * np.cos(tilt), lengths * np.sin(tilt)], axis=1)
    pos = np.cumsum(r[::-1], axis=0)[::-1]
    links, rates = positions_to_links(pos, np.zeros_like(pos))
    y0 = np.concatenate([*cartesian_to_links(links, rates), [0.0]])
    forces = [ConstantForce(subsatellite=(0, 0, force), per_length=(0, 0, per_length))]
    return BeadModel(system, chain, y0, forces=forces)


def galerkin_model(system, modes, force, per_length=0.0, compiled=True):
    """theta at the first-order closed form, sin(theta) = Z_l / S(l), and the in-plane
    modes C_i of the first-order bend: w(y) = Z(y) - Z_l S(y) / S(l), Z(y) = int_0^y
    T_Z (1 / T_s + 1 / EA)."""
    lateral, longitudinal = modes
    forces = [ConstantForce(subsatellite=(0, 0, force), per_length=(0, 0, per_length))]
    k1, _, b = static_stretch_constants(system, LENGTH)
    ts = static_tension_continuum(system, LENGTH)
    y = np.linspace(0.0, LENGTH, 4001)
    slope = (force + per_length * (LENGTH - y)) * (1.0 / ts(y) + 1.0 / system.axial_stiffness)
    z = cumulative_trapezoid(slope, y, initial=0.0)
    s = b * np.sin(k1 * y)
    theta = np.arcsin(z[-1] / s[-1])  # F c1 when f = 0
    model = GalerkinModel(system, lateral_modes=lateral, longitudinal_modes=longitudinal,
                          length=LENGTH, theta=theta, forces=forces, compiled=compiled)
    w = z - s / s[-1] * z[-1]
    n, nl = model.basis.n, model.basis.nl
    y0 = model.initial_state()
    for i in range(n):
        y0[2 + n + nl + i] = 2.0 / LENGTH * np.trapezoid(w * np.sin((i + 1) * np.pi * y / LENGTH), y)
    return model, y0


def galerkin_tail(system, modes, force):
    """The modal truncation's share of the tether's gravity-gradient torque, relative to
    the subsatellite's: the bend's modes beyond the model's, sum_i>n C_i (-1)^(i+1) l^2 /
    (i pi) rho / (m l Z_l), from the first-order bend (galerkin_model)."""
    model, y0 = galerkin_model(system, (40, 1), force)
    n, nl = model.basis.n, model.basis.nl
    c = y0[2 + n + nl:2 + 2 * n + nl]
    i = np.arange(1, n + 1)
    moment = c * (-1.0) ** (i + 1) * LENGTH ** 2 / (i * np.pi)
    z_end = np.sin(y0[0]) * LENGTH
    return abs(moment[modes[0]:].sum() * system.tether_density / (
        system.subsatellite_mass * LENGTH * z_end))


# -- measuring the equilibrium ----------------------------------------------------------
def libration_centre(t, theta, omega0):
    """(c, A, rms): the fit c + a cos(w t) + b sin(w t), w free within 10 % of omega0."""
    def fit(w):
        basis = np.column_stack([np.ones_like(t), np.cos(w * t), np.sin(w * t)])
        coef = np.linalg.lstsq(basis, theta, rcond=None)[0]
        return coef, float(np.sum((basis @ coef - theta) ** 2))
    best = minimize_scalar(lambda w: fit(w)[1], bounds=(0.9 * omega0, 1.1 * omega0),
                           method="bounded", options={"xatol": 1e-12 * omega0})
    coef, ss = fit(best.x)
    return coef[0], float(np.hypot(coef[1], coef[2])), np.sqrt(ss / t.size)


def measured_equilibrium(model, y0, method, theta_guess, rtol=RTOL):
    """(theta, its measurement error) over two libration periods (module doc)."""
    om = model.system.omega
    omega0 = np.sqrt(3.0) * om * np.cos(theta_guess)
    t_end = 2 * 2 * np.pi / omega0
    t_out = np.linspace(0.0, t_end, 801)
    if isinstance(model, BeadModel):
        n, h = model.n_beads, model.segment_length
        atol = rtol * (h if "cartesian" in method else np.concatenate(
            [np.ones(2 * n), np.full(n, h), np.full(2 * n, om), np.full(n, om * h), [h]]))
    else:
        big_n = model.n_coordinates
        atol = rtol * np.concatenate([np.ones(big_n), np.full(big_n, om), [LENGTH]])
    seg = integrate_segment(model.rhs, 0.0, y0, t_end, t_out, [], method, rtol, atol,
                            model.diverged)
    assert seg.status == "completed", seg.message
    theta = np.array([model.observables(t, y)["theta"] for t, y in zip(seg.t, seg.y)])
    c, amp, rms = libration_centre(np.asarray(seg.t), theta, omega0)
    return c, 0.75 * abs(np.tan(c)) * amp ** 2 + 2 * rms + 10 * rtol * abs(c)


def relative_sin(theta, reference_sin):
    return np.sin(theta) / reference_sin - 1.0


def sin_error(theta, error):
    """Relative error of sin(theta) that an error of theta carries."""
    return error / abs(np.tan(theta))


# -- the closed form itself -------------------------------------------------------------
def continuum_statics(system, force, length=LENGTH, per_length=0.0):
    """theta of the exact static equilibrium of the continuous extensible tether with F
    along Z on the subsatellite and f along Z per unit length: T' = -rho (0, 3 Omega^2 Y,
    0) - (0, 0, f), r' = (1 + |T|/EA) T/|T|, T(l) = (3 m Omega^2 Y_l, F) (the outboard
    load), r(0) = 0: shot from the subsatellite."""
    om2, m, ea, rho = (system.omega ** 2, system.subsatellite_mass, system.axial_stiffness,
                       system.tether_density)

    def rhs(_, u):
        y, z, ty, tz = u
        tension = np.hypot(ty, tz)
        k = (1 + tension / ea) / tension
        return [k * ty, k * tz, -3 * rho * om2 * y, -per_length]

    def miss(end):
        sol = solve_ivp(rhs, (length, 0.0), [end[0], end[1], 3 * m * om2 * end[0], force],
                        method="DOP853", rtol=1e-12, atol=1e-9)
        return sol.y[:2, -1]

    end = fsolve(miss, [length, force / (3 * m * om2)], xtol=1e-12, full_output=True)[0]
    assert np.max(np.abs(miss(end))) < 1e-6
    return np.arctan2(end[1], end[0])


def test_first_order_closed_form_against_continuum_statics():
    """sin(theta) = F c1 leaves O(mu^2 theta^2): within FINITE_ANGLE mu^2 theta^2 of the
    exact static equilibrium, from the small angles (where it is exact to first order)
    to theta = 0.18; the rigid rod is off by the bend's 1.3e-3."""
    c1 = c1_continuum(PAPER)
    for force in (0.4, 2.0, 4.0, 8.0):
        theta = continuum_statics(PAPER, force)
        assert abs(relative_sin(theta, force * c1)) <= FINITE_ANGLE * mu(PAPER) ** 2 * theta ** 2
        assert abs(relative_sin(theta, rigid_rod(PAPER, force))) > 1e-3
    # a massless tether: the plain formula with the stretched length
    light = System(tether_density=1e-12)  # mu / 3 = 1.3e-11
    theta = continuum_statics(light, 4.0)
    # |r| = l (1 + T / EA) with T = 3 m Omega^2 |r| at any angle
    stretched = LENGTH / (1 - 3 * light.subsatellite_mass * light.omega ** 2 * LENGTH
                          / light.axial_stiffness)
    assert relative_sin(theta, 4.0 / (3 * light.subsatellite_mass * light.omega ** 2
                                      * stretched)) == pytest.approx(0.0, abs=1e-10)
    assert massless_continuum(light, 4.0, 0.0) == pytest.approx(theta, rel=1e-10)


def test_massless_closed_forms_against_statics():
    """The distributed-force closed forms: the continuum's against the static shooting,
    the chain's against the bead model's own static equilibrium (a tether of 0.1 g/km:
    its mass moves the angle by mu / 3 to 5 mu / 12 (module doc), less than mu / 2 =
    2e-6)."""
    light = System(tether_density=1e-7)
    for force, per_length in ((0.0, 2e-4), (2.0, 2e-4), (-1.0, 4e-4)):
        theta = continuum_statics(light, force, per_length=per_length)
        assert massless_continuum(light, force, per_length) == pytest.approx(
            theta, rel=mu(light) / 2)
        model = bead_model(light, 4, force, per_length)
        assert bead_static_theta(model, model_rhs(model)) == pytest.approx(
            massless_chain(light, model.chain, force, per_length),
            rel=mu_chain(light, model.chain) / 2)


# -- the static equilibrium of every right-hand side -------------------------------------
def model_rhs(model):
    return lambda t, y: model.rhs(t, y)


def compiled_rhs(model, coordinates="native"):
    prob = (bead_problem(model, coordinates) if isinstance(model, BeadModel)
            else galerkin_problem(model))

    def rhs(t, y):
        out = np.empty(y.size)
        prob.rhs(t, np.ascontiguousarray(y, dtype=float), prob.params, out)
        return out
    return rhs


def bead_static_theta(model, rhs, cartesian=False):
    """theta of bead_static_state."""
    return bead_static_state(model, rhs, cartesian)[0]


def bead_static_state(model, rhs, cartesian=False):
    """theta where the in-plane forces on every bead vanish at rest: m_j (Y'', Z'') of
    bead j from `rhs` (link form: unknowns alpha, L of each link, bead accelerations the
    sums of the link ones r'' = L'' e + L alpha'' e_alpha; Cartesian form: Y, Z)."""
    n, y0 = model.n_beads, model.initial_state()
    mass = model.chain.masses()[:, None]
    if cartesian:
        z0 = links_to_beads(y0, n)
        free = np.concatenate([np.arange(1, 3 * n, 3), np.arange(2, 3 * n, 3)])
    else:
        z0 = y0.copy()
        free = np.concatenate([np.arange(n), np.arange(2 * n, 3 * n)])

    def residual(x):
        z = z0.copy()
        z[free] = x
        d = rhs(0.0, z)
        if cartesian:
            acc = d[3 * n:6 * n].reshape(n, 3)[:, 1:]
        else:
            alpha, length = z[:n], z[2 * n:3 * n]
            dda, ddl = d[3 * n:4 * n], d[5 * n:6 * n]
            link = (ddl[:, None] * np.stack([np.cos(alpha), np.sin(alpha)], axis=1)
                    + (length * dda)[:, None] * np.stack([-np.sin(alpha), np.cos(alpha)], axis=1))
            acc = np.cumsum(link[::-1], axis=0)[::-1]
        return (mass * acc).T.ravel()

    x = fsolve(residual, z0[free], xtol=1e-13, full_output=True)[0]
    z = z0.copy()
    z[free] = x
    y = beads_to_links(z, n) if cartesian else z
    # newtons: 1e-10 of the tension, so theta is found to ~1e-10 rad (the link form sums
    # link accelerations T / m_j into the subsatellite's: its round-off is ~1e-11 T for
    # the 0.1 g/km chain)
    tension = 3 * model.system.subsatellite_mass * model.system.omega ** 2 * model.chain.length
    assert np.max(np.abs(residual(x))) < 1e-10 * tension
    return model.observables(0.0, y)["theta"], y


def galerkin_static_theta(model, y0, rhs):
    """theta of galerkin_static_state."""
    return galerkin_static_state(model, y0, rhs)[0]


def galerkin_static_state(model, y0, rhs):
    """theta where theta'', B'', C'' of `rhs` vanish at rest (A = phi = 0 in the plane).

    Each residual is divided by its own stiffness (the Jacobian's diagonal at the start,
    by differences), so it reads as the error of its unknown: below 1e-12 rad for theta
    and 1e-8 m for the modes.
    """
    n, big_n = model.basis.n, model.n_coordinates
    free = np.concatenate([[0], np.arange(2 + n, big_n)])
    step = np.concatenate([[1e-6], np.full(free.size - 1, 1e-2)])

    def accelerations(x):
        y = y0.copy()
        y[free] = x
        return rhs(0.0, y)[big_n + free]

    x0 = y0[free]
    stiffness = np.array([(accelerations(x0 + step[i] * np.eye(free.size)[i])[i]
                           - accelerations(x0)[i]) / step[i] for i in range(free.size)])
    x = fsolve(lambda x: accelerations(x) / stiffness, x0, xtol=1e-14, full_output=True)[0]
    error = np.abs(accelerations(x) / stiffness)
    assert error[0] < 1e-12 and np.all(error[1:] < 1e-8)
    y = y0.copy()
    y[free] = x
    return x[0], y


BEAD_RHS = {"BeadModel.rhs": lambda m: (model_rhs(m), False),
            "DOP853-compiled": lambda m: (compiled_rhs(m, "native"), False),
            "DOP853-compiled-cartesian": lambda m: (compiled_rhs(m, "cartesian"), True)}


@pytest.mark.parametrize("path", list(BEAD_RHS))
@pytest.mark.parametrize("system, force", [(LIGHT, 4.0), (LIGHT, -4.0), (PAPER, 4.0)])
def test_static_equilibrium_of_every_bead_rhs(path, system, force):
    """Where each bead right-hand side (the numpy force terms of BeadModel.rhs, the
    compiled link and Cartesian forms) is at rest: sin(theta) = F c1 (4 beads)."""
    model = bead_model(system, 4, force)
    rhs, cartesian = BEAD_RHS[path](model)
    theta = bead_static_theta(model, rhs, cartesian)
    assert np.sign(theta) == np.sign(force)
    bound = FINITE_ANGLE * mu_chain(system, model.chain) ** 2 * theta ** 2 + 1e-9
    assert abs(relative_sin(theta, force * c1_chain(system, model.chain))) <= bound


GALERKIN_RHS = {"GalerkinModel.rhs (compiled solve)": lambda m: model_rhs(m),
                "DOP853-compiled": lambda m: compiled_rhs(m)}


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "numpy"])
@pytest.mark.parametrize("system, force, modes", [(LIGHT, 4.0, (3, 1)), (LIGHT, -4.0, (3, 1)),
                                                  (PAPER, 4.0, (3, 3))])
def test_static_equilibrium_of_every_galerkin_rhs(compiled, system, force, modes):
    """Where the Galerkin right-hand sides (numpy kernel, galerkin_solve, the compiled
    problem) are at rest: sin(theta) = F c1 of the continuum, within the finite-angle
    term and twice the modal truncation's share of the torque (galerkin_tail)."""
    model, y0 = galerkin_model(system, modes, force, compiled=compiled)
    rhs_list = [model_rhs(model)] + ([compiled_rhs(model)] if compiled else [])
    for rhs in rhs_list:
        theta = galerkin_static_theta(model, y0, rhs)
        assert np.sign(theta) == np.sign(force)
        bound = (FINITE_ANGLE * mu(system) ** 2 * theta ** 2
                 + 2 * galerkin_tail(system, modes, force) + 1e-9)
        assert abs(relative_sin(theta, force * c1_continuum(system))) <= bound


@pytest.mark.parametrize("force, per_length", [(0.0, 2e-4), (2.0, 2e-4)])
def test_static_equilibrium_under_a_distributed_force(force, per_length):
    """f per unit length along Z (and F): every bead and Galerkin right-hand side at
    rest against the massless tether's closed form (chain and continuum), the light
    tether's mass a term below mu / 2."""
    model = bead_model(LIGHT, 4, force, per_length)
    ref = massless_chain(LIGHT, model.chain, force, per_length)
    for path, make in BEAD_RHS.items():
        rhs, cartesian = make(model)
        theta = bead_static_theta(model, rhs, cartesian)
        assert theta == pytest.approx(ref, rel=mu_chain(LIGHT, model.chain) / 2), path
    ref = massless_continuum(LIGHT, force, per_length)
    for compiled in (True, False):
        gal, y0 = galerkin_model(LIGHT, (3, 1), force, per_length, compiled=compiled)
        for rhs in [model_rhs(gal)] + ([compiled_rhs(gal)] if compiled else []):
            theta = galerkin_static_theta(gal, y0, rhs)
            assert theta == pytest.approx(ref, rel=mu(LIGHT) / 2 + 2 * galerkin_tail(
                LIGHT, (3, 1), force + per_length * LENGTH / 2))


# -- the integrated motion librates about the closed form ---------------------------------
def strain_scale(system):
    """eps = 3 m Omega^2 l / EA, the tether's strain near the subsatellite."""
    return 3 * system.subsatellite_mass * system.omega ** 2 * LENGTH / system.axial_stiffness


def run_case(kind, system, force, method, rtol, per_length=0.0, modes=None):
    """(theta measured, its measurement error, mu of the model's mass distribution, the
    Galerkin truncation term)."""
    if kind == "bead":
        model = bead_model(system, 4, force, per_length)
        c, err = measured_equilibrium(model, model.initial_state(), method, np.arcsin(
            force * c1_chain(system, model.chain)), rtol)
        return c, err, mu_chain(system, model.chain), 0.0, model
    compiled = method != "numpy"
    model, y0 = galerkin_model(system, modes, force, per_length, compiled=compiled)
    c, err = measured_equilibrium(model, y0, "DOP853" if not compiled else method, y0[0],
                                  rtol)
    return c, err, mu(system), 2 * galerkin_tail(system, modes, force), model


def c1_of(kind, system, model):
    return c1_chain(system, model.chain) if kind == "bead" else c1_continuum(system)


LIGHT_CASES = [("bead", "DOP853-compiled", 4.0, None, RTOL),
               ("bead", "DOP853-compiled", -4.0, None, RTOL),
               ("bead", "DOP853-compiled-cartesian", 4.0, None, RTOL),
               ("galerkin", "DOP853-compiled", 4.0, (3, 1), 1e-9),
               ("galerkin", "DOP853-compiled", -4.0, (3, 1), 1e-9),
               ("galerkin", "DOP853", 4.0, (3, 1), 1e-9),
               pytest.param("galerkin", "numpy", 4.0, (3, 1), 1e-8, marks=pytest.mark.slow)]


@pytest.mark.parametrize("kind, method, force, modes, rtol", LIGHT_CASES)
def test_light_tether_librates_about_the_closed_form(kind, method, force, modes, rtol):
    """mu = 3.3e-3, F = 4 N (theta = 0.1): the plain formula sin(theta) = F / (3 m Omega^2
    l) holds to the neglected tether torque mu / 3 and stretch eps; sin(theta) = F c1 to
    the measurement (4 beads; Galerkin (3, 1) modes, "numpy": its numpy kernel)."""
    theta, err, mu_model, tail, model = run_case(kind, LIGHT, force, method, rtol,
                                                 modes=modes)
    assert np.sign(theta) == np.sign(force)
    bound = FINITE_ANGLE * mu_model ** 2 * theta ** 2 + tail + sin_error(theta, err)
    assert abs(relative_sin(theta, force * c1_of(kind, LIGHT, model))) <= bound
    plain = force / (3 * LIGHT.subsatellite_mass * LIGHT.omega ** 2 * LENGTH)
    neglected = mu_model / 3 + strain_scale(LIGHT)
    assert abs(relative_sin(theta, plain)) <= neglected + mu_model ** 2 + bound


PAPER_CASES = [("bead", "DOP853-compiled", None, RTOL),
               ("bead", "DOP853-compiled-cartesian", None, RTOL),
               pytest.param("bead", "DOP853", None, 1e-8, marks=pytest.mark.slow),
               ("bead", "RODAS4-compiled-cartesian", None, 1e-7),
               ("galerkin", "DOP853-compiled", (3, 3), RTOL),
               ("galerkin", "DOP853", (3, 3), 1e-8),
               pytest.param("galerkin", "numpy", (1, 1), 1e-8, marks=pytest.mark.slow)]


@pytest.mark.parametrize("kind, method, modes, rtol", PAPER_CASES)
def test_paper_tether_librates_about_the_flexible_closed_form(kind, method, modes, rtol):
    """The paper's tether (mu = 0.33), F = 4 N: sin(theta) = F c1 of the flexible tether
    (bead chain: its own c1), closer than the rigid rod's 1.3e-3 (4 beads, Galerkin
    (3, 3) modes; "DOP853": scipy on the model's rhs; "numpy": the Galerkin numpy
    kernel, (1, 1) modes)."""
    force = 4.0
    theta, err, mu_model, tail, model = run_case(kind, PAPER, force, method, rtol,
                                                 modes=modes)
    bound = FINITE_ANGLE * mu_model ** 2 * theta ** 2 + tail + sin_error(theta, err)
    assert abs(relative_sin(theta, force * c1_of(kind, PAPER, model))) <= bound
    if kind == "galerkin":  # the continuum, which the rigid rod is the stiff limit of
        assert abs(relative_sin(theta, rigid_rod(PAPER, force))) > 2 * bound


@pytest.mark.parametrize("kind, modes", [("bead", None), ("galerkin", (3, 1))])
def test_distributed_force_tilts_the_light_tether_to_the_massless_closed_form(kind, modes):
    """F = 2 N and f = 2e-4 N/m along Z (theta = 0.1): the massless tether's closed form
    (bead chain: lumped on its beads, massless_chain), to the tether's mass (< mu / 2)."""
    force, per_length = 2.0, 2e-4
    rtol = RTOL if kind == "bead" else 1e-9
    theta, err, mu_model, tail, model = run_case(kind, LIGHT, force, "DOP853-compiled", rtol,
                                                 per_length, modes)
    ref = (massless_chain(LIGHT, model.chain, force, per_length) if kind == "bead"
           else massless_continuum(LIGHT, force, per_length))
    assert abs(theta / ref - 1.0) <= mu_model / 2 + tail + err / abs(theta)


# -- every path integrates the same forced motion ----------------------------------------
FORCE = ConstantForce(subsatellite=(0.3, -1.0, 2.0), per_length=(1e-5, -2e-5, 3e-5))


def _fig5(kind, forces, **over):
    from dataclasses import replace

    from tethersim import load_scenario
    from tethersim.control import build_control
    from tethersim.models.bead import build_bead_model
    from tethersim.models.galerkin import build_galerkin_model
    from tethersim.models.setup import ModelSetup
    sc = load_scenario("scenarios/fig5_constant_length.toml", {"model.beads": 6} | over)
    build = build_bead_model if kind == "bead" else build_galerkin_model
    return build(replace(ModelSetup.from_scenario(sc), forces=tuple(forces)), build_control(sc))


def _positions(model, method, rtol, t_end, atol_scale):
    t_out = np.linspace(0.0, t_end, 21)
    seg = integrate_segment(model.rhs, 0.0, model.initial_state(), t_end, t_out, [], method,
                            rtol, rtol * atol_scale, model.diverged)
    assert seg.status == "completed", seg.message
    if isinstance(model, BeadModel):
        return np.array([model.bead_states(y)[0] for y in seg.y])
    return np.array([model.observables(t, y)["tether_position"] for t, y in zip(seg.t, seg.y)])


@pytest.mark.parametrize("kind", ["bead", "galerkin"])
def test_every_path_integrates_the_same_forced_motion(kind):
    """A force with every component, on the tether and the subsatellite, over 0.05 orbit
    of the Fig. 5 motion: each path (scipy on the model's rhs, hence its numpy force
    terms; the compiled problem; for the bead model its Cartesian forms, and the
    Galerkin numpy kernel) within 10 rtol l of a tight (rtol 1e-12) compiled solution,
    test_fast_integrator's bound; and the force moves the tether far more than that."""
    model = _fig5(kind, [FORCE])
    t_end = 0.05 * model.system.orbit_period
    scale = 1e-3 * LENGTH if kind == "bead" else 1e-3
    tight = _positions(model, "DOP853-compiled", 1e-12, t_end, scale)
    paths = {"DOP853": 1e-8, "DOP853-compiled": 1e-8}
    if kind == "bead":
        paths |= {"DOP853-compiled-cartesian": 1e-10, "RODAS4-compiled-cartesian": 1e-7}
    for method, rtol in paths.items():
        err = np.max(np.abs(_positions(model, method, rtol, t_end, scale) - tight))
        assert err <= 10 * rtol * LENGTH, method
    if kind == "galerkin":
        model.compiled = False  # the numpy kernel, on scipy's DOP853
        err = np.max(np.abs(_positions(model, "DOP853", 1e-8, t_end, scale) - tight))
        assert err <= 10 * 1e-8 * LENGTH
    free = _positions(_fig5(kind, []), "DOP853-compiled", 1e-12, t_end, scale)
    assert np.max(np.abs(free - tight)) > 1e3 * 10 * 1e-7 * LENGTH
