"""A model written outside the package: a massless rigid tether with its subsatellite.

The subsatellite swings on a rigid tether of fixed length l about O in the gravity
gradient of the circular orbit (a spherical pendulum in the LVLH frame):

    theta'' = 2 (theta' + Omega) phi' tan(phi) - 3 Omega^2 sin(theta) cos(theta)
    phi''   = -[(theta' + Omega)^2 + 3 Omega^2 cos^2(theta)] sin(phi) cos(phi)

whose small oscillations have the frequencies sqrt(3) Omega (in plane) and
2 Omega (out of plane). It is one file and one `register_model` line, following
the contract of tethersim.models.base.
"""
import numpy as np

from tethersim.models.base import EventOutcome, Output, TetherModel


class RigidTetherModel(TetherModel):
    kind = "rigid_tether"
    outputs = (Output("theta_rate", "rad/s", "in-plane libration rate"),)

    def __init__(self, system, length, theta, phi, theta_rate, phi_rate, max_length):
        self.system = system
        self.length = length
        self.max_length = max_length
        self._y0 = np.array([theta, phi, theta_rate, phi_rate], float)

    def initial_state(self):
        return self._y0.copy()

    def rhs(self, t, y):
        th, ph, dth, dph = y
        om = self.system.omega
        ddth = 2.0 * (dth + om) * dph * np.tan(ph) - 3.0 * om**2 * np.sin(th) * np.cos(th)
        ddph = -((dth + om)**2 + 3.0 * om**2 * np.cos(th)**2) * np.sin(ph) * np.cos(ph)
        return np.array([dth, dph, ddth, ddph])

    def events(self):
        return []

    def apply_event(self, name, t, y):
        return EventOutcome(None, {}, name)

    def observables(self, t, y):
        th, ph, dth, dph = y
        om, m, l = self.system.omega, self.system.subsatellite_mass, self.length
        tension = m * l * ((dth + om)**2 * np.cos(ph)**2 + dph**2
                           + om**2 * (3.0 * np.cos(th)**2 * np.cos(ph)**2 - 1.0))
        return {"length": l, "length_rate": 0.0, "theta": float(th), "phi": float(ph),
                "u_mid": 0.0, "w_mid": 0.0, "v_end": 0.0, "tension0": float(tension),
                "tension0_nd": float(tension) / self.system.tension_scale(self.max_length),
                "jacobi": float("nan"), "theta_rate": float(dth)}

    def jacobi(self, t, y):
        return float("nan")

    def diverged(self, y):
        return not np.all(np.isfinite(y))

    def describe(self):
        return {"model_kind": self.kind}


def build(setup, control):
    ini = setup.initial
    return RigidTetherModel(setup.system, ini.length, ini.theta, ini.phi, ini.theta_rate,
                            ini.phi_rate, setup.max_length)
