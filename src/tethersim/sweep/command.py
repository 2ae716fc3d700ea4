"""`tethersim sweep`: argument checks, a progress bar over runs, a closing summary."""
from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

SCHEME = re.compile(r"^(tcp|tls|ucx|ws|wss|inproc)://\S+$")


def sweep_command(sweep_file: Path, out: Path | None, scheduler: str | None,
                  workers: int | None, quiet: bool, fail, console,
                  overrides: dict | None = None):
    """Validate everything, then run; bad input -> fail(one line) before any file is written."""
    import typer
    from rich.console import Console
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                               TimeElapsedColumn, TimeRemainingColumn)

    from . import SweepError, WorkerError, load_sweep, run_sweep
    if workers is not None and workers < 0:
        fail(f"--workers {workers}: expected 0 (in this process) or more")
    if workers is not None and scheduler:
        fail("--workers sets the local cluster's size; it does not apply with --scheduler")
    if scheduler is not None and not SCHEME.match(scheduler):
        fail(f"--scheduler {scheduler!r}: expected an address such as tcp://HOST:PORT")
    try:
        spec = load_sweep(sweep_file, overrides)
    except SweepError as err:
        fail(str(err))
    out = out or Path("results") / spec.name
    if out.exists() and not out.is_dir():
        fail(f"--out {out} exists and is not a directory")
    where = scheduler or ("this process" if workers == 0 else
                          f"a local cluster of {workers or 'all'} worker processes")
    console.print(f"[bold]{spec.name}[/bold]: {len(spec.runs)} runs on {where} -> {out}",
                  highlight=False)
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), TimeRemainingColumn(), TextColumn("{task.fields[last]}"),
                  console=console, disable=quiet, transient=False) as bar:
        task = bar.add_task(spec.name, total=len(spec.runs), last="")

        def on_start(skipped, total):
            bar.update(task, completed=skipped)
            if skipped:
                bar.console.print(f"{skipped} of {total} runs already done: skipped",
                                  highlight=False)

        def on_row(row, n, total):
            bar.update(task, completed=n, last=f"{row['run']} {row['status']}")

        try:
            table = run_sweep(spec, out, scheduler, workers, on_row, on_start)
        except KeyboardInterrupt:
            console.print("interrupted: the summary so far is written; the same command "
                          "resumes the sweep", highlight=False)
            raise typer.Exit(130)
        except WorkerError as err:
            fail(str(err), 1)
        except OSError as err:  # the scheduler could not be reached, a disk is full
            fail((f"{scheduler}: " if scheduler else "") + " ".join(str(err).split()), 1)
    counts = Counter(table["status"])
    c = Console()
    c.print(f"{spec.name}: " + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())),
            highlight=False)
    for _, r in table[table["status"] == "error"].iterrows():
        c.print(f"  {r['run']}: {r['message']}", highlight=False, soft_wrap=True)
    c.print(f"  summary {out / 'summary.csv'}", highlight=False)
    if counts.get("lost") or counts.get("pending"):
        raise typer.Exit(1)
