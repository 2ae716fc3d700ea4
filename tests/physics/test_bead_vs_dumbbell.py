"""Slow retrievals of a short tether: the bead model against the massive dumbbell,
and the two retrieval methods (anchor, variable mass) against each other."""
import numpy as np
from scipy.integrate import solve_ivp

from tethersim import simulate
from tethersim.control import build_control
from tethersim.control.dumbbell import dumbbell_rhs, law_on_dumbbell
from tethersim.scenario import scenario_from_dict

L0 = 2e3  # a short tether: 2 km -> 1 km under the Lyapunov law


def retrieval(beads, method="anchor", orbits=1.0):
    data = {"model": {"kind": "bead", "beads": beads, "retrieval_method": method},
            "initial": {"length": f"{L0} m"},
            "control": {"law": "lyapunov", "final_length": f"{L0 / 2} m"},
            "run": {"duration": f"{orbits} orbit", "output_interval": "20 s", "rtol": 1e-9}}
    sc = scenario_from_dict(data)
    return sc, simulate(sc)


def dumbbell(sc, times):
    om = sc.physical_system().omega
    eps = sc.system.tether_density * L0 / sc.system.subsatellite_mass
    f = law_on_dumbbell(build_control(sc), om, L0)
    sol = solve_ivp(lambda s, x: dumbbell_rhs(s, x, eps, f), (0, times[-1] * om),
                    [1.0, 0.0, 0.0, 0.0], rtol=1e-11, atol=1e-13, dense_output=True)
    return sol.sol(times * om)


def test_bead_retrieval_follows_the_massive_dumbbell():
    beads = 8
    sc, ds = retrieval(beads)
    assert ds.attrs["status"] == "completed"
    x = dumbbell(sc, ds.time.values)
    # What separates them is the lumping of the tether's mass: bead N carries the
    # whole shuttle-side link (rest up to 2 l_s) at its outer end, so the gravity-gradient
    # load exceeds the continuous one by up to 3 Omega^2 rho (2 l_s)^2 / 2; the law's
    # length feedback k1 answers it with a length offset
    #     dl = 3 rho (2 l_s)^2 / (2 m k1)          (k1 = 1)
    # Elastic stretch (T l / EA ~ 0.1 m) and the 2 s reel-rate lag are far smaller.
    l_s = L0 / beads
    dl = 3 * 8.35e-3 * (2 * l_s) ** 2 / (2 * 500 * 1.0)
    assert np.abs(ds.length.values - L0 * x[0]).max() <= 2 * dl
    # theta is driven by lambda' through the Coriolis term: the same relative error,
    # dl / (l_0 - l_f), on the libration it pumps (plus a floor for the bobbing).
    theta_max = np.abs(x[2]).max()
    assert theta_max > np.radians(3)  # the retrieval does pump the libration
    assert np.abs(ds.theta.values - x[2]).max() <= 2 * dl / (L0 / 2) * theta_max + np.radians(0.05)


def test_retrieval_methods_agree_on_libration_and_length():
    sc, anchor = retrieval(8, "anchor")
    _, variable = retrieval(8, "variable_mass")
    for ds in (anchor, variable):
        assert ds.attrs["status"] == "completed"
    assert int(variable.n_beads.min()) == 8  # variable mass: N fixed
    assert int(anchor.n_beads[-1]) < int(anchor.n_beads[0])  # anchor: beads removed
    # Both discretise the same tether; they differ in where the mass is lumped
    # (anchor: bead N carries link N + b; variable mass: uniform l/N), i.e. by the
    # same load offset as above, bounded by twice the anchor method's.
    l_s = L0 / 8
    dl = 3 * 8.35e-3 * (2 * l_s) ** 2 / (2 * 500 * 1.0)
    assert np.abs(anchor.length.values - variable.length.values).max() <= 2 * dl
    theta_max = np.abs(anchor.theta.values).max()
    assert np.abs(anchor.theta.values - variable.theta.values).max() <= \
        2 * dl / (L0 / 2) * theta_max + np.radians(0.05)
