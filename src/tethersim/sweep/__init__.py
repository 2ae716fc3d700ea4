"""Sweeps and Monte Carlo: many runs of one base scenario, locally or on a Dask cluster.

    spec = load_sweep("sweeps/beads.toml")            # validated; SweepError if bad
    table = run_sweep(spec, "results/beads")          # all local cores
    table = run_sweep(spec, out, scheduler="tcp://host:8786")   # an existing cluster

spec.py parses sweep files (the schema is in its docstring and docs/sweeps.md),
execute.py runs them and marks completion, summary.py writes the table.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable

from .execute import WorkerError, completed_row, execute, prepare
from .spec import MAX_RUNS, RunSpec, SweepError, SweepSpec, load_sweep
from .summary import TIMING, summary_table, write_summary

__all__ = ["MAX_RUNS", "RunSpec", "SweepError", "SweepSpec", "TIMING", "WorkerError", "load_sweep",
           "run_sweep"]


def run_sweep(spec: SweepSpec, out, scheduler: str | None = None, workers: int | None = None,
              on_row: Callable[[dict, int, int], None] | None = None, on_start=None):
    """Run every run of `spec` not already done in `out`; return the summary DataFrame.

    scheduler: address of a running Dask scheduler; None starts a LocalCluster of
    `workers` processes (default: all cores); workers=0 runs in this process.
    on_start(n_skipped, n_total) is called once, on_row(row, n_finished, n_total)
    after each run's files are written. Ctrl-C writes the summary so far
    (unfinished runs "pending") and re-raises KeyboardInterrupt.
    """
    if isinstance(spec, (str, Path)):
        spec = load_sweep(spec)
    out = Path(out)
    prepare(out, spec)
    rows = {}
    for run in spec.runs:
        row = completed_row(out, run)
        if row is not None:
            rows[run.run_id] = row
    todo = [run for run in spec.runs if run.run_id not in rows]
    total = len(spec.runs)
    if on_start:
        on_start(len(rows), total)

    def finished(row):
        rows[row["run"]] = row
        if on_row:
            on_row(row, len(rows), total)

    try:
        if todo:
            execute(spec, out, todo, scheduler, workers, finished)
    finally:
        table = summary_table(spec, rows)
        write_summary(table, out)
    return table
