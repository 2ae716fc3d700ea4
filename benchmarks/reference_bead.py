"""The bead chain written the plain way: Cartesian beads, numpy, scipy solve_ivp.

This is the yardstick for the compiled path (benchmarks/bench_bead.py): the same
physics as tethersim's bead model, written independently of its link
coordinates. Bead j (0 is the subsatellite) sits at R_j in the rotating LVLH
frame; link j joins bead j+1 (the shuttle point O for the last one) to bead j.

    m_j R_j'' = T_{j-1} - T_j + m_j [(-W^2 X, 3 W^2 Y + 2 W Z', -2 W Y')]_j
    T_j = EA (|r_j| - rest_j) / rest_j * r_j / |r_j|,   r_j = R_j - R_{j+1},  T_{-1} = 0

(design.md §1: X'' = -W^2 X, Y'' - 2 W Z' = 3 W^2 Y, Z'' + 2 W Y' = 0 plus the
applied force per unit mass.)

Run:  python benchmarks/reference_bead.py [beads] [orbits]
"""
from __future__ import annotations

import sys
import time

import numpy as np
from scipy.integrate import solve_ivp


def bead_chain_rhs(t, state, mass, rest, ea, omega, slack=False):
    n = mass.size
    pos = state[: 3 * n].reshape(n, 3)
    vel = state[3 * n:].reshape(n, 3)
    outer = np.vstack([pos[1:], np.zeros((1, 3))])  # bead j+1; O after the last bead
    link = pos - outer
    length = np.linalg.norm(link, axis=1)
    stretch = length - rest
    if slack:
        stretch = np.maximum(stretch, 0.0)
    tension = (ea * stretch / rest / length)[:, None] * link  # tension vector of each link
    force = -tension
    force[1:] += tension[:-1]  # link j-1 pulls bead j toward bead j-1
    acc = force / mass[:, None]
    w2 = omega * omega
    acc[:, 0] += -w2 * pos[:, 0]
    acc[:, 1] += 3.0 * w2 * pos[:, 1] + 2.0 * omega * vel[:, 2]
    acc[:, 2] += -2.0 * omega * vel[:, 1]
    return np.concatenate([vel.ravel(), acc.ravel()])


def hanging_chain_rhs(t, state, mass, rest, ea, gravity):
    """The same chain in the simplified system (the paper's Fig. 4): an inertial frame,
    the shuttle O fixed, uniform gravity g along +Y on every bead, and the subsatellite
    (bead 0) held on the vertical: the constraint force cancels its X and Z
    accelerations, so started there at rest sideways it moves along Y only.

        m_j R_j'' = T_{j-1} - T_j + m_j (0, g, 0),   R_0'' . X = R_0'' . Z = 0
    """
    n = mass.size
    pos = state[: 3 * n].reshape(n, 3)
    vel = state[3 * n:].reshape(n, 3)
    outer = np.vstack([pos[1:], np.zeros((1, 3))])
    link = pos - outer
    length = np.linalg.norm(link, axis=1)
    tension = (ea * (length - rest) / rest / length)[:, None] * link
    force = -tension
    force[1:] += tension[:-1]
    acc = force / mass[:, None]
    acc[:, 1] += gravity
    acc[0, 0] = acc[0, 2] = 0.0  # the subsatellite on the vertical
    return np.concatenate([vel.ravel(), acc.ravel()])


def jacobi(state, mass, rest, ea, omega):
    n = mass.size
    pos = state[: 3 * n].reshape(n, 3)
    vel = state[3 * n:].reshape(n, 3)
    outer = np.vstack([pos[1:], np.zeros((1, 3))])
    length = np.linalg.norm(pos - outer, axis=1)
    kinetic = 0.5 * np.sum(mass * np.sum(vel * vel, axis=1))
    potential = 0.5 * omega**2 * np.sum(mass * (pos[:, 0] ** 2 - 3.0 * pos[:, 1] ** 2))
    elastic = 0.5 * np.sum(ea / rest * (length - rest) ** 2)
    return kinetic + potential + elastic


def integrate(pos0, vel0, mass, rest, ea, omega, t_end, t_eval, rtol=1e-8, atol=1e-11):
    """solve_ivp DOP853 of the Cartesian chain; returns (solution, wall seconds)."""
    y0 = np.concatenate([np.ravel(pos0), np.ravel(vel0)])
    started = time.perf_counter()
    sol = solve_ivp(bead_chain_rhs, (0.0, t_end), y0, method="DOP853", t_eval=t_eval,
                    rtol=rtol, atol=atol, args=(mass, rest, ea, omega))
    return sol, time.perf_counter() - started


def fig5_chain(beads=80):
    """Fig. 5's initial chain (20 km, Amp = (100, 1, 100) m), from tethersim's set-up."""
    from tethersim import load_scenario
    from tethersim.control import build_control
    from tethersim.models import build_model

    from pathlib import Path
    sc = load_scenario(Path(__file__).parent.parent / "scenarios" / "fig5_constant_length.toml",
                       {"model.beads": beads})
    model = build_model(sc, build_control(sc))
    pos, vel = model.bead_states(model.initial_state())
    return model, pos, vel


if __name__ == "__main__":
    beads = int(sys.argv[1]) if len(sys.argv) > 1 else 80
    orbits = float(sys.argv[2]) if len(sys.argv) > 2 else 0.05
    model, pos, vel = fig5_chain(beads)
    s = model.system
    t_end = orbits * s.orbit_period
    sol, wall = integrate(pos, vel, model.chain.masses(), model.chain.rest_lengths(),
                          s.axial_stiffness, s.omega, t_end, None)
    args = (model.chain.masses(), model.chain.rest_lengths(), s.axial_stiffness, s.omega)
    print(f"{beads} beads, {orbits} orbit: {wall:.2f} s, {sol.t.size - 1} steps, "
          f"{sol.nfev} rhs, Jacobi drift {jacobi(sol.y[:, -1], *args) - jacobi(sol.y[:, 0], *args):.3e}")
