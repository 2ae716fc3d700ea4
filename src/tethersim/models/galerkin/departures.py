"""Controlled departures from the exact Galerkin formulation (`model.galerkin_departures`).

Each departure is an approximation the literature of the paper's time made, applied
alone or with others to the exact model of reference.py / kernel.py, so that which one
produces the paper's divergence in retrieval can be tested (docs/divergence.md). None
is the default: the exact model, bitwise unchanged.

Kinematic departures change how the time derivative of a modal field is read. With
u = sum A_i phi_i(xi), xi = y / l, and a label whose xi moves at D xi / Dt = lam c(xi),
lam = l' / l, the velocity and acceleration are

    Du/Dt   = phi A' + lam c phi' A
    D2u/Dt2 = phi A'' + 2 lam c phi' A' + (l''/l - lam^2) c phi' A + lam^2 c (c phi')' A

and for every c below c' = -1, so c (c phi')' = -c phi' + c^2 phi'': the exact formula
of reference.py with chi = c phi' and kap = c^2 phi'' in place of the material tables:

    exact          c = 1 - xi  the material point (Dy/Dt = l', label s = l - y fixed)
    fixed_y_rates  c = -xi     d/dt at fixed y: the shapes' dependence on l(t) kept, the
                               transport of material through the reel (l' d/dy) dropped
    frozen_shapes  c = 0       d/dt at fixed xi: the shapes treated as constants (chi,
                               kap and the l'' coefficient of the modal parts vanish)

Both keep the static part S(y, l)'s material derivative (it is the reel's own motion).
The same tables serve u, w and the modal part of v (psi). `axial_pull` puts the whole
commanded tension along the body axis in Eq. (8a) (the paper's form; the exact model
pulls along the tether at O). The force departures (steady_tension, linear_lateral,
printed_gravity) change the generalised forces: departures_kernel.py. `strong_tip`
imposes Eq. (8b) in strong form in place of the weak form's tip term: departures_tip.py.
"""
from __future__ import annotations

import dataclasses

DEPARTURES = {
    "frozen_shapes": "time derivatives at fixed xi = y / l: the shape functions' "
                     "dependence on l(t) dropped",
    "fixed_y_rates": "time derivatives at fixed y: the reel's transport of material "
                     "(l' d/dy) dropped",
    "axial_pull": "Eq. (8a) with the commanded tension along the body axis at O",
    "steady_tension": "the lateral equations with the static tension EA (S_y - 1) in "
                      "place of the actual one",
    "linear_lateral": "the lateral equations with the tension EA v_y (no lateral slopes), "
                      "the v equations with Eq. (4)",
    "printed_gravity": "Eq. (3c) as printed: the gravity term on w with sin^2 phi",
    "strong_tip": "Eq. (8b) in strong form: the v row that carries the tip replaced by "
                  "m a_y(l) = -EA eps(l)",
}

# departures that change the shape tables: exclusive of each other
_KINEMATIC = ("frozen_shapes", "fixed_y_rates")
# departures that change the generalised forces (departures_kernel.py), and their flags
_FORCE = {"steady_tension": 1, "linear_lateral": 2, "printed_gravity": 4}


def check_departures(departures) -> tuple[str, ...]:
    """The departures as a sorted tuple; ValueError naming an unknown or a clash."""
    names = tuple(sorted(set(departures or ())))
    for name in names:
        if name not in DEPARTURES:
            raise ValueError(f"unknown departure {name!r} (known: {', '.join(DEPARTURES)})")
    if sum(name in _KINEMATIC for name in names) > 1:
        raise ValueError("frozen_shapes and fixed_y_rates are two readings of the same "
                         "derivative: choose one")
    if "steady_tension" in names and "linear_lateral" in names:
        raise ValueError("steady_tension and linear_lateral both replace the lateral "
                         "tension: choose one")
    return names


def check_setting(departures, keplerian: bool, damped: bool, forces: bool) -> None:
    """ValueError if a force departure or strong_tip meets what departures_kernel.py
    and departures_tip.py do not carry."""
    if force_flags(departures) and (keplerian or damped or forces):
        raise ValueError("the force departures (steady_tension, linear_lateral, "
                         "printed_gravity) are written for the circular orbit or the "
                         "simplified system, without damping or added forces")
    if strong_tip(departures) and (keplerian or damped or forces):
        raise ValueError("strong_tip is written for the circular orbit or the simplified "
                         "system, without damping or added forces")


def strong_tip(departures) -> bool:
    return "strong_tip" in departures


def force_flags(departures) -> int:
    """The flags of departures_kernel.corrected_solve (0: no force departure)."""
    return sum(_FORCE.get(name, 0) for name in departures)


def depart_basis(basis, departures):
    """The basis with the reeling tables (chi, kap) of the kinematic departure, if any."""
    xi = basis.xi[:, None]
    if "frozen_shapes" in departures:
        c = 0.0 * xi
    elif "fixed_y_rates" in departures:
        c = -xi
    else:
        return basis
    # the exact tables are (1 - xi) phi' and (1 - xi)^2 phi'': recover phi' and phi''
    # from the tables themselves (phi'' = kap / (1 - xi)^2, nodes are interior)
    one = 1.0 - xi
    d2phi, d2psi = basis.kap_phi / one**2, basis.kap_psi / one**2
    return dataclasses.replace(
        basis, chi_phi=c * basis.dphi, kap_phi=c**2 * d2phi,
        chi_psi=c * basis.dpsi, kap_psi=c**2 * d2psi)


def pull_along_axis(departures) -> bool:
    return "axial_pull" in departures
