"""The simplified system (the paper's Fig. 4) in the bead model."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tethersim.control import build_control
from tethersim.models import build_model
from tethersim.models.bead import BeadChain, equilibrium_state
from tethersim.models.bead.model import BeadModel
from tethersim.scenario import scenario_from_dict
from tethersim.system import static_tension


def simplified(beads=10, amplitude=("0 km", "0 km", "0.1 km"), **control):
    data = {"system": {"kind": "simplified"}, "model": {"beads": beads},
            "initial": {"amplitude": list(amplitude)}, "run": {"duration": "0.02 orbit"}}
    if control:
        data["control"] = control
    sc = scenario_from_dict(data)
    return sc, build_model(sc, build_control(sc))


def test_static_tension_matches_the_orbiting_system_at_20_km():
    sc, model = simplified(beads=40)
    orbiting = scenario_from_dict({}).physical_system()
    t_orbit = float(static_tension(orbiting, 0.0, 20e3))
    # continuous hanging tether: T(0) = g (m + rho l)
    sysm = sc.physical_system()
    assert sysm.gravity * (sysm.subsatellite_mass + sysm.tether_density * 20e3) == \
        pytest.approx(t_orbit, rel=1e-14)
    # and the discrete chain in exact equilibrium carries the same total load at O:
    # uniform gravity has no lumping error in the sum of the loads
    chain = BeadChain.uniform(20e3, 40, 500.0, 8.35e-3)
    m = BeadModel(sysm, chain, equilibrium_state(sysm, chain))
    y = m.initial_state()
    assert float(m.tensions(y)[-1]) == pytest.approx(t_orbit, rel=1e-12)
    # rest to round-off: tensions ~ EA * strain carry an error ~ eps * EA, divided by
    # the smallest bead masses, summed over a few terms
    inv = m.chain.inverse_masses()
    bound = 8 * 2 * np.finfo(float).eps * 61645.0 * np.max(inv[:-1] + inv[1:])
    assert np.abs(m.rhs(0.0, y)).max() < bound


def test_subsatellite_stays_on_the_vertical_and_energy_is_conserved():
    _, model = simplified()
    y0 = model.initial_state()
    sol = solve_ivp(model.rhs, (0, 300.0), y0, method="DOP853", rtol=1e-11, atol=1e-11)
    assert sol.success
    for y in sol.y.T[::50]:
        pos, vel = model.bead_states(y)
        # the constraint is imposed on accelerations: Z and X of the subsatellite
        # drift only by integration error (rtol 1e-11 on 2e4 m)
        assert abs(pos[0, 2]) < 1e-5 and abs(pos[0, 0]) < 1e-9
        assert abs(vel[0, 2]) < 1e-7
    # the constraint force does no work (the subsatellite moves along Y only) and
    # gravity is uniform: energy is conserved to the integration error
    j0, j1 = model.jacobi(0, y0), model.jacobi(0, sol.y[:, -1])
    assert abs(j1 - j0) <= 1e-10 * abs(j0)
    # the tether does vibrate laterally (in-plane, Z)
    mid = [model.observables(0, y)["w_mid"] for y in sol.y.T]
    assert max(mid) > 50 and min(mid) < -50


def test_simplified_tension_law_holds_the_static_tether():
    # with no vibration and l = l_f, the law commands exactly the hanging tension
    sc, model = simplified(amplitude=("0 km", "0 km", "0 km"), law="lyapunov",
                           final_length="1 km", ramp_time="0 s")
    law = model.control
    sysm = sc.physical_system()
    from tethersim.control.base import ControlInput
    inp = ControlInput(0.0, 1e3, 0.0, 0.0, 0.0)
    assert law.tension(inp) == pytest.approx(sysm.gravity * (500 + 8.35e-3 * 1e3), rel=1e-13)
