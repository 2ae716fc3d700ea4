"""The simplified-system retrieval (Fig. 8) against the rigid tether, an independent model.

An inextensible tether hanging straight under uniform gravity g, all of it moving at
l' along itself, obeys (m + rho l) l'' = (m + rho l) g - T_O: the momentum the reeled
material carries into the reel at O is exactly the momentum flux rho l'^2 that
leaves the hanging part, so they cancel. With the tension law's T_O =
g (m + rho l) + m Omega^2 L [ramp k1 (l - l_f)/L + k2 l'/(Omega L)] this is a scalar
ODE, solved here by scipy. Without lateral motion the bead and Galerkin models must
follow it up to the elastic stretch that it neglects: the subsatellite rides on a
tether stretched by T l / EA, and the law acts on the unstretched l, so the two
differ by up to the largest stretch of the run so far (17 m at the start, 20 km and
54 N).

With lateral motion the tether leaves the reel at a slope psi_O, and the reel's pull
along it has only cos(psi_O) of the commanded tension along the vertical: the law's
weak gain on length (k1 m Omega^2 = 6.8e-4 N/m) turns the 0.25 % into ~100 m of lag
(docs/galerkin_model.md). The bead chain and the nonlinear Galerkin model both carry
it and must agree with each other (to the same stretch bound: their axial models
differ); the linear Galerkin model, which keeps the paper's T(0) along the axis,
follows the rigid tether.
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


def run(overrides, variant="Bead"):
    """(scenario, l at TIMES, the largest stretch up to each) of a Fig. 8 variant."""
    sc = load_scenario(FIG8, {"run.duration": f"{max(TIMES)} s"} | overrides, variant=variant)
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


def galerkin_run(overrides):
    return run(overrides, variant="Nonlinear Galerkin")


def test_galerkin_retrieval_without_lateral_motion_follows_the_rigid_tether():
    sc, got, stretch = galerkin_run({"initial.amplitude": ["0 km", "0 km", "0 km"]})
    want = rigid_lengths(sc, TIMES)
    assert np.all(np.abs(got - want) <= stretch), (got - want, stretch)


def test_with_lateral_motion_bead_and_nonlinear_galerkin_lag_alike():
    _, bead, stretch = run({"model.beads": 80})
    sc, galerkin, _ = galerkin_run({})
    rigid = rigid_lengths(sc, TIMES)
    assert np.all(np.abs(bead - galerkin) <= stretch), (bead - galerkin, stretch)
    # and the lag behind the rigid tether is real: well beyond that bound by 6000 s
    assert galerkin[-1] - rigid[-1] > 3 * stretch[-1]


def test_linear_galerkin_keeps_the_axial_pull_and_follows_the_rigid_tether():
    sc, got, stretch = galerkin_run({"model.nonlinear": False})
    want = rigid_lengths(sc, TIMES)
    assert np.all(np.abs(got - want) <= stretch), (got - want, stretch)
