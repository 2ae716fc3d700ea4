"""Reeling: the Galerkin model against the massive dumbbell (control/dumbbell.py).

The dumbbell is a straight inextensible massive tether reeled at O, every
material point sliding out at l' (the same reel assumption as the Galerkin
model), in the orbit plane. A stiff Galerkin tether with one mode per direction
must follow it; what differs is the tether's flexibility: the Coriolis load of
the reeled material bows it laterally by w ~ C_1, and the elastic stretch is
eps_s. The tolerance is the bow measured in the Galerkin run itself, max|C_1| / l,
plus eps_s; a wrong sign or a missing reeling term moves theta by O(theta) instead.
"""
import numpy as np
from scipy.integrate import solve_ivp

from tethersim.control import ProgramLaw
from tethersim.control.dumbbell import dumbbell_rhs, law_on_dumbbell
from tethersim.control.feedback import TensionLaw
from tethersim.models.galerkin import GalerkinModel
from tethersim.system import System, static_tension

STIFF = System(axial_stiffness=100 * 61645.0)
OM = STIFF.omega
L, LF = 20e3, 1e3
EPS = STIFF.tether_density * L / STIFF.subsatellite_mass


def _galerkin(law, t_eval):
    model = GalerkinModel(STIFF, 1, 1, length=L, control=law)
    sol = solve_ivp(model.rhs, (0.0, t_eval[-1]), model.initial_state(), method="DOP853",
                    rtol=1e-9, atol=1e-9, t_eval=t_eval)
    assert sol.success
    N = model.n_coordinates
    bow = np.max(np.abs(sol.y[2 + 1 + 1])) / L  # C_1, the in-plane lateral mode
    eps_s = float(static_tension(STIFF, 0.0, L)) / STIFF.axial_stiffness
    return sol.y[2 * N] / L, sol.y[0], bow + eps_s


def test_tension_law_retrieval_follows_dumbbell():
    law = TensionLaw("lyapunov", STIFF.subsatellite_mass, STIFF.tether_density, OM, L, LF,
                     (1.0, 2.0, 6.0), 600.0)
    t_eval = np.linspace(0.0, 0.3 * STIFF.orbit_period, 31)
    lam, theta, tol = _galerkin(law, t_eval)
    ref = solve_ivp(lambda s, x: dumbbell_rhs(s, x, EPS, tension_nd=law_on_dumbbell(law, OM, L)),
                    (0.0, t_eval[-1] * OM), [1.0, 0.0, 0.0, 0.0], rtol=1e-11, atol=1e-13,
                    t_eval=t_eval * OM)
    assert ref.y[0, -1] < 0.9 and ref.y[2, -1] > 0.1  # a real retrieval, theta grows
    assert np.max(np.abs(lam - ref.y[0])) < tol
    assert np.max(np.abs(theta - ref.y[2])) < tol


def test_prescribed_reel_rate_follows_dumbbell():
    tau = 3000.0
    law = ProgramLaw(time_constant=tau, final_length=LF)
    t_eval = np.linspace(0.0, 0.3 * STIFF.orbit_period, 31)
    lam, theta, tol = _galerkin(law, t_eval)
    lam_f, s_tau = LF / L, tau * OM

    def reel(s):
        d = (1.0 - lam_f) * np.exp(-s / s_tau)
        return -d / s_tau, d / s_tau**2

    ref = solve_ivp(lambda s, x: dumbbell_rhs(s, x, EPS, length_rate_nd=reel),
                    (0.0, t_eval[-1] * OM), [1.0, 0.0, 0.0, 0.0], rtol=1e-11, atol=1e-13,
                    t_eval=t_eval * OM)
    exact = lam_f + (1.0 - lam_f) * np.exp(-t_eval / tau)
    assert np.max(np.abs(lam - exact)) < 1e-7  # l is integrated from the law itself
    assert ref.y[2, -1] > 0.1
    assert np.max(np.abs(theta - ref.y[2])) < tol
