"""The bead count follows the deployed length: l / l_s beads, l_s = L / beads."""
from pathlib import Path

import pytest

from tethersim import load_scenario, simulate
from tethersim.scenario import scenario_from_dict

FIG7 = Path(__file__).resolve().parents[2] / "scenarios" / "fig7_retrieval.toml"


def retrieve_then_deploy(beads):
    sc = load_scenario(FIG7, {"model.beads": beads})
    ds = simulate(sc)
    assert ds.attrs["status"] == "final_length"
    seg = 20e3 / beads
    # stopped within 0.1 % above l_f = 1 km: the anchor segment b is then in (0, l_s],
    # and the count is l_f / l_s (b = l_s - 1 m means the next removal is 1 m away)
    n_end = int(ds.n_beads[-1])
    assert n_end == round(1e3 / seg)
    removals = int((ds.event_kind.values == "bead_removal").sum())
    assert removals == int(ds.n_beads[0]) - n_end
    # deploy a 1 km tether of the same springs back out to 20 km + l_s / 2 (at 10 m/s,
    # the tether already moving out at t = 0): `beads` springs and b = l_s / 2; the
    # reel outruns the springs near O at 1 km (they go slack): slack links
    final = 20e3 + seg / 2
    dep = scenario_from_dict({
        "model": {"beads": beads, "slack": True},
        "initial": {"length": "1 km", "length_rate": "10 m/s"},
        "control": {"law": "program", "length_rate": "10 m/s", "final_length": f"{final} m",
                    "reference_length": "20 km"},
        "run": {"duration": "2000 s", "output_interval": "20 s"}})
    out = simulate(dep)
    assert out.attrs["status"] == "completed", out.attrs.get("status_message")
    assert float(out.length[-1]) == pytest.approx(final, rel=1e-9)
    assert int(out.n_beads[0]) == round(1e3 / seg)
    assert int(out.n_beads[-1]) == beads  # restored
    additions = int((out.event_kind.values == "bead_addition").sum())
    assert additions == beads - int(out.n_beads[0])
    return ds, out


def test_bead_count_follows_length_20_beads():
    retrieve_then_deploy(20)


@pytest.mark.slow
def test_bead_count_follows_length_80_beads():
    ds, out = retrieve_then_deploy(80)
    assert int(ds.n_beads[-1]) == 4


# scipy's loop on the model (41 s on a 2-core AMD EPYC) in the slow set; the compiled path
# runs by default
@pytest.mark.parametrize("method", [pytest.param("DOP853", marks=pytest.mark.slow),
                                    "DOP853-compiled"])
def test_deployment_to_a_whole_number_of_springs(method):
    # at l_f = L the last addition and the final-length stop fall on the same instant:
    # either order must end with `beads` beads and b = 0
    dep = scenario_from_dict({
        "model": {"beads": 20},
        "initial": {"length": "1 km", "length_rate": "10 m/s"},
        "control": {"law": "program", "length_rate": "10 m/s", "final_length": "20 km"},
        "run": {"duration": "2000 s", "output_interval": "20 s", "method": method}})
    out = simulate(dep)
    assert int(out.n_beads[-1]) == 20
    assert float(out.link_rest_length[-1].max()) == pytest.approx(1e3, rel=1e-9)
