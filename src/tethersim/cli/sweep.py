"""`tethersim sweep`: argument checks, a progress bar over runs, a closing summary.

The sweep itself (files, completion marks, the Dask cluster) is tethersim.sweep's.
"""
from __future__ import annotations

import re
from collections import Counter
from pathlib import Path
from typing import List, Optional

import typer
from rich.text import Text

from .app import Quiet, console, fail, overrides, say

SCHEME = re.compile(r"^(tcp|tls|ucx|ws|wss|inproc)://\S+$")
# a sweep of more runs than this shows a progress bar while its runs are validated
SHOW_VALIDATION = 200


def sweep(
    sweep_file: Path = typer.Argument(..., help="sweep file (TOML)"),
    out: Optional[Path] = typer.Option(None, "--out", "-o",
                                       help="output directory [default: results/<sweep name>]"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler",
                                            help="a running Dask scheduler, tcp://HOST:PORT"),
    workers: Optional[int] = typer.Option(None, "--workers", "-w",
                                          help="local worker processes [default: all cores]; "
                                               "0 runs in this process"),
    set_: Optional[List[str]] = typer.Option(None, "--set",
                                             help="override for every run: key=TOML value"),
    quiet: Quiet = False,
    force: bool = typer.Option(False, "--force",
                               help="an --out that holds another sweep: keep its runs that "
                                    "match this one, move the rest to OUT/superseded/"),
):
    """Run a sweep (a grid or random samples of a base scenario), locally or on a Dask cluster."""
    from ..scenario import ScenarioError
    try:
        given = overrides(set_)
    except ScenarioError as err:
        fail(str(err))
    sweep_command(sweep_file, out, scheduler, workers, quiet, given, force)


def sweep_command(sweep_file: Path, out: Path | None, scheduler: str | None,
                  workers: int | None, quiet: bool, given: dict | None = None,
                  force: bool = False):
    """Validate everything, then run; bad input -> fail(one line) before any file is written.

    force: an --out that holds another sweep keeps the runs that match this one and
    moves the rest to OUT/superseded/ (without it: refused, exit status 2).
    """
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from ..sweep import SweepError, check_out, load_sweep
    if workers is not None and workers < 0:
        fail(f"--workers {workers}: expected 0 (in this process) or more")
    if workers is not None and scheduler:
        fail("--workers sets the local cluster's size; it does not apply with --scheduler")
    if scheduler is not None and not SCHEME.match(scheduler):
        fail(f"--scheduler {scheduler!r}: expected an address such as tcp://HOST:PORT")
    checking = {}

    def on_validate(k, n):  # a big sweep takes a while to validate: show it
        if n <= SHOW_VALIDATION or quiet:
            return
        if not checking:
            checking["bar"] = Progress(TextColumn("validating runs"), BarColumn(),
                                       MofNCompleteColumn(), TimeElapsedColumn(),
                                       console=console, transient=True)
            checking["bar"].start()
            checking["task"] = checking["bar"].add_task("", total=n)
        checking["bar"].update(checking["task"], completed=k)

    try:
        spec = load_sweep(sweep_file, given or {}, on_validate)
    except SweepError as err:
        fail(str(err))
    finally:
        if checking:
            checking["bar"].stop()
    out = out or Path("results") / spec.name
    try:
        check_out(out, spec, force)
    except SweepError as err:
        fail(str(err))
    where = scheduler or ("this process" if workers == 0 else
                          f"a local cluster of {workers or 'all'} worker processes")
    console.print(Text.assemble((spec.name, "bold"),
                                f": {len(spec.runs)} runs on {where} -> {out}"), highlight=False)
    table = _run(spec, out, scheduler, workers, quiet, force)
    counts = Counter(table["status"])
    say(f"{spec.name}: " + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())))
    for _, r in table[table["status"] == "error"].iterrows():
        say(f"  {r['run']}: {r['message']}", soft_wrap=True)
    redone = table[table["redone"].fillna("") != ""]
    if len(redone):
        say(f"  {len(redone)} redone: an earlier record failed its check (column redone)")
    say(f"  summary {out / 'summary.csv'}")
    if counts.get("lost") or counts.get("pending"):
        raise typer.Exit(1)


def _run(spec, out: Path, scheduler: str | None, workers: int | None, quiet: bool,
         force: bool):
    """run_sweep under a progress bar; the summary table, or one line and an exit status."""
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                               TimeElapsedColumn, TimeRemainingColumn)

    from ..sweep import SweepError, WorkerError, run_sweep
    with Progress(TextColumn("{task.description}", style="bold", markup=False), BarColumn(),
                  MofNCompleteColumn(), TimeElapsedColumn(), TimeRemainingColumn(),
                  TextColumn("{task.fields[last]}", markup=False),
                  console=console, disable=quiet, transient=False) as bar:
        task = bar.add_task(spec.name, total=len(spec.runs), last="")
        check = {}

        def on_check(k, n):
            if "task" not in check:
                check["task"] = bar.add_task("checking recorded runs", total=n, last="")
            bar.update(check["task"], completed=k)
            if k == n:
                bar.remove_task(check["task"])

        def on_note(text):
            bar.console.print(text, highlight=False, markup=False)

        def on_start(skipped, total):
            bar.update(task, completed=skipped)
            if skipped:
                bar.console.print(f"{skipped} of {total} runs already done: skipped",
                                  highlight=False)

        def on_row(row, n, total):
            bar.update(task, completed=n, last=f"{row['run']} {row['status']}")

        try:
            return run_sweep(spec, out, scheduler, workers, on_row, on_start,
                             other_sweep="keep" if force else "refuse", on_note=on_note,
                             on_check=on_check)
        except SweepError as err:  # another sweep took --out meanwhile
            fail(str(err))
        except KeyboardInterrupt:
            console.print("interrupted: the summary so far is written; the same command "
                          "resumes the sweep", highlight=False)
            raise typer.Exit(130)
        except WorkerError as err:
            fail(str(err), 1)
        except OSError as err:  # the scheduler could not be reached, a disk is full
            fail((f"{scheduler}: " if scheduler else "") + " ".join(str(err).split()), 1)
