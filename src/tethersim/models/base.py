"""The contract every tether model follows.

A model describes equations and nothing else: its state layout, its right-hand
side, its events (a change of topology, a final length), how its state maps to
the observables, and its invariants. It never loops over time; the simulation
(tethersim.simulation) drives it through tethersim.integrate and writes what it
declares (tethersim.results).

A model is a subclass of `TetherModel`. It must:

1. set ``kind`` (class attribute): the name it is registered under
   (models/registry.py) and written as the result's ``model_kind``;
2. set ``system``: the tethersim.system.System it simulates;
3. declare ``outputs`` (class attribute): an `Output` for every model-specific
   value ``observables`` returns beyond `COMMON_OUTPUTS` (name, units, long name,
   dimensions after time, and a ``role`` where plotting may use it: see ROLES);
   ``observables`` may return other values, but only declared ones are written;
4. implement ``initial_state() -> ndarray``: the state vector at t = 0;
5. implement ``rhs(t, y) -> ndarray``: dy/dt, a pure function of (t, y) within a
   segment (it may read the model's layout, which only ``apply_event`` changes);
6. implement ``events() -> list[Event]``: root functions g(t, y) with ``terminal``
   and ``direction`` (scipy's convention), for the current layout. A terminal
   event ends the segment exactly at its root;
7. implement ``apply_event(name, t, y) -> EventOutcome``: called at a terminal
   event; returns the state to restart from in the (possibly new) layout, or
   ``state = None`` with the ``end_status`` the run ends with; its ``record``
   holds values for the keys of `EVENT_FIELDS` it knows (the rest default);
8. implement ``observables(t, y) -> dict``: every name of `COMMON_OUTPUTS` but
   ``orbits`` as a float, plus the declared ``outputs`` (arrays of the declared
   dimensions; an axis may change length between segments, e.g. beads);
9. implement ``jacobi(t, y) -> float``: the Jacobi integral of the rotating frame,
   or nan when it is not an invariant (length changing, control acting);
10. implement ``diverged(y) -> bool``: True when the state is beyond any physical
    size (the integrator stops the run with status "diverged");
    Optionally override ``left_regime(t, y) -> str | None``: None while the state
    is in the regime the equations describe (the default), else one sentence
    naming what left it, where and when, and how to allow it (the run then ends
    "left_physical_regime", the sentence its message); a state beyond any
    physical size is ``diverged``'s, not this. Its tolerance follows from the
    integration tolerances (``ModelSetup.tolerances``): a departure within them
    is round-off, not physics. A compiled problem reports the same verdict with
    out[0] < 0 from its divergence test (integrate/problem.py, rule 4);
11. implement ``describe() -> dict``: attributes that identify the model in results
    (netCDF attribute values: str, int, float or lists of them);
12. optionally override ``compiled_problem(coordinates) -> CompiledProblem``
    (tethersim.integrate.problem): the same equations, events and divergence test
    as compiled functions, for the compiled integrators; ``coordinates`` is
    "native" (the model's state) or another name of an equivalent form the problem
    maps to and from the state ("cartesian", "vectors": the bead chain's bead
    positions and link vectors). A run with run.method unset is integrated in the
    coordinates the model registered (models/registry.py, register_model;
    "native" unless it says), or, where the model registered a form whose
    accelerations read the positions only (``second_order``: the bead chain's
    "inertial" link vectors) and can offer it now, in that form by RKN12 / RKN4
    (CompiledProblem.second_order). Raise NotImplementedError for what it cannot
    offer (the simulation then uses scipy's DOP853). It is asked for again after
    every event, since the layout may have changed;
13. optionally override ``layout_size`` (the number of points of its current
    layout, e.g. beads; recorded before and after each event);
14. to be checkpointed (a long run saved and resumed: tethersim.checkpoint),
    implement ``checkpoint_state() -> dict`` and ``restore_state(state)``: every
    attribute ``apply_event`` may change (the layout, a held length), as numbers,
    strings, booleans or float arrays; ``restore_state`` on a model freshly built
    from the same scenario makes it the model that wrote the state, bit for bit.
    Everything else is rebuilt from the scenario (control laws keep no state:
    control/base.py, rule 3). The base class raises NotImplementedError: a run
    of such a model cannot be checkpointed.
15. optionally override ``initial_events() -> list[dict]``: events the model is
    already in at t = 0 (a reel saturated from the start), as records with
    ``event`` (the name) and values for `EVENT_FIELDS`; written at time 0.

The base class keeps the last outcome: ``on_event(name, t, y)`` applies an event
and returns its state only, and ``last_event_info`` / ``end_status`` read the
outcome back (for callers that step a model by hand).
"""
from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Callable, ClassVar

import numpy as np


@dataclass(frozen=True)
class Output:
    """One observable a model writes at every output time."""

    name: str
    units: str
    long_name: str
    dims: tuple[str, ...] = ()  # dimensions after time (an array output)
    role: str = ""  # one of ROLES, or "" for none
    angle: bool = False  # an angle written continuous in time (unwrapped, not in (-pi, pi])


# What plotting may draw an output as (tethersim.plotting.geometry):
ROLES = {
    "tether_points": "(point, axis) LVLH positions along the tether, subsatellite first",
    "point_count": "how many rows of the tether_points are valid at each time",
    "segment_rest_length": "undeformed length of the segment inboard of each point",
}

COMMON_OUTPUTS = (
    Output("orbits", "1", "time in orbits, t Omega / (2 pi)"),
    Output("length", "m", "undeformed deployed tether length l"),
    Output("length_rate", "m/s", "reel rate dl/dt"),
    Output("theta", "rad", "in-plane libration of the line from O to the subsatellite",
           angle=True),
    Output("phi", "rad", "out-of-plane libration of the line from O to the subsatellite",
           angle=True),
    Output("u_mid", "m", "body-x displacement of the material point at l/2"),
    Output("w_mid", "m", "body-z displacement of the material point at l/2"),
    Output("v_end", "m", "longitudinal displacement of the subsatellite, |r_sub| - l"),
    Output("tension0", "N", "tension at the shuttle attachment point"),
    Output("tension0_nd", "1", "tension0 / (m Omega^2 L), L the maximum tether length"),
)
# The reel's commanded and actual quantities (control/limits.py), declared by the models
# that carry reel limits; nan where the law does not command the quantity.
REEL_OUTPUTS = (
    Output("reel_saturated", "1", "reel limit in force: 0 free, 1 max_speed, "
           "2 max_acceleration, 3 min_tension, 4 max_tension"),
    Output("reel_rate_command", "m/s", "reel rate the law commands (nan under a tension law)"),
    Output("reel_tension_command", "N",
           "tension at O the law commands (nan under a length-rate law)"),
    Output("reel_tension", "N", "tension at O the reel applies, along the tether"),
)
JACOBI_OUTPUT = Output("jacobi", "J",
                       "Jacobi integral of the rotating frame (nan when not an invariant)")

# name: (units, long name) of the common observables (the table form of COMMON_OUTPUTS)
COMMON_OBSERVABLES = {o.name: (o.units, o.long_name) for o in COMMON_OUTPUTS}


@dataclass(frozen=True)
class EventField:
    """One column of the results' event table."""

    name: str
    dtype: type  # int or float
    missing: float  # the value when a model does not record it
    units: str = ""


# The event table of every result: time and kind, then these (rule 7).
EVENT_FIELDS = (
    EventField("n_before", int, -1),
    EventField("n_after", int, -1),
    EventField("bead", int, -1),
    EventField("delta_kinetic", float, math.nan, "J"),
    EventField("delta_momentum", float, math.nan, "kg m/s"),
    EventField("delta_length", float, math.nan, "m"),
    EventField("reel_saturated", int, -1),  # reel_limit/reel_release: the arc after it
)


@dataclass
class Event:
    """A root function g(t, y) = 0 for the integrator, named for the model."""

    name: str
    function: Callable[[float, np.ndarray], float]
    terminal: bool = True
    direction: float = 0.0

    def __call__(self, t, y):
        return self.function(t, y)


@dataclass
class EventOutcome:
    """What a terminal event did (rule 7)."""

    state: np.ndarray | None  # the state to restart from; None ends the run
    record: dict = field(default_factory=dict)  # values for EVENT_FIELDS
    end_status: str | None = None  # with state None: the run's status
    # rows of further events the model applied at the same instant (each with its
    # "time", "event", "n_before", "n_after" and values for EVENT_FIELDS)
    following: tuple[dict, ...] = ()


class TetherModel(ABC):
    """Base class of every tether model; the contract is the module docstring."""

    kind: ClassVar[str] = ""
    outputs: ClassVar[tuple[Output, ...]] = ()
    system = None
    _last_outcome: EventOutcome | None = None

    @abstractmethod
    def initial_state(self) -> np.ndarray: ...

    @abstractmethod
    def rhs(self, t, y) -> np.ndarray: ...

    @abstractmethod
    def events(self) -> list[Event]: ...

    @abstractmethod
    def apply_event(self, name: str, t: float, y: np.ndarray) -> EventOutcome: ...

    @abstractmethod
    def observables(self, t, y) -> dict: ...

    @abstractmethod
    def jacobi(self, t, y) -> float: ...

    @abstractmethod
    def diverged(self, y) -> bool: ...

    @abstractmethod
    def describe(self) -> dict: ...

    def left_regime(self, t, y) -> str | None:
        return None

    def compiled_problem(self, coordinates: str = "native"):
        raise NotImplementedError(f"the {self.kind} model offers no compiled equations")

    @property
    def layout_size(self) -> int:
        return 0

    def checkpoint_state(self) -> dict:
        raise NotImplementedError(f"the {self.kind} model cannot be checkpointed "
                                  "(models/base.py, rule 14)")

    def restore_state(self, state: dict) -> None:
        raise NotImplementedError(f"the {self.kind} model cannot be checkpointed "
                                  "(models/base.py, rule 14)")

    def initial_events(self) -> list[dict]:
        return []

    # -- conveniences over apply_event ------------------------------------------
    def on_event(self, name: str, t: float, y: np.ndarray):
        """Apply an event and return only the state to restart from (None: the end)."""
        self._last_outcome = self.apply_event(name, t, y)
        return self._last_outcome.state

    @property
    def last_event_info(self) -> dict:
        return dict(self._last_outcome.record) if self._last_outcome else {}

    @property
    def end_status(self) -> str | None:
        return self._last_outcome.end_status if self._last_outcome else None

    @classmethod
    def output_table(cls) -> tuple[Output, ...]:
        """Every output a result of this model holds, in the order they are written."""
        return COMMON_OUTPUTS + tuple(o for o in cls.outputs if not o.dims) + (JACOBI_OUTPUT,) \
            + tuple(o for o in cls.outputs if o.dims)
