"""Signals: SIGTERM, like Ctrl-C, stops a run at its next step and keeps what it
computed in a valid result (status "interrupted", exit status 130); no temporary
file is left beside it."""
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import tethersim
from tethersim.integrate import interrupt

FIG5 = Path(__file__).resolve().parents[2] / "scenarios" / "fig5_constant_length.toml"


def _start(out, *extra):
    return subprocess.Popen([sys.executable, "-m", "tethersim", "run", str(FIG5), "-o", str(out),
                             "--set", 'run.duration="500 orbit"', "--set", "model.beads=20",
                             "--set", 'run.output_interval="100 s"', *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_running(proc, seconds):
    """Let the run get going (past imports and compilation) without finishing."""
    time.sleep(seconds)
    assert proc.poll() is None, proc.communicate()


@pytest.mark.slow  # 25 s of waiting; test_sigterm_in_process covers the mechanism quickly
def test_sigterm_keeps_a_valid_interrupted_result(tmp_path):
    out = tmp_path / "run.nc"
    proc = _start(out)
    # past the imports and the first compilation (a fresh install compiles for ~15 s)
    _wait_running(proc, 25.0)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    ds = tethersim.read_netcdf(out)
    assert ds.attrs["status"] == "interrupted"
    t = ds["time"].values
    assert t.size > 1 and np.all(np.diff(t) > 0) and t[-1] < ds.attrs["end_time_s"] + 1e-9
    assert np.all(np.isfinite(ds["theta"].values))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]


def test_sigterm_in_process_stops_at_the_next_step():
    sc = tethersim.load_scenario(FIG5, {"model.beads": 10, "run.duration": "50 orbit"})
    tethersim.simulate(tethersim.load_scenario(FIG5, {"model.beads": 10, "run.duration": "20 s"}))
    before = signal.getsignal(signal.SIGTERM)
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGTERM))
    timer.start()
    ds = tethersim.simulate(sc)
    timer.join()
    assert ds.attrs["status"] == "interrupted"
    assert 1 < ds.sizes["time"] and ds.attrs["end_time_s"] < sc.duration
    assert not interrupt.requested()
    assert signal.getsignal(signal.SIGTERM) is before
