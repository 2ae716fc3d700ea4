"""The control laws as plain numba functions of a parameter array.

`compiled_law(law)` turns a ControlLaw into (law_id, params): an integer the
compiled right-hand side dispatches on and a float64 array of the law's numbers.
`length_rate(law_id, c, t, length)` and `tension(law_id, c, t, length,
length_rate, theta_rate)` evaluate the law with the same floating-point
expressions, in the same order, as the Python classes (program.py,
feedback.py), so that the two agree bitwise.

Laws
- NONE (NoControl): no reel motion.
- PROGRAM_RATE (ProgramLaw with length_rate): the constant rate, 0 once l has
  reached l_f (c = [rate, l_f or nan]).
- PROGRAM_EXP (ProgramLaw with time_constant): l' = -(l - l_f) / tau
  (c = [tau, l_f]).
- TENSION (TensionLaw, "rupp" and "lyapunov"): T = m Omega^2 L tau with
  tau = static(lam) + ramp(t) k1 (lam - lam_f) + k2 lam' - k3 lam theta',
  static = 3 lam (1 + eps lam/2) on the orbit, g (1 + eps lam) / (Omega^2 L) under
  uniform gravity g (TensionLaw.static_nd)
  (c = [scale, L, l_f, eps, omega, k1, k2, k3, ramp_time, g or nan]).

A law of any other class (or a subclass overriding the evaluated method) is
refused with NotImplementedError, so the compiled path never integrates a law it
does not know.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .base import NoControl
from .feedback import TensionLaw
from .program import ProgramLaw

NONE, PROGRAM_RATE, PROGRAM_EXP, TENSION = 0, 1, 2, 3
MODE_OF = {NONE: "none", PROGRAM_RATE: "length_rate", PROGRAM_EXP: "length_rate",
           TENSION: "tension"}
N_PARAMS = 12  # slots reserved for a law's parameters


def compiled_law(law) -> tuple[int, np.ndarray]:
    """(law_id, params) of a control law; NotImplementedError for an unknown one."""
    c = np.zeros(N_PARAMS)
    kind = type(law)
    if kind is NoControl:
        return NONE, c
    if kind is ProgramLaw or (isinstance(law, ProgramLaw)
                              and kind.length_rate is ProgramLaw.length_rate):
        lf = law.final_length
        if law.time_constant is not None:
            c[:2] = [law.time_constant, lf]
            return PROGRAM_EXP, c
        c[:2] = [law.rate, np.nan if lf is None else lf]
        return PROGRAM_RATE, c
    if isinstance(law, TensionLaw) and all(
            getattr(kind, f) is getattr(TensionLaw, f)
            for f in ("tension", "tension_nd", "ramp", "static_nd")):
        k1, k2 = law.gains[0], law.gains[1]
        k3 = law.gains[2] if len(law.gains) > 2 else 0.0
        gravity = getattr(law, "gravity", None)
        c[:10] = [law.scale, law.L, law.final_length, law.eps, law.omega, k1, k2, k3,
                  law.ramp_time, np.nan if gravity is None else gravity]
        return TENSION, c
    raise NotImplementedError(
        f"control law {getattr(law, 'name', kind.__name__)!r} ({kind.__name__}) has no "
        "compiled form; use method 'DOP853'")


@njit(cache=True, fastmath=False)
def length_rate(law, c, t, length):
    """Commanded dl/dt of a length-rate law (ProgramLaw.length_rate)."""
    if law == PROGRAM_EXP:
        return -(length - c[1]) / c[0]
    if law == PROGRAM_RATE:
        rate = c[0]
        lf = c[1]
        if lf == lf and ((rate < 0.0 and length <= lf) or (rate > 0.0 and length >= lf)):
            return 0.0  # hold l_f
        return rate
    return 0.0


@njit(cache=True, fastmath=False)
def tension_nd(c, t, length, length_rate, theta_rate):
    """TensionLaw.tension_nd, expression for expression."""
    big_l = c[1]
    eps = c[3]
    omega = c[4]
    k1 = c[5]
    k2 = c[6]
    k3 = c[7]
    ramp_time = c[8]
    lam = length / big_l
    lam_f = c[2] / big_l
    dlam = length_rate / (omega * big_l)
    dtheta = theta_rate / omega
    ramp = 1.0 if ramp_time <= 0.0 else min(t / ramp_time, 1.0)
    gravity = c[9]
    if gravity != gravity:  # TensionLaw.static_nd: orbiting
        static = 3.0 * lam * (1.0 + 0.5 * eps * lam)
    else:  # uniform gravity
        static = gravity / (omega ** 2 * big_l) * (1.0 + eps * lam)
    return static + ramp * k1 * (lam - lam_f) + k2 * dlam - k3 * lam * dtheta


@njit(cache=True, fastmath=False)
def tension(law, c, t, length, length_rate, theta_rate):
    """Commanded tension at the shuttle in newtons (TensionLaw.tension)."""
    if law == TENSION:
        return c[0] * tension_nd(c, t, length, length_rate, theta_rate)
    return math.nan
