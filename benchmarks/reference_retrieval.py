"""The Fig. 7 retrieval written the plain way: Cartesian beads, numpy, scipy solve_ivp.

The yardstick for the compiled reel (benchmarks/bench_bead.py, section 6): the
chain of reference_bead.py (its `bead_chain_rhs`) whose shuttle-side link is
reeled in under the lyapunov tension law, by the paper's anchor method, with
the same equations as tethersim's bead model but written independently of its
link coordinates. Only the initial state and the parameters come from
tethersim's scenario set-up.

State z = [R_0 .. R_{n-1} (n x 3), R_0' .. R_{n-1}' (n x 3), s] in the rotating
LVLH frame; bead 0 is the subsatellite, bead n-1 the one next to the shuttle O.
Link j joins bead j+1 (O for the last) to bead j. The springs have rest lengths
l_j (250 m: 80 springs over L = 20 km); the last link also holds the
inextensible anchor segment b, so its rest length is l_{n-1} + b and

    m_0 = m + rho l_0 / 2,   m_j = rho (l_{j-1} + l_j) / 2,
    m_{n-1} = rho (l_{n-2} / 2 + l_{n-1} + b),
    m_j R_j'' = T_{j-1} - T_j + m_j (-W^2 X, 3 W^2 Y + 2 W Z', -2 W Y')_j,
    T_j = EA (|r_j| - rest_j) / rest_j  r_j / |r_j|,   r_j = R_j - R_{j+1},  T_{-1} = 0.

The law (docs/control.md) commands the tension at O, with lambda = l / L:

    T(l) = m W^2 L [3 lambda (1 + eps lambda / 2) + min(t / 600 s, 1) k1 (lambda - lambda_f)
                    + k2 s / (W L) - k3 lambda theta' / W],   eps = rho L / m,
    theta' = (Y_0 Z_0' - Z_0 Y_0') / (Y_0^2 + Z_0^2)   (the subsatellite's in-plane angle),

and the last link carries it: rest_{n-1} = |R_{n-1}| EA / (EA + T), so b is not a
state but follows from

    l = sum_{j < n-1} l_j + |R_{n-1}| EA / (EA + T(l))   (fixed point: four passes
                                                          from l = sum l_j),
    b = |R_{n-1}| EA / (EA + T) - l_{n-1}.

The law sees the lagged reel rate s (the reel's inertia, time constant tau = 2 s):

    s' = (|R_{n-1}|' EA / (EA + T) - s) / tau

(l' = |R_{n-1}|' EA / (EA + T) leaves out the strain-rate term, of relative size
T' / EA, as the model does: docs/control.md).

Events, terminal (solve_ivp is started again after each):
- b = 0, decreasing (n > 1): bead n-1 leaves. Every other bead keeps its position
  and velocity and s is kept; the new last link, O to the former bead n-2, takes
  its rest length from the law again, i.e. it keeps the strain T / EA of the old
  last link (T is continuous but for dT/dl times the jump of l, the chord of the
  two merged links);
- l = l_f (1 + 1e-3): the law has arrived; the run stops (run.stop_at_final_length).

With Params.gravity set, the same chain runs in the simplified system (uniform
gravity, the shuttle fixed, the subsatellite on the vertical:
reference_bead.hanging_chain_rhs) under the law's hanging-tether static term:
reference_simplified.py, Fig. 8.

Run:  python benchmarks/reference_retrieval.py [beads]
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.integrate import DOP853, solve_ivp

sys.path.insert(0, str(Path(__file__).parent))
from reference_bead import bead_chain_rhs, hanging_chain_rhs  # noqa: E402

SCENARIO = Path(__file__).parent.parent / "scenarios" / "fig7_retrieval.toml"


@dataclass(frozen=True)
class Params:
    ea: float  # axial stiffness EA (N)
    omega: float  # orbit rate W (rad/s)
    rho: float  # tether density (kg/m)
    m: float  # subsatellite mass (kg)
    big_l: float  # L, the largest length (m)
    final_length: float  # l_f (m)
    gains: tuple  # (k1, k2, k3)
    ramp_time: float  # s
    tau: float  # lag of the reel rate (s)
    arrival: float | None  # l at which the run stops (m); None: it does not
    gravity: float | None = None  # None: orbiting; g: the simplified system (m/s^2)


def tension(t, length, rate, theta_rate, p):
    """The lyapunov law: commanded tension at O (N). Its static term is the tension
    that holds the tether at rest on the vertical: 3 lambda (1 + eps lambda / 2) in
    orbit, g (m + rho l) / (m W^2 L) for the hanging tether of the simplified system."""
    k1, k2, k3 = p.gains
    lam = length / p.big_l
    eps = p.rho * p.big_l / p.m
    ramp = min(t / p.ramp_time, 1.0) if p.ramp_time > 0 else 1.0
    static = (3.0 * lam * (1.0 + 0.5 * eps * lam) if p.gravity is None
              else p.gravity / (p.omega ** 2 * p.big_l) * (1.0 + eps * lam))
    nd = (static + ramp * k1 * (lam - p.final_length / p.big_l)
          + k2 * rate / (p.omega * p.big_l) - k3 * lam * theta_rate / p.omega)
    return p.m * p.omega ** 2 * p.big_l * nd


def reel(t, z, seg, p):
    """(b, l, raw reel rate l', T) at state z of a chain with springs seg."""
    n = seg.size
    x, y, w = z[3 * n - 3: 3 * n].tolist()
    vx, vy, vw = z[6 * n - 3: 6 * n].tolist()
    dist = math.sqrt(x * x + y * y + w * w)  # |R_{n-1}|: bead n-1 from O
    dist_rate = (x * vx + y * vy + w * vw) / dist
    y0, z0, vy0, vz0 = z[1].item(), z[2].item(), z[3 * n + 1].item(), z[3 * n + 2].item()
    theta_rate = (y0 * vz0 - z0 * vy0) / (y0 * y0 + z0 * z0)
    head = float(seg[:-1].sum())
    length = float(seg.sum())
    for _ in range(4):
        force = tension(t, length, z[-1].item(), theta_rate, p)
        factor = p.ea / (p.ea + force)
        length = head + dist * factor
    return dist * factor - seg[-1], length, dist_rate * factor, force


def layout(seg, b, p):
    """Rest lengths and masses of the links and beads for anchor segment b."""
    rest = seg.copy()
    rest[-1] += b
    mass = 0.5 * p.rho * (seg + np.concatenate(([0.0], seg[:-1])))
    mass[0] += p.m
    mass[-1] += p.rho * (0.5 * seg[-1] + b)
    return rest, mass


def rhs(t, z, seg, p):
    b, _, rate, _ = reel(t, z, seg, p)
    rest, mass = layout(seg, b, p)
    dz = np.empty_like(z)
    if p.gravity is None:
        dz[:-1] = bead_chain_rhs(t, z[:-1], mass, rest, p.ea, p.omega)
    else:
        dz[:-1] = hanging_chain_rhs(t, z[:-1], mass, rest, p.ea, p.gravity)
    dz[-1] = (rate - z[-1]) / p.tau
    return dz


def remove_bead(z, n):
    """The state after bead n-1 leaves: the others' positions, velocities and s kept."""
    pos, vel = z[: 3 * n], z[3 * n: 6 * n]
    return np.concatenate([pos[:-3], vel[:-3], z[-1:]])


def observables(t, z, seg, p):
    """length, theta, phi, u_mid, w_mid, v_end, tension0 (as tethersim's bead model
    defines them)."""
    n = seg.size
    b, length, _, _ = reel(t, z, seg, p)
    rest, _ = layout(seg, b, p)
    pos = z[: 3 * n].reshape(n, 3)
    x, y, w = pos[0]
    theta = math.atan2(w, y)
    phi = math.atan2(-x, math.hypot(y, w))
    x_b = np.array([math.cos(phi), math.cos(theta) * math.sin(phi),
                    math.sin(theta) * math.sin(phi)])
    z_b = np.array([0.0, -math.sin(theta), math.cos(theta)])
    # the material point half way along the undeformed tether: each spring stretches
    # uniformly, so it lies on its link at the same fraction of the rest length
    coord = np.append(np.cumsum(rest[::-1])[::-1], 0.0)  # arc length from O of beads, O
    points = np.vstack([pos, np.zeros((1, 3))])
    half = 0.5 * length
    j = min(max(int(np.argmax(coord <= half)), 1), n)
    f = (half - coord[j]) / (coord[j - 1] - coord[j])
    mid = points[j] + f * (points[j - 1] - points[j])
    last = np.linalg.norm(pos[-1])
    return {"length": length, "theta": theta, "phi": phi, "u_mid": float(mid @ x_b),
            "w_mid": float(mid @ z_b),
            "v_end": float(np.linalg.norm(pos[0]) - length),
            "tension0": p.ea * (last - rest[-1]) / rest[-1]}


def removal(t, z, seg, p):
    """Event: b = 0."""
    return reel(t, z, seg, p)[0]


def arrival(t, z, seg, p):
    """Event: l = l_f (1 + 1e-3)."""
    return reel(t, z, seg, p)[1] - p.arrival


removal.terminal, removal.direction = True, -1.0
arrival.terminal, arrival.direction = True, 0.0


class CountingDOP853(DOP853):
    """scipy's DOP853, counting its accepted steps (solve_ivp does not report them)."""

    accepted = 0

    def _step_impl(self):
        ok, message = super()._step_impl()
        CountingDOP853.accepted += ok
        return ok, message


def retrieve(z0, seg, p, t_end, t_out, rtol=1e-8, atol=1e-11):
    """The retrieval to the arrival (or t_end): solve_ivp DOP853 from event to event,
    outputs at t_out.

    Returns a dict: t, observables at t_out (arrays), events [(time, name, n)],
    n_beads at each output, end time, steps, rhs evaluations.
    """
    t, z, seg = 0.0, np.asarray(z0, float), np.asarray(seg, float).copy()
    ts, rows, counts, events = [], [], [], []
    nfev = 0
    CountingDOP853.accepted = 0
    first = True
    while True:
        evs = [removal] if seg.size > 1 else []
        if p.arrival is not None:
            evs.append(arrival)
        t_eval = t_out[(t_out >= t) if first else (t_out > t)]
        first = False
        sol = solve_ivp(rhs, (t, t_end), z, method=CountingDOP853, t_eval=t_eval,
                        events=evs or None, rtol=rtol, atol=atol, args=(seg, p))
        nfev += sol.nfev
        if sol.status < 0:
            raise RuntimeError(sol.message)
        # (no output time in the segment: solve_ivp gives y as an empty list)
        for tt, zz in zip(sol.t, np.reshape(sol.y, (z.size, -1)).T):
            ts.append(tt)
            rows.append(observables(tt, zz, seg, p))
            counts.append(seg.size)
        if sol.status == 0:  # reached t_end
            t = t_end
            break
        k = next(i for i, te in enumerate(sol.t_events) if te.size)
        ev = evs[k]
        t, z = float(sol.t_events[k][0]), sol.y_events[k][0]
        events.append((t, ev.__name__, seg.size))
        if ev is arrival:
            if not ts or ts[-1] < t:  # the final state, as tethersim records it
                ts.append(t)
                rows.append(observables(t, z, seg, p))
                counts.append(seg.size)
            break
        z = remove_bead(z, seg.size)
        seg = seg[:-1]
    obs = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    return {"t": np.array(ts), "obs": obs, "n_beads": np.array(counts), "events": events,
            "t_end": t, "steps": CountingDOP853.accepted, "nfev": nfev}


def fig7_setup(beads=80, overrides=None):
    """(z0, springs, Params, scenario, model) of Fig. 7 from tethersim's set-up."""
    from tethersim import load_scenario
    from tethersim.control import build_control
    from tethersim.control.base import ARRIVAL_TOLERANCE
    from tethersim.models import build_model

    sc = load_scenario(SCENARIO, {"model.beads": beads} | (overrides or {}))
    model = build_model(sc, build_control(sc))
    s, c = sc.physical_system(), sc.control
    pos, vel = model.bead_states(model.initial_state())
    z0 = np.concatenate([pos.ravel(), vel.ravel(), [sc.initial.length_rate]])
    p = Params(s.axial_stiffness, s.omega, s.tether_density, s.subsatellite_mass,
               sc.max_length, c.final_length, tuple(c.gains), c.ramp_time, c.rate_filter,
               c.final_length * (1.0 + ARRIVAL_TOLERANCE) if sc.run.stop_at_final_length
               else None)
    return z0, np.array(model.chain.segment, float), p, sc, model


def run_fig7(beads=80, overrides=None):
    """The whole Fig. 7 retrieval at the scenario's tolerance and output interval:
    (result of retrieve, CPU s, wall s)."""
    z0, seg, p, sc, _ = fig7_setup(beads, overrides)
    atol = sc.run.atol if sc.run.atol is not None else sc.run.rtol * 1e-3
    t_end = sc.duration
    t_out = np.arange(0.0, t_end, sc.output_interval)
    c0, w0 = time.process_time(), time.perf_counter()
    res = retrieve(z0, seg, p, t_end, t_out, sc.run.rtol, atol)
    return res, time.process_time() - c0, time.perf_counter() - w0


if __name__ == "__main__":
    beads = int(sys.argv[1]) if len(sys.argv) > 1 else 80
    res, cpu, wall = run_fig7(beads)
    removals = sum(e[1] == "removal" for e in res["events"])
    print(f"Fig. 7, {beads} beads: {cpu:.1f} s CPU, {wall:.1f} s wall, {res['steps']} steps, "
          f"{res['nfev']} rhs; {removals} removals, stopped at t = {res['t_end']:.3f} s, "
          f"l = {res['obs']['length'][-1]:.3f} m")
