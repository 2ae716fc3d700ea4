"""Sweeps on real Dask clusters: --scheduler equals the default path; kill and restart."""
import logging
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from tethersim.sweep import TIMING, load_sweep, run_sweep

ROOT = Path(__file__).resolve().parents[2]
FIG5 = ROOT / "scenarios" / "fig5_constant_length.toml"


@pytest.fixture(scope="module")
def scheduler():
    """A real two-worker LocalCluster of processes, as a user would start one."""
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.ERROR)
    client = Client(cluster)
    # the workers are separate processes; they import tethersim like any user's would
    versions = client.run(lambda: __import__("tethersim").__version__)
    assert len(versions) == 2
    client.close()
    yield cluster.scheduler_address
    cluster.close()


def deterministic(table):
    return table.drop(columns=TIMING).reset_index(drop=True)


def sweep_cli(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "tethersim", "sweep", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def test_scheduler_gives_the_same_summary_as_the_default_local_cluster(tmp_path, scheduler):
    p = tmp_path / "small.toml"
    p.write_text(f'''
scenario = "{FIG5}"
[set]
"run.duration" = "0.02 orbit"
"run.output_interval" = "1 s"
"initial.state" = "equilibrium"
[grid]
"model.beads" = [3, 4]
"initial.length" = ["20 km", "3 km"]
''')
    out_remote, out_local = tmp_path / "remote", tmp_path / "local"
    proc = sweep_cli(p, "--out", out_remote, "--scheduler", scheduler, "-q")
    # meanwhile, the default path (a LocalCluster on all cores) from the Python API
    local = run_sweep(load_sweep(p), out_local)
    stdout, stderr = proc.communicate(timeout=180)
    assert proc.returncode == 0, stderr
    remote = pd.read_csv(out_remote / "summary.csv")
    assert list(remote["status"]) == ["completed"] * 4
    pd.testing.assert_frame_equal(deterministic(remote),
                                  deterministic(pd.read_csv(out_local / "summary.csv")))
    assert local["wall_time_s"].notna().sum() == 4
    for run in ("run-0000", "run-0001", "run-0002", "run-0003"):
        assert (out_remote / "runs" / f"{run}.nc").is_file()


def test_killed_sweep_restarts_without_redoing_completed_runs(tmp_path, scheduler):
    p = tmp_path / "six.toml"
    p.write_text(f'''
scenario = "{FIG5}"
[set]
"model.beads" = 4
"run.duration" = "1 orbit"
"run.output_interval" = "20 s"
[grid]
"initial.theta" = ["0 deg", "1 deg", "2 deg", "3 deg", "4 deg", "5 deg"]
''')
    out = tmp_path / "out"
    runs = out / "runs"
    proc = sweep_cli(p, "--out", out, "--scheduler", scheduler, "-q", start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not list(runs.glob("*.done.json")):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # the whole job, with no chance to tidy up
    proc.communicate(timeout=30)
    done = {f: f.stat().st_mtime_ns for f in runs.glob("*.done.json")}
    results = {f: f.stat().st_mtime_ns for f in runs.glob("*.nc")}
    assert 1 <= len(done) < 6, "kill the sweep part way"
    proc = sweep_cli(p, "--out", out, "--scheduler", scheduler, "-q")
    stdout, stderr = proc.communicate(timeout=180)
    assert proc.returncode == 0, stderr
    assert f"{len(done)} of 6 runs already done: skipped" in stderr
    for f, t in done.items():
        assert f.stat().st_mtime_ns == t, f"{f.name} was redone"
    for f, t in results.items():
        if f.with_name(f.name.replace(".nc", ".done.json")) in done:
            assert f.stat().st_mtime_ns == t, f"{f.name} was rewritten"
    assert len(list(runs.glob("*.done.json"))) == 6
    # the same summary as an uninterrupted sweep
    reference = run_sweep(load_sweep(p), tmp_path / "reference", scheduler=scheduler)
    pd.testing.assert_frame_equal(deterministic(pd.read_csv(out / "summary.csv")),
                                  deterministic(pd.read_csv(tmp_path / "reference" / "summary.csv")))
    assert list(reference["status"]) == ["completed"] * 6


def test_a_truncated_result_is_redone_on_the_cluster_too(tmp_path, scheduler):
    p = tmp_path / "two.toml"
    p.write_text(f'''
scenario = "{FIG5}"
[set]
"model.beads" = 4
"run.duration" = "0.01 orbit"
"run.output_interval" = "2 s"
[grid]
"initial.theta" = ["0 deg", "1 deg"]
''')
    out = tmp_path / "out"
    run_sweep(load_sweep(p), out, scheduler=scheduler)
    first = pd.read_csv(out / "summary.csv")
    nc = out / "runs" / "run-0001.nc"
    os.truncate(nc, nc.stat().st_size - 100)
    proc = sweep_cli(p, "--out", out, "--scheduler", scheduler)
    stdout, stderr = proc.communicate(timeout=180)
    assert proc.returncode == 0, stderr
    assert "run-0001 is redone: its result file is truncated" in " ".join(stderr.split())
    assert "1 of 2 runs already done: skipped" in stderr
    table = pd.read_csv(out / "summary.csv")
    assert table["redone"][1].startswith("its result file is truncated")
    pd.testing.assert_frame_equal(deterministic(table).drop(columns="redone"),
                                  deterministic(first).drop(columns="redone"))
