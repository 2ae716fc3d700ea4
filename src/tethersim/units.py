"""Physical quantities at the edge: "20 km" -> 20000.0 (SI), checked by dimension."""
from __future__ import annotations

import math
from functools import lru_cache

import pint


@lru_cache(maxsize=1)
def registry() -> pint.UnitRegistry:
    ureg = pint.UnitRegistry()
    # "orbit" is a count of orbital periods; it becomes seconds once Omega is known
    ureg.define("orbit = [orbit_count] = orbits")
    return ureg


def parse_quantity(value, dimension: str, key: str = "value") -> float:
    """Convert `value` ("20 km", "8.35 kg/km", "5 deg") to SI magnitude.

    `dimension` is a pint dimensionality such as "[length]" or "[mass]/[length]";
    "" means dimensionless (plain numbers allowed). Raises ValueError with a
    message naming what is wrong.
    """
    ureg = registry()
    if isinstance(value, bool):
        raise ValueError(f"expected a quantity with units of {dimension or 'none'}, got {value!r}")
    if isinstance(value, (int, float)):
        if dimension not in ("", "[angle]"):
            raise ValueError(f"'{value}' has no unit; expected units of {dimension}, e.g. \"{value} {_example(dimension)}\"")
        mag = float(value)
    elif isinstance(value, str):
        try:
            q = ureg.Quantity(value)
        except Exception:
            raise ValueError(f"cannot read {value!r} as a quantity") from None
        if dimension == "[angle]":
            if q.dimensionless:
                mag = float(q.to("radian").magnitude)
            else:
                raise ValueError(f"{value!r} is not an angle")
        elif dimension == "":
            if not q.dimensionless:
                raise ValueError(f"{value!r} should have no units")
            mag = float(q.to("dimensionless").magnitude)
        else:
            if not q.check(dimension):
                raise ValueError(f"{value!r} has the wrong unit; expected units of {dimension}")
            mag = float(q.to_base_units().magnitude)
    else:
        raise ValueError(f"expected a quantity such as \"1 {_example(dimension)}\", got {value!r}")
    if not math.isfinite(mag):
        raise ValueError(f"{value!r} is not a finite number")
    return mag


def parse_duration(value, omega: float) -> float:
    """A time ("600 s") or a count of orbits ("0.2 orbit") in seconds."""
    ureg = registry()
    if isinstance(value, str):
        try:
            q = ureg.Quantity(value)
        except Exception:
            raise ValueError(f"cannot read {value!r} as a duration") from None
        if q.check("[orbit_count]"):
            mag = float(q.to("orbit").magnitude) * 2.0 * math.pi / omega
            if not math.isfinite(mag):
                raise ValueError(f"{value!r} is not a finite number")
            return mag
    return parse_quantity(value, "[time]")


def _example(dimension: str) -> str:
    return {"[length]": "km", "[mass]": "kg", "[time]": "s", "[mass]/[length]": "kg/km",
            "[force]": "N", "[length]/[time]": "m/s", "[mass]*[length]/[time]**2": "N",
            "1/[time]": "rad/s", "[length]/[time]**2": "m/s**2"}.get(dimension, "unit")
