"""Ctrl-C during a run (integrate/interrupt.py): the first press stops the run at its
next step with what was computed, a second raises KeyboardInterrupt; outside a run
Ctrl-C is Python's own again."""
import os
import signal
import threading
from pathlib import Path

import pytest

from tethersim import load_scenario, simulate
from tethersim.integrate import interrupt

FIG5 = Path(__file__).resolve().parents[2] / "scenarios" / "fig5_constant_length.toml"


def test_first_press_is_a_request_second_raises():
    before = signal.getsignal(signal.SIGINT)
    with interrupt.deferred():
        assert not interrupt.requested()
        os.kill(os.getpid(), signal.SIGINT)
        assert interrupt.requested()
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
    assert not interrupt.requested()
    assert signal.getsignal(signal.SIGINT) is before


@pytest.mark.parametrize("method", ["DOP853-compiled", "DOP853", "RODAS4-compiled-cartesian"])
def test_a_run_stops_at_the_next_step_and_keeps_what_it_has(method):
    sc = load_scenario(FIG5,
                       {"model.beads": 10, "run.duration": "50 orbit", "run.method": method})
    simulate(load_scenario(FIG5,
                           {"model.beads": 10, "run.duration": "20 s", "run.method": method}))
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    ds = simulate(sc)
    timer.join()
    assert ds.attrs["status"] == "interrupted"
    assert 1 < ds.sizes["time"]
    assert ds.attrs["end_time_s"] < sc.duration
    assert not interrupt.requested()
