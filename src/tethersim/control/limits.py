"""Reel limits: what the reel can do, shared by every law and model (docs/control.md,
"Reel limits").

The reel follows the law on a free arc. When the law asks for more than the reel
can give it saturates: it holds the limit exactly (saturation, not smoothing) until
the free law would bring it back inside. A saturated arc is one of two reels the
models already have:

- a rate reel: l' = r0 + a (t - t0), with a = 0 at max_speed (l' = +-max_speed) and
  a = +-max_acceleration on an acceleration arc; the tension at O is what the
  dynamics give;
- a tension reel: T(0) = min_tension or max_tension; the rate is what the dynamics give.

The switches are events located by the integrators: "reel_limit" (a limit is
reached: the largest of the violations below crosses 0 upward) and "reel_release"
(the arc's release function, positive while saturated, crosses 0 downward).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# the limit codes: the `reel_saturated` observable and the events' reel_limit field
FREE, MAX_SPEED, MAX_ACCELERATION, MIN_TENSION, MAX_TENSION = range(5)
LIMIT_NAMES = ("free", "max_speed", "max_acceleration", "min_tension", "max_tension")
RATE_ARCS = (MAX_SPEED, MAX_ACCELERATION)  # the reel holds a rate history
TENSION_ARCS = (MIN_TENSION, MAX_TENSION)  # the reel holds a tension


@dataclass(frozen=True)
class ReelLimits:
    """The bounds of control.max_speed, max_acceleration, min_tension, max_tension (SI;
    None: no bound)."""

    max_speed: float | None = None
    max_acceleration: float | None = None
    min_tension: float | None = None
    max_tension: float | None = None

    @property
    def any(self) -> bool:
        return any(v is not None for v in self.bounds())

    def bounds(self):
        return (self.max_speed, self.max_acceleration, self.min_tension, self.max_tension)

    def bound(self, code: int) -> float:
        return self.bounds()[code - 1]

    @classmethod
    def from_config(cls, control) -> "ReelLimits":
        return cls(control.max_speed, control.max_acceleration, control.min_tension,
                   control.max_tension)

    def pack(self):
        """[vmax, amax, Tmin, Tmax], nan for no bound (the compiled kernels' block)."""
        return [math.nan if v is None else float(v) for v in self.bounds()]

    def describe(self) -> dict:
        return {f"control_{n}": v for n, v in zip(LIMIT_NAMES[1:], self.bounds())
                if v is not None}


@dataclass(frozen=True)
class Arc:
    """The reel's current arc: FREE, or a limit with its sign and data.

    sign: +1 or -1, the side of the bound (l' = sign max_speed; l'' = sign
    max_acceleration; +1 for max_tension, -1 for min_tension). A rate arc's rate is
    rate0 + accel (t - t0); lag0 is the lagged reel rate a tension law sees, at t0
    (the bead model carries it in closed form while its last state is the reel).
    """

    code: int = FREE
    sign: float = 0.0
    t0: float = 0.0
    rate0: float = 0.0
    accel: float = 0.0
    lag0: float = 0.0

    @property
    def free(self) -> bool:
        return self.code == FREE

    @property
    def rate_arc(self) -> bool:
        return self.code in RATE_ARCS

    @property
    def tension_arc(self) -> bool:
        return self.code in TENSION_ARCS

    def rate(self, t: float) -> float:
        return self.rate0 + self.accel * (t - self.t0)

    def lagged(self, t: float, tau: float) -> float:
        """The lagged rate x' = (r(t) - x) / tau from x(t0) = lag0 under r = rate(t)."""
        s = t - self.t0
        a = self.accel
        return (self.rate0 + a * s - a * tau
                + (self.lag0 - self.rate0 + a * tau) * math.exp(-s / tau))


def arc_numbers(arc: Arc) -> np.ndarray:
    """The arc as numbers, for a checkpoint (models/base.py, rule 14)."""
    return np.array([arc.code, arc.sign, arc.t0, arc.rate0, arc.accel, arc.lag0], dtype=float)


def arc_from_numbers(numbers) -> Arc:
    """The arc arc_numbers wrote (None: the free reel)."""
    if numbers is None:
        return Arc()
    code, sign, t0, rate0, accel, lag0 = (float(v) for v in numbers)
    return Arc(int(code), sign, t0, rate0, accel, lag0)


def violations(limits: ReelLimits, rate, accel, tension, skip: int = FREE):
    """[(code, g)] for each bound that is set: g > 0 beyond it. A nan quantity (one the
    arc does not know) and the code `skip` (the arc's own) are left out."""
    out = []
    for code, bound, value in ((MAX_SPEED, limits.max_speed, abs(rate)),
                               (MAX_ACCELERATION, limits.max_acceleration, abs(accel)),
                               (MIN_TENSION, limits.min_tension, -tension),
                               (MAX_TENSION, limits.max_tension, tension)):
        if bound is None or code == skip or not math.isfinite(value):
            continue
        out.append((code, value - (-bound if code == MIN_TENSION else bound)
                    - NOISE * abs(bound)))
    return out


# reel_limit's g when no bound applies on the arc: negative, constant (never a root)
NONE_APPLIES = -1.0
# Right after a switch the other event's g starts at zero, with a zero slope where the
# held quantity is continuous, so its first steps see only the round-off of the
# quantity (the bead model's tension: EA eps ~ 1e-11 N, 1e-11 of it): each g is
# moved by NOISE of its scale to the side it must start on. A bound is then
# entered NOISE beyond it, a release happens NOISE inside.
NOISE = 1e-10


def commanded_release(limits: ReelLimits, arc, mode: str, rate, rate_command,
                      tension_command):
    """reel_release's g where the command decides it (both models): under a length-rate
    law (rate_command() the law's rate), or on a tension arc (tension_command() the
    law's tension); None where the model's own dynamics decide (a tension law's rate
    arcs). g > 0 while the free law would take the reel beyond the limit."""
    if mode == "length_rate":
        c = rate_command()
        if arc.code == MAX_SPEED:
            return arc.sign * c - limits.max_speed + NOISE * limits.max_speed
        if arc.code == MAX_ACCELERATION:  # the reel catches up with the command
            return arc.sign * (c - rate) + NOISE * abs(c)
        return arc.sign * (rate - c) + NOISE * abs(c)  # slipping until the rates match
    if arc.tension_arc:
        bound = limits.bound(arc.code)
        return arc.sign * (tension_command() - bound) + NOISE * abs(bound)
    return None


def worst(viol):
    """(code, g) of the largest violation, (FREE, NONE_APPLIES) without any."""
    return max(viol, key=lambda cg: cg[1], default=(FREE, NONE_APPLIES))


def sign_of(code: int, rate, accel) -> float:
    """The side of the bound a quantity is on when it reaches limit `code`."""
    if code == MAX_SPEED:
        return 1.0 if rate >= 0 else -1.0
    if code == MAX_ACCELERATION:
        return 1.0 if accel >= 0 else -1.0
    return 1.0 if code == MAX_TENSION else -1.0


# The integrators' root tolerance (integrate/loop.py and scipy_loop.py: Brent's xtol
# 1e-13 max(1, |t|), rtol 4 eps): a located root is within xtol + rtol |t| of the true one.
ROOT_XTOL = 1e-13
ROOT_RTOL = 4.0 * np.finfo(float).eps


def falls_together(remaining: float, rate: float, t: float) -> bool:
    """Whether an event located at t falls together with the final_length event, the
    length still to go being `remaining` (<= 0: reached) at the reel's rate `rate`:
    two roots of one instant differ by up to twice the root tolerance, in which the
    reel covers |rate| times that."""
    window = 2.0 * (ROOT_XTOL * max(1.0, abs(t)) + ROOT_RTOL * abs(t))
    return remaining <= abs(rate) * window


def arriving_side(arrive: float, direction: float) -> float:
    """The length next to `arrive` on the side the reel comes from (direction -1: a
    retrieval, from above): where a law that steps at l_f still commands its arriving
    rate (the program law commands 0 from l_f on)."""
    return float(np.nextafter(arrive, np.inf if direction < 0 else -np.inf))


def turned_back(limits: ReelLimits, released: Arc, accel: float) -> float:
    """At the release of an acceleration arc (the reel has caught up with a length-rate
    law's command), the free law's l'' may lie beyond the bound on the other side: the
    command turns back faster than max_acceleration (a law that reads theta'). l''
    jumps there, with no crossing to locate: the sign of the arc the reel enters at
    once, on that side (0: none)."""
    if released.code != MAX_ACCELERATION or not math.isfinite(accel):
        return 0.0
    amax = limits.max_acceleration
    return -released.sign if -released.sign * accel - amax - NOISE * amax > 0.0 else 0.0
