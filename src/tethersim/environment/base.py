"""The contracts of the environment a tether flies in, and of the forces added to it.

Both are written once for numpy (the readable references, methods of the classes
below) and once for numba (their compiled twins: plain module-level functions of
scalars, compiled in environment/compiled.py and inlined by the kernels). The models
call them; no model writes gravity, the
frame's terms or an added force itself. docs/environment.md derives how each
enters the bead and the Galerkin equations.

Components are LVLH (design.md section 1: X orbit normal, Y toward the centre of
the Earth, Z = X x Y), velocities are relative to the frame, everything is SI.
"""
from __future__ import annotations

# What a compiled term that an environment or force does not have returns: -0.0 is
# the additive identity of IEEE arithmetic (x + -0.0 == x for every x, -0.0
# included), so a kernel may add every term, and the compiler drops the additions
# of this constant: the arithmetic is exactly that of the terms that exist.
ABSENT = -0.0

# environment codes the compiled kernels dispatch on (Environment.code)
ORBITING, SIMPLIFIED = 0, 1


class Environment:
    """The reference frame, the gravity field and the tether's static shape in it.

    An environment must provide:

    1. ``kind``: the ``System.kind`` it models, and ``code``: the integer the
       compiled kernels dispatch on (``ORBITING``, ``SIMPLIFIED`` above; a new
       environment adds a code and a branch where the kernels call rule 7).
    2. ``frame_rate``: the rotation rate of the reference frame about X (rad/s);
       ``librating``: whether the libration angles theta, phi are free.
    3. ``acceleration(r, v) -> (..., 3)``: the acceleration per unit mass of a free
       material point at LVLH position r moving at v relative to the frame (gravity
       plus the frame's centrifugal and Coriolis terms), so that a point mass obeys
       r'' = acceleration(r, v) + F / m. It must be affine in (r, v): the bead
       model's link equations take the difference of two beads' accelerations as the
       linear part applied to the link vector, and add ``acceleration(0, 0)`` (the
       uniform part) to the last link only, whose far end O does not move.
    4. ``gravity(p, ct, st, cp, sp) -> (Q, 3)``: a_G of Eq. (2b) in body components
       at body positions p (Q, 3), the body frame at (theta, phi) given by the
       cosines and sines; F_G = -rho dy a_G (the Galerkin model's a = a_I + a_G).
       Rules 3 and 4 are the same field: acceleration(r, v) = -a_G(r) - W x (W x r)
       - 2 W x v with W = frame_rate X (tests/unit/test_environment.py).
    5. ``potential(x, y)``: the potential per unit mass of rule 3's position terms
       (gravity plus centrifugal), in LVLH coordinates (for the Jacobi integral).
    6. ``static(y, l) -> (S, S_y, c1, c2)``: the static position S(y, l) = y +
       v_s(y, l) of the continuous tether's material point at undeformed arc length
       y along body y, and the derivatives the reeling kinematics need:
       c1 = S_y + S_l and c2 = S_yy + 2 S_yl + S_ll.
    7. Compiled twins, plain module-level functions of scalars in the environment's
       module (compiled in environment/compiled.py), the same field as the methods
       (to round-off, tests/unit/test_environment.py):
       ``acceleration_terms(omega, gravity, s, x, y, z, vx, vy, vz)`` (rule 3 at the
       point s (x, y, z), as the 9-tuple of its uniform, position and velocity
       terms, ``ABSENT`` where the environment has none, so that each kernel sums
       them in its own order), ``body_gravity(...)`` (rule 4 at one point) and
       ``static_shape(...)`` (rule 6).
    8. ``compiled_parameters()``: (code, frame_rate, omega, k1, k2, gravity,
       librating), the numbers the compiled Galerkin kernel reads.
    9. ``keplerian``: whether the frame's motion depends on time (the shuttle on an
       eccentric orbit, kepler.py), then ``orbit`` = (e, n, M0);
       ``frame_motion(t)`` -> (frame rate, its derivative, the gravity gradient's
       mu / R^3), and ``acceleration_at(t, r, v)``, ``gravity_at(t, p, ...)``:
       rules 3 and 4 at time t (equal to them when not keplerian).
    """

    kind: str = ""
    code: int = -1
    frame_rate: float = 0.0
    librating: bool = True
    keplerian: bool = False

    def frame_motion(self, t):
        raise NotImplementedError

    def acceleration_at(self, t, r, v):
        raise NotImplementedError

    def gravity_at(self, t, p, ct, st, cp, sp):
        raise NotImplementedError

    def acceleration(self, r, v):
        raise NotImplementedError

    def gravity(self, p, ct, st, cp, sp):
        raise NotImplementedError

    def potential(self, x, y):
        raise NotImplementedError

    def static(self, y, length):
        raise NotImplementedError

    def compiled_parameters(self):
        raise NotImplementedError


class Force:
    """A force added to the environment: on the tether per unit length and/or on the
    subsatellite, in LVLH components, a function of time, position, velocity and the
    tether's local direction.

    "Per unit length" is per unit undeformed length (the bead model lumps it on its
    beads as it lumps the tether's mass; the Galerkin model integrates it over the
    undeformed arc length as it does gravity). A force must provide:

    1. ``kind``: its registry name (environment/registry.py, ``FORCES``), and
       ``Schema``: a pydantic model of its scenario table (a ``kind`` Literal and its
       parameters, units at the edge), with ``from_config(schema_instance, system)``
       building the force in SI (``system``: the System it acts on, for the forces
       that read its masses, orbit or tether diameter; None when not known).
    2. ``per_length(t, r, v, tangent) -> (..., 3)``: the force per unit length (N/m)
       on the tether material at LVLH positions r (..., 3) moving at v (..., 3)
       relative to the frame, where the tether's unit tangent is ``tangent`` (..., 3),
       pointing from the shuttle toward the subsatellite (bead model: the mean of the
       adjacent links' directions; Galerkin: the shape's slope at the node).
    3. ``on_subsatellite(t, r, v, tangent) -> (3,)``: the force (N) on the
       subsatellite at r (3,), v (3,); tangent the tether's direction at its end
       (bead model: the last link's; Galerkin: the body y axis).
    4. ``code``: a unique integer, and a compiled twin of 2 and 3, a plain function
       of scalars ``(t, x, y, z, vx, vy, vz, tx, ty, tz, subsatellite, b, c, s,
       table, size) -> (fx, fy, fz)`` returning the subsatellite force (N) when
       ``subsatellite`` is true and the force per unit length (N/m) otherwise; b is
       the force block and c, s, table offsets in it: b[c + i] the force's i-th
       parameter, b[table + i] its table (rule 5, ``size`` numbers), b[s + i] its
       terms at time t: what depends on time only (the orbit's angle, a current),
       written once per right-hand side by an optional ``(t, b, c, s, table, size)
       -> None`` twin (at most
       ``compiled.TIME_TERMS`` numbers) so that the twin at each material point
       does not recompute them. Compile and register them in environment/compiled.py
       (``force_at``, ``forces_at_points`` and ``prepare_forces``: one branch on
       ``code``; ``COMPILED``).
       Without a twin the force runs on scipy's methods only (the compiled paths
       refuse it).
    5. ``compiled_parameters() -> sequence``: c, at most ``compiled.FORCE_PARAMS``
       numbers; ``compiled_table() -> 1-d array``: numbers of any count the twin
       reads (a density or current table; empty by default); ``compiled_orbit()``:
       the frame's orbit, for a force that needs where the frame is (below).
    6. ``describe() -> str``: the force and its parameters, for the results'
       attributes.
    7. ``reads_velocity`` (class attribute, True unless set): False for a force of the
       positions, the tangent and t only, which lets the bead chain keep its form for
       the Runge-Kutta-Nystrom pairs (the twin is then given no velocity worth reading).

    A force that needs where the frame is (its distance R to the Earth's centre, its
    rate, its argument of latitude) takes them at t from a geometry.FrameOrbit, the
    Keplerian orbit's when the system has one, and its twin from its time terms.

    It may assume the position and velocity it is given are the material point's
    own (the bead model gives a bead's, the Galerkin model a quadrature node's). It
    must keep no state of its own: it is evaluated at every right-hand side call,
    trial stages and finite-difference Jacobians included.
    """

    kind: str = ""
    code: int = -1
    Schema = None
    # whether the force reads the velocity it is given: one that does not (of the
    # positions, the tangent and t only) keeps the bead chain's accelerations free of
    # its velocities, for the Runge-Kutta-Nystrom pairs (models/bead/kernel_inertial.py)
    reads_velocity: bool = True

    @classmethod
    def from_config(cls, config, system=None) -> "Force":
        raise NotImplementedError

    def per_length(self, t, r, v, tangent):
        raise NotImplementedError

    def on_subsatellite(self, t, r, v, tangent):
        raise NotImplementedError

    def compiled_parameters(self):
        raise NotImplementedError

    def compiled_table(self):
        return ()

    def compiled_orbit(self):
        """geometry.FrameOrbit.compiled() for a force that reads where the frame is
        (its twin then finds R, rate, mu / R^3 and u at b[s + compiled.FRAME + 0:4]);
        empty for one that does not."""
        return ()

    def describe(self) -> str:
        return self.kind
