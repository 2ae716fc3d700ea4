"""The longitudinal bases of the Galerkin model (model.longitudinal_basis).

- Conditioning: the mass and stiffness matrices of v in the state's coordinates,
  rho l int psi_i psi_j + m psi_i(1) psi_j(1) and EA / l int psi_i' psi_j', at 1..7 modes.
- "legendre" spans the monomials' space: the same Galerkin solution, so the same
  frequencies to the round-off of the linearisation and the same Fig. 8 retrieval to
  integration accuracy.
- "rod_modes" (a different span) against the closed form of the bar with its end mass,
  at the length the basis was made for and at a quarter of it (a retrieved tether).
"""
from pathlib import Path

import numpy as np
import pytest

from tethersim import load_scenario, simulate
from tethersim.models.galerkin import GalerkinModel, make_basis
from tethersim.models.galerkin.longitudinal_modes import rod_wavenumbers
from tethersim.system import System

from test_galerkin_frequencies import FD_REL, OM, _eps_static, bar_frequencies

SYS = System()
RHO, MASS, EA = SYS.tether_density, SYS.subsatellite_mass, SYS.axial_stiffness
ROOT = Path(__file__).resolve().parents[2]


def v_matrices(basis, length):
    """(M, K) of the v coordinates B: kinetic 1/2 B'.M.B', elastic 1/2 B.K.B."""
    mass = RHO * length * basis.gram_psi + MASS * np.outer(basis.psi_end, basis.psi_end)
    dpsi = basis.dpsi
    stiff = EA / length * dpsi.T @ (basis.w[:, None] * dpsi)
    return mass, stiff


def test_condition_numbers_of_mass_and_stiffness():
    length = 20e3
    cond = {}
    for kind in ("monomial", "legendre", "rod_modes"):
        for nl in range(1, 8):
            b = make_basis(3, nl, 0, kind, RHO * length / MASS)
            M, K = v_matrices(b, length)
            cond[kind, nl] = (np.linalg.cond(M), np.linalg.cond(K))
    print("\n nl   cond M: monomial  legendre  rod_modes   cond K: monomial  legendre  rod_modes")
    for nl in range(1, 8):
        row = [cond[k, nl] for k in ("monomial", "legendre", "rod_modes")]
        print(f" {nl}  " + "".join(f"{c[0]:10.3g}" for c in row) + "   "
              + "".join(f"{c[1]:10.3g}" for c in row))
    # the integrated Legendre derivatives are orthonormal: K = EA / l I to round-off
    for nl in range(1, 8):
        assert cond["legendre", nl][1] == pytest.approx(1.0, abs=1e-12)
    # the monomials' matrices are Hilbert-like: their condition grows geometrically
    # (~40x per mode); the other two grow as a power of nl (the Legendre mass matrix's
    # diagonal falls as 1 / i^2, the rod's stiffness is diagonal-dominant ~ beta_i^2)
    assert cond["monomial", 7][0] > 1e10 and cond["monomial", 7][1] > 1e7
    for nl in range(2, 8):
        for kind in ("legendre", "rod_modes"):
            assert max(cond[kind, nl]) <= max(cond[kind, 2]) * (nl / 2) ** 4
        assert cond["monomial", nl][0] >= 10 * cond["monomial", nl - 1][0]


def test_legendre_functions():
    """psi_i(0) = 0, psi_i(1) = delta_i1, int psi_i' psi_j' = delta_ij, and the tables'
    derivatives are those of psi (psi_i is a polynomial of degree i: its interpolant
    on i + 1 points is itself, and that one's derivatives are exact)."""
    from tethersim.models.galerkin.longitudinal_modes import longitudinal_shapes

    b = make_basis(1, 7, 0, "legendre")
    assert np.array_equal(b.psi_end, np.eye(7)[0])
    assert np.abs(b.dpsi.T @ (b.w[:, None] * b.dpsi) - np.eye(7)).max() < 1e-13
    assert np.abs(longitudinal_shapes("legendre", 7, np.array([0.0]))[0]).max() == 0.0
    psi, dpsi, d2psi = longitudinal_shapes("legendre", 7, b.xi)
    for i in range(7):
        nodes = np.linspace(0.0, 1.0, i + 2)
        values = longitudinal_shapes("legendre", 7, nodes)[0][:, i]
        fit = np.polynomial.Polynomial.fit(nodes, values, i + 1)
        assert np.abs(fit(b.xi) - psi[:, i]).max() < 1e-13
        assert np.abs(fit.deriv()(b.xi) - dpsi[:, i]).max() < 1e-11
        assert np.abs(fit.deriv(2)(b.xi) - d2psi[:, i]).max() < 1e-9


def test_rod_wavenumbers():
    a = RHO * 20e3 / MASS
    beta = rod_wavenumbers(7, a)
    assert np.abs(beta * np.tan(beta) - a).max() < 1e-12
    assert np.all(np.diff(beta) > 0)


def in_plane_eigen(model):
    """In-plane eigenvalues of the linearised rhs (central differences about the static
    state, the steps of linear_frequencies) with their condition numbers
    |x| |y| / |y^H x| (x, y right and left eigenvectors): how much a relative
    perturbation of the Jacobian moves each one, in units of |J|."""
    from scipy.linalg import eig

    y0 = model.initial_state()
    N, n, nl = model.n_coordinates, model.basis.n, model.basis.nl
    idx = [0] + list(range(2 + n, 2 + 2 * n + nl))
    full = idx + [i + N for i in idx]
    step = np.r_[1e-6, 1e-6, [1e-3] * n, [1e-4] * nl, [1e-3] * n]
    step = np.r_[step, 1e-2 * step]
    jac = np.empty((len(full), len(full)))
    for c, k in enumerate(full):
        e = np.zeros_like(y0)
        e[k] = step[k]
        jac[:, c] = (model.rhs(0.0, y0 + e) - model.rhs(0.0, y0 - e))[full] / (2 * step[k])
    lam, left, right = eig(jac, left=True, right=True)
    kappa = (np.linalg.norm(left, axis=0) * np.linalg.norm(right, axis=0)
             / np.abs(np.einsum("ij,ij->j", left.conj(), right)))
    up = lam.imag > 0
    order = np.argsort(lam.imag[up])
    return lam.imag[up][order], kappa[up][order], np.linalg.norm(jac, 2)


def test_legendre_has_the_monomials_frequencies():
    """The same Galerkin solution: the frequencies agree within the sensitivity of each
    eigenvalue to the Jacobian's relative round-off FD_REL. In the monomials'
    coordinates the eigenvectors are nearly parallel (condition numbers up to ~1e5 at
    nl = 7): that is where the two differ, not in the physics."""
    for nl in (1, 3, 7):
        mono, k_mono, j_mono = in_plane_eigen(GalerkinModel(SYS, 1, nl, length=2e3))
        leg, k_leg, j_leg = in_plane_eigen(GalerkinModel(SYS, 1, nl, length=2e3,
                                                         longitudinal_basis="legendre"))
        print(f"\n nl = {nl}: eigenvalue condition, max over modes: monomial "
              f"{k_mono.max():.3g}, legendre {k_leg.max():.3g}")
        bound = FD_REL * (k_mono * j_mono + k_leg * j_leg)
        assert np.all(np.abs(leg - mono) <= bound)
        assert k_leg.max() <= k_mono.max() * (1 + 1e-9)


def at_length(model, length):
    """The model with its initial state moved to the static state of `length` (B = 0 is
    the static state at every length: the static shape is built in)."""
    model._y0[2 * model.n_coordinates] = length
    return model


@pytest.mark.parametrize("ratio", [1.0, 0.05])
def test_rod_modes_converge_to_bar(ratio):
    """At the basis's own length the rod's modes are the bar's: every frequency within the
    model-form floor at every nl. At 1 km, a basis made at 20 km (the Fig. 7-9
    retrievals' range: tip ratio 20x smaller) is a basis like another: Ritz (decreasing
    as modes are added, to the round-off of the linearisation), converging to the bar."""
    made, length = 20e3, 20e3 * ratio
    ref = bar_frequencies(length, 12000 * OM * 2e3 / length)
    floor = _eps_static(length) + (2 * OM / ref[0]) ** 2
    eig = {nl: in_plane_eigen(at_length(GalerkinModel(SYS, 1, nl, length=made,
                                                      longitudinal_basis="rod_modes"), length))
           for nl in (1, 3, 5, 7)}
    for k in (0, 1, 2):
        ns = [nl for nl in (1, 3, 5, 7) if nl >= k + 1]
        w = np.array([eig[nl][0][2 + k] for nl in ns])
        noise = np.array([FD_REL * eig[nl][1][2 + k] * eig[nl][2] for nl in ns])
        print(f"\n ratio {ratio}, bar mode {k + 1}: relative error at nl = {ns}: "
              + " ".join(f"{e:.2e}" for e in w / ref[k] - 1))
        assert np.all(np.diff(w) <= noise[1:] + noise[:-1])
        truncation = abs(w[-2] - w[-1]) if len(w) > 1 else np.inf
        if ratio == 1.0:
            assert np.abs(w / ref[k] - 1).max() < floor
        else:
            assert abs(w[-1] - ref[k]) <= truncation + floor * ref[k]


def _fig8_galerkin(basis, rtol, duration="0.05 orbit"):
    sc = load_scenario(ROOT / "scenarios/fig8_simplified_retrieval.toml",
                       overrides={"model.kind": "galerkin", "model.longitudinal_basis": basis,
                                  "run.rtol": rtol, "run.duration": duration,
                                  "run.output_interval": "5 s"})
    ds = simulate(sc)
    assert ds.attrs["status"] == "completed"
    return ds


def test_legendre_retrieval_matches_monomials():
    """The Fig. 8 retrieval (3, 3), its first 0.05 orbit (the ramp and the start of the
    reel): both bases solve the same equations in other coordinates, so they differ by
    their integration errors, measured here by each one's change from rtol 1e-8 to 1e-10."""
    runs = {(b, r): _fig8_galerkin(b, r) for b in ("monomial", "legendre") for r in (1e-8, 1e-10)}
    for name in ("length", "w_mid", "v_end", "tension0"):
        mono, leg = runs["monomial", 1e-8][name].values, runs["legendre", 1e-8][name].values
        err = (np.abs(mono - runs["monomial", 1e-10][name].values).max()
               + np.abs(leg - runs["legendre", 1e-10][name].values).max())
        scale = np.abs(mono).max()
        assert np.abs(leg - mono).max() <= 2 * err + 1e-12 * scale, name


@pytest.mark.parametrize("basis", ["legendre", "rod_modes"])
def test_jacobi_integral_conserved(basis):
    """Any basis gives Lagrange's equations of a discretised tether: at constant length
    the Jacobi integral is an exact invariant, its drift the integrator's, shrinking with
    the tolerance (as test_galerkin_jacobi.py for the monomials)."""
    from scipy.integrate import solve_ivp

    def drift(rtol):
        model = GalerkinModel(SYS, 7, 7, length=20e3, amplitude=(100.0, 1.0, 100.0),
                              theta=0.05, phi=0.05, longitudinal_basis=basis)
        y0 = model.initial_state()
        j0 = model.jacobi(0.0, y0)
        t_end = 0.02 * SYS.orbit_period
        sol = solve_ivp(model.rhs, (0.0, t_end), y0, method="DOP853", rtol=rtol,
                        atol=rtol * 1e-6, t_eval=np.linspace(0.0, t_end, 21))
        assert sol.success
        return max(abs(model.jacobi(t, y) - j0) for t, y in zip(sol.t, sol.y.T)) / abs(j0)

    tight, loose = drift(1e-11), drift(1e-7)
    assert tight < 1e-9
    assert tight < loose


def _solve_args(model, y, t=0.0):
    N = model.n_coordinates
    return (model._tables + (y[:N], y[N:2 * N], float(y[2 * N]), -2.0) + model._params
            + tuple(model.env.compiled_parameters()) + (t, model._force_block, 0.0,
                                                        model.damping))


@pytest.mark.parametrize("system", ["orbiting", "simplified"])
@pytest.mark.parametrize("basis", ["monomial", "legendre", "rod_modes"])
def test_closed_form_solve_equals_lu(system, basis, random_galerkin_state):
    """kernel.galerkin_solve_structured (M in closed form: diagonal plus rank one,
    bordered by the libration rows) against the LU of galerkin_solve at random states,
    (7, 7) modes: equal within the round-off of two solves of the n x n block, each
    within cond(M) gamma_3n = cond(M) 3 n eps of the exact one (the backward error of an
    LU with partial pivoting, growth factor 1 for these matrices, through the condition
    number: Higham 2002, Thm. 9.4 and Eq. 7.2). The bound before, N cond eps (23 cond
    eps), was below one solve's: on an AMD EPYC the two differed by 24.5 cond eps."""
    from tethersim.models.galerkin.kernel import (_assemble, galerkin_solve,
                                                  galerkin_solve_structured)
    path = "fig7_models.toml" if system == "orbiting" else "fig8_simplified_retrieval.toml"
    sc = load_scenario(ROOT / "scenarios" / path, variant="Nonlinear Galerkin",
                       overrides={"model.lateral_modes": 7, "model.longitudinal_modes": 7,
                                  "model.longitudinal_basis": basis})
    from tethersim.control import build_control
    from tethersim.models import build_model
    model = build_model(sc, build_control(sc))
    rng = np.random.default_rng(3)
    N = model.n_coordinates
    for _ in range(3):
        y = random_galerkin_state(model, rng)
        args = _solve_args(model, y)
        lu, closed = galerkin_solve(*args), galerkin_solve_structured(*args)
        M = _assemble(*args)[0]
        s0 = 0 if model.env.librating else 2
        n = N - s0  # the solved block
        bound = 2 * 3 * n * np.linalg.cond(M[s0:, s0:]) * np.finfo(float).eps
        for a, b in zip(lu[:4], closed[:4]):
            a, b = np.atleast_1d(a), np.atleast_1d(b)
            assert np.abs(a - b).max() <= bound * np.abs(a).max()


def _fig9_77(basis, rtol):
    sc = load_scenario(ROOT / "scenarios/fig9_modes.toml", variant="Nonlinear Galerkin (7, 7)",
                       overrides={"model.longitudinal_basis": basis, "run.rtol": rtol,
                                  "run.duration": "0.02 orbit", "run.output_interval": "5 s"})
    ds = simulate(sc)
    assert ds.attrs["status"] == "completed"
    return ds


def test_fast_77_retrieval_matches_monomials():
    """The Fig. 9 (7, 7) retrieval's first 0.02 orbit: Legendre (the closed-form solve)
    and the monomials (LU) span the same space, so they differ by their integration
    errors, each one's change from rtol 1e-8 to 1e-10."""
    runs = {(b, r): _fig9_77(b, r) for b in ("monomial", "legendre") for r in (1e-8, 1e-10)}
    for name in ("length", "w_mid", "v_end", "tension0"):
        mono, leg = runs["monomial", 1e-8][name].values, runs["legendre", 1e-8][name].values
        err = (np.abs(mono - runs["monomial", 1e-10][name].values).max()
               + np.abs(leg - runs["legendre", 1e-10][name].values).max())
        scale = np.abs(mono).max()
        assert np.abs(leg - mono).max() <= 2 * err + 1e-12 * scale, name
