"""The body frame of the libration angles and the line-of-sight observables.

Rotate LVLH by theta about X, then by phi about the new z axis. In LVLH:
    x_b = ( cos phi, cos theta sin phi, sin theta sin phi)
    y_b = (-sin phi, cos theta cos phi, sin theta cos phi)
    z_b = ( 0,      -sin theta,         cos theta)
"""
from __future__ import annotations

import numpy as np


def body_axes(theta, phi):
    """x_b, y_b, z_b as arrays of shape (..., 3)."""
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(phi), np.sin(phi)
    if np.ndim(ct) == 0 and np.ndim(cp) == 0:  # one row's axes (+ 0.0: as zero below)
        return (np.array([cp + 0.0, ct * sp, st * sp]), np.array([-sp + 0.0, ct * cp, st * cp]),
                np.array([0.0, -st + 0.0, ct + 0.0]))
    zero = np.zeros_like(ct * cp)
    # filled column by column (np.stack's bookkeeping cost more than the maths)
    x_b, y_b, z_b = (np.empty(np.shape(zero) + (3,)) for _ in range(3))
    x_b[..., 0], x_b[..., 1], x_b[..., 2] = cp + zero, ct * sp, st * sp
    y_b[..., 0], y_b[..., 1], y_b[..., 2] = -sp + zero, ct * cp, st * cp
    z_b[..., 0], z_b[..., 1], z_b[..., 2] = zero, -st + zero, ct + zero
    return x_b, y_b, z_b


def body_axes_partials(theta, phi):
    """d(x_b, y_b, z_b)/dtheta and d(x_b, y_b, z_b)/dphi."""
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(phi), np.sin(phi)
    d_theta = (np.array([0.0, -st * sp, ct * sp]), np.array([0.0, -st * cp, ct * cp]),
               np.array([0.0, -ct, -st]))
    d_phi = (np.array([-sp, ct * cp, st * cp]), np.array([-cp, -ct * sp, -st * sp]),
             np.zeros(3))
    return d_theta, d_phi


def libration_angles(position, velocity=None):
    """theta, phi of the line from O to `position` (LVLH), and their rates.

    theta = atan2(Z, Y), phi = atan2(-X, sqrt(Y^2 + Z^2)). Returns
    (theta, phi) or (theta, phi, theta_rate, phi_rate) when velocity is given.
    """
    x, y, z = position[..., 0], position[..., 1], position[..., 2]
    rho2 = y * y + z * z
    theta = np.arctan2(z, y)
    phi = np.arctan2(-x, np.sqrt(rho2))
    if velocity is None:
        return theta, phi
    dx, dy, dz = velocity[..., 0], velocity[..., 1], velocity[..., 2]
    theta_rate = (y * dz - z * dy) / rho2
    r2 = rho2 + x * x
    rho = np.sqrt(rho2)
    phi_rate = -(dx * rho - x * (y * dy + z * dz) / rho) / r2
    return theta, phi, theta_rate, phi_rate
