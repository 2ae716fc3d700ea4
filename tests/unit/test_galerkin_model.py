"""The Galerkin model's contract: layout, observables, factory, events, control modes."""
from pathlib import Path

import numpy as np
import pytest

from tethersim.control import NoControl, ProgramLaw
from tethersim.control.base import ControlLaw
from tethersim.models import build_model
from tethersim.models.base import COMMON_OBSERVABLES
from tethersim.models import build_model
from tethersim.models.galerkin import GalerkinModel
from tethersim.scenario import load_scenario
from tethersim.system import System

SYS = System()
SCEN = Path(__file__).resolve().parents[2] / "scenarios"


class ConstantTension(ControlLaw):
    mode = "tension"
    name = "constant_tension"

    def __init__(self, value):
        self.value = value

    def tension(self, inp):
        return self.value


def test_state_layout_and_initial_state():
    m = GalerkinModel(SYS, 3, 2, length=20e3, amplitude=(100.0, 1.0, 50.0), theta=0.1,
                      phi=-0.2, theta_rate=1e-4, phi_rate=2e-4)
    y = m.initial_state()
    assert m.n_coordinates == 2 + 3 + 2 + 3
    assert y.shape == (m.n_states,) == (2 * m.n_coordinates + 1,)
    A, B, C = m.modal(y)
    assert list(A) == [100.0, 0, 0] and list(B) == [1.0, 0] and list(C) == [50.0, 0, 0]
    q, dq, length, _ = m.split(y)
    assert (q[0], q[1], dq[0], dq[1], length) == (0.1, -0.2, 1e-4, 2e-4, 20e3)
    assert np.all(dq[2:] == 0)
    mt = GalerkinModel(SYS, 3, 2, length=20e3, control=ConstantTension(60.0), length_rate=-2.0)
    assert mt.n_states == 2 * mt.n_coordinates + 2
    assert mt.length_rate(0.0, mt.initial_state()) == -2.0


def test_observables():
    m = GalerkinModel(SYS, 3, 3, length=20e3, amplitude=(100.0, 1.0, 100.0), theta=0.05)
    obs = m.observables(0.0, m.initial_state())
    for name in set(COMMON_OBSERVABLES) - {"orbits"}:
        assert isinstance(obs[name], float), name
    assert obs["u_mid"] == pytest.approx(100.0) and obs["w_mid"] == pytest.approx(100.0)
    assert obs["theta"] == 0.05 and obs["phi"] == 0.0
    assert obs["tension0_nd"] == pytest.approx(obs["tension0"] / SYS.tension_scale(20e3))
    pos = obs["tether_position"]
    assert pos.shape == (41, 3)
    assert np.all(pos[-1] == 0.0)  # O
    assert np.linalg.norm(pos[0]) == pytest.approx(20e3 + obs["v_end"], rel=1e-12)
    assert obs["modal_A"].shape == (3,) and obs["modal_B"].shape == (3,)
    assert np.isfinite(obs["jacobi"])


def test_factory_from_scenario():
    sc = load_scenario(SCEN / "fig5_constant_length.toml",
                       {"model.kind": "galerkin", "model.lateral_modes": 4,
                        "model.longitudinal_modes": 2, "model.nonlinear": False})
    m = build_model(sc, NoControl())
    assert isinstance(m, GalerkinModel)
    assert (m.basis.n, m.basis.nl, m.nonlinear) == (4, 2, False)
    A, B, C = m.modal(m.initial_state())
    assert (A[0], B[0], C[0]) == pytest.approx((100.0, 1.0, 100.0))
    assert m.describe()["model_kind"] == "galerkin"
    assert isinstance(build_model(sc, NoControl()), GalerkinModel)


def test_diverged():
    m = GalerkinModel(SYS, 2, 2, length=5e3, amplitude=(100.0, 0.0, 0.0))
    y = m.initial_state()
    assert not m.diverged(y)
    y2 = y.copy(); y2[2] = 6e3
    assert m.diverged(y2)
    y3 = y.copy(); y3[5] = np.nan
    assert m.diverged(y3)
    # large alternating monomial coefficients of a small field are not a divergence:
    # v = 6000 (xi - xi^2) is at most 1500 m on a 5 km tether
    y4 = y.copy(); y4[4], y4[5] = 6e3, -6e3
    assert not m.diverged(y4)
    y4[4], y4[5] = 3e4, -3e4
    assert m.diverged(y4)


def test_events():
    law = ProgramLaw(length_rate=-5.0, final_length=1e3)
    m = GalerkinModel(SYS, 2, 2, length=20e3, control=law, stop_at_final_length=True)
    names = [e.name for e in m.events()]
    assert names == ["length_floor", "final_length"]
    y = m.initial_state()
    assert m.events()[1](0.0, y) == pytest.approx(19e3)
    assert m.on_event("final_length", 0.0, y) is None
    # without stop_at_final_length the reel stops at l_f and holds it
    held = GalerkinModel(SYS, 2, 2, length=20e3, control=law)
    assert [e.name for e in held.events()] == ["length_floor", "final_length"]
    y_new = held.on_event("final_length", 100.0, y)
    assert np.array_equal(y_new, y) and held.holding
    assert held.rhs(100.0, y)[-1] == 0.0
    assert [e.name for e in held.events()] == ["length_floor"]
    assert [e.name for e in GalerkinModel(SYS, 2, 2).events()] == ["length_floor"]


def test_reel_acceleration_follows_the_law():
    """l'' from the central difference of an exponential reel law: l'' = (l - l_f) / tau^2."""
    tau, lf = 2000.0, 1e3
    law = ProgramLaw(time_constant=tau, final_length=lf)
    m = GalerkinModel(SYS, 3, 3, length=20e3, amplitude=(100.0, 1.0, 100.0), control=law)
    y = m.initial_state()
    dy = m.rhs(0.0, y)
    assert dy[-1] == pytest.approx(-(20e3 - lf) / tau, rel=1e-14)
    _, ldd = m.accelerations(0.0, y)
    # the law is linear in l: the central difference is exact up to round-off
    assert ldd == pytest.approx((20e3 - lf) / tau**2, rel=1e-9)


def test_reel_stop_gives_no_acceleration_spike():
    """A constant-rate law that switches to 0 at l_f: l'' = 0 up to the switch."""
    law = ProgramLaw(length_rate=-2.6, final_length=1e3)
    m = GalerkinModel(SYS, 2, 2, length=1e3 + 1e-3, control=law)
    _, ldd = m.accelerations(0.0, m.initial_state())
    assert ldd == 0.0


def test_tension_mode_meets_the_commanded_tension():
    """With a tension law, Eq. (8a) fixes l'': the reported tension0 (the force along the
    body axis at O) is the command's share along it, 1/|(u', 1, w')| at O."""
    m = GalerkinModel(SYS, 3, 3, length=20e3, amplitude=(100.0, 1.0, 100.0),
                      control=ConstantTension(40.0), length_rate=-3.0)
    y = m.initial_state()
    obs = m.observables(0.0, y)
    slope = np.pi * 100.0 / 20e3  # u'(0) = w'(0) of the first sine mode
    assert m._reel_pull_y(y) == pytest.approx(1.0 / np.sqrt(1.0 + 2.0 * slope**2), rel=1e-14)
    assert obs["tension0"] == pytest.approx(40.0 * m._reel_pull_y(y), rel=1e-12)
    assert obs["length_rate"] == -3.0
    dy = m.rhs(0.0, y)
    assert dy[-2] == -3.0 and dy[-1] == pytest.approx(obs["length_acceleration"])
    # less than the static T(0) (47 N) plus the lateral stretch: the reel pays out (l'' > 0)
    assert dy[-1] > 0


def test_simplified_system_holds_the_vertical():
    s = System(kind="simplified", gravity=3.0e-3)
    m = GalerkinModel(s, 2, 2, length=20e3, amplitude=(0.0, 1.0, 100.0), theta=0.3)
    y = m.initial_state()
    assert y[0] == 0.0
    dy = m.rhs(0.0, y)
    N = m.n_coordinates
    assert dy[N] == 0.0 and dy[N + 1] == 0.0
    assert np.isfinite(m.jacobi(0.0, y))


def test_compiled_integrator_matches_scipy():
    """integrate_segment(method="DOP853-compiled") on the Galerkin model's compiled problem."""
    from tethersim.integrate import integrate_segment
    m = GalerkinModel(SYS, 3, 3, length=20e3, amplitude=(100.0, 1.0, 100.0), theta=0.05)
    t_end = 0.02 * SYS.orbit_period
    t_out = np.linspace(0.0, t_end, 5)
    rtol, atol = 1e-10, 1e-12
    segs = [integrate_segment(m.rhs, 0.0, m.initial_state(), t_end, t_out, m.events(), meth,
                              rtol, atol, m.diverged) for meth in ("DOP853-compiled", "DOP853")]
    assert all(s.status == "completed" for s in segs)
    ya, yb = np.array(segs[0].y), np.array(segs[1].y)
    # the same method and tolerances: the two agree to the tolerance times the size
    assert np.max(np.abs(ya - yb)) < 1e3 * rtol * np.max(np.abs(yb))
    # a law without a compiled form (control/compiled.py) is refused
    with pytest.raises(NotImplementedError):
        GalerkinModel(SYS, 2, 2, control=ConstantTension(40.0)).compiled_problem()
