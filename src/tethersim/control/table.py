"""A tabulated reel rate ("table"): l'(t) linear between (time, rate) points.

For a flown deployment profile that the other laws cannot express (SEDS-2's reference
trajectory: ejection, acceleration, braking). Before the first time the rate is the
first rate, after the last time the last one; with control.final_length the reel
holds l_f once it is reached in the rate's direction (as the program law does).

control.times (increasing, at most MAX_POINTS) and control.rates (as many). The
compiled form packs [n, times (MAX_POINTS slots), rates (MAX_POINTS), l_f (0: none)]
in the law's 12 parameter slots.
"""
from __future__ import annotations

import math

from ..integrate.jit import njit
from .base import LENGTH, T, ControlInput, ControlLaw
from .compiled import LAW_SIG
from .registry import CompiledForm, Key, LawEntry, register_law

NAME = "table"
MAX_POINTS = 5  # 1 + 2 * 5 + 1 = 12 parameter slots


def interpolate(times, rates, t):
    """The tabulated rate at t: linear between points, constant beyond them."""
    if t <= times[0]:
        return rates[0]
    for k in range(1, len(times)):
        if t <= times[k]:
            w = (t - times[k - 1]) / (times[k] - times[k - 1])
            return rates[k - 1] + w * (rates[k] - rates[k - 1])
    return rates[-1]


class TableLaw(ControlLaw):
    mode = "length_rate"
    name = NAME

    def __init__(self, times, rates, final_length=None):
        self.times = tuple(times)
        self.rates = tuple(rates)
        self.final_length = final_length

    def length_rate(self, inp: ControlInput) -> float:
        rate = interpolate(self.times, self.rates, inp.t)
        lf = self.final_length
        if lf is not None and ((rate < 0 and inp.length <= lf) or
                               (rate > 0 and inp.length >= lf)):
            return 0.0  # hold l_f
        return rate

    def breakpoints(self) -> tuple[float, ...]:
        """The table's times: the rate's slope jumps at each (ControlLaw.breakpoints)."""
        return tuple(float(t) for t in self.times)

    def describe(self) -> dict:
        d = {"control_law": self.name, "control_times": list(self.times),
             "control_rates": list(self.rates)}
        if self.final_length is not None:
            d["control_final_length"] = self.final_length
        return d


@njit(LAW_SIG, cache=True, fastmath=False)
def table_rate(state, c):
    """TableLaw.length_rate; c = [n, t_0..t_4, r_0..r_4, l_f (0: none)]."""
    n = int(c[0])
    t = state[T]
    if t <= c[1]:
        rate = c[1 + MAX_POINTS]
    else:
        rate = c[MAX_POINTS + n]  # beyond the last time
        for k in range(1, n):
            if t <= c[1 + k]:
                w = (t - c[k]) / (c[1 + k] - c[k])
                rate = c[MAX_POINTS + k] + w * (c[1 + MAX_POINTS + k] - c[MAX_POINTS + k])
                break
    lf = c[1 + 2 * MAX_POINTS]
    length = state[LENGTH]
    if lf > 0.0 and ((rate < 0.0 and length <= lf) or (rate > 0.0 and length >= lf)):
        return 0.0
    return rate


def _pack(law):
    n = len(law.times)
    pad = (0.0,) * (MAX_POINTS - n)
    lf = law.final_length if law.final_length is not None else 0.0
    return (float(n),) + law.times + pad + law.rates + pad + (lf,)


def _check(config, plant):
    times, rates = config.times, config.rates
    if times is None or rates is None:
        return  # the registry names the missing key
    if not 2 <= len(times) <= MAX_POINTS:
        raise ValueError(f"control.times: give 2 to {MAX_POINTS} points, got {len(times)}")
    if len(rates) != len(times):
        raise ValueError(f"control.rates: {len(rates)} rates for {len(times)} times")
    if not all(math.isfinite(v) for v in times + rates):
        raise ValueError("control.times: every time and rate must be finite")
    if times[0] < 0.0 or any(b <= a for a, b in zip(times, times[1:])):
        raise ValueError("control.times: must start at or after 0 s and increase")


register_law(LawEntry(
    NAME, "length_rate", TableLaw,
    lambda config, plant: TableLaw(config.times, config.rates, config.final_length),
    keys=(Key("times", "[time]", required=True, sequence=True,
              doc="the table's times, increasing"),
          Key("rates", "[length]/[time]", required=True, sequence=True,
              doc="the reel rate at each time, linear between"),
          Key("final_length", "[length]", doc="hold l_f once it is reached")),
    check=_check,
    compiled=CompiledForm(table_rate, _pack, reads=("t", "length")),
    doc="a tabulated reel rate l'(t), linear between points"))
