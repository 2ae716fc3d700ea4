"""The bead model of the tether: equations, observables and invariants.

State vector (length 6N + 1):
    [alpha_1..N, beta_1..N, L_1..N, alpha'_1..N, beta'_1..N, L'_1..N, b]
with L_i = rest_i + v_i the stretched length of link i (the paper's v_i is the
extension). Using L rather than v as the coordinate keeps the kinematics free of
b'' when the reel moves: the reel only changes the rest length of link N.
"""
from __future__ import annotations

import numpy as np

from ...control import limits as rl
from ...control.base import ControlInput, ControlLaw, NoControl
from ...control.exit import exit_angles, link_direction
from ...environment import describe_forces, make_environment
from ...frame import body_axes, libration_angles
from ...system import System
from ..base import REEL_OUTPUTS, Event, EventOutcome, Output, TetherModel
from ..row_memo import RowMemo
from . import remesh
from .chain import BeadChain
from .kinematics import (bead_positions, cartesian_to_links, link_accelerations, link_basis,
                         links_to_cartesian, positions_to_links)
from .reference import (bead_chain_accelerations, bead_forces, damping_link_accelerations,
                        damping_tensions, kepler_link_accelerations, link_force_accelerations,
                        link_tensions)

# Without model.slack a link's spring also pushes, which a tether cannot: a link
# shorter than its rest length has left the model's physical regime. Shorter by how
# much: the integrator holds every coordinate to rtol |y| + atol per step, and the
# coordinates a link's length follows from are at most the deployed length l in size
# (the link length itself in link coordinates, a difference of two bead positions in
# the Cartesian form), so a taut link that is nearly slack can read short by up to
# about rtol l + atol from the integration alone. The margin of 10 covers the two
# positions of the Cartesian difference and the growth of the error over the steps
# (the global error of these runs stays below their local tolerance: l to 1e-5 m of
# 20 km at rtol 1e-8, benchmarks/RESULTS.md). At the scenarios' rtol 1e-8 on 20 km
# that is 2 mm, a strain of 1.6e-5 on a 125 m spring, about 1 N of push (the static
# tension at O of a 20 km tether is 58 N); on 1 km a twentieth of it.
COMPRESSION_MARGIN = 10.0


class BeadModel(RowMemo, TetherModel):
    """The bead chain in the paper's link coordinates.

    The reel acts on the last state element s: b, the anchor segment, for the
    paper's method ("anchor": beads removed at b = 0 and added at b = l_N), or the
    deployed length l for GTOSS's method ("variable_mass": N fixed, every rest
    length l/N and every mass scaling with l). A length-rate law integrates
    s' = l'. A tension law makes the shuttle-side link's rest length follow from
    bead N's distance so that its tension is the commanded one; s is then algebraic
    and the last state element is instead the reel rate seen by the law, l' passed
    through a first-order lag of `rate_filter` seconds (the reel's inertia): the
    raw rate jumps when link N changes at a bead removal, the reel's does not.

    The "remesh" method is the anchor method whose chain is re-discretised at its
    removals and additions (remesh.py): at least `min_beads` beads (links split), and
    on deployment links merged while none exceeds `max_link_length`.

    Reel limits (control/limits.py): on a rate arc (max_speed, max_acceleration)
    the last element is s, s' = the arc's rate, and under a tension law the lagged
    rate follows in closed form (Arc.lagged); on a tension arc s follows from the
    limiting tension as under a tension law, and under a length-rate law the last
    element tracks s (s' = l').
    """

    kind = "bead"
    outputs = (
        Output("n_beads", "1", "number of beads", role="point_count"),
        Output("bead_position", "m", "bead positions in LVLH (bead 0 = subsatellite)",
               ("bead", "axis"), role="tether_points"),
        Output("bead_velocity", "m/s", "bead velocities relative to LVLH", ("bead", "axis")),
        Output("bead_mass", "kg", "bead masses", ("bead",)),
        Output("link_rest_length", "m", "undeformed length of the link inboard of each bead",
               ("bead",), role="segment_rest_length"),
    ) + REEL_OUTPUTS

    def __init__(self, system: System, chain: BeadChain, initial_state: np.ndarray,
                 control: ControlLaw | None = None, slack: bool = False,
                 max_length: float | None = None, divergence_length: float | None = None,
                 method: str = "anchor", segment_length: float | None = None,
                 stop_at_final_length: bool = False, direction: int = 0,
                 rate_filter: float = 2.0, initial_length_rate: float = 0.0, forces=(),
                 tolerances: tuple[float, float] = (1e-8, 1e-11),
                 reel_limits=None, fd_step: float = 1e-2, min_beads: int | None = None,
                 max_link_length: float | None = None):
        self.system = system
        self.chain = chain
        self.control = control or NoControl()
        self.forces = tuple(forces)  # added forces (environment/base.py, Force)
        self.slack = bool(slack)
        self.method = method
        self.max_length = float(max_length or chain.length)
        # rest length of the spring a new bead brings (anchor method)
        self.segment_length = float(segment_length or chain.segment[-1])
        # the remesh method: the floor of the bead count, the longest merged link
        self.min_beads = int(min_beads or chain.n_beads)
        self.max_link_length = float(max_link_length or self.segment_length)
        self.stop_at_final_length = stop_at_final_length
        # -1 retrieval (beads removed), +1 deployment (beads added): a transient
        # reversal of the reel then only lengthens or shortens the shuttle-side link
        self.direction = direction
        self._y0 = np.asarray(initial_state, dtype=float).copy()
        self.rate_filter = float(rate_filter)
        if self.control.mode == "tension":
            self._y0[-1] = initial_length_rate  # the reel's rate at t = 0
        # a displacement beyond this is no physical tether any more
        self.divergence_length = divergence_length or 10.0 * self.max_length
        # (a, b) of the compression tolerance a l + b (COMPRESSION_MARGIN; tolerances:
        # the run's rtol, atol)
        rtol, atol = tolerances
        self.compression = (COMPRESSION_MARGIN * float(rtol), COMPRESSION_MARGIN * float(atol))
        self._orbiting = system.kind == "orbiting"
        self._env = make_environment(system)  # the frame's motion (Keplerian orbit)
        self.damping = float(system.damping)  # Kelvin-Voigt c (N s), 0: none
        self.holding = False  # a length-rate law has reached l_f and holds it
        self.limits = reel_limits or rl.ReelLimits()
        self.arrival_length = None  # where the law is read at a final_length stop
        self.arc = rl.Arc()  # the reel's arc: free, or saturated at a limit
        self.initial_rate = float(initial_length_rate)
        self.fd_step = float(fd_step)  # of the derivative of a length-rate law
        if self.limits.any and self.control.mode != "none":
            self._y0 = self._start_arc(self._y0)
        self._start = self.arc  # the arc at t = 0

    # -- state layout ---------------------------------------------------------
    @property
    def n_beads(self) -> int:
        return self.chain.n_beads

    @property
    def layout_size(self) -> int:
        return self.n_beads

    def split(self, y):
        n = self.n_beads
        q = y[: 3 * n].reshape(3, n)
        dq = y[3 * n: 6 * n].reshape(3, n)
        return q, dq, y[6 * n]

    @staticmethod
    def pack(q, dq, reel) -> np.ndarray:
        return np.concatenate([np.ravel(q), np.ravel(dq), [reel]])

    def initial_state(self) -> np.ndarray:
        return self._y0.copy()

    # -- the reel ---------------------------------------------------------------
    def _layout(self, reel):
        """Rest lengths, inverse masses and deployed length for reel variable s."""
        if self.method == "variable_mass":
            n = self.n_beads
            chain = BeadChain(np.full(n, reel / n), 0.0, self.chain.subsatellite_mass,
                              self.chain.tether_density)
            return chain.rest_lengths(), chain.inverse_masses(), reel, chain
        return (self.chain.rest_lengths(reel), self.chain.inverse_masses(reel),
                self.chain.segment.sum() + reel, self.chain.with_anchor(reel))

    def _length_of(self, rest_last):
        """Deployed length when the shuttle-side link has rest length rest_last."""
        if self.method == "variable_mass":
            return rest_last * self.n_beads
        return self.chain.segment[:-1].sum() + rest_last

    def reel_state(self, t, y):
        """(s, l, l') at this instant: s is b (anchor) or l (variable_mass)."""
        return self.once("reel_state", t, y, lambda: self._reel_state(t, y))

    def _reel_state(self, t, y):
        q, dq, reel = self.split(y)
        mode = self.control.mode
        arc = self.arc
        if mode == "none" or (self.holding and arc.free):
            return reel, self._layout(reel)[2], 0.0
        if arc.rate_arc:
            return reel, self._layout(reel)[2], arc.rate(t)
        if arc.tension_arc:
            return self._tension_reel(t, y, q, dq, self.limits.bound(arc.code))
        if mode == "length_rate":
            rest, _, length, _ = self._layout(reel)
            read = length if self.arrival_length is None else self.arrival_length
            inp = self._control_input(t, y, read, 0.0, self._shuttle_tension(q, rest))
            return reel, length, float(self.control.length_rate(inp))
        return self._tension_reel(t, y, q, dq)

    def _tension_reel(self, t, y, q, dq, tension=None):
        """The reel under a commanded tension T: rest_N = L_N EA / (EA + T).

        The law sees the lagged reel rate y[-1]. The raw l' returned is bead N's
        radial rate times EA / (EA + T) (times N for the variable mass method),
        leaving out the strain-rate term of relative size T'/EA (docs/control.md).
        T depends on l only through lambda, so three fixed-point passes converge to
        round-off (each contracts by ~L_N / (L EA) * dT/dlambda ~ 1e-3).
        """
        ea = self.system.axial_stiffness
        per = self.n_beads if self.method == "variable_mass" else 1.0
        length_n, rate_n = q[2, -1], dq[2, -1]
        if tension is not None:  # a tension held at a limit
            factor = ea / (ea + tension)
        else:
            inp = self._control_input(t, y, self._nominal_length(), y[-1])
            for _ in range(3):
                factor = ea / (ea + self.control.tension(inp))
                inp.length = self._length_of(length_n * factor)
            factor = ea / (ea + self.control.tension(inp))
        length = self._length_of(length_n * factor)
        reel = length if self.method == "variable_mass" else length_n * factor - self.chain.segment[-1]
        return reel, length, rate_n * factor * per

    def _nominal_length(self):
        if self.method == "variable_mass":
            return self.chain.length
        return self.chain.segment.sum()

    def _control_input(self, t, y, length, length_rate, tension0=np.nan) -> ControlInput:
        angles = self.once("law_angles", None, y, lambda: self._law_angles(y))
        return ControlInput(t, length, length_rate, *angles[:4], float(tension0), *angles[4:])

    def _law_angles(self, y):
        """theta, theta', phi, phi' and the exit angles and rates the law reads."""
        r, dr = self.link_vectors(y)
        theta, phi, dtheta, dphi = libration_angles(r.sum(axis=0), dr.sum(axis=0))
        q, dq, _ = self.split(y)
        # the exit direction at O: the shuttle-side link's
        tangent = link_direction(q[0, -1], q[1, -1], dq[0, -1], dq[1, -1])
        exits = exit_angles(*tangent, float(theta), float(phi), float(dtheta), float(dphi))
        return (float(theta), float(dtheta), float(phi), float(dphi), *map(float, exits))

    def _shuttle_tension(self, q, rest):
        """The tension of the shuttle-side link, for rest lengths `rest`."""
        return link_tensions(q[2, -1:], rest[-1:], self.system.axial_stiffness, self.slack)[0]

    def control_input(self, t, y) -> ControlInput:
        """The measured state the law reads at (t, y) (tension0 nan under a tension law:
        it is the law's output)."""
        reel, length, lrate = self.reel_state(t, y)
        tension0 = np.nan
        if self.control.mode != "tension" or self.holding or self.arc.rate_arc:
            tension0 = self._shuttle_tension(self.split(y)[0], self._layout(reel)[0])
        return self._control_input(t, y, length, lrate, tension0)

    # -- equations ------------------------------------------------------------
    def rhs(self, t, y):
        q, dq, _ = self.split(y)
        reel, _, lrate = self.reel_state(t, y)
        rest, inv_mass, _, _ = self._layout(reel)
        omega = self.system.omega
        if self._env.keplerian:  # the circular terms at the frame's rate, then the rest
            omega, accel, n3 = self._env.frame_motion(t)
        acc = bead_chain_accelerations(
            q, dq, rest, inv_mass, self.system.axial_stiffness,
            omega, self.system.gravity, self._orbiting, self.slack)
        if self._env.keplerian:
            acc = acc + kepler_link_accelerations(q, n3 - omega * omega, accel)
        if self.damping:
            acc = acc + damping_link_accelerations(
                q, inv_mass, self._damping_tensions(q, dq, rest, lrate))
        if self.forces:
            pos, vel = self.bead_states(y)
            acc = acc + link_force_accelerations(
                q, inv_mass, bead_forces(t, pos, vel, rest, self.forces))
        if not self._orbiting:
            acc = self._constrain_subsatellite(q, dq, acc, inv_mass[0])
        if self._lagged():
            lrate = (lrate - y[-1]) / self.rate_filter  # the lagged reel rate
        return np.concatenate([dq.ravel(), acc.ravel(), [lrate]])

    # -- checkpoints (models/base.py, rule 14) ------------------------------------
    def checkpoint_state(self) -> dict:
        """What events change: the chain's springs and anchor, whether l_f is held, and
        the reel's arc (control/limits.py)."""
        return {"segment": self.chain.segment.copy(), "anchor": float(self.chain.anchor),
                "holding": bool(self.holding), "arc": rl.arc_numbers(self.arc)}

    def restore_state(self, state: dict) -> None:
        self.chain = BeadChain(np.array(state["segment"], dtype=float), float(state["anchor"]),
                               self.chain.subsatellite_mass, self.chain.tether_density)
        self.holding = bool(state["holding"])
        self.arc = rl.arc_from_numbers(state.get("arc"))

    def _damping_tensions(self, q, dq, rest, lrate):
        """c eps' of each link at reel rate l' (reference.damping_tensions)."""
        rest_rate = np.zeros(self.n_beads)
        if self.method == "variable_mass":
            rest_rate[:] = lrate / self.n_beads
        else:
            rest_rate[-1] = lrate  # b' = l': the reel changes link N only
        return damping_tensions(q[2], dq[2], rest, rest_rate, self.system.axial_stiffness,
                                self.damping, self.slack)

    def _lagged(self) -> bool:
        """Whether the last state element is the lagged reel rate (else it is s)."""
        return self.control.mode == "tension" and not self.holding and not self.arc.rate_arc

    # -- reel limits (control/limits.py) -----------------------------------------
    def lagged_rate(self, t, y) -> float:
        """The reel rate a tension law sees (nan under another law)."""
        if self.control.mode != "tension":
            return float("nan")
        return self.arc.lagged(t, self.rate_filter) if self.arc.rate_arc else float(y[-1])

    def rate_command(self, t, y) -> float:
        """The reel rate a length-rate law commands (0 once it holds l_f; nan otherwise)."""
        if self.control.mode != "length_rate":
            return float("nan")
        if self.holding:
            return 0.0
        return float(self.control.length_rate(self._rate_input(t, y)))

    def _rate_input(self, t, y):
        """What a length-rate law reads at (t, y): l from the reel variable."""
        reel, length, _ = self.reel_state(t, y)
        q = self.split(y)[0]
        tension0 = self._shuttle_tension(q, self._layout(reel)[0]) if not self.arc.tension_arc \
            else self.limits.bound(self.arc.code)
        return self._control_input(t, y, length, 0.0, tension0)

    def tension_command(self, t, y) -> float:
        """The tension at O a tension law commands at the reel's length (nan otherwise)."""
        if self.control.mode != "tension":
            return float("nan")
        length = self.reel_state(t, y)[1]
        inp = self._control_input(t, y, length, self.lagged_rate(t, y))
        return float(self.control.tension(inp))

    def _rate_law_derivative(self, t, y, rate) -> float:
        """dc/dt of a length-rate law of t and l along the motion (central difference
        over +-fd_step; scenario_limits refuses an acceleration limit for other laws)."""
        inp = self._rate_input(t, y)
        length, h = inp.length, self.fd_step
        inp.t, inp.length = t + h, length + h * rate
        up = self.control.length_rate(inp)
        inp.t, inp.length = t - h, length - h * rate
        return (up - self.control.length_rate(inp)) / (2.0 * h)

    def _reel_quantities(self, t, y):
        """(l', l'' or nan where the reel's acceleration is not known, the tension at O)."""
        reel, _, rate = self.reel_state(t, y)
        arc = self.arc
        if arc.tension_arc:
            return rate, np.nan, self.limits.bound(arc.code)
        if self._lagged():
            return rate, np.nan, self.tension_command(t, y)
        tension = self._shuttle_tension(self.split(y)[0], self._layout(reel)[0])
        if arc.rate_arc:
            return rate, arc.accel, tension
        accel = np.nan
        if self.limits.max_acceleration is not None:
            accel = self._rate_law_derivative(t, y, rate)
        return rate, accel, tension

    def _limit_g(self, t, y):
        """reel_limit's g: the largest violation of a limit the arc does not hold."""
        rate, accel, tension = self._reel_quantities(t, y)
        return rl.worst(rl.violations(self.limits, rate, accel, tension, self.arc.code))

    def _release_g(self, t, y) -> float:
        """reel_release's g: > 0 while the free law would take the reel beyond the limit."""
        arc = self.arc
        rate = self.reel_state(t, y)[2]
        g = rl.commanded_release(self.limits, arc, self.control.mode, rate,
                                 lambda: self.rate_command(t, y),
                                 lambda: self.tension_command(t, y))
        if g is not None:
            return g
        # at max_speed: the rate the free law would give is back inside
        q, dq, _ = self.split(y)
        free = self._tension_reel(t, np.concatenate([y[:-1], [self.lagged_rate(t, y)]]), q, dq)[2]
        vmax = self.limits.max_speed
        return arc.sign * free - vmax + rl.NOISE * vmax

    def _switch(self, arc, t, y):
        """y for the arc `arc` from the current one (the last element: s or the lagged rate)."""
        reel, _, _ = self.reel_state(t, y)
        lag = self.lagged_rate(t, y)
        if self.control.mode == "tension" and arc.rate_arc:
            arc = rl.Arc(arc.code, arc.sign, arc.t0, arc.rate0, arc.accel, lag)
        self.arc = arc
        last = lag if self._lagged() else reel
        return np.concatenate([y[:-1], [last]])

    def _enter(self, code, t, y, rate_before=None):
        """Saturate at limit `code` from state y at t (rate_before: the reel's rate
        before a release, which it keeps)."""
        rate, accel, _ = self._reel_quantities(t, y)
        if rate_before is not None:
            rate = rate_before
        sign = rl.sign_of(code, rate, accel)
        if code == rl.MAX_ACCELERATION and self.control.mode == "length_rate":
            c = self.rate_command(t, y)  # the reel accelerates toward the command
            sign = sign if c == rate else (1.0 if c > rate else -1.0)
        if code == rl.MAX_SPEED:
            arc = rl.Arc(code, sign, t, sign * self.limits.max_speed)
        elif code == rl.MAX_ACCELERATION:
            arc = rl.Arc(code, sign, t, rate, sign * self.limits.max_acceleration)
        else:
            arc = rl.Arc(code, sign, t, rate)
        return self._switch(arc, t, y)

    def _release(self, t, y):
        """Back to the free law; straight into another limit if the free law violates it."""
        old = self.arc
        released, started, rate_before = self.arc.code, self.arc.t0, self.reel_state(t, y)[2]
        y = self._switch(rl.Arc(), t, y)
        if self.holding:
            return y  # a reel that stopped at l_f holds it
        if t == started:
            return y  # an arc of no duration (a command that jumps): no new one at once
        # another bound the free law is beyond (not the one just released: at the
        # release instant its violation is zero to round-off, and shrinking)
        quantities = self._reel_quantities(t, y)[:3]
        code, g = rl.worst(rl.violations(self.limits, *quantities, released))
        if g > 0.0:
            return self._enter(code, t, y, rate_before)
        sign = rl.turned_back(self.limits, old, quantities[1])
        if sign != 0.0:
            return self._switch(rl.Arc(rl.MAX_ACCELERATION, sign, t, rate_before,
                                       sign * self.limits.max_acceleration), t, y)
        return y

    def _final_length_target(self):
        """(arrival length, direction) while the final_length event is watched, else None."""
        lf = getattr(self.control, "final_length", None)
        mode = self.control.mode
        if (lf is None or self.holding or mode == "none"
                or not (mode == "length_rate" or self.stop_at_final_length)):
            return None
        direction = self.direction or -1
        return self.control.arrival_length(direction), direction

    def _together_with_final_length(self, t, y) -> bool:
        """Whether a reel switch located at t falls together with the final_length event
        (within the roots' tolerance, control/limits.py falls_together)."""
        target = self._final_length_target()
        if target is None or not self.limits.any:
            return False
        arrive, direction = target
        _, length, rate = self.reel_state(t, y)
        return rl.falls_together(direction * (arrive - length), rate, t)

    def _arrival_reading(self, t, y):
        """Where the law is read as the reel reaches l_f (GalerkinModel._arrival_reading):
        None, or next to l_f on the side the reel comes from where a free reel under
        max_acceleration has its final_length root at or past l_f."""
        target = self._final_length_target()
        if (target is None or self.limits.max_acceleration is None or not self.arc.free
                or self.control.mode != "length_rate"):
            return None
        arrive, direction = target
        if direction * (arrive - self.reel_state(t, y)[1]) > 0.0:  # not there yet
            return None
        return rl.arriving_side(arrive, direction)

    def _arriving_rate(self, t, y) -> float:
        """The reel's rate as it reaches l_f (_arrival_reading)."""
        near = self._arrival_reading(t, y)
        if near is None:
            return self.reel_state(t, y)[2]
        inp = self._rate_input(t, y)
        inp.length = near
        return float(self.control.length_rate(inp))

    def _beyond_after_topology(self, t, y, record):
        """A free reel's rate jumps with link N at a bead removal or addition; if the jump
        takes it beyond a bound, the reel saturates there (no crossing to locate)."""
        if not self.limits.any or self.holding:
            return y, record
        code, g = self._limit_g(t, y)
        if g > 0.0:
            y = self._enter(code, t, y)
            record = record | {"reel_saturated": self.arc.code}
        return y, record

    def initial_events(self) -> list[dict]:
        """A reel saturated from t = 0 (models/base.py, rule 15)."""
        if self.limits.any and self.control.mode != "none" and self._start.code != rl.FREE:
            return [{"event": "reel_limit", "reel_saturated": self._start.code}]
        return []

    def _start_arc(self, y):
        """The arc at t = 0 (GalerkinModel._start_arc)."""
        if self.control.mode == "length_rate" and self.limits.max_acceleration is not None:
            c = self.rate_command(0.0, y)
            if c != self.initial_rate:
                sign = 1.0 if c > self.initial_rate else -1.0
                self.arc = rl.Arc(rl.MAX_ACCELERATION, sign, 0.0, self.initial_rate,
                                  sign * self.limits.max_acceleration)
        code, g = self._limit_g(0.0, y)
        return self._enter(code, 0.0, y) if g > 0.0 else y

    def compiled_problem(self, coordinates: str = "native"):
        """The current layout's equations for the compiled methods (problem.py)."""
        from .problem import compiled_problem
        return compiled_problem(self, coordinates)

    @staticmethod
    def _constrain_subsatellite(q, dq, acc, inv_m1):
        """The simplified system: the subsatellite moves only along the vertical Y.

        A constraint force F Z_hat on bead 1 enters only link 1's equation (15), as
        F/m_1. Each link's coordinate accelerations are the exact projection of its
        Cartesian acceleration, so Z_1'' = sum_i r_i''.Z_hat + F/m_1 = 0 fixes F; the
        same holds for X (the motion stays planar and on the vertical).
        """
        dd = link_accelerations(q, dq, acc)  # (N, 3): r_i'' for the free chain
        total = dd.sum(axis=0)
        force = np.array([-total[0], 0.0, -total[2]])  # F / m_1 cancels X and Z
        e, e_a, e_b = link_basis(q[0, 0], q[1, 0])
        length, cb = q[2, 0], np.cos(q[1, 0])
        acc = acc.copy()
        acc[0, 0] += force @ e_a / (length * cb * cb)
        acc[1, 0] += force @ e_b / length
        acc[2, 0] += force @ e
        return acc

    def length_rate(self, t, y) -> float:
        return self.reel_state(t, y)[2]

    def events(self) -> list[Event]:
        evs = []
        mode = self.control.mode
        if mode == "none" or (self.holding and self.arc.free):
            return evs
        if self.method in ("anchor", "remesh"):
            if self.direction < 0 and self.n_beads > 1:
                evs.append(Event("bead_removal", lambda t, y: self.reel_state(t, y)[0], True, -1.0))
            if self.direction > 0:
                evs.append(Event("bead_addition",
                                 lambda t, y: self.reel_state(t, y)[0] - self.segment_length,
                                 True, 1.0))
        if self.limits.any:
            if not self.holding:
                evs.append(Event("reel_limit", lambda t, y: self._limit_g(t, y)[1], True, 1.0))
            if not self.arc.free:
                evs.append(Event("reel_release", self._release_g, True, -1.0))
        lf = self.control.final_length
        if self.holding:
            return evs
        if lf is not None and (mode == "length_rate" or self.stop_at_final_length):
            arrive = self.control.arrival_length(self.direction or -1)
            evs.append(Event("final_length", lambda t, y: self.reel_state(t, y)[1] - arrive,
                             True, 0.0))
        return evs

    def apply_event(self, name, t, y) -> EventOutcome:
        if name in ("reel_limit", "reel_release") and self._together_with_final_length(t, y):
            # the final_length event wins (GalerkinModel.apply_event): the state there
            # is the one the arc in force reached
            out = self.apply_event("final_length", t, y)
            return EventOutcome(out.state, {"event": "final_length"} | out.record,
                                out.end_status, out.following)
        if name == "reel_limit":
            y = self._enter(self._limit_g(t, y)[0], t, y)
            return EventOutcome(y, {"reel_saturated": self.arc.code})
        if name == "reel_release":
            y = self._release(t, y)
            return EventOutcome(y, {"reel_saturated": self.arc.code})
        if name in ("bead_removal", "bead_addition"):
            n_before = self.n_beads
            y, record = (self._remove_bead if name == "bead_removal" else self._add_bead)(t, y)
            n_removed = self.n_beads
            y, following = self._remeshed(t, y)
            if following:  # the row of the removal/addition itself, before the remesh
                record = record | {"n_before": n_before, "n_after": n_removed}
            return EventOutcome(*self._beyond_after_topology(t, y, record), following=following)
        if name == "final_length":
            if self.stop_at_final_length:
                self.arrival_length = self._arrival_reading(t, y)  # the stop's sample
                return EventOutcome(None, {}, "final_length")
            reel = self.reel_state(t, y)[0]
            record = {}
            if (self.method in ("anchor", "remesh") and self.direction > 0
                    and reel >= self.segment_length * (1.0 - 1e-9)):
                # l_f is a whole number of springs: the addition due at the same instant
                y, record = self._add_bead(t, y)
                y, following = self._remeshed(t, y)
                reel = self.reel_state(t, y)[0]
            else:
                following = ()
            rate = self._arriving_rate(t, y)  # with max_acceleration it brakes from it
            self.holding = True  # the law holds l_f from here on
            self.arc = rl.Arc()
            if self.limits.max_acceleration is not None and rate != 0.0:
                sign = -1.0 if rate > 0 else 1.0  # it brakes at the limit
                self.arc = rl.Arc(rl.MAX_ACCELERATION, sign, t, rate,
                                  sign * self.limits.max_acceleration)
                record = record | {"reel_saturated": self.arc.code}
            return EventOutcome(np.concatenate([y[:-1], [reel]]), record, following=following)
        return EventOutcome(None, {}, name)

    def _remeshed(self, t, y):
        """The remesh method after a removal or addition (remesh.py): links split while
        fewer than min_beads remain, or one pair merged after an addition; (y, records
        of the bead_split / bead_merge events). Other methods: y unchanged, no records."""
        records = []
        while self.method == "remesh":
            seg = self.chain.segment
            if self.n_beads < self.min_beads:
                name, index = "bead_split", remesh.split_index(seg)
            elif self.direction > 0 and self.n_beads > self.min_beads and not records:
                name, index = "bead_merge", remesh.merge_index(seg, self.max_link_length)
            else:
                break
            if index is None:
                break
            y, record = self._rediscretised(t, y, name, index)
            records.append(record)
        return y, tuple(records)

    def _rediscretised(self, t, y, name, index):
        """One split of link `index` or merge at bead `index`; (y, its event record)."""
        n_before = self.n_beads
        reel, length_before, _ = self.reel_state(t, y)
        chain = self.chain.with_anchor(reel)
        ke0, p0 = self._energy_momentum(y, chain)
        pos, vel = self.bead_states(y)
        change = remesh.split if name == "bead_split" else remesh.merge
        pos, vel, seg = change(pos, vel, chain, index)
        self.chain = BeadChain(seg, self.chain.anchor, chain.subsatellite_mass,
                               chain.tether_density)
        r, dr = positions_to_links(pos, vel)
        alpha, beta, length, da, db, dl = cartesian_to_links(r, dr)
        y_new = self.pack(np.stack([alpha, beta, length]), np.stack([da, db, dl]), y[-1])
        reel_new, length_after, _ = self.reel_state(t, y_new)
        ke1, p1 = self._energy_momentum(y_new, self._layout(reel_new)[3])
        bead = index + 2 if name == "bead_split" else index + 1  # counted from 1
        return y_new, {"time": t, "event": name, "n_before": n_before,
                       "n_after": self.n_beads, "bead": bead, "delta_kinetic": ke1 - ke0,
                       "delta_momentum": float(np.linalg.norm(p1 - p0)),
                       "delta_length": length_after - length_before}

    def _energy_momentum(self, y, chain):
        pos, vel = self.bead_states(y)
        mass = chain.masses()
        return (0.5 * float(np.sum(mass * np.einsum("ij,ij->i", vel, vel))),
                (mass[:, None] * vel).sum(axis=0))

    def _remove_bead(self, t, y):
        """Bead N leaves at b = 0; the former bead N-1 becomes bead N (Eq. 12).

        Positions and velocities of every remaining bead are kept exactly: the new
        N-th link vector is the old R_{N-1}. Its rest length keeps the strain of
        the old N-th link, so the shuttle-end tension is continuous (Eq. 12c-d).
        """
        def remove(pos, vel, reel, strain, length_n, lrate):
            seg = self.chain.segment[:-1].copy()
            anchor = np.linalg.norm(pos[-2]) / (1.0 + strain) - seg[-1]
            return pos[:-1], vel[:-1], seg, anchor, self.n_beads
        return self._change_topology(t, y, remove)

    def _add_bead(self, t, y):
        """A new bead appears at the anchor point when b reaches one link length.

        It sits on the shuttle-side link at the stretched distance b (1 + s); the
        anchor segment becomes the new bead's spring (rest b) and the new anchor is 0.
        Both springs keep the strain s, so tensions and all positions are continuous.
        Its velocity is that of the tether material there: turning with the link, and
        moving out along it at l' (1 + s), the rate that keeps the strain of the new
        shuttle-side link (whose rest length now grows at l') and leaves the old link N,
        of fixed rest length now, at its length.
        """
        def add(pos, vel, reel, strain, length_n, lrate):
            frac = reel * (1.0 + strain) / length_n
            e = pos[-1] / length_n
            v_new = frac * vel[-1] + (lrate * (1.0 + strain) - frac * (vel[-1] @ e)) * e
            seg = np.concatenate([self.chain.segment, [reel]])
            return (np.vstack([pos, frac * pos[-1]]), np.vstack([vel, v_new]), seg,
                    0.0, self.n_beads + 1)
        return self._change_topology(t, y, add)

    def _change_topology(self, t, y, change):
        """Apply a bead removal/addition `change` to the chain; record what it does to
        the kinetic energy, momentum and deployed length: (new state, record)."""
        reel, length_before, lrate = self.reel_state(t, y)
        q, _, _ = self.split(y)
        old_chain = self.chain.with_anchor(reel)
        ke0, p0 = self._energy_momentum(y, old_chain)
        pos, vel = self.bead_states(y)
        rest_old = old_chain.rest_lengths()[-1]
        strain = (q[2, -1] - rest_old) / rest_old
        new_pos, new_vel, seg, anchor, bead = change(pos, vel, reel, strain, q[2, -1], lrate)
        self.chain = BeadChain(seg, 0.0, old_chain.subsatellite_mass, old_chain.tether_density)
        r, dr = positions_to_links(new_pos, new_vel)
        alpha, beta, length, da, db, dl = cartesian_to_links(r, dr)
        last = y[-1] if self._lagged() else anchor  # the lagged rate carries over
        y_new = self.pack(np.stack([alpha, beta, length]), np.stack([da, db, dl]), last)
        reel_new, length_after, _ = self.reel_state(t, y_new)
        ke1, p1 = self._energy_momentum(y_new, self._layout(reel_new)[3])
        return y_new, {"bead": bead, "delta_kinetic": ke1 - ke0,
                       "delta_momentum": float(np.linalg.norm(p1 - p0)),
                       "delta_length": length_after - length_before}

    def diverged(self, y) -> bool:
        q, dq, b = self.split(y)
        return (not np.all(np.isfinite(y))) or bool(np.any(np.abs(q[2]) > self.divergence_length))

    def compression_tolerance(self, length) -> float:
        """How much shorter than its rest length a link may read at deployed length l
        before it counts as compressed (COMPRESSION_MARGIN)."""
        return self.compression[0] * length + self.compression[1]

    def left_regime(self, t, y) -> str | None:
        """Without slack: the most compressed link beyond compression_tolerance, named
        (counted from the subsatellite, with its distance from O) with its strain."""
        if self.slack or not np.all(np.isfinite(y)):
            return None
        q, _, _ = self.split(y)
        reel, length, _ = self.reel_state(t, y)
        rest, _, _, chain = self._layout(reel)
        stretch = q[2] - rest
        beyond = stretch < -self.compression_tolerance(length)
        if not np.any(beyond):
            return None
        i = int(np.argmin(np.where(beyond, stretch / rest, np.inf)))
        where = chain.material_coordinates()[i] - 0.5 * rest[i]  # its middle, from O
        return (f"link {i + 1} of {self.n_beads} (counted from the subsatellite, "
                f"{where / 1e3:.4g} km from O) compressed to strain {stretch[i] / rest[i]:.2e} "
                f"at t = {t:.6g} s; set model.slack = true to allow slack links")

    # -- geometry and observables ---------------------------------------------
    def link_vectors(self, y):
        return self.once("link_vectors", None, y, lambda: self._link_vectors(y))

    def _link_vectors(self, y):
        q, dq, _ = self.split(y)
        return links_to_cartesian(q[0], q[1], q[2], dq[0], dq[1], dq[2])

    def bead_states(self, y):
        """Bead positions and velocities in LVLH, bead 0 the subsatellite."""
        r, dr = self.link_vectors(y)
        return bead_positions(r), bead_positions(dr)

    def tensions(self, y, t=0.0):
        """Each link's tension: EA eps, plus c eps' with damping."""
        q, dq, _ = self.split(y)
        reel, _, lrate = self.reel_state(t, y)
        rest = self._layout(reel)[0]
        tension = link_tensions(q[2], rest, self.system.axial_stiffness, self.slack)
        if self.damping:
            tension = tension + self._damping_tensions(q, dq, rest, lrate)
        return tension

    def dissipation(self, t, y) -> float:
        """The power the tether's damping dissipates (W): sum of c eps'^2 rest over the
        links (the damping tension c eps' times the stretch rate rest eps')."""
        if not self.damping:
            return 0.0
        q, dq, _ = self.split(y)
        reel, _, lrate = self.reel_state(t, y)
        rest = self._layout(reel)[0]
        extra = self._damping_tensions(q, dq, rest, lrate)
        return float(np.sum(extra * extra * rest) / self.damping)

    def observables(self, t, y) -> dict:
        with self.output_row(t, y):  # the law's inputs and the outputs read one geometry
            return self._observables(t, y)

    def _observables(self, t, y) -> dict:
        q, dq, _ = self.split(y)
        reel, length, lrate = self.reel_state(t, y)
        rest, _, _, chain = self._layout(reel)
        pos, vel = self.bead_states(y)
        theta, phi = libration_angles(pos[0])
        x_b, y_b, z_b = body_axes(theta, phi)
        mid = self._material_point(pos, chain, 0.5 * length)
        tension0 = float(link_tensions(q[2, -1:], rest[-1:], self.system.axial_stiffness,
                                       self.slack)[0])
        if self.damping:
            tension0 = tension0 + float(self._damping_tensions(q, dq, rest, lrate)[-1])
        return {
            "length": length,
            "length_rate": lrate,
            "theta": float(theta),
            "phi": float(phi),
            "u_mid": float(mid @ x_b),
            "w_mid": float(mid @ z_b),
            "v_end": float(np.linalg.norm(pos[0]) - length),
            "tension0": tension0,
            "tension0_nd": tension0 / self.system.tension_scale(self.max_length),
            "n_beads": self.n_beads,
            "jacobi": self.jacobi(t, y),
            "bead_position": pos,
            "bead_velocity": vel,
            "bead_mass": chain.masses(),
            "link_rest_length": rest,
            "reel_saturated": self.arc.code,
            "reel_rate_command": self.rate_command(t, y),
            "reel_tension_command": self.tension_command(t, y),
            "reel_tension": tension0,
        }

    @staticmethod
    def _material_point(pos, chain, s):
        """Position of the material point at undeformed arc length s from O.

        Each spring stretches uniformly, so the point lies on the straight link
        at the same fraction of its rest length.
        """
        coord = chain.material_coordinates()  # decreasing, bead 0 at l
        outer = np.concatenate([pos, np.zeros((1, 3))])  # bead N+1 is O
        coord = np.concatenate([coord, [0.0]])
        j = int(np.searchsorted(-coord, -s))  # first bead with coord <= s
        j = min(max(j, 1), len(coord) - 1)
        s0, s1 = coord[j], coord[j - 1]
        f = (s - s0) / (s1 - s0)
        return outer[j] + f * (outer[j - 1] - outer[j])

    def jacobi(self, t, y) -> float:
        """Jacobi integral: relative kinetic + effective potential + elastic energy.

        An invariant only at constant length without control or added forces (they
        do work), on the circular orbit (the Keplerian frame's rate varies); nan
        otherwise. With damping it falls at the rate `dissipation`.
        """
        if self.control.mode != "none" or self.forces or self._env.keplerian:
            return float("nan")
        q, dq, b = self.split(y)
        pos, vel = self.bead_states(y)
        mass = self.chain.masses(b)
        kinetic = 0.5 * np.sum(mass * np.einsum("ij,ij->i", vel, vel))
        if self._orbiting:
            w2 = self.system.omega ** 2
            potential = 0.5 * w2 * np.sum(mass * (pos[:, 0] ** 2 - 3.0 * pos[:, 1] ** 2))
        else:
            potential = -self.system.gravity * np.sum(mass * pos[:, 1])
        rest = self.chain.rest_lengths(b)
        stretch = q[2] - rest
        if self.slack:
            stretch = np.maximum(stretch, 0.0)
        elastic = 0.5 * np.sum(self.system.axial_stiffness / rest * stretch ** 2)
        return float(kinetic + potential + elastic)

    def describe(self) -> dict:
        return {"model_kind": "bead", "slack": int(self.slack),
                "forces": describe_forces(self.forces)} | self.limits.describe()
