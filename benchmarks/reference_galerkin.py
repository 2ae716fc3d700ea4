"""The Fig. 8 simplified retrieval in the nonlinear Galerkin (3, 3) model, written the
plain way from its equations: numpy, Gauss quadrature, scipy solve_ivp DOP853.

An independent formulation of what tethersim's GalerkinModel solves (the paper's
Eqs. 3-9, docs/galerkin_model.md), derived here and sharing no code with it. The
simplified system: inertial frame, the shuttle O fixed, uniform gravity g along +Y,
the body frame the inertial one (theta = phi = 0; the subsatellite on the vertical).

Fields. The element at undeformed arc length y from O (xi = y / l) sits at
p = (u, S(y, l) + v, w) with

    u = sum A_i sin(i pi xi),   w = sum C_i sin(i pi xi),   v = sum B_i xi^i,
    S = y + c ((m + rho l) y - rho y^2 / 2),   c = g / EA     (the hanging tether's
                                                             static stretch).

Reeling. A material point keeps its distance l - y from the subsatellite, so
Dy/Dt = l' and D xi/Dt = lam (1 - xi), lam = l' / l. For f = sum q_i f_i(xi), with
chi_i = (1 - xi) f_i' and kap_i = (1 - xi)^2 f_i'':

    Df   = sum q_i' f_i + lam sum q_i chi_i
    D2f  = sum q_i'' f_i + 2 lam sum q_i' chi_i + (l''/l - 2 lam^2) sum q_i chi_i
           + lam^2 sum q_i kap_i
    D2S  = l'' sigma + l'^2 c rho,   sigma = S_y + S_l = 1 + c (m + rho l)

(D chi_i = lam (kap_i - chi_i), D lam = l''/l - lam^2; S_yy + 2 S_yl + S_ll = c rho).
The acceleration less gravity is a = D2p - g Y; at the subsatellite (xi = 1: sin(i pi)
= 0, chi = kap = 0 there) a(l) = (0, sum B_i'' + sigma l'' + c rho l'^2 - g, 0).

Strain and tension (Eqs. 4, 5): eps = v_y + (u_y^2 + w_y^2) / 2 with
v_y = S_y - 1 + sum B_i psi_i' / l, T = EA eps (u_y, 1, w_y).

Weak form (virtual work), one row per coordinate q_j, test function dp/dq_j:

    int_0^l rho a . dp/dq_j dy + m a(l) . dp/dq_j(l) + int_0^l T . d(dp/dq_j)/dy dy = 0

(dp/dA_j = phi_j X, dp/dB_j = psi_j Y, dp/dC_j = phi_j Z). The reel: the global force
balance along Y (Eq. 8a), T_y(0) = -(int_0^l rho a_y dy + m a_y(l)), with the reel's
pull along the tether at O: T_y(0) = T_cmd / sqrt(1 + u_y(0)^2 + w_y(0)^2). Every
row is linear in (A'', B'', C'', l''): a 10 x 10 system per evaluation.

The law (lyapunov, the simplified system's static term, theta' = 0):

    T_cmd = g (m + rho l) + m W^2 L [min(t / 600 s, 1) k1 (l - l_f) / L + k2 l' / (W L)].

State [A, B, C, A', B', C', l, l']. Initial: A_1, C_1 the scenario's amplitudes
(x, z), B = 0 (the static shape), at rest. Integrals: Gauss-Legendre in xi, QUAD nodes
(the integrands are trigonometric of frequency up to 12 pi times quadratics).

Run:  python benchmarks/reference_galerkin.py [duration s]
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

SCENARIO = Path(__file__).parent.parent / "scenarios" / "fig8_simplified_retrieval.toml"
QUAD = 48  # Gauss nodes on [0, 1]


@dataclass(frozen=True)
class Params:
    ea: float  # EA (N)
    rho: float  # kg/m
    m: float  # subsatellite mass (kg)
    g: float  # uniform gravity (m/s^2)
    omega: float  # orbit rate W: the unit of time of the gains (rad/s)
    big_l: float  # L (m)
    final_length: float  # l_f (m)
    gains: tuple  # (k1, k2, k3)
    ramp_time: float  # s
    arrival: float | None  # l at which the run stops (m)


class Tables:
    """Shape functions and their chi, kap forms at the Gauss nodes: (modes, nodes)."""

    def __init__(self, n_lat=3, n_lon=3, nodes=QUAD):
        x, wq = np.polynomial.legendre.leggauss(nodes)
        xi = 0.5 * (x + 1.0)
        self.w = 0.5 * wq
        one = 1.0 - xi
        k = np.pi * np.arange(1, n_lat + 1)[:, None]
        self.phi = np.sin(k * xi)
        self.dphi = k * np.cos(k * xi)
        self.chi = one * self.dphi
        self.kap = -one ** 2 * k ** 2 * self.phi
        j = np.arange(1, n_lon + 1)[:, None]
        self.psi = xi ** j
        self.dpsi = j * xi ** (j - 1)
        self.chi_v = one * self.dpsi
        self.kap_v = one ** 2 * j * (j - 1) * xi ** np.maximum(j - 2, 0)
        self.dphi0 = np.pi * np.arange(1, n_lat + 1)  # phi_i'(0)
        self.mid = np.sin(0.5 * np.pi * np.arange(1, n_lat + 1))  # phi_i(1/2)
        self.xi = xi
        self.n, self.nl = n_lat, n_lon
        # the constant mass integrals int phi_i phi_j, int psi_i psi_j, int psi_i
        self.mpp = (self.phi * self.w) @ self.phi.T
        self.mvv = (self.psi * self.w) @ self.psi.T
        self.mv1 = self.psi @ self.w


def tension_command(t, length, rate, p):
    k1, k2 = p.gains[0], p.gains[1]
    ramp = min(t / p.ramp_time, 1.0) if p.ramp_time > 0 else 1.0
    return (p.g * (p.m + p.rho * length) + p.m * p.omega ** 2 * p.big_l
            * (ramp * k1 * (length - p.final_length) / p.big_l + k2 * rate / (p.omega * p.big_l)))


def rhs(t, z, tb, p):
    n, nl = tb.n, tb.nl
    nq = 2 * n + nl
    a, b, c = z[:n], z[n:n + nl], z[n + nl:nq]
    da, db, dc = z[nq:nq + n], z[nq + n:nq + n + nl], z[nq + n + nl:2 * nq]
    length, rate = z[2 * nq], z[2 * nq + 1]
    lam = rate / length
    cg = p.g / p.ea
    sigma = 1.0 + cg * (p.m + p.rho * length)
    rl = p.rho * length
    w = tb.w
    # accelerations at the nodes: a = (known part) + (l'' part) l'' + modal accelerations
    xa, xc, xb = a @ tb.chi, c @ tb.chi, b @ tb.chi_v
    acc_x = 2 * lam * (da @ tb.chi) - 2 * lam ** 2 * xa + lam ** 2 * (a @ tb.kap)
    acc_z = 2 * lam * (dc @ tb.chi) - 2 * lam ** 2 * xc + lam ** 2 * (c @ tb.kap)
    acc_y = (2 * lam * (db @ tb.chi_v) - 2 * lam ** 2 * xb + lam ** 2 * (b @ tb.kap_v)
             + cg * p.rho * rate ** 2 - p.g)
    lx, lz, ly = xa / length, xc / length, xb / length + sigma  # d a / d l''
    acc_y_end = cg * p.rho * rate ** 2 - p.g  # at xi = 1, less sum B'' + sigma l''
    # strain and tension
    uy, wy = (a @ tb.dphi) / length, (c @ tb.dphi) / length
    y = tb.xi * length
    vy = cg * (p.m + p.rho * (length - y)) + (b @ tb.dpsi) / length
    eps = vy + 0.5 * (uy ** 2 + wy ** 2)
    tens = p.ea * eps
    # rows: [A_j, B_j, C_j, reel], unknowns [A'', B'', C'', l'']
    mat = np.zeros((nq + 1, nq + 1))
    f = np.empty(nq + 1)
    sa, sb, sc_ = slice(0, n), slice(n, n + nl), slice(n + nl, nq)
    mat[sa, sa] = rl * tb.mpp
    mat[sc_, sc_] = rl * tb.mpp
    mat[sb, sb] = rl * tb.mvv + p.m  # psi_i(1) = 1
    mat[sa, nq] = rl * (tb.phi @ (w * lx))
    mat[sc_, nq] = rl * (tb.phi @ (w * lz))
    mat[sb, nq] = rl * (tb.psi @ (w * ly)) + p.m * sigma
    f[sa] = -(rl * (tb.phi @ (w * acc_x)) + tb.dphi @ (w * tens * uy))
    f[sc_] = -(rl * (tb.phi @ (w * acc_z)) + tb.dphi @ (w * tens * wy))
    f[sb] = -(rl * (tb.psi @ (w * acc_y)) + p.m * acc_y_end + tb.dpsi @ (w * tens))
    # reel: -(int rho a_y + m a_y(l)) = T_cmd / |(u_y, 1, w_y)| at O
    mat[nq, sb] = rl * tb.mv1 + p.m
    mat[nq, nq] = rl * (w @ ly) + p.m * sigma
    slope2 = (a @ tb.dphi0 / length) ** 2 + (c @ tb.dphi0 / length) ** 2
    f[nq] = (-tension_command(t, length, rate, p) / math.sqrt(1.0 + slope2)
             - rl * (w @ acc_y) - p.m * acc_y_end)
    x = np.linalg.solve(mat, f)
    return np.concatenate([z[nq:2 * nq], x[:nq], [rate, x[nq]]])


def arrival(t, z, tb, p):
    return z[-2] - p.arrival


arrival.terminal, arrival.direction = True, 0.0


def observables(z, tb):
    nq = 2 * tb.n + tb.nl
    return {"length": z[2 * nq], "w_mid": z[tb.n + tb.nl:nq] @ tb.mid}


def fig8_setup(overrides=None):
    """(z0, Tables, Params, scenario) of Fig. 8 (nonlinear Galerkin (3, 3))."""
    from tethersim import load_scenario
    from tethersim.control.base import ARRIVAL_TOLERANCE

    # the plain equations are written in the paper's coordinates, the monomials' B_i
    ov = {"model.kind": "galerkin", "model.nonlinear": True,
          "model.longitudinal_basis": "monomial"} | (overrides or {})
    sc = load_scenario(SCENARIO, ov)
    s, ctl, ini = sc.physical_system(), sc.control, sc.initial
    amp = [float(v) for v in ini.amplitude]
    if amp[1] != 0.0:
        raise ValueError("a longitudinal amplitude is not modelled here")
    tb = Tables(sc.model.lateral_modes, sc.model.longitudinal_modes)
    z0 = np.zeros(2 * (2 * tb.n + tb.nl) + 2)
    z0[0], z0[tb.n + tb.nl] = amp[0], amp[2]
    z0[-2:] = ini.length, ini.length_rate
    p = Params(s.axial_stiffness, s.tether_density, s.subsatellite_mass, float(s.gravity),
               s.omega, sc.max_length, ctl.final_length, tuple(ctl.gains), ctl.ramp_time,
               ctl.final_length * (1.0 + ARRIVAL_TOLERANCE) if sc.run.stop_at_final_length
               else None)
    return z0, tb, p, sc


def retrieve(t_end, t_out, rtol=1e-8, atol=1e-11, overrides=None):
    """The retrieval to t_end (or the arrival): {t, length, w_mid, nfev}."""
    z0, tb, p, _ = fig8_setup(overrides)
    sol = solve_ivp(rhs, (0.0, t_end), z0, method="DOP853", t_eval=t_out, rtol=rtol,
                    atol=atol, args=(tb, p), events=arrival if p.arrival else None)
    if sol.status < 0:
        raise RuntimeError(sol.message)
    obs = [observables(zz, tb) for zz in sol.y.T]
    return {"t": sol.t} | {k: np.array([o[k] for o in obs]) for k in obs[0]} | {
        "nfev": sol.nfev}


if __name__ == "__main__":
    t_end = float(sys.argv[1]) if len(sys.argv) > 1 else 2000.0
    c0 = time.process_time()
    res = retrieve(t_end, np.arange(0.0, t_end, 10.0))
    print(f"Fig. 8 Galerkin (3, 3): {time.process_time() - c0:.2f} s CPU, {res['nfev']} rhs; "
          f"l = {res['length'][-1]:.3f} m, w(l/2) = {res['w_mid'][-1]:.3f} m at "
          f"t = {res['t'][-1]:.0f} s")
