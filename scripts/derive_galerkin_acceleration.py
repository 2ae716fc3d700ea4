"""Derive the body-frame acceleration a = a_I + a_G of a tether element (Eq. 3) with
SymPy and compare it with the printed Eqs. (3a-c).

Frame (design.md section 1): LVLH rotating at +Omega about X; body axes from theta
about X, then phi about the new z. The element sits at p = (u, eta, w) in body
components, eta = y + v, with every dot a material derivative (Dy/Dt = l', so
eta' = l' + v', eta'' = l'' + v'').

Run: python scripts/derive_galerkin_acceleration.py
Prints, for each component, the printed equation minus the derivation.
"""
import sympy as sp

t = sp.symbols("t")
Om = sp.symbols("Omega", positive=True)
th, ph, u, eta, w = (sp.Function(n)(t) for n in ("theta", "phi", "u", "eta", "w"))

# body axes in LVLH, as columns of R
ct, st, cp, sph = sp.cos(th), sp.sin(th), sp.cos(ph), sp.sin(ph)
xb = sp.Matrix([cp, ct * sph, st * sph])
yb = sp.Matrix([-sph, ct * cp, st * cp])
zb = sp.Matrix([0, -st, ct])
R = sp.Matrix.hstack(xb, yb, zb)
r = R * sp.Matrix([u, eta, w])  # LVLH position
X = sp.Matrix([1, 0, 0])
Y = sp.Matrix([0, 1, 0])
omega = Om * X
vel = r.diff(t)
acc_rel = vel.diff(t)
a_inertial = acc_rel + 2 * omega.cross(vel) + omega.cross(omega.cross(r))
a_gravity = Om**2 * (r - 3 * (r.dot(Y)) * Y)  # Eq. (2b) with / |R0|^2, R0 along -Y
a_body = sp.simplify(R.T * (a_inertial + a_gravity))

# the printed Eqs. (3a-c), with y + v = eta, l' + v' = eta', l'' + v'' = eta''
d, dd = (lambda f: f.diff(t)), (lambda f: f.diff(t, 2))
W = Om + d(th)
Ct, St, Cp, Sp = ct, st, cp, sph
printed = [
    dd(u) - eta * dd(ph) - w * dd(th) * Sp - 2 * d(eta) * d(ph) - 2 * d(w) * W * Sp
    - u * (W**2 * Sp**2 + d(ph)**2) - eta * W**2 * Cp * Sp
    + Om**2 * (u * (1 - 3 * Ct**2 * Sp**2) - 3 * eta * Ct**2 * Cp * Sp + 3 * w * Ct * St * Sp),
    dd(eta) + u * dd(ph) - w * dd(th) * Cp + 2 * d(u) * d(ph) - 2 * d(w) * W * Cp
    - eta * (W**2 * Cp**2 + d(ph)**2) - u * W**2 * Cp * Sp
    + Om**2 * (-3 * u * Ct**2 * Cp * Sp + eta * (1 - 3 * Ct**2 * Cp**2) + 3 * w * Ct * St * Cp),
    dd(w) + (u * Sp + eta * Cp) * dd(th) + 2 * d(u) * W * Sp + 2 * d(eta) * W * Cp
    + 2 * u * W * d(ph) * Cp - w * W**2 - 2 * eta * W * d(ph) * Sp
    + Om**2 * (3 * u * Ct * St * Sp + 3 * eta * Ct * St * Cp + w * (1 - 3 * Sp**2)),
]

if __name__ == "__main__":
    for name, pr, de in zip("xyz", printed, a_body):
        diff = sp.simplify(sp.expand_trig(pr - de))
        print(f"a_{name}: printed - derived = {sp.factor(diff)}")
