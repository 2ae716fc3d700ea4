"""A control law's kink in time (its ramp's end) is a segment boundary of the run.

The Lyapunov law ramps its gain k1 in over ramp_time: its command's derivative jumps
at t = ramp_time. A step across the jump loses the method's order there, and the
error it makes stays in the run: on Fig. 8's Galerkin retrieval at rtol 1e-8 the
length's error against rtol 1e-11 was 6e-9 m before 600 s and 1.2e-6 m at 1000 s.
The run now stops its integration at the law's breakpoints and starts it again
(ControlLaw.breakpoints, simulation._run_segments), so the error of a smooth law is
all there is.
"""
from pathlib import Path

import numpy as np

import tethersim
from tethersim.control import build_control

SCENARIOS = Path(__file__).parents[2] / "scenarios"
FIG8 = SCENARIOS / "fig8_simplified_retrieval.toml"


def test_laws_name_their_kinks():
    sc = tethersim.load_scenario(FIG8)
    assert build_control(sc).breakpoints() == (600.0,)
    sc = tethersim.load_scenario(FIG8, {"control.ramp_time": "0 s"})
    assert build_control(sc).breakpoints() == ()
    sc = tethersim.load_scenario(SCENARIOS / "fig5_constant_length.toml")
    assert build_control(sc).breakpoints() == ()


def test_a_rate_table_names_its_times():
    """SEDS-2's tabulated reel rate is linear between its points: its slope jumps at each."""
    sc = tethersim.load_scenario(SCENARIOS / "missions" / "seds2.toml")
    law = build_control(sc)
    assert law.name == "table" and law.breakpoints() == tuple(law.times)


def test_no_step_straddles_the_ramp_end():
    """Fig. 8's nonlinear Galerkin retrieval over 1000 s: the length at rtol 1e-8 against
    rtol 1e-11 is as accurate after the ramp's end (600 s) as before it (within 3x:
    the error of the smooth law grows no faster; a step across the kink made it 200x),
    and the output at the breakpoint, an output time, is there once."""
    over = {"model.kind": "galerkin", "model.nonlinear": True, "run.duration": "1000 s"}
    loose, tight = (tethersim.simulate(tethersim.load_scenario(FIG8, over | {"run.rtol": r}))
                    for r in (1e-8, 1e-11))
    t = loose["time"].values
    assert np.all(np.diff(t) > 0) and np.count_nonzero(t == 600.0) == 1
    error = np.abs(loose["length"].values - tight["length"].values)
    before = error[t < 600.0].max()
    assert before > 0.0
    assert error.max() < 3.0 * before
