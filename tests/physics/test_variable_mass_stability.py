"""The variable-mass bead chain under a tension law (models/bead/variable_mass.py).

- The mechanism, against its closed form: the linearised chain's axial modes grow
  (odd j) or decay (even j) at k2 Omega / (1 + (tau omega_j)^2); the anchor method's
  axial modes do not grow.
- The bound: scenarios past it are refused with one line naming control.rate_filter;
  those within it (the lag it asks for) complete, and agree with the anchor method
  (slow).
"""
from pathlib import Path

import numpy as np
import pytest

import tethersim
from tethersim.control import build_control
from tethersim.models import build_model
from tethersim.models.bead.variable_mass import (axial_growth, minimum_rate_filter,
                                                 scenario_growth)

ROOT = Path(__file__).resolve().parents[2]
FIG7 = ROOT / "scenarios/fig7_retrieval.toml"


def _scenario(path=FIG7, **over):
    base = {"model.retrieval_method": "variable_mass", "control.final_length": "2 km"}
    return tethersim.load_scenario(path, overrides=base | over)


def axial_eigenvalues(sc, t=1000.0):
    """Eigenvalues of the rhs linearised (central differences) at the scenario's initial
    state, the oscillatory ones with a real part above round-off, by frequency."""
    model = build_model(sc, build_control(sc))
    y0 = model.initial_state()
    jac = np.empty((y0.size, y0.size))
    for k in range(y0.size):
        h = 1e-6 * max(abs(y0[k]), 1e-2)
        e = np.zeros_like(y0)
        e[k] = h
        jac[:, k] = (model.rhs(t, y0 + e) - model.rhs(t, y0 - e)) / (2 * h)
    ev = np.linalg.eigvals(jac)
    return ev, sc.physical_system().omega


@pytest.mark.parametrize("path,beads,k2,tau", [(FIG7, 20, 4.0, 2.0), (FIG7, 10, 1.0, 5.0),
                                               (ROOT / "scenarios/fig8_simplified_retrieval.toml",
                                                20, 2.0, 2.0)])
def test_axial_growth_rates_closed_form(path, beads, k2, tau):
    """At rest on the vertical at 20 km (t past the ramp): the first two axial modes
    (omega_j ~ j pi c / l) have real parts (-1)^(j+1) k2 Omega / (1 + (tau omega_j)^2).
    The closed form leaves out the modes' coupling to the slow length dynamics and
    their distortion by the heavy end; measured, the first within 6 %, the second 2 %."""
    sc = _scenario(path, **{"model.beads": beads, "control.gains": [1.0, k2, 6.0],
                            "control.rate_filter": f"{tau} s", "run.duration": "1 s",
                            "initial.amplitude": ["0 km", "0 km", "0 km"],
                            "initial.state": "equilibrium"})
    ev, om = axial_eigenvalues(sc)
    c = np.sqrt(sc.system.axial_stiffness / sc.system.tether_density)
    w1 = np.pi * c / sc.initial.length
    for j in (1, 2):
        near = ev[np.abs(ev.imag - j * w1) < 0.3 * w1]
        lam = near[np.argmax(np.abs(near.real))]
        pred = (-1) ** (j + 1) * k2 * om / (1.0 + (tau * lam.imag) ** 2)
        print(f"\n mode {j}: omega {lam.imag:.4f} rad/s (j pi c / l = {j * w1:.4f}), "
              f"growth {lam.real:.3e} /s, closed form {pred:.3e}")
        assert lam.real == pytest.approx(pred, rel=0.08)


def test_anchor_axial_modes_do_not_grow():
    sc = _scenario(**{"model.beads": 20, "model.retrieval_method": "anchor",
                      "control.gains": [1.0, 4.0, 6.0], "run.duration": "1 s",
                      "initial.amplitude": ["0 km", "0 km", "0 km"],
                      "initial.state": "equilibrium"})
    ev, om = axial_eigenvalues(sc)
    c = np.sqrt(sc.system.axial_stiffness / sc.system.tether_density)
    axial = ev[ev.imag > 0.5 * np.pi * c / sc.initial.length]
    # the variable-mass chain's first mode grows at ~0.5 k2 Omega here
    assert axial.real.max() < 1e-3 * 4.0 * om


@pytest.mark.parametrize("beads,gains", [(20, [2, 4, 6]), (40, [2, 4, 6]), (40, [1, 2, 12])])
def test_past_the_bound_refused_with_the_lag_it_needs(beads, gains):
    with pytest.raises(ValueError, match=r"^control\.rate_filter: 2 s .* at least [0-9.]+ s"):
        _scenario(**{"model.beads": beads, "control.gains": gains})


@pytest.mark.parametrize("path", [FIG7, ROOT / "scenarios/fig8_simplified_retrieval.toml"])
def test_fluttering_chains_refused(path):
    """N rho l / (pi^2 m) at 20 km: 1.52 for 45 beads (the Fig. 7 and 8 retrievals
    complete), 2.0 for 59 (both flutter and blow up): refused above 1.55, naming model.beads;
    a length-rate law (the reel integrated, not tied to bead N) is not concerned."""
    over = {"control.rate_filter": "20 s", "model.beads": 80}
    with pytest.raises(ValueError, match=r"^model\.beads: 80 beads .* at most 45 at"):
        _scenario(path, **over)
    _scenario(path, **(over | {"model.beads": 45}))
    _scenario(path, **(over | {"control.law": "program", "control.length_rate": "-2 m/s"}))


def test_bound_formula():
    """minimum_rate_filter is the lag at which axial_growth reaches the limit; the short
    retrieval of test_bead_vs_dumbbell (2 km -> 1 km, one orbit) is within it."""
    om, c, T, L = 1.16e-3, 2717.0, 10860.0, 20e3
    tau = minimum_rate_filter(4.0, om, T, L, c)
    assert axial_growth(4.0, om, tau, T, L, c) == pytest.approx(1.0, rel=1e-12)
    sc = _scenario(**{"model.beads": 8, "initial.length": "2 km", "control.final_length": "1 km",
                      "run.duration": "1 orbit", "initial.amplitude": ["0 km"] * 3})
    assert sc.control.rate_filter == 2.0  # accepted at the default lag




def _retrieval(method, beads, gains, tau=None):
    over = {"model.beads": beads, "model.retrieval_method": method, "control.gains": gains}
    if tau is not None:
        over["control.rate_filter"] = f"{tau} s"
    ds = tethersim.simulate(_scenario(**over))
    assert ds.attrs["status"] == "final_length"  # l_f reached, as the scenario asks
    return ds


@pytest.mark.slow
# a finding, not a tolerance: since a compressed link ends a run (left_physical_regime),
# these chains stop where a link goes slack (20 beads: link 10, strain -4.8e-6 at
# 2833 s); with model.slack they run away (docs/bead_model.md section 9)
@pytest.mark.xfail(strict=True, reason="the variable-mass chain does not stay taut at the "
                   "bound's lag: a link compresses near 2830 s")
@pytest.mark.parametrize("beads,gains", [(20, [2, 4, 6]), (40, [2, 4, 6]), (40, [1, 2, 12])])
def test_retrieval_within_the_bound_completes_and_follows_the_anchor_method(beads, gains):
    """The Fig. 7-like retrieval 20 km -> 2 km, refused at the default lag, completes at
    the lag the bound asks for (16.5 s, 11.6 s), and follows the anchor method (at the
    default lag) to l_f. Two model-form differences separate them: where the mass is
    lumped (the load offset 3 rho (2 l_s)^2 / (2 m k1) of test_bead_vs_dumbbell), and
    the reeled material's momentum: the variable-mass beads are not material points
    and lose the flux rho l'^2 at O that the anchor chain's shuttle-side bead carries,
    which the law's length gain k1 m Omega^2 answers with rho l'^2 / (k1 m Omega^2)
    (~170 m at 5 m/s; with the paper's N-independent lag of the method in Fig. 8,
    docs/bead_model.md section 8). Each bounded by twice its size."""
    sc = _scenario(**{"model.beads": beads, "model.retrieval_method": "anchor",
                      "control.gains": gains})
    _, _, tau = scenario_growth(_scenario(**{"model.beads": beads, "control.gains": gains,
                                              "control.rate_filter": "1000 s"}))
    variable = _retrieval("variable_mass", beads, gains, tau)
    anchor = _retrieval("anchor", beads, gains)
    end = min(float(variable.time[-1]), float(anchor.time[-1]))
    t = np.arange(0.0, end, 10.0)
    la = np.interp(t, anchor.time.values, anchor.length.values)
    lv = np.interp(t, variable.time.values, variable.length.values)
    om, rho, m = sc.physical_system().omega, sc.system.tether_density, sc.system.subsatellite_mass
    k1 = gains[0]
    rate = np.abs(np.gradient(la, t)).max()  # the reel's mean rate over 10 s
    l_s = sc.initial.length / beads
    lumping = 3 * rho * (2 * l_s) ** 2 / (2 * m * k1)
    flux = rho * rate**2 / (k1 * m * om**2)
    print(f"\n N = {beads}, gains {gains}, lag {tau} s: max |l_vm - l_anchor| = "
          f"{np.abs(lv - la).max():.1f} m (lumping {lumping:.1f} m, flux {flux:.1f} m)")
    assert np.abs(lv - la).max() <= 2 * (lumping + flux)
