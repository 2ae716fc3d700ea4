"""Prescribed length histories ("program"): a constant reel rate, or an
exponential approach to the final length; both hold l_f once it is reached."""
from __future__ import annotations

import math

from .base import ControlInput, ControlLaw


class ProgramLaw(ControlLaw):
    mode = "length_rate"
    name = "program"

    def __init__(self, length_rate: float | None = None, time_constant: float | None = None,
                 final_length: float | None = None):
        self.rate = length_rate
        self.time_constant = time_constant
        self.final_length = final_length

    def length_rate(self, inp: ControlInput) -> float:
        lf = self.final_length
        if self.time_constant is not None:
            return -(inp.length - lf) / self.time_constant
        if lf is not None and ((self.rate < 0 and inp.length <= lf) or
                               (self.rate > 0 and inp.length >= lf)):
            return 0.0  # hold l_f
        return self.rate

    def describe(self) -> dict:
        d = {"control_law": self.name}
        if self.rate is not None:
            d["control_length_rate"] = self.rate
        if self.time_constant is not None:
            d["control_time_constant"] = self.time_constant
        if self.final_length is not None and math.isfinite(self.final_length):
            d["control_final_length"] = self.final_length
        return d
