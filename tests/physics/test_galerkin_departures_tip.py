"""`strong_tip` (models/galerkin/departures_tip.py): Eq. (8b) in strong form.

Checked against Eq. (3) evaluated directly (reference.acceleration_field) and the tip's
slopes by finite differences of the shape functions: the solved accelerations satisfy
the subsatellite's equation m a_y(l) = -EA eps(l) exactly (the exact model does not),
and the projections of the field equation on the v test functions that vanish at the
tip, and on the lateral and libration test functions, as the exact model does.
"""
import numpy as np
import pytest

from tethersim.models.galerkin import GalerkinModel
from tethersim.models.galerkin.basis import evaluate_shapes
from tethersim.models.galerkin.reference import acceleration_field, fields, strain
from tethersim.system import System

ORBITING = System()
SIMPLIFIED = System(kind="simplified", gravity=3.0e-3)


def _state(n, nl, rng, librating):
    q = np.r_[0.3, -0.2, rng.normal(size=n) * 80, rng.normal(size=nl) * 2,
              rng.normal(size=n) * 80]
    dq = np.r_[2e-4, -1e-4, rng.normal(size=n) * 0.5, rng.normal(size=nl) * 0.05,
               rng.normal(size=n) * 0.5]
    if not librating:
        q[:2] = dq[:2] = 0.0
    return q, dq


def _residuals(model, system, q, dq, length, rate, ldd, lateral_tension=None):
    """(tip residual m a_y(l) + EA eps(l), the V0 rows, the lateral and libration rows),
    each with its scale, for the model's accelerations at l'' = ldd; the lateral rows
    with `lateral_tension` at the nodes if given (EA eps otherwise)."""
    b, n, nl = model.basis, model.basis.n, model.basis.nl
    z0, z1, *_ = model._modal_solve(q, dq, length, rate)
    z = z0 + ldd * z1
    a = acceleration_field(b, model.env, q, dq, length, rate, z, ldd)
    rho, mass, ea = system.tether_density, system.subsatellite_mass, system.axial_stiffness
    A, B, C = q[2:2 + n], q[2 + n:2 + n + nl], q[2 + n + nl:]
    # eps(l) from Eq. (4), the slopes at xi = 1 by central differences of the shapes
    h = 1e-5
    (php, psp), (phm, psm) = evaluate_shapes(b, [1.0 + h]), evaluate_shapes(b, [1.0 - h])
    d_phi, d_psi = (php - phm)[0] / (2 * h), (psp - psm)[0] / (2 * h)
    _, s_y, _, _ = model.env.static(np.array([length]), length)
    eps_l = s_y[0] - 1.0 + (d_psi @ B) / length + 0.5 * ((d_phi @ A)**2 + (d_phi @ C)**2) / length**2
    tip = mass * a[-1, 1] + ea * eps_l
    tip_scale = mass * np.max(np.abs(a[-1])) + ea * abs(eps_l)
    # the field equation projected on test functions: rho l sum w a . dp + sum w T . dp'
    fl = fields(b, model.env, q, dq, length, rate)
    eps, _ = strain(b, fl, length, True)
    ten = ea * eps
    Q, rl = b.xi.size, rho * length
    an = a[:Q]
    v0 = [b.psi[:, j] - b.psi_end[j] / b.psi_end[0] * b.psi[:, 0] for j in range(1, nl)]
    dv0 = [b.dpsi[:, j] - b.psi_end[j] / b.psi_end[0] * b.dpsi[:, 0] for j in range(1, nl)]
    rows, scales = [], []
    for p, dp in zip(v0, dv0):
        rows.append(rl * b.w @ (an[:, 1] * p) + b.w @ (ten * dp))
        scales.append(rl * b.w @ np.abs(an[:, 1] * p) + b.w @ np.abs(ten * dp))
    lat = ten if lateral_tension is None else lateral_tension
    for i in range(n):
        for k, slope in ((0, fl["u_xi"]), (2, fl["w_xi"])):
            rows.append(rl * b.w @ (an[:, k] * b.phi[:, i])
                        + b.w @ (lat * slope * b.dphi[:, i]) / length)
            scales.append(rl * b.w @ np.abs(an[:, k] * b.phi[:, i])
                          + b.w @ np.abs(lat * slope * b.dphi[:, i]) / length)
    if model.env.librating:  # the moment about X of Eq. (7): tether and subsatellite
        th, ph = q[0], q[1]
        P = fl["P"]
        xhat = np.array([np.cos(ph), -np.sin(ph), 0.0])
        lever = np.cross(xhat, P)
        wt = np.append(rl * b.w, mass)
        rows.append(wt @ np.einsum("ij,ij->i", lever, a))
        scales.append(wt @ np.abs(np.einsum("ij,ij->i", lever, a)))
    return tip, tip_scale, np.array(rows), np.array(scales)


@pytest.mark.parametrize("system", [ORBITING, SIMPLIFIED], ids=["orbiting", "simplified"])
@pytest.mark.parametrize("nl", [1, 3])
def test_strong_tip_satisfies_the_subsatellite_equation_and_the_other_rows(system, nl):
    n = 3
    librating = system.kind == "orbiting"
    q, dq = _state(n, nl, np.random.default_rng(3), librating)
    length, rate, ldd = 12e3, -3.0, 0.01
    model = GalerkinModel(system, n, nl, length=length, departures=("strong_tip",))
    exact = GalerkinModel(system, n, nl, length=length)
    tip, tip_scale, rows, scales = _residuals(model, system, q, dq, length, rate, ldd)
    # finite differences of the slopes: h^2 / 6 times the shapes' third derivative
    # (pi^3 n^3 h^2 ~ 1e-8 relative for the sines), quadrature exact for the rest
    assert abs(tip) < 1e-7 * tip_scale
    np.testing.assert_array_less(np.abs(rows), 1e-9 * scales + 1e-12)
    # the exact model keeps every row but the tip equation, which it holds only weakly
    etip, etip_scale, erows, escales = _residuals(exact, system, q, dq, length, rate, ldd)
    np.testing.assert_array_less(np.abs(erows), 1e-9 * escales + 1e-12)
    assert abs(etip) > 1e-4 * etip_scale


@pytest.mark.parametrize("system", [ORBITING, SIMPLIFIED], ids=["orbiting", "simplified"])
def test_strong_tip_with_linear_lateral_keeps_both_changes(system):
    """The combination: the tip row in strong form and the lateral rows with EA v_y."""
    n, nl = 3, 3
    q, dq = _state(n, nl, np.random.default_rng(4), system.kind == "orbiting")
    length, rate, ldd = 9e3, -4.0, -0.02
    model = GalerkinModel(system, n, nl, length=length,
                          departures=("strong_tip", "linear_lateral"))
    fl = fields(model.basis, model.env, q, dq, length, rate)
    lin = system.axial_stiffness * (fl["eta_xi"] / length - 1.0)
    tip, tip_scale, rows, scales = _residuals(model, system, q, dq, length, rate, ldd, lin)
    assert abs(tip) < 1e-7 * tip_scale
    np.testing.assert_array_less(np.abs(rows), 1e-9 * scales + 1e-12)
    # and the lateral rows are not those of Eq. (4)'s tension
    _, _, rows4, scales4 = _residuals(model, system, q, dq, length, rate, ldd)
    assert np.max(np.abs(rows4) / (scales4 + 1e-300)) > 1e-6


@pytest.mark.parametrize("nl", [1, 2, 3, 5])
def test_strong_tip_reel_mass_is_the_tether_mass_left_behind_by_a_rigid_pull(nl):
    """With the tip's equation in strong form the subsatellite follows a rigid pull
    exactly, p(1) = 1, and the v space's V0 rows make the modal part p the constrained
    least-squares fit of the pull (min int (1 - p)^2, p(0) = 0, p(1) = 1), so Eq. (8a)'s
    l'' coefficient is rho l int (1 - p), not the exact model's rho l int (1 - p)^2."""
    model = GalerkinModel(SIMPLIFIED, 3, nl, length=20e3, departures=("strong_tip",))
    q, dq, length, _ = model.split(model.initial_state())
    _, _, _, hz1, k, _ = model._modal_solve(q, dq, length, 0.0)
    # the constrained least squares over xi^1..xi^nl (KKT system, the Hilbert matrix)
    j = np.arange(1, nl + 1)
    gram = 1.0 / (j[:, None] + j[None, :] + 1.0)
    kkt = np.block([[gram, np.ones((nl, 1))], [np.ones((1, nl)), np.zeros((1, 1))]])
    coef = np.linalg.solve(kkt, np.r_[1.0 / (j + 1.0), 1.0])[:nl]
    left_behind = 1.0 - coef @ (1.0 / (j + 1.0))
    rl = SIMPLIFIED.tether_density * length
    # the pull moves the static part by c1 = S_y + S_l, uniform in the simplified system
    _, _, c1, _ = model.env.static(length * np.array([0.0, 0.5, 1.0]), length)
    assert np.ptp(c1) == 0.0
    assert hz1 + k == pytest.approx(rl * left_behind * c1[0], rel=1e-10)


def test_scenario_refuses_strong_tip_on_an_eccentric_orbit_naming_the_key():
    from tethersim.scenario import ScenarioError, load_scenario
    sc = load_scenario("scenarios/fig7_retrieval.toml", overrides={
        "model.kind": "galerkin", "model.galerkin_departures": ["strong_tip"]})
    assert sc.model.galerkin_departures == ("strong_tip",)
    with pytest.raises(ScenarioError, match=r"^model\.galerkin_departures: strong_tip"):
        load_scenario("scenarios/fig7_retrieval.toml", overrides={
            "model.kind": "galerkin", "model.galerkin_departures": ["strong_tip"],
            "system.eccentricity": 0.01})
