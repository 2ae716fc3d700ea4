"""Rupp's law in the bead model: a retrieval that starts from rest and stays in tension."""
import numpy as np

from tethersim import simulate
from tethersim.control.base import ControlInput
from tethersim.scenario import scenario_from_dict


def test_rupp_retrieves_and_is_the_law_without_libration_feedback():
    sc = scenario_from_dict({"model": {"beads": 8}, "initial": {"length": "2 km"},
                             "control": {"law": "rupp", "final_length": "1 km"},
                             "run": {"duration": "0.5 orbit", "output_interval": "20 s"}})
    ds = simulate(sc)
    assert ds.attrs["status"] == "completed"
    assert ds.attrs["control_law"] == "rupp"
    # it reels in, monotonically on average, and never pushes
    assert float(ds.length[-1]) < 0.9 * 2e3
    assert float(ds.tension0.min()) > 0
    # Rupp's tension: static term of the massive tether + k1 (lambda - lambda_f) + k2 lambda',
    # with no ramp and no libration term
    from tethersim.control import build_control
    law = build_control(sc)
    om, L, m = sc.physical_system().omega, 2e3, 500.0
    eps = 8.35e-3 * L / m
    inp = ControlInput(t=0.0, length=1.5e3, length_rate=-1.0, theta=0.2, theta_rate=3e-4)
    lam, dlam = 0.75, -1.0 / (om * L)
    expect = m * om ** 2 * L * (3 * lam * (1 + eps * lam / 2) + 1.0 * (lam - 0.5) + 2.0 * dlam)
    assert np.isclose(law.tension(inp), expect, rtol=1e-14)
