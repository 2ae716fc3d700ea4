"""The hybrid continuous tether discretised by Galerkin's method (Eqs. 1-10).

State vector (n lateral, nl longitudinal modes, N = 2 + 2 n + nl):

    [theta, phi, A_1..n, B_1..nl, C_1..n,  their N rates,  l  (, l')]

l' is a state (`rate_state`) when the control law commands the tension (Eq. 8a
then fixes l'') and on a tension-limited arc of a length-rate law. With no
control l stays constant; with a length-rate law
dl/dt = law(...) and l'' (needed by the reeling kinematics) is the derivative
of the law along the trajectory, taken by a central difference of the law
over +-fd_step seconds of the current motion (exact for laws linear in time).

u = sum A_i sin(i pi y / l), w = sum C_i sin(i pi y / l),
v = v_s(y, l) + sum B_i (y / l)^i. See docs/galerkin_model.md.
"""
from __future__ import annotations

import numpy as np

from ...control import limits as rl
from ...control.base import ControlInput, ControlLaw, NoControl
from ...environment import describe_forces, make_environment
from ...environment.compiled import compiled_forces
from ...frame import body_axes
from ...system import System
from ..base import REEL_OUTPUTS, Event, EventOutcome, Output, TetherModel
from ..row_memo import RowMemo
from .basis import evaluate_shapes, make_basis
from .departures import (check_departures, check_setting, depart_basis, force_flags,
                         pull_along_axis, strong_tip)
from .departures_kernel import corrected_solve
from .departures_tip import strong_tip_solve
from .exit import exit_angles
from .kernel import _assemble, galerkin_solve
from .kernel_tables import galerkin_solve_tables, table_rows
from .reference import assemble, fields, split_coordinates, strain, strain_rate

N_TETHER_POINTS = 41

# The model describes a taut tether: a tension at O below zero (the reel pushing it)
# has left its physical regime. The tension there is the Eq. (8a) boundary force,
# the one the reel and the shuttle feel (observable tension0). The strain field along
# the tether is not used: a few-mode Galerkin representation fixes it only in the weak
# sense, and in the nonlinear retrievals of Figs. 7-10 it reads -1e-3 to -5e-3 at the
# quadrature node next to O (and -2e-4 in the mean at the end of Fig. 7) while the
# tension at O is +0.4 to +35 N: a criterion on it would end those runs on an artefact
# of the representation, not on a slack tether. Threshold: the integrator holds the
# states to rtol |y| + atol per step, so the strain at O carries about rtol + atol / l
# of integration error, a tension of EA (rtol + atol / l); below minus STRAIN_MARGIN
# times that it is not round-off (the margin covers the growth of the error over the
# steps: the global error of these runs stays below their local tolerance,
# benchmarks/RESULTS.md). At the scenarios' rtol 1e-8 that is -6 mN. Under a tension
# law the tension at O is the law's command (Eq. 8a), not a response of the tether:
# it is not checked (the Lyapunov law of Fig. 7 briefly commands -0.04 N near 1 km).
STRAIN_MARGIN = 10.0


class GalerkinModel(RowMemo, TetherModel):
    kind = "galerkin"
    outputs = (
        Output("tether_position", "m", "tether positions in LVLH at fixed material points",
               ("point", "axis"), role="tether_points"),
        Output("modal_A", "m", "modal coordinates of u", ("lateral_mode",)),
        Output("modal_B", "m", "modal coordinates of v", ("longitudinal_mode",)),
        Output("modal_C", "m", "modal coordinates of w", ("lateral_mode",)),
    ) + REEL_OUTPUTS

    def __init__(self, system: System, lateral_modes: int = 3, longitudinal_modes: int = 3,
                 nonlinear: bool = True, length: float = 20e3,
                 amplitude=(0.0, 0.0, 0.0), theta: float = 0.0, phi: float = 0.0,
                 theta_rate: float = 0.0, phi_rate: float = 0.0,
                 control: ControlLaw | None = None, max_length: float | None = None,
                 quadrature_order: int = 0, length_rate: float = 0.0,
                 stop_at_final_length: bool = False, min_length: float = 1.0,
                 fd_step: float = 1e-2, compiled: bool = True, forces=(),
                 tolerances: tuple[float, float] = (1e-8, 1e-11),
                 longitudinal_basis: str = "monomial", reel_limits=None, departures=()):
        self.system = system
        # approximations of the exact formulation, for docs/divergence.md (none: exact)
        self.departures = check_departures(departures)
        # the rod_modes basis: the rod's axial modes at the initial length
        tip_ratio = system.tether_density * float(length) / system.subsatellite_mass
        self.basis = make_basis(lateral_modes, longitudinal_modes, quadrature_order,
                                longitudinal_basis, tip_ratio)
        if self.departures:
            self.basis = depart_basis(self.basis, self.departures)
        self._force_departures = force_flags(self.departures)
        self._strong_tip = strong_tip(self.departures)
        self.env = make_environment(system)
        check_setting(self.departures, self.env.keplerian, bool(system.damping), bool(forces))
        self.forces = tuple(forces)  # added forces (environment/base.py, Force)
        self.damping = float(system.damping)  # Kelvin-Voigt c (N s), 0: none
        self._force_block = compiled_forces(self.forces)  # None: a force without one
        self.nonlinear = bool(nonlinear)
        self.control = control or NoControl()
        if self.control.mode not in ("none", "length_rate", "tension"):
            raise ValueError(f"unknown control mode {self.control.mode!r}")
        self.max_length = float(max_length or length)
        self.stop_at_final_length = bool(stop_at_final_length)
        self.min_length = float(min_length)
        self.fd_step = float(fd_step)
        self.compiled = bool(compiled)
        self.holding = False  # a length-rate law has reached l_f and holds it
        self.initial_length = float(length)
        rtol, atol = tolerances  # the run's: what left_regime counts as round-off
        self.strain_margin = (STRAIN_MARGIN * float(rtol), STRAIN_MARGIN * float(atol))
        self.limits = reel_limits or rl.ReelLimits()
        self.arc = rl.Arc()  # the reel's arc: free, or saturated at a limit
        self.arrival_length = None  # where the law is read at a final_length stop
        self.rate_state = self.tension_mode  # l' is a state (the layout's tail)
        self.initial_rate = float(length_rate)
        b = self.basis
        self._tables = (b.xi, b.w, b.phi, b.dphi, b.chi_phi, b.kap_phi, b.psi, b.dpsi,
                        b.chi_psi, b.kap_psi, b.w_psit, b.w_dpsit, b.psit_end, b.to_tilde,
                        b.psi_end)
        # the paper's monomials keep the LU of before (their results bitwise); the
        # other bases take M's closed-form solve with the fields as table products
        # (kernel_tables.py: the tables transposed, `rows`, after them)
        self._solver = galerkin_solve if b.longitudinal == "monomial" else galerkin_solve_tables
        self._rows = table_rows(b)
        self._solver_tables = (self._tables if self._solver is galerkin_solve
                               else self._tables + (self._rows,))
        self._params = (system.tether_density, system.subsatellite_mass,
                        system.axial_stiffness, self.nonlinear)
        if not self.env.librating:
            theta = phi = theta_rate = phi_rate = 0.0  # subsatellite held on the vertical
        n, nl = self.basis.n, self.basis.nl
        q = np.zeros(self.n_coordinates)
        q[0], q[1] = theta, phi
        ax, ay, az = (float(a) for a in amplitude)
        q[2], q[2 + n], q[2 + n + nl] = ax, ay, az
        dq = np.zeros(self.n_coordinates)
        dq[0], dq[1] = theta_rate, phi_rate
        tail = [float(length)] + ([float(length_rate)] if self.tension_mode else [])
        self._y0 = np.concatenate([q, dq, tail])
        xi_out = np.linspace(1.0, 0.0, N_TETHER_POINTS)
        self._xi_out = xi_out
        self._phi_out, self._psi_out = evaluate_shapes(self.basis, xi_out)
        self._mid = np.sin(np.arange(1, n + 1) * np.pi / 2)
        self._k_pi = np.arange(1, n + 1) * np.pi
        if self.limits.any and self.control.mode != "none":
            self._y0 = self._start_arc(self._y0)
        self._start = self.arc  # the arc at t = 0

    # -- state layout ----------------------------------------------------------
    @property
    def n_coordinates(self) -> int:
        return 2 + self.basis.n_modal

    @property
    def tension_mode(self) -> bool:
        return self.control.mode == "tension"

    @property
    def n_states(self) -> int:
        return 2 * self.n_coordinates + (2 if self.rate_state else 1)

    def split(self, y):
        """(q, dq, l, l_state_rate or None)."""
        N = self.n_coordinates
        return y[:N], y[N:2 * N], y[2 * N], (y[2 * N + 1] if self.rate_state else None)

    def modal(self, y):
        """(A, B, C) modal coordinates (metres)."""
        return self.once("modal", None, y, lambda: split_coordinates(
            self.basis, y[:self.n_coordinates])[2:])

    def initial_state(self) -> np.ndarray:
        return self._y0.copy()

    # -- control ---------------------------------------------------------------
    def _input(self, t, q, dq, length, rate) -> ControlInput:
        inp = ControlInput(t, float(length), float(rate), float(q[0]), float(dq[0]),
                           float(q[1]), float(dq[1]))
        if self.tension_mode:  # under a rate law, l' (in the exit rates) is the law's output
            b = self.basis
            (inp.exit_in_plane, inp.exit_out_of_plane, inp.exit_in_plane_rate,
             inp.exit_out_of_plane_rate) = map(float, exit_angles(
                np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(dq, dtype=float),
                b.n, b.nl, float(length), float(rate),
                np.ascontiguousarray(b.dpsi_start, dtype=float)))
        return inp

    def length_rate(self, t, y) -> float:
        q, dq, length, lstate = self.split(y)
        mode = self.control.mode
        if mode == "none" or (self.holding and self.arc.free):
            return 0.0
        if self.rate_state:
            return float(lstate)
        if self.arc.rate_arc:
            return self.arc.rate(t)
        if self.arrival_length is not None:  # stopped at l_f: the stop's sample
            length = self.arrival_length
        return float(self.control.length_rate(self._input(t, q, dq, length, 0.0)))

    def rate_command(self, t, y) -> float:
        """The reel rate a length-rate law commands (0 once it holds l_f; nan otherwise)."""
        if self.control.mode != "length_rate":
            return float("nan")
        if self.holding:
            return 0.0
        q, dq, length, _ = self.split(y)
        return float(self.control.length_rate(self._input(t, q, dq, length, 0.0)))

    def tension_command(self, t, y) -> float:
        """The tension at O a tension law commands (nan under another law)."""
        if self.control.mode != "tension":
            return float("nan")
        return self.once("tension_command", t, y, lambda: self._tension_command(t, y))

    def _tension_command(self, t, y) -> float:
        q, dq, length, lstate = self.split(y)
        return float(self.control.tension(self._input(t, q, dq, length, lstate)))

    def _law_derivative(self, t, q, dq, length, rate, ddth, ddph):
        """d/dt of the commanded length rate along the motion.

        A central difference over +-fd_step; where the law has a kink inside the
        window (the two one-sided differences disagree) the backward one is used,
        so a law that switches (a reel stopping at l_f) does not produce an l''
        spike before the switch: the switch itself is the final_length event.
        """
        h = self.fd_step
        law = self.control.length_rate

        def at(s):
            return law(ControlInput(t + s, length + s * rate, 0.0, q[0] + s * dq[0],
                                    dq[0] + s * ddth, q[1] + s * dq[1], dq[1] + s * ddph))
        f0 = at(0.0)
        forward, backward = (at(h) - f0) / h, (f0 - at(-h)) / h
        scale = max(abs(forward), abs(backward))
        if abs(forward - backward) > 1e-3 * scale + 1e-9:
            return backward
        return 0.5 * (forward + backward)

    def _reel_pull_y(self, y) -> float:
        """The y (body axis) share of the commanded tension at O, 1/|(u', 1, w')| there.

        The reel pulls along the tether, whose direction at O is (u_y, 1, w_y) (Eq. 5),
        so Eq. (8a) gets T_cmd / sqrt(1 + u_y^2 + w_y^2). A geometric nonlinearity: the
        linear model keeps the paper's T(0) along y. It matters because the laws' gain
        on length is weak: a slope of 0.07 at O costs 0.25 % of the pull, which the
        Lyapunov law answers with ~100 m of length (docs/galerkin_model.md).
        """
        if not self.nonlinear or pull_along_axis(self.departures):
            return 1.0
        return self.once("reel_pull_y", None, y, lambda: self._pull_y(y))

    def _pull_y(self, y) -> float:
        _, _, length, _ = self.split(y)
        A, _, C = self.modal(y)
        su = (self._k_pi @ A) / length
        sw = (self._k_pi @ C) / length
        return 1.0 / np.sqrt(1.0 + su * su + sw * sw)

    # -- equations -------------------------------------------------------------
    def _reference_solve(self, q, dq, length, rate, t=0.0):
        """The numpy reference (reference.py): z0, z1, h.zt0, h.zt1, k, r0 and the fields."""
        fl = fields(self.basis, self.env, q, dq, length, rate)
        M, f, g, (h, k, r0), _ = assemble(self.basis, self.env, self._params, q, dq, length,
                                          rate, fl, self.forces, t, self.damping)
        N = self.n_coordinates
        zt = np.zeros((N, 2))  # B part in the orthonormal (tilde) coordinates
        s = 0 if self.env.librating else 2
        zt[s:] = np.linalg.solve(M[s:, s:], -np.column_stack([f[s:], g[s:]]))
        n, nl = self.basis.n, self.basis.nl
        ib = slice(2 + n, 2 + n + nl)
        z = zt.copy()
        z[ib] = self.basis.to_tilde @ zt[ib]
        return z[:, 0], z[:, 1], h @ zt[:, 0], h @ zt[:, 1], k, r0

    def _modal_solve(self, q, dq, length, rate, t=0.0):
        if self._strong_tip and not self._force_departures:
            return strong_tip_solve(self.basis, self.env, self._params, q, dq, length, rate,
                                    self._exact_system(q, dq, length, rate))
        out = self._exact_modal_solve(q, dq, length, rate, t)
        if not self._force_departures:
            return out
        z0, z1, hz0, hz1, k, r0 = out
        z_exact = z0
        b = self.basis
        kind, _, omega, k1, k2, grav, librating = self.env.compiled_parameters()
        rho, mass, ea, _ = self._params
        z0, hz0 = corrected_solve(self._force_departures, b.xi, b.w, b.phi, b.dphi, b.psi,
                                  b.dpsi, b.w_psit, b.psit_end, b.to_tilde, b.psi_end,
                                  np.ascontiguousarray(q, dtype=float), float(length), rho,
                                  mass, ea, kind, omega, k1, k2, grav, librating, z0,
                                  float(hz0))
        if self._strong_tip:  # the tip row replaced, the force change kept
            return strong_tip_solve(self.basis, self.env, self._params, q, dq, length, rate,
                                    self._exact_system(q, dq, length, rate), z0 - z_exact)
        return z0, z1, hz0, hz1, k, r0

    def _exact_system(self, q, dq, length, rate):
        """The exact (M, f, g, h, k, r0) in the orthonormal v coordinates (strong_tip)."""
        if not self.compiled:
            M, f, g, (h, k, r0), _ = assemble(self.basis, self.env, self._params, q, dq,
                                              length, rate)
            return M, f, g, h, k, r0
        rho, mass, ea, nonlinear = self._params
        M, rhs, h, k, r0 = _assemble(*self._tables, np.ascontiguousarray(q, dtype=float),
                                     np.ascontiguousarray(dq, dtype=float), float(length),
                                     float(rate), rho, mass, ea, nonlinear,
                                     *self.env.compiled_parameters(), 0.0, self._force_block,
                                     0.0, 0.0)
        return M, -rhs[:, 0], -rhs[:, 1], h, k, r0

    def _exact_modal_solve(self, q, dq, length, rate, t=0.0):
        if not self.compiled or self._force_block is None:
            return self._reference_solve(q, dq, length, rate, t)
        rho, mass, ea, nonlinear = self._params
        if self.env.keplerian:  # the frame at t; the gravity gradient's sqrt(mu / R^3)
            kind, _, _, k1, k2, grav, librating = self.env.compiled_parameters()
            frame_rate, frame_accel, n3 = self.env.frame_motion(t)
            return self._solver(*self._solver_tables, q, dq, float(length), float(rate), rho, mass,
                                ea, nonlinear, kind, frame_rate, np.sqrt(n3), k1, k2, grav,
                                librating, float(t), self._force_block, frame_accel,
                                self.damping)
        return self._solver(*self._solver_tables, q, dq, float(length), float(rate), rho, mass, ea,
                            nonlinear, *self.env.compiled_parameters(), float(t),
                            self._force_block, 0.0, self.damping)

    def _solve(self, t, y):
        """Accelerations z, l'', the reel rate and the Eq. (8a) force at (t, y)."""
        z0, z1, ldd, rate, force_y, _ = self._reel_solve(t, y)
        return z0 + ldd * z1, ldd, rate, force_y

    def _reel_solve(self, t, y):
        """(z0, z1, l'', l', the Eq. (8a) force, l'' the tension law's command gives):
        the accelerations are z0 + l'' z1; the last is nan without a tension law."""
        q, dq, length, lstate = self.split(y)
        rate = self.length_rate(t, y)
        z0, z1, hz0, hz1, k, r0 = self._modal_solve(q, dq, length, rate, t)
        mode = self.control.mode
        arc = self.arc
        free_ldd = float("nan")
        if mode == "tension":
            tcmd = self.tension_command(t, y)
            free_ldd = -(tcmd * self._reel_pull_y(y) + r0 + hz0) / (hz1 + k)
        if mode == "none" or (self.holding and arc.free):
            ldd = 0.0
        elif arc.rate_arc:
            ldd = arc.accel  # the reel holds its speed, or accelerates at the limit
        elif arc.tension_arc:  # the reel holds the limiting tension (Eq. 8a)
            ldd = -(self.limits.bound(arc.code) * self._reel_pull_y(y) + r0 + hz0) / (hz1 + k)
        elif mode == "length_rate":
            read = length if self.arrival_length is None else self.arrival_length
            d0 = self._law_derivative(t, q, dq, read, rate, z0[0], z0[1])
            d1 = self._law_derivative(t, q, dq, read, rate, z0[0] + z1[0], z0[1] + z1[1])
            ldd = d0 / (1.0 - (d1 - d0))
        else:
            ldd = free_ldd
        force_y = float(hz0 + ldd * hz1 + k * ldd + r0)  # Eq. (8a): = -T(0)
        return z0, z1, ldd, rate, force_y, free_ldd

    # -- reel limits (control/limits.py) -----------------------------------------
    def _reel_quantities(self, t, y):
        """(l', l'', the reel's tension along the tether, free l'' of a tension law)."""
        _, _, ldd, rate, force_y, free_ldd = self._reel_solve(t, y)
        return rate, ldd, -force_y / self._reel_pull_y(y), free_ldd

    def _limit_g(self, t, y):
        """reel_limit's g: the largest violation of a limit the arc does not hold. A
        length-rate law's reel slipping at a tension bound has the l'' of the dynamics,
        not watched (as the bead model's: the two bounds cannot both hold, and the
        slip is what keeps the tension)."""
        rate, ldd, tension, _ = self._reel_quantities(t, y)
        if self.arc.tension_arc and self.control.mode == "length_rate":
            ldd = float("nan")
        return rl.worst(rl.violations(self.limits, rate, ldd, tension, self.arc.code))

    def _release_g(self, t, y) -> float:
        """reel_release's g: > 0 while the free law would take the reel beyond the limit."""
        arc = self.arc
        rate, _, _, free_ldd = self._reel_quantities(t, y)
        g = rl.commanded_release(self.limits, arc, self.control.mode, rate,
                                 lambda: self.rate_command(t, y),
                                 lambda: self.tension_command(t, y))
        if g is not None:
            return g
        if arc.code == rl.MAX_SPEED:
            return arc.sign * free_ldd
        amax = self.limits.max_acceleration
        return arc.sign * free_ldd - amax + rl.NOISE * amax

    def _final_length_target(self):
        """(arrival length, direction) while the final_length event is watched, else None."""
        lf = getattr(self.control, "final_length", None)
        mode = self.control.mode
        if (lf is None or self.holding or not
                (mode == "length_rate" or (mode == "tension" and self.stop_at_final_length))):
            return None
        # a tension law approaches l_f asymptotically: it arrives within 0.1 %
        direction = -1 if self.initial_length > lf else 1
        return self.control.arrival_length(direction), direction

    def _together_with_final_length(self, t, y) -> bool:
        """Whether a reel switch located at t falls together with the final_length event
        (within the roots' tolerance, control/limits.py falls_together)."""
        target = self._final_length_target()
        if target is None or not self.limits.any:
            return False
        arrive, direction = target
        return rl.falls_together(direction * (arrive - y[2 * self.n_coordinates]),
                                 self.length_rate(t, y), t)

    def _arrival_reading(self, y):
        """Where the law is read as the reel reaches l_f: None (at the state's length),
        or next to l_f on the side the reel comes from. On a free arc of a length-rate
        law with max_acceleration, a law that steps at l_f (the program law's drop to 0)
        is a switch at the final_length instant the reel cannot take: where the located
        root is at or past l_f, the reel arrives with the law's rate from before it."""
        target = self._final_length_target()
        if (target is None or self.limits.max_acceleration is None or not self.arc.free
                or self.control.mode != "length_rate"):
            return None
        arrive, direction = target
        if direction * (arrive - y[2 * self.n_coordinates]) > 0.0:  # not there yet
            return None
        return rl.arriving_side(arrive, direction)

    def _arriving_rate(self, t, y) -> float:
        """The reel's rate as it reaches l_f (_arrival_reading)."""
        near = self._arrival_reading(y)
        if near is None:
            return self.length_rate(t, y)
        q, dq, _, _ = self.split(y)
        return float(self.control.length_rate(self._input(t, q, dq, near, 0.0)))

    def _tension_jump(self, t, y, skip=rl.FREE):
        """The tension at O is algebraic in l'' (Eq. 8a): a switch that makes l'' jump (a
        ramp's end, a reel that re-engages, the braking at l_f, the start) makes it jump,
        and a jump past a tension bound has no crossing to locate. So after each switch,
        if the new arc's tension is beyond a bound (not `skip`, the one just released),
        the reel enters that bound's arc at once: (y, the rows of that reel_limit)."""
        if not self.limits.any or self.arc.tension_arc or (self.holding and self.arc.free):
            return y, ()
        tension = self._reel_quantities(t, y)[2]
        code, g = rl.worst(rl.violations(self.limits, np.nan, np.nan, tension, skip))
        if g <= 0.0:
            return y, ()
        y = self._enter(code, t, y)
        return y, ({"time": t, "event": "reel_limit", "n_before": self.layout_size,
                    "n_after": self.layout_size, "reel_saturated": self.arc.code},)

    def _relayout(self, y, rate_state, rate):
        """y with l' as a state (value `rate`) or without it."""
        N = self.n_coordinates
        y = np.asarray(y, dtype=float)[:2 * N + 1]
        self.rate_state = rate_state
        return np.concatenate([y, [rate]]) if rate_state else y.copy()

    def _enter(self, code, t, y, rate_before=None):
        """Saturate at limit `code` from state y at t: the new arc and state
        (rate_before: the reel's rate before a release, which it keeps)."""
        rate, accel, _, _ = self._reel_quantities(t, y)
        if rate_before is not None:
            rate = rate_before
        sign = rl.sign_of(code, rate, accel)
        if code == rl.MAX_ACCELERATION and self.control.mode == "length_rate":
            c = self.rate_command(t, y)  # the reel accelerates toward the command
            sign = sign if c == rate else (1.0 if c > rate else -1.0)
        lim = self.limits
        if code == rl.MAX_SPEED:
            self.arc = rl.Arc(code, sign, t, sign * lim.max_speed)
        elif code == rl.MAX_ACCELERATION:
            self.arc = rl.Arc(code, sign, t, rate, sign * lim.max_acceleration)
        else:
            self.arc = rl.Arc(code, sign, t, rate)
        keep = self.tension_mode or self.arc.tension_arc
        return self._relayout(y, keep, self.arc.rate0 if code == rl.MAX_SPEED else rate)

    def _release(self, t, y):
        """Back to the free law; straight into another limit if the free law violates it."""
        rate = self.length_rate(t, y)
        old = self.arc
        released, started, rate_before = self.arc.code, self.arc.t0, rate
        self.arc = rl.Arc()
        y = self._relayout(y, self.tension_mode, rate)
        if self.holding and self.control.mode == "length_rate":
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
            self.arc = rl.Arc(rl.MAX_ACCELERATION, sign, t, rate_before,
                              sign * self.limits.max_acceleration)
        return y

    def initial_events(self) -> list[dict]:
        """A reel saturated from t = 0 (models/base.py, rule 15)."""
        if self.limits.any and self.control.mode != "none" and self._start.code != rl.FREE:
            return [{"event": "reel_limit", "reel_saturated": self._start.code}]
        return []

    def _start_arc(self, y):
        """The arc at t = 0: a length-rate law whose command differs from the reel's
        initial rate starts by accelerating at the limit; any limit beyond which the
        free reel starts is held from t = 0."""
        if self.control.mode == "length_rate" and self.limits.max_acceleration is not None:
            c = self.rate_command(0.0, y)
            if c != self.initial_rate:
                sign = 1.0 if c > self.initial_rate else -1.0
                self.arc = rl.Arc(rl.MAX_ACCELERATION, sign, 0.0, self.initial_rate,
                                  sign * self.limits.max_acceleration)
        code, g = self._limit_g(0.0, y)
        y = self._enter(code, 0.0, y) if g > 0.0 else y
        return self._tension_jump(0.0, y)[0]  # (initial_events records the arc it ends on)

    def rhs(self, t, y):
        q, dq, length, lstate = self.split(y)
        z, ldd, rate, *_ = self._solve(t, y)
        tail = [rate, ldd] if self.rate_state else [rate]
        return np.concatenate([dq, z, tail])

    def accelerations(self, t, y):
        """(z, l'') = ([theta'', phi'', A'', B'', C''], l'')."""
        z, ldd, *_ = self._solve(t, y)
        return z, ldd

    # -- events ----------------------------------------------------------------
    def events(self) -> list[Event]:
        """length_floor (l = min_length) always; final_length (l = l_f) for a
        length-rate law (then held) or with stop_at_final_length (then the end)."""
        N = self.n_coordinates
        floor = self.min_length
        evs = [Event("length_floor", lambda t, y: y[2 * N] - floor, True, -1.0)]
        mode = self.control.mode
        if self.limits.any and mode != "none" and not (self.holding and self.arc.free):
            if not self.holding:
                evs.append(Event("reel_limit", lambda t, y: self._limit_g(t, y)[1], True, 1.0))
            if not self.arc.free:
                evs.append(Event("reel_release", self._release_g, True, -1.0))
        target = self._final_length_target()
        if target is not None:
            arrive = target[0]
            evs.append(Event("final_length", lambda t, y: y[2 * N] - arrive, True, 0.0))
        return evs

    def apply_event(self, name, t, y) -> EventOutcome:
        if name in ("reel_limit", "reel_release") and self._together_with_final_length(t, y):
            # the final_length event wins: the switch changes only how the reel goes on
            # from this instant, and at l_f it stops (the run ends, or the reel holds
            # l_f or brakes): the state there is the one the arc in force reached
            out = self.apply_event("final_length", t, y)
            return EventOutcome(out.state, {"event": "final_length"} | out.record,
                                out.end_status, out.following)
        if name == "reel_limit":
            y = self._enter(self._limit_g(t, y)[0], t, y)
            record = {"reel_saturated": self.arc.code}
            y, rows = self._tension_jump(t, y)
            return EventOutcome(y, record, following=rows)
        if name == "reel_release":
            released = self.arc.code
            y = self._release(t, y)
            record = {"reel_saturated": self.arc.code}
            y, rows = self._tension_jump(t, y, released)
            return EventOutcome(y, record, following=rows)
        if name == "final_length" and self.stop_at_final_length:
            self.arrival_length = self._arrival_reading(y)  # the stop's sample reads it
            return EventOutcome(None, {}, name)
        if name == "final_length":
            rate = self._arriving_rate(t, y)  # with max_acceleration it brakes from it
            self.holding = True  # the reel stops at l_f and holds it from here on
            y = np.asarray(y, dtype=float).copy()
            if self.limits.max_acceleration is not None:
                self.arc = rl.Arc()
                y = self._relayout(y, False, rate)
                if rate != 0.0:
                    sign = -1.0 if rate > 0 else 1.0
                    self.arc = rl.Arc(rl.MAX_ACCELERATION, sign, t, rate,
                                      sign * self.limits.max_acceleration)
                record = {"reel_saturated": self.arc.code}
                y, rows = self._tension_jump(t, y)
                return EventOutcome(y, record, following=rows)
            self.arc = rl.Arc()
            return EventOutcome(self._relayout(y, False, 0.0))
        return EventOutcome(None, {}, name)

    def diverged(self, y) -> bool:
        """A non-finite state, l <= 0, or a displacement field (u, w, or the modal
        part of v, at the quadrature nodes and the subsatellite) beyond the length.

        The fields, not the coefficients: the monomial B_i of a modest v can be
        large and of alternating sign (an ill-conditioned representation).
        """
        if not np.all(np.isfinite(y)):
            return True
        _, _, length, _ = self.split(y)
        if length <= 0.0:
            return True
        A, B, C = self.modal(y)
        b = self.basis
        size = max(np.max(np.abs(b.phi @ A)), np.max(np.abs(b.phi @ C)),
                   np.max(np.abs(b.psi @ B)), abs(b.tip(B)))
        return bool(size > length)

    def left_regime(self, t, y) -> str | None:
        """The tension at O (Eq. 8a) below -EA (STRAIN_MARGIN (rtol + atol / l)), named
        with when."""
        if not np.all(np.isfinite(y)) or self.split(y)[2] <= 0.0:
            return None
        if self.tension_mode and not self.holding:
            return None  # the tension at O is the law's command
        length = self.split(y)[2]
        tension0 = -self._solve(t, y)[3]
        a_r, a_a = self.strain_margin
        if not tension0 < -self.system.axial_stiffness * (a_r + a_a / length):
            return None
        return (f"tension at O {tension0:.3g} N (the tether pushed, strain "
                f"{tension0 / self.system.axial_stiffness:.2e}) at l = {length / 1e3:.4g} km, "
                f"t = {t:.6g} s; the Galerkin model describes a taut tether only (the bead "
                "model with model.slack = true allows slack links)")

    # -- observables -----------------------------------------------------------
    def tension0_strain(self, y) -> float:
        """EA times the strain at y = 0 (Eq. 5, y component, at O)."""
        q, _, length, _ = self.split(y)
        A, B, C = self.modal(y)
        _, s_y, _, _ = self.env.static(np.array([0.0]), length)
        slope = B[0] if self.basis.longitudinal == "monomial" else self.basis.dpsi_start @ B
        dv = s_y[0] - 1.0 + slope / length
        eps = dv
        if self.nonlinear:
            eps = eps + 0.5 * ((self._k_pi @ A) ** 2 + (self._k_pi @ C) ** 2) / length**2
        return float(self.system.axial_stiffness * eps)

    def tether_body_positions(self, y):
        """(P, 3) body-frame positions at xi = 1 .. 0 (index 0 the subsatellite)."""
        _, _, length, _ = self.split(y)
        A, B, C = self.modal(y)
        s, _, _, _ = self.env.static(length * self._xi_out, length)
        return np.column_stack([self._phi_out @ A, s + self._psi_out @ B, self._phi_out @ C])

    def observables(self, t, y) -> dict:
        with self.output_row(t, y):  # the law's command and the modal split read once
            return self._observables(t, y)

    def _observables(self, t, y) -> dict:
        q, dq, length, _ = self.split(y)
        A, B, C = self.modal(y)
        z, ldd, rate, force_y = self._solve(t, y)
        tension0 = -force_y
        tcmd = self.tension_command(t, y) if self.control.mode == "tension" else np.nan
        x_b, y_b, z_b = body_axes(q[0], q[1])
        pb = self.tether_body_positions(y)
        pos = pb[:, :1] * x_b + pb[:, 1:2] * y_b + pb[:, 2:] * z_b
        return {
            "length": float(length),
            "length_rate": float(rate),
            "theta": float(q[0]),
            "phi": float(q[1]),
            "u_mid": float(self._mid @ A),
            "w_mid": float(self._mid @ C),
            "v_end": float(pb[0, 1] - length),
            "tension0": tension0,
            "tension0_nd": tension0 / self.system.tension_scale(self.max_length),
            "tension0_strain": self.tension0_strain(y),
            "length_acceleration": float(ldd),
            "jacobi": self.jacobi(t, y),
            "modal_A": A.copy(),
            "modal_B": B.copy(),
            "modal_C": C.copy(),
            "tether_position": pos,
            "reel_saturated": self.arc.code,
            "reel_rate_command": self.rate_command(t, y),
            "reel_tension_command": tcmd,
            "reel_tension": tension0 / self._reel_pull_y(y),
        }

    def energy(self, t, y) -> dict:
        """Kinetic (relative to the frame), effective potential and elastic energy."""
        q, dq, length, _ = self.split(y)
        rate = self.length_rate(t, y)
        fl = fields(self.basis, self.env, q, dq, length, rate)
        th, ph, dth, dph = q[0], q[1], dq[0], dq[1]
        ct, st, cp, sp = np.cos(th), np.sin(th), np.cos(ph), np.sin(ph)
        P, Pd = fl["P"], fl["Pd"]
        om_rel = np.array([dth * cp, -dth * sp, dph])
        vel = Pd + np.cross(om_rel, P)
        rho, mass, ea, _ = self._params
        wt = np.append(rho * length * self.basis.w, mass)
        kinetic = 0.5 * wt @ np.einsum("ij,ij->i", vel, vel)
        big_x = P @ np.array([cp, -sp, 0.0])
        big_y = P @ np.array([ct * sp, ct * cp, -st])
        potential = wt @ self.env.potential(big_x, big_y)
        _, eps = strain(self.basis, fl, length, True)
        elastic = 0.5 * ea * length * (self.basis.w @ eps**2)
        return {"kinetic": float(kinetic), "potential": float(potential),
                "elastic": float(elastic)}

    def jacobi(self, t, y) -> float:
        """Jacobi integral (kinetic relative to the frame + effective potential + elastic).

        Exact invariant of the nonlinear model at constant length (falling at the rate
        `dissipation` with damping); nan on a Keplerian orbit, while the
        length is controlled (it is again an invariant once a reel law holds l_f)
        and with added forces (they do work).
        The elastic energy is 1/2 EA eps^2 with the strain of Eq. (4) for both
        models (the linear model has no exact invariant).
        """
        if ((self.control.mode != "none" and not (self.holding and self.arc.free))
                or self.forces or self.env.keplerian):
            return float("nan")  # (an added force does work; the Keplerian frame varies)
        e = self.energy(t, y)
        return e["kinetic"] + e["potential"] + e["elastic"]

    # -- checkpoints (models/base.py, rule 14) ------------------------------------
    def checkpoint_state(self) -> dict:
        """What events change: whether the reel holds l_f, and the reel's arc with
        whether l' is a state (control/limits.py)."""
        return {"holding": bool(self.holding), "arc": rl.arc_numbers(self.arc),
                "rate_state": bool(self.rate_state)}

    def restore_state(self, state: dict) -> None:
        self.holding = bool(state["holding"])
        self.arc = rl.arc_from_numbers(state.get("arc"))
        self.rate_state = bool(state.get("rate_state", self.tension_mode))

    def dissipation(self, t, y) -> float:
        """The power the tether's damping dissipates (W) at constant length: the
        integral of c eps'^2 over the tether (eps' of the Eq. 4 strain)."""
        if not self.damping:
            return 0.0
        q, dq, length, _ = self.split(y)
        fl = fields(self.basis, self.env, q, dq, length, 0.0)
        rate = strain_rate(self.basis, fl, dq, length, self.nonlinear)  # as the tension's
        return float(self.damping * length * (self.basis.w @ rate**2))

    def compiled_problem(self, coordinates: str = "native"):
        """The equations for integrate_segment(method="DOP853-compiled"): the current
        law and holding, reel included (problem.py); NotImplementedError for a law
        without a compiled form."""
        if self.departures:
            raise NotImplementedError("model.galerkin_departures run on SciPy's DOP853 "
                                      '(run.method = "DOP853")')
        from .problem import compiled_problem
        return compiled_problem(self, coordinates)

    def describe(self) -> dict:
        return {"model_kind": "galerkin", "lateral_modes": self.basis.n,
                "longitudinal_modes": self.basis.nl,
                "longitudinal_basis": self.basis.longitudinal, "nonlinear": int(self.nonlinear),
                "quadrature_order": self.basis.order,
                "reel": "at O; material points move out at l'; shape functions on [0, l(t)]",
                "forces": describe_forces(self.forces)} | self.limits.describe() | (
                    {"galerkin_departures": ", ".join(self.departures)} if self.departures
                    else {})
