"""Running a sweep: one task per run, on a Dask cluster (local or remote) or in-process.

The workers only compute: each task turns a resolved scenario TOML into
(Dataset, summary row) and ships both back. The client writes every file, so a
remote cluster needs no shared filesystem, only tethersim installed on its
workers. A run is complete when, in this order, its netCDF has been written
atomically and then its done-marker (the summary row as JSON, with the digest
of the scenario it came from) has been written atomically. A restarted sweep
skips every run whose marker matches its scenario and does the rest.
"""
from __future__ import annotations

import json
import math
import os
import tempfile
import time
import tomllib
from pathlib import Path
from typing import Callable

from .spec import RunSpec, SweepSpec

# statuses that mean "redo this run next time" (the run did not finish on its own terms)
NOT_DONE = {"interrupted", "lost"}


def run_one(run_id: str, scenario_toml: str, window: float = 0.25):
    """Worker task: simulate one resolved scenario; never raises.

    Returns (dataset or None, row) where row has status, message, times and the
    scalar measures of tethersim.analysis.measures.
    """
    started = time.perf_counter()
    row = {"run": run_id}
    ds = None
    try:
        from ..analysis.measures import summarize
        from ..scenario import scenario_from_dict
        from ..simulation import simulate
        sc = scenario_from_dict(tomllib.loads(scenario_toml), source=scenario_toml)
        ds = simulate(sc)
        row["status"] = str(ds.attrs["status"])
        row["message"] = _one_line(ds.attrs.get("status_message", ""))
        row["wall_time_s"] = float(ds.attrs.get("wall_time_s", math.nan))
        row.update(summarize(ds, window))
    except Exception as err:  # a fault in one run must not sink the sweep
        row["status"] = "error"
        row["message"] = _one_line(f"{type(err).__name__}: {err}")
    row["run_time_s"] = time.perf_counter() - started
    return ds, row


def _one_line(text) -> str:
    return " ".join(str(text).split())


# -- files ---------------------------------------------------------------------------
def run_paths(out: Path, run: RunSpec) -> dict[str, Path]:
    d = out / "runs"
    return {"toml": d / f"{run.run_id}.toml", "nc": d / f"{run.run_id}.nc",
            "done": d / f"{run.run_id}.done.json"}


def _atomic_write_text(path: Path, text: str):
    fd, tmp = tempfile.mkstemp(suffix=".part", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def completed_row(out: Path, run: RunSpec) -> dict | None:
    """The recorded row of a run already done for this very scenario, else None."""
    p = run_paths(out, run)
    try:
        marker = json.loads(p["done"].read_text())
    except (OSError, ValueError):
        return None
    if marker.get("digest") != run.digest:
        return None
    if marker["row"].get("status") not in ("error",) and not p["nc"].is_file():
        return None
    return marker["row"]


def record(out: Path, run: RunSpec, ds, row: dict):
    """Write the run's result (atomically), then its done-marker (atomically)."""
    from ..results import write_netcdf
    p = run_paths(out, run)
    if ds is not None:
        write_netcdf(ds, p["nc"])
    if row.get("status") in NOT_DONE:
        return
    _atomic_write_text(p["done"], json.dumps({"digest": run.digest, "row": row}, default=_json))


def _json(value):
    if hasattr(value, "item"):
        return value.item()
    raise TypeError(f"cannot store {value!r}")


def prepare(out: Path, spec: SweepSpec):
    """Create the output directory and write every run's resolved scenario."""
    (out / "runs").mkdir(parents=True, exist_ok=True)
    for stale in (out / "runs").glob("*.part"):  # torn temporaries of a killed sweep
        stale.unlink(missing_ok=True)
    _write_if_changed(out / "sweep.toml", spec.text)
    for run in spec.runs:
        _write_if_changed(run_paths(out, run)["toml"], run.scenario_toml)


def _write_if_changed(path: Path, text: str):
    try:
        if path.read_text() == text:
            return
    except OSError:
        pass
    _atomic_write_text(path, text)


# -- execution -----------------------------------------------------------------------
def execute(spec: SweepSpec, out: Path, todo: list[RunSpec], scheduler: str | None,
            workers: int | None, on_row: Callable[[dict], None]):
    """Run `todo`; call on_row(row) as each finishes (after its files are written)."""
    if workers == 0 and scheduler is None:
        for run in todo:
            ds, row = run_one(run.run_id, run.scenario_toml, spec.window)
            record(out, run, ds, row)
            on_row(row)
        return
    from distributed import Client, as_completed
    cluster = None
    if scheduler is None:
        cluster = _local_cluster(workers)
        client = Client(cluster)
    else:
        client = Client(scheduler, timeout="20s")
    try:
        _check_workers(client)
        futures = {}
        for priority, run in enumerate(todo):
            f = client.submit(run_one, run.run_id, run.scenario_toml, spec.window,
                              key=f"tethersim-{spec.name}-{run.run_id}-{run.digest[:12]}",
                              pure=False, priority=-priority, retries=0)
            futures[f] = run
        for f in as_completed(futures):
            run = futures[f]
            try:
                ds, row = f.result()
            except Exception as err:  # the worker died, the connection broke
                ds, row = None, {"run": run.run_id, "status": "lost",
                                 "message": _one_line(f"{type(err).__name__}: {err}")}
            record(out, run, ds, row)
            on_row(row)
            f.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _local_cluster(workers):
    import logging

    from distributed import LocalCluster
    n = workers or os.cpu_count() or 1
    return LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                        dashboard_address=None, silence_logs=logging.ERROR)


class WorkerError(RuntimeError):
    """The cluster cannot run tethersim."""


def _check_workers(client):
    client.wait_for_workers(1, timeout=60)
    try:
        versions = client.run(_probe_by_value())
    except Exception as err:
        raise WorkerError(f"the Dask workers cannot import tethersim ({type(err).__name__}: "
                          f"{_one_line(err)}); install it where the workers run") from None
    from .. import __version__
    bad = {w: v for w, v in versions.items() if v != __version__}
    if bad:
        w, v = next(iter(bad.items()))
        raise WorkerError(f"worker {w} has tethersim {v}, this client {__version__}")


def _probe_by_value():
    # a closure cloudpickle sends by value, so a worker without tethersim reports
    # ModuleNotFoundError instead of failing to unpickle the task
    def probe():
        import tethersim
        return tethersim.__version__
    return probe
