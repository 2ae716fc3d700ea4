"""Jacobi integral of the nonlinear Galerkin model at constant length, no control.

At constant length the Galerkin equations are Lagrange's equations of the
discretised tether in the rotating frame (the test functions are the virtual
displacements, and Eqs. 4-5 derive from the strain energy EA eps^2 / 2), so the
Jacobi integral is an exact invariant of the discrete system: what drifts is the
integrator's error, which must shrink with the tolerance.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tethersim.models.galerkin import GalerkinModel
from tethersim.system import System

SYS = System()


def _drift(modes, rtol, orbits, amplitude=(100.0, 1.0, 100.0), length=20e3):
    model = GalerkinModel(SYS, *modes, nonlinear=True, length=length, amplitude=amplitude,
                          theta=0.05, phi=0.05)
    y0 = model.initial_state()
    j0 = model.jacobi(0.0, y0)
    t_end = orbits * SYS.orbit_period
    sol = solve_ivp(model.rhs, (0.0, t_end), y0, method="DOP853", rtol=rtol,
                    atol=rtol * 1e-6, t_eval=np.linspace(0.0, t_end, 41))
    assert sol.success
    j = np.array([model.jacobi(t, y) for t, y in zip(sol.t, sol.y.T)])
    # the motion is not trivial: energy moves between kinetic, potential and elastic
    e0, e1 = model.energy(0.0, y0), model.energy(t_end, sol.y[:, -1])
    assert abs(e1["kinetic"] - e0["kinetic"]) > 1e-3 * abs(j0 - _static_jacobi(modes, length))
    return np.max(np.abs(j - j0)) / abs(j0)


def _static_jacobi(modes, length):
    model = GalerkinModel(SYS, *modes, length=length)
    return model.jacobi(0.0, model.initial_state())


def test_jacobi_conserved_over_one_orbit_3x3():
    tight = _drift((3, 3), 1e-11, 1.0)
    loose = _drift((3, 3), 1e-8, 1.0)
    assert tight < 1e-9
    assert tight < loose


def test_jacobi_short_run_7x7():
    tight = _drift((7, 7), 1e-11, 0.02)
    loose = _drift((7, 7), 1e-7, 0.02)
    assert tight < 1e-9
    assert tight < loose


@pytest.mark.slow
def test_jacobi_conserved_over_one_orbit_7x7():
    assert _drift((7, 7), 1e-11, 1.0) < 1e-9


def test_jacobi_nan_under_control():
    from tethersim.control import ProgramLaw
    model = GalerkinModel(SYS, 2, 2, length=20e3, control=ProgramLaw(length_rate=-5.0))
    assert np.isnan(model.jacobi(0.0, model.initial_state()))


def test_energy_conserved_simplified_system():
    """The simplified system (inertial frame, uniform gravity): energy is the invariant."""
    system = System(kind="simplified", gravity=3.0e-3)
    model = GalerkinModel(system, 3, 3, nonlinear=True, length=20e3,
                          amplitude=(0.0, 1.0, 100.0))
    y0 = model.initial_state()
    t_end = 0.2 * SYS.orbit_period
    drifts = []
    for rtol in (1e-11, 1e-8):
        sol = solve_ivp(model.rhs, (0.0, t_end), y0, method="DOP853", rtol=rtol,
                        atol=rtol * 1e-6, t_eval=np.linspace(0.0, t_end, 21))
        assert sol.success
        j = np.array([model.jacobi(t, y) for t, y in zip(sol.t, sol.y.T)])
        drifts.append(np.max(np.abs(j - j[0])) / abs(j[0]))
        assert np.all(sol.y[2:5] == 0.0)  # planar: the A modes stay zero
    assert drifts[0] < 1e-9
    assert drifts[0] < drifts[1]
