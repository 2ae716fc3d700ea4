"""The simplified-system retrieval (Fig. 8) against the rigid tether, an independent model.

An inextensible tether hanging straight under uniform gravity g, all of it moving at
l' along itself, obeys (m + rho l) l'' = (m + rho l) g - T_O: the momentum the reeled
material carries into the reel at O is exactly the momentum flux rho l'^2 that
leaves the hanging part, so they cancel. With the tension law's T_O =
g (m + rho l) + m Omega^2 L [ramp k1 (l - l_f)/L + k2 l'/(Omega L)] this is a scalar
ODE, solved here by scipy. The bead model and the Galerkin model must follow it up
to the elastic stretch that it neglects: the subsatellite rides on a tether stretched
by T l / EA, and the law acts on the unstretched l, so the two differ by up to the
largest stretch of the run so far (17 m at the start, 20 km and 54 N).

Without lateral motion the bead model does, at any N. With the paper's lateral
amplitude (w = 0.1 km) the Galerkin model still does (within 1.5 m at 6000 s, at 1
to 7 modes) but the bead model falls behind, more as N grows: +17, +92, +147, +139 m
at 6000 s for N = 20, 40, 80, 160 (docs/bead_model.md, section 8). That is recorded
by the strict xfail below until it is understood.
"""
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tethersim import load_scenario, simulate

FIG8 = Path(__file__).resolve().parents[2] / "scenarios" / "fig8_simplified_retrieval.toml"
TIMES = (2000.0, 4000.0, 6000.0)


def rigid_lengths(sc, times):
    s = sc.physical_system()
    m, rho, g, w = s.subsatellite_mass, s.tether_density, s.gravity, s.omega
    big_l, lf = sc.initial.length, sc.control.final_length
    k1, k2 = sc.control.gains[:2]
    ramp = sc.control.ramp_time

    def f(t, y):
        length, rate = y
        mass = m + rho * length
        law = g * mass + m * w ** 2 * big_l * (min(t / ramp, 1.0) * k1 * (length - lf) / big_l
                                                + k2 * rate / (w * big_l))
        return [rate, (mass * g - law) / mass]

    sol = solve_ivp(f, (0.0, max(times)), [big_l, 0.0], rtol=1e-10, atol=1e-8,
                    dense_output=True)
    return np.array([sol.sol(t)[0] for t in times])


def run(overrides):
    sc = load_scenario(FIG8, {"run.duration": f"{max(TIMES)} s"} | overrides, variant="Bead")
    ds = simulate(sc)
    t, length, tension = ds["time"].values, ds["length"].values, ds["tension0"].values
    idx = [int(np.argmin(np.abs(t - tt))) for tt in TIMES]
    return sc, length[idx], largest_stretch(sc, t, length, tension, idx)


def largest_stretch(sc, t, length, tension, idx):
    """The largest elastic stretch T l / EA up to each of the times idx."""
    stretch = np.maximum.accumulate(tension * length / sc.physical_system().axial_stiffness)
    return stretch[idx]


@pytest.mark.parametrize("beads", [20, 80])
def test_bead_retrieval_without_lateral_motion_follows_the_rigid_tether(beads):
    sc, got, stretch = run({"model.beads": beads,
                            "initial.amplitude": ["0 km", "0 km", "0 km"]})
    want = rigid_lengths(sc, TIMES)
    assert np.all(np.abs(got - want) <= stretch), (got - want, stretch)


@pytest.mark.xfail(strict=True, reason="open: with lateral motion the bead model's "
                   "retrieval lags the rigid tether and the Galerkin model, more as N grows "
                   "(docs/bead_model.md, section 8)")
def test_bead_retrieval_with_lateral_motion_follows_the_rigid_tether():
    sc, got, stretch = run({"model.beads": 80})
    want = rigid_lengths(sc, TIMES)
    assert np.all(np.abs(got - want) <= stretch), (got - want, stretch)


def test_galerkin_retrieval_with_lateral_motion_follows_the_rigid_tether():
    sc = load_scenario(FIG8, {"run.duration": f"{max(TIMES)} s"}, variant="Nonlinear Galerkin")
    ds = simulate(sc)
    t, length, tension = ds["time"].values, ds["length"].values, ds["tension0"].values
    idx = [int(np.argmin(np.abs(t - tt))) for tt in TIMES]
    stretch = largest_stretch(sc, t, length, tension, idx)
    want = rigid_lengths(sc, TIMES)
    assert np.all(np.abs(length[idx] - want) <= stretch), (length[idx] - want, stretch)
