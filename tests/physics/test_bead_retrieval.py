"""Bead removal and addition at the anchor point: continuity, mass, topology."""
import numpy as np
import pytest

from tethersim.control import build_control
from tethersim.integrate import integrate_segment
from tethersim.models import build_model
from tethersim.scenario import scenario_from_dict

RHO, M = 8.35e-3, 500.0


def make(control, length="2 km", beads=8, amplitude=("20 m", "0 m", "20 m"),
         length_rate="0 m/s", **model):
    data = {"model": {"kind": "bead", "beads": beads, **model},
            "initial": {"length": length, "amplitude": list(amplitude), "theta": "2 deg",
                        "phi": "1 deg", "length_rate": length_rate},
            "control": control, "run": {"duration": "1 orbit", "rtol": 1e-10}}
    sc = scenario_from_dict(data)
    return build_model(sc, build_control(sc))


def until_event(model, name, t_stop=20000.0):
    y0 = model.initial_state()
    seg = integrate_segment(model.rhs, 0.0, y0, t_stop, np.array([]), model.events(),
                            rtol=1e-10, atol=1e-10)
    assert seg.status == "event" and seg.event == name, (seg.status, seg.event)
    return seg.t_end, seg.y_end


def snapshot(model, t, y):
    obs = model.observables(t, y)
    return obs, obs["bead_position"], obs["bead_velocity"]


RETRIEVALS = {
    "program": {"law": "program", "length_rate": "-5 m/s", "final_length": "0.5 km"},
    # 1.76 km on 250 m springs (reference length 2 km): b starts at 10 m, so the first
    # removal comes early
    "lyapunov": {"law": "lyapunov", "final_length": "0.5 km", "ramp_time": "0 s",
                 "reference_length": "2 km"},
}
START = {"program": "2 km", "lyapunov": "1.76 km"}


@pytest.mark.parametrize("law", list(RETRIEVALS))
def test_removal_is_continuous(law):
    model = make(RETRIEVALS[law], length=START[law])
    n0 = model.n_beads
    t, y = until_event(model, "bead_removal")
    before, pos0, vel0 = snapshot(model, t, y)
    ci = model.control_input(t, y)
    y_new = model.on_event("bead_removal", t, y)
    after, pos1, vel1 = snapshot(model, t, y_new)
    assert model.n_beads == n0 - 1
    # every remaining bead keeps its position and velocity (round-off of the
    # Cartesian <-> link-coordinate maps: ~1e-16 relative to the tether length)
    scale = np.abs(pos0).max()
    assert np.abs(pos1 - pos0[:-1]).max() <= 1e-12 * scale
    assert np.abs(vel1 - vel0[:-1]).max() <= 1e-12 * max(np.abs(vel0).max(), 1.0)
    info = model.last_event_info
    if law == "program":
        # the shuttle-end tension is continuous (Eq. 12c keeps the strain)
        assert after["tension0"] == pytest.approx(before["tension0"], rel=1e-9)
    else:
        # a tension law: its inputs theta' and the lagged reel rate are continuous, but
        # lambda moves with the deployed length's jump dl (the merged links' chord), so
        # T jumps by dT/dl * dl = m Omega^2 (3 (1 + eps lambda) + k1 - k3 theta'/Omega) dl,
        # to second order in dl (relative error ~ dl / l).
        om, lam, eps = model.system.omega, before["length"] / 2e3, RHO * 2e3 / M  # L = 2 km
        slope = M * om ** 2 * (3 * (1 + eps * lam) + 1.0 - 6.0 * ci.theta_rate / om)
        dl = info["delta_length"]
        assert after["tension0"] - before["tension0"] == pytest.approx(
            slope * dl, rel=10 * abs(dl) / before["length"] + 1e-9, abs=1e-9 * before["tension0"])
    # total tether mass is rho l before and after
    for obs in (before, after):
        assert obs["bead_mass"].sum() == pytest.approx(M + RHO * obs["length"], rel=1e-13)
    # Kinetic energy and momentum are not conserved: the removed bead's mass is
    # taken up by the new bead N, which keeps its own velocity (Eq. 12). The change is
    # exactly that of moving the mass dm = m_N' - m_{N-1} from v_N to v_{N-1}.
    m0, m1 = before["bead_mass"], after["bead_mass"]
    dm = m1[-1] - m0[-2]
    # (dm = m_N + rho * delta_length: the mass follows the deployed length)
    assert dm == pytest.approx(m0[-1] + RHO * info["delta_length"], rel=1e-9)
    v_n, v_n1 = vel0[-1], vel0[-2]
    dke = 0.5 * dm * v_n1 @ v_n1 - 0.5 * m0[-1] * v_n @ v_n
    dp = dm * v_n1 - m0[-1] * v_n
    assert info["delta_kinetic"] == pytest.approx(dke, rel=1e-9, abs=1e-12)
    assert info["delta_momentum"] == pytest.approx(np.linalg.norm(dp), rel=1e-9, abs=1e-12)
    # the deployed length jumps by the chord mismatch of the two merged links: the
    # new link is straight from O to the old bead N-1
    rest = before["link_rest_length"]
    strain = after["tension0"] / 61645.0  # the strain the new link carries
    chord = np.linalg.norm(pos0[-2]) / (1 + strain) - rest[-2:].sum()
    assert info["delta_length"] == pytest.approx(chord, rel=1e-9, abs=1e-9)


def test_addition_is_continuous():
    # segment 4 km / 20 = 200 m; the tether already moving out at 3 m/s (no step start)
    model = make({"law": "program", "length_rate": "+3 m/s", "final_length": "4 km"},
                 length="1.9 km", beads=20, length_rate="3 m/s")
    n0 = model.n_beads
    t, y = until_event(model, "bead_addition")
    before, pos0, vel0 = snapshot(model, t, y)
    y_new = model.on_event("bead_addition", t, y)
    after, pos1, vel1 = snapshot(model, t, y_new)
    assert model.n_beads == n0 + 1
    scale = np.abs(pos0).max()
    assert np.abs(pos1[:-1] - pos0).max() <= 1e-12 * scale
    assert np.abs(vel1[:-1] - vel0).max() <= 1e-12 * max(np.abs(vel0).max(), 1.0)
    # the new bead lies on the old shuttle-side link
    cross = np.cross(pos1[-1], pos0[-1])
    assert np.linalg.norm(cross) <= 1e-12 * np.linalg.norm(pos0[-1]) ** 2
    # ... moving out along it with the material, at l' (1 + s), so that the new
    # shuttle-side link keeps its strain while its rest length grows at l'; across the
    # link it turns with it (the transverse velocity of that point of the straight link)
    e = pos1[-1] / np.linalg.norm(pos1[-1])
    strain = before["tension0"] / 61645.0
    assert vel1[-1] @ e == pytest.approx(3.0 * (1 + strain), rel=1e-12)
    frac = np.linalg.norm(pos1[-1]) / np.linalg.norm(pos0[-1])
    transverse = lambda v: v - (v @ e) * e  # noqa: E731
    assert np.allclose(transverse(vel1[-1]), frac * transverse(vel0[-1]), rtol=1e-12, atol=1e-12)
    assert after["tension0"] == pytest.approx(before["tension0"], rel=1e-9)
    assert after["length"] == pytest.approx(before["length"], rel=1e-14)
    for obs in (before, after):
        assert obs["bead_mass"].sum() == pytest.approx(M + RHO * obs["length"], rel=1e-13)


def test_removal_of_a_straight_chain_keeps_length():
    # With the chain straight and equally strained, Eq. (12c) gives back exactly the
    # rest length of the two merged links: the deployed length does not jump.
    model = make({"law": "program", "length_rate": "-5 m/s", "final_length": "0.5 km"},
                 amplitude=("0 m", "0 m", "0 m"))
    q, dq, _ = model.split(model.initial_state())
    y = model.initial_state().copy()
    n = model.n_beads
    y[:2 * n] = 0.0  # on the local vertical
    y[6 * n] = 0.0  # at the removal instant
    strain = 1e-3
    y[2 * n:3 * n] = model.chain.rest_lengths(0.0) * (1 + strain)
    before = model.observables(0.0, y)
    model.on_event("bead_removal", 0.0, y)
    assert model.last_event_info["delta_length"] == pytest.approx(0.0, abs=1e-9 * before["length"])
