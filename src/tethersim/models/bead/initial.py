"""Initial states of the bead chain.

paper_state: the paper's "Amp = (Ampx, Ampy, Ampz)" — first modal amplitudes of
u, v and w — on top of the static stretch v_s of Eq. (10), rotated to the initial
libration angles, with the rigid-body velocity of the libration rates.
equilibrium_state: the exact static equilibrium of the discrete chain along the
local vertical (or, for the simplified system, along gravity).
"""
from __future__ import annotations

import numpy as np

from ...frame import body_axes, body_axes_partials
from ...system import System, static_stretch
from .chain import BeadChain
from .kinematics import cartesian_to_links, positions_to_links


def _to_state(positions, velocities, anchor):
    r, dr = positions_to_links(positions, velocities)
    alpha, beta, length, da, db, dl = cartesian_to_links(r, dr)
    return np.concatenate([alpha, beta, length, da, db, dl, [anchor]])


def _rotate(body_pos, theta, phi, theta_rate, phi_rate):
    """Body-frame (u, y+v, w) positions to LVLH, with the libration-rate velocity."""
    axes = body_axes(theta, phi)
    pos = sum(body_pos[:, k:k + 1] * axes[k] for k in range(3))
    d_theta, d_phi = body_axes_partials(theta, phi)
    vel = sum(body_pos[:, k:k + 1] * (theta_rate * d_theta[k] + phi_rate * d_phi[k])
              for k in range(3))
    return pos, vel


def paper_state(system: System, chain: BeadChain, amplitude=(0.0, 0.0, 0.0), theta=0.0,
                phi=0.0, theta_rate=0.0, phi_rate=0.0, length_rate=0.0) -> np.ndarray:
    """Beads at u = Ax sin(pi y/l), w = Az sin(pi y/l), v = v_s(y) + Ay y/l (metres).

    With a reel rate l' already running, all the deployed tether slides along the
    line O -> subsatellite at l' (every material point, the subsatellite included).
    """
    length = chain.length
    y = chain.material_coordinates()
    ax, ay, az = amplitude
    shape = np.sin(np.pi * y / length)
    if system.kind == "orbiting":
        v = static_stretch(system, y, length)
    else:
        v = _uniform_gravity_stretch(system, chain, y)
    body = np.stack([ax * shape, y + v + ay * y / length, az * shape], axis=1)
    pos, vel = _rotate(body, theta, phi, theta_rate, phi_rate)
    vel = vel + length_rate * body_axes(theta, phi)[1]
    return _to_state(pos, vel, chain.anchor)


def _uniform_gravity_stretch(system: System, chain: BeadChain, y):
    """Static stretch of a hanging tether under uniform gravity g (continuous)."""
    g, rho, ea = system.gravity, system.tether_density, system.axial_stiffness
    length = chain.length
    # T(s) = g (m + rho (l - s)); v(y) = int_0^y T/EA ds
    return g * (system.subsatellite_mass * y + rho * (length * y - 0.5 * y * y)) / ea


def equilibrium_lengths(system: System, chain: BeadChain, tol=1e-15, max_iter=200):
    """Stretched link lengths of the chain in exact static equilibrium on the vertical.

    Bead j: T_j = T_{j-1} + m_j g_j with g_j = 3 Omega^2 Y_j (orbiting) or g; the
    strains are ~1e-3, so the fixed-point iteration contracts by ~1e-3 a step.
    """
    rest = chain.rest_lengths()
    mass = chain.masses()
    ea = system.axial_stiffness
    lengths = rest.copy()
    for _ in range(max_iter):
        if system.kind == "orbiting":
            load = 3.0 * system.omega ** 2 * mass * np.cumsum(lengths[::-1])[::-1]
        else:
            load = system.gravity * mass
        tension = np.cumsum(load)  # T_j = sum_{i<=j} load_i
        new = rest * (1.0 + tension / ea)
        if np.max(np.abs(new - lengths)) <= tol * lengths.sum():
            return new
        lengths = new
    raise RuntimeError("static equilibrium of the bead chain did not converge")


def equilibrium_state(system: System, chain: BeadChain) -> np.ndarray:
    n = chain.n_beads
    zeros = np.zeros(n)
    lengths = equilibrium_lengths(system, chain)
    return np.concatenate([zeros, zeros, lengths, zeros, zeros, zeros, [chain.anchor]])
