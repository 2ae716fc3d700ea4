"""Control laws defined outside tethersim, registered through its public registry.

Imported by tests/physics/test_user_law.py (registering on import). Each law is
a ControlLaw subclass (the Python form, which the compiled path is checked
against) and a numba function of control.compiled.LAW_SIG (the compiled form).

- "user_rupp": Rupp's tension law written in newtons from docs/control.md,
  T = 3 Omega^2 (m l + rho l^2 / 2) + k1 m Omega^2 (l - l_f) + k2 m Omega l' + bias
  (tethersim's "rupp" is the same law in units of m Omega^2 L, with L the
  scenario's largest length, which this form does not use); own key
  control.tension_bias (a force, default 0 N).
- "user_weight": the tension that holds a hanging tether at rest under uniform
  gravity, T = g (m + rho l) + excess, no feedback; own key control.excess (a
  force, default 0 N); the simplified system only.
- "user_probe": a length-rate law commanding l' = scale * state[slot], one slot
  of the measured-state record (control.unmeasured where the slot is nan): what
  the models fill, read back.
"""
from __future__ import annotations

from numba import njit

from tethersim.control import CompiledForm, ControlLaw, Key, LawEntry, register_law
from tethersim.control.base import LENGTH, LENGTH_RATE, STATE_NAMES
from tethersim.control.compiled import LAW_SIG

FORCE = "[mass]*[length]/[time]**2"


# -- user_rupp ------------------------------------------------------------------------
class DimensionalRupp(ControlLaw):
    mode = "tension"
    name = "user_rupp"

    def __init__(self, mass, density, omega, final_length, gains, bias):
        self.mass, self.density, self.omega = mass, density, omega
        self.final_length = final_length
        self.k1, self.k2 = gains
        self.bias = bias

    def tension(self, inp):
        m, rho, om, lf = self.mass, self.density, self.omega, self.final_length
        l, dl = inp.length, inp.length_rate
        return (3.0 * om * om * (m * l + 0.5 * rho * l * l) + self.k1 * m * om * om * (l - lf)
                + self.k2 * m * om * dl + self.bias)


@njit(LAW_SIG, cache=True)
def dimensional_rupp(state, c):
    m, rho, om, lf, k1, k2, bias = c[0], c[1], c[2], c[3], c[4], c[5], c[6]
    l, dl = state[LENGTH], state[LENGTH_RATE]
    return (3.0 * om * om * (m * l + 0.5 * rho * l * l) + k1 * m * om * om * (l - lf)
            + k2 * m * om * dl + bias)


def _build_rupp(config, plant):
    s = plant.system
    return DimensionalRupp(s.subsatellite_mass, s.tether_density, s.omega, config.final_length,
                           config.gains, config.tension_bias)


register_law(LawEntry(
    "user_rupp", "tension", DimensionalRupp, _build_rupp,
    keys=(Key("final_length", "[length]", required=True),
          Key("tension_bias", FORCE, default=0.0)),
    gains=2, default_gains=(1.0, 2.0),
    compiled=CompiledForm(dimensional_rupp, lambda law: (
        law.mass, law.density, law.omega, law.final_length, law.k1, law.k2, law.bias))))
# (reads: every slot, the default: the models measure the whole record for it)


# -- user_weight ----------------------------------------------------------------------
class HangingWeight(ControlLaw):
    mode = "tension"
    name = "user_weight"

    def __init__(self, gravity, mass, density, excess):
        self.gravity, self.mass, self.density, self.excess = gravity, mass, density, excess

    def tension(self, inp):
        return self.gravity * (self.mass + self.density * inp.length) + self.excess


@njit(LAW_SIG, cache=True)
def hanging_weight(state, c):
    return c[0] * (c[1] + c[2] * state[LENGTH]) + c[3]


def _check_weight(config, plant):
    if plant.system.kind != "simplified":
        raise ValueError("control.law = \"user_weight\" needs system.kind = \"simplified\"")


register_law(LawEntry(
    "user_weight", "tension", HangingWeight,
    lambda config, plant: HangingWeight(plant.system.gravity, plant.system.subsatellite_mass,
                                        plant.system.tether_density, config.excess),
    keys=(Key("excess", FORCE, default=0.0),), check=_check_weight,
    compiled=CompiledForm(hanging_weight,
                          lambda law: (law.gravity, law.mass, law.density, law.excess),
                          reads=("length",))))


# -- user_probe -----------------------------------------------------------------------
class Probe(ControlLaw):
    mode = "length_rate"
    name = "user_probe"

    def __init__(self, slot, scale, unmeasured):
        self.slot, self.scale, self.unmeasured = int(slot), scale, unmeasured

    def length_rate(self, inp):
        value = inp.record()[self.slot]
        return self.scale * value if value == value else self.unmeasured


@njit(LAW_SIG, cache=True)
def probe(state, c):
    value = state[int(c[0])]
    return c[1] * value if value == value else c[2]


def _check_probe(config, plant):
    if config.slot not in range(len(STATE_NAMES)):
        raise ValueError(f"control.slot: a slot of the record, 0 to {len(STATE_NAMES) - 1}")


register_law(LawEntry(
    "user_probe", "length_rate", Probe,
    lambda config, plant: Probe(config.slot, config.scale, config.unmeasured),
    keys=(Key("slot", "", required=True), Key("scale", "", default=1.0),
          Key("unmeasured", "[length]/[time]", default=0.0)),
    check=_check_probe,
    compiled=CompiledForm(probe, lambda law: (law.slot, law.scale, law.unmeasured))))
