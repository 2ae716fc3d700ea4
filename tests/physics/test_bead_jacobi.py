"""The Jacobi integral of the bead chain is conserved at constant length, no control.

In the rotating LVLH frame the chain is autonomous and the Coriolis force does no
work, so J = sum m_j |R_j'|^2 / 2 + Omega^2/2 sum m_j (X_j^2 - 3 Y_j^2)
+ sum k_i v_i^2 / 2 is constant (docs/bead_model.md). J is dominated by the
constant gravity-gradient potential (-3/2 Omega^2 m l^2 ~ -4.5e5 J for 20 km) while
what actually varies is the vibrational energy, of the order of the kinetic energy
(~1e2 J here). So the drift is reported two ways:
    drift_J  = max_t |J(t) - J(0)| / |J(0)|       (the brief's measure)
    drift_KE = max_t |J(t) - J(0)| / max_t KE(t)  (relative to the exchanged energy)
with drift_KE = drift_J * |J| / KE ~ 3.6e3 drift_J.

Why the bounds:
- drift_J < 1e-9 at rtol = 1e-12 (the brief's bound). It separates two scales.
  A model inconsistency (a mass, stiffness or gravity coefficient differing
  between rhs and jacobi) changes J by a fraction of the vibrational energy,
  >~ 1e-3 KE ~ 1e-1 J ~ 2e-7 |J|. The integration error: each step's error
  changes J by at most ~ rtol |J| (J is quadratic in positions held to rtol), so
  ~2e4 steps at the tolerance would give 2e-8 |J| in the very worst case; but
  DOP853's true 8th-order error is far below its embedded 5th/3rd-order estimate
  and the per-step errors do not all add, so in practice it is orders of magnitude
  below 1e-9 (and is checked to be integration error by the next point).
- The drift must shrink with rtol: DOP853 holds each step's error at the
  tolerance, so the global error, and with it the drift, scales about like rtol:
  a factor 1e3 from rtol 1e-9 to 1e-12. We require at least 30: that leaves room
  for the round-off floor of J itself (~ 100 eps |J| ~ 2e-14 |J|, sums of terms of
  size |J|) being approached at rtol 1e-12. A drift that is a model error does not
  shrink at all.

N = 5 beads keeps the pair of one-orbit runs near 20 s on two cores: the step is
set by the fastest longitudinal mode (omega_max ~ 0.27 N rad/s), so the cost grows
like N; N = 10 is the slow variant.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tethersim.models.bead.chain import BeadChain
from tethersim.models.bead.initial import paper_state
from tethersim.models.bead.model import BeadModel


def jacobi_drift(system, bead_atol, n_beads, rtol, samples=401):
    chain = BeadChain.uniform(20e3, n_beads, 500.0, 8.35e-3)
    y0 = paper_state(system, chain, amplitude=(100.0, 1.0, 100.0))
    model = BeadModel(system, chain, y0)
    period = system.orbit_period
    sol = solve_ivp(model.rhs, (0.0, period), y0, method="DOP853", rtol=rtol,
                    atol=bead_atol(n_beads, chain.length / n_beads, system.omega, rtol),
                    t_eval=np.linspace(0.0, period, samples))
    assert sol.success
    jac = np.array([model.jacobi(t, y) for t, y in zip(sol.t, sol.y.T)])
    mass = chain.masses()
    kinetic = np.array([0.5 * np.sum(mass * np.sum(model.bead_states(y)[1] ** 2, axis=1))
                        for y in sol.y.T])
    drift = np.max(np.abs(jac - jac[0]))
    return drift / abs(jac[0]), drift / kinetic.max(), jac[0], kinetic.max(), sol.nfev


@pytest.mark.parametrize("n_beads", [5, pytest.param(10, marks=pytest.mark.slow)])
def test_jacobi_conserved_and_converges(system, bead_atol, n_beads):
    loose = jacobi_drift(system, bead_atol, n_beads, 1e-9)
    tight = jacobi_drift(system, bead_atol, n_beads, 1e-12)
    print(f"\nN = {n_beads}: J = {tight[2]:.6e} J, max KE = {tight[3]:.4g} J")
    for rtol, (d_j, d_ke, _, _, nfev) in ((1e-9, loose), (1e-12, tight)):
        print(f"  rtol {rtol:.0e}: drift/|J| = {d_j:.3e}, drift/KE = {d_ke:.3e} ({nfev} rhs calls)")
    assert np.isfinite(tight[0]) and tight[0] < 1e-9
    assert tight[0] < loose[0] / 30.0
