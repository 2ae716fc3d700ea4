"""The Fig. 8 simplified retrieval written the plain way: Cartesian beads, numpy, scipy
solve_ivp DOP853, restarted at each bead removal.

The simplified system (the paper's Fig. 4): the shuttle O inertially fixed, uniform
gravity g along +Y (chosen so that the static tension at O equals the orbiting
system's at 20 km), planar motion, the subsatellite held on the vertical. The chain
is reference_retrieval.py's, with reference_bead.hanging_chain_rhs for the forces:

    m_j R_j'' = T_{j-1} - T_j + m_j (0, g, 0),   R_0'' . X = R_0'' . Z = 0,

the same bead masses, anchor segment b in the last link, lagged reel rate s and
events (b = 0: bead n-1 leaves, every other bead and s kept; l = l_f (1 + 1e-3):
the run stops). The lyapunov law keeps its form with the hanging tether's static
term (control/feedback.py):

    T(l) = m W^2 L [g (1 + eps lambda) / (W^2 L) + min(t / 600 s, 1) k1 (lambda - lambda_f)
                    + k2 s / (W L) - k3 lambda theta' / W],   lambda = l / L,

W the orbit rate of the paper's system (the unit of time of the gains); the
subsatellite stays on the vertical, so theta' = 0 and the k3 term drops out.
Only the initial state and the parameters come from tethersim's scenario set-up.

Run:  python benchmarks/reference_simplified.py [beads] [duration s]
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import reference_retrieval as rr  # noqa: E402

SCENARIO = Path(__file__).parent.parent / "scenarios" / "fig8_simplified_retrieval.toml"


def fig8_setup(beads=40, overrides=None):
    """(z0, springs, Params, scenario, model) of Fig. 8 (bead variant) from tethersim's
    set-up."""
    from tethersim import load_scenario
    from tethersim.control import build_control
    from tethersim.control.base import ARRIVAL_TOLERANCE
    from tethersim.models import build_model

    ov = {"model.kind": "bead", "model.beads": beads} | (overrides or {})
    sc = load_scenario(SCENARIO, ov)
    model = build_model(sc, build_control(sc))
    s, c = sc.physical_system(), sc.control
    pos, vel = model.bead_states(model.initial_state())
    z0 = np.concatenate([pos.ravel(), vel.ravel(), [sc.initial.length_rate]])
    p = rr.Params(s.axial_stiffness, s.omega, s.tether_density, s.subsatellite_mass,
                  sc.max_length, c.final_length, tuple(c.gains), c.ramp_time, c.rate_filter,
                  c.final_length * (1.0 + ARRIVAL_TOLERANCE) if sc.run.stop_at_final_length
                  else None, float(s.gravity))
    return z0, np.array(model.chain.segment, float), p, sc, model


def retrieve(beads, t_end, t_out, rtol=1e-8, atol=1e-11):
    """reference_retrieval.retrieve of the Fig. 8 chain to t_end (or the arrival)."""
    z0, seg, p, _, _ = fig8_setup(beads, {"run.duration": f"{t_end} s"})
    return rr.retrieve(z0, seg, p, t_end, t_out, rtol, atol)


if __name__ == "__main__":
    beads = int(sys.argv[1]) if len(sys.argv) > 1 else 40
    t_end = float(sys.argv[2]) if len(sys.argv) > 2 else 2000.0
    c0 = time.process_time()
    res = retrieve(beads, t_end, np.arange(0.0, t_end, 10.0))
    removals = sum(e[1] == "removal" for e in res["events"])
    print(f"Fig. 8, {beads} beads: {time.process_time() - c0:.1f} s CPU, {res['steps']} steps, "
          f"{res['nfev']} rhs; {removals} removals, stopped at t = {res['t_end']:.3f} s, "
          f"l = {res['obs']['length'][-1]:.3f} m, w(l/2) = {res['obs']['w_mid'][-1]:.3f} m")
