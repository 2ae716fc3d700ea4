"""The Galerkin kinematics against an independent Cartesian computation.

For a material point (fixed label s = l - y; the reel at O, so dy/dt = l') the
body-frame acceleration a = a_I + a_G the model uses (Eq. 3, rederived) must
equal what finite differences of its LVLH position give, with the rotating-frame
terms of design.md section 1: a_I = r'' + 2 Omega X x r' + Omega X x (Omega X x r)
and a_G = Omega^2 (r - 3 (r . Y) Y) (Eq. 2b with |R0|^2).
"""
import numpy as np
import pytest

from tethersim.frame import body_axes
from tethersim.models.galerkin import GalerkinModel
from tethersim.models.galerkin.basis import evaluate_shapes
from tethersim.models.galerkin.reference import acceleration_field, split_coordinates
from tethersim.system import System

ORBITING = System()
SIMPLIFIED = System(kind="simplified", gravity=3.0e-3)


def _lvlh_position(model, q, length, s):
    """LVLH position of the material points with labels s (distance from the subsatellite)."""
    xi = (length - s) / length
    ph, ps = evaluate_shapes(model.basis, xi)
    th, phi, A, B, C = split_coordinates(model.basis, q)
    S, *_ = model.env.static(length * xi, length)
    p = np.column_stack([ph @ A, S + ps @ B, ph @ C])
    x_b, y_b, z_b = body_axes(th, phi)
    return p[:, :1] * x_b + p[:, 1:2] * y_b + p[:, 2:] * z_b


@pytest.mark.parametrize("system", [ORBITING, SIMPLIFIED], ids=["orbiting", "simplified"])
@pytest.mark.parametrize("rate", [0.0, -8.0, 5.0])
def test_body_acceleration_matches_cartesian_differences(system, rate):
    rng = np.random.default_rng(11)
    model = GalerkinModel(system, 3, 4, length=10e3)
    n, nl = 3, 4
    librating = system.kind == "orbiting"
    q = np.r_[0.3, -0.2, rng.normal(size=n) * 80, rng.normal(size=nl) * 2, rng.normal(size=n) * 80]
    dq = np.r_[2e-4, -1e-4, rng.normal(size=n) * 0.5, rng.normal(size=nl) * 0.05,
               rng.normal(size=n) * 0.5]
    z = np.r_[1e-6, 3e-7, rng.normal(size=n) * 1e-2, rng.normal(size=nl) * 1e-3,
              rng.normal(size=n) * 1e-2]
    if not librating:
        q[:2] = dq[:2] = z[:2] = 0.0
    length, ldd = 10e3, 0.02
    xi = np.append(model.basis.xi, 1.0)
    s = length * (1.0 - xi)
    a_body = acceleration_field(model.basis, model.env, q, dq, length, rate, z, ldd)

    h = 0.05
    def r(t):
        return _lvlh_position(model, q + t * dq + 0.5 * t * t * z,
                              length + t * rate + 0.5 * t * t * ldd, s)
    r0, rp, rm = r(0.0), r(h), r(-h)
    vel = (rp - rm) / (2 * h)
    acc = (rp - 2 * r0 + rm) / h**2
    om = model.env.frame_rate
    X = np.array([1.0, 0.0, 0.0])
    a_i = acc + 2 * om * np.cross(X, vel) + om**2 * np.cross(X, np.cross(X, r0))
    if librating:
        a_g = system.omega**2 * (r0 - 3 * np.outer(r0[:, 1], [0.0, 1.0, 0.0]))
    else:
        a_g = np.outer(np.ones(len(r0)), [0.0, -system.gravity, 0.0])
    x_b, y_b, z_b = body_axes(q[0], q[1])
    a_ref = np.column_stack([(a_i + a_g) @ x_b, (a_i + a_g) @ y_b, (a_i + a_g) @ z_b])
    scale = np.max(np.abs(a_ref))
    # second differences: round-off ~ eps |r| / h^2 ~ 1e-9, truncation ~ h^2 |r''''| smaller
    assert np.max(np.abs(a_body - a_ref)) < 1e-6 * scale
