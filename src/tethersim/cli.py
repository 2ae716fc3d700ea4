"""The `tethersim` command. It parses arguments and calls the library."""
from __future__ import annotations

import sys
from pathlib import Path
from typing import List, Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from .scenario import ScenarioError, load_scenario, parse_override

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="tethersim: flexible tethered satellite systems.")
console = Console(stderr=True)


@app.callback()
def _root():
    """tethersim: flexible tethered satellite systems."""


def fail(message: str, code: int = 2):
    """One line, no traceback, exit status 2 for bad input."""
    console.print(f"[red]error:[/red] {message}", highlight=False, soft_wrap=True)
    raise typer.Exit(code)


def _overrides(values: list[str] | None) -> dict:
    out = {}
    for text in values or []:
        key, value = parse_override(text)
        out[key] = value
    return out


@app.command()
def run(
    scenario: Path = typer.Argument(..., help="scenario file (TOML)"),
    output: Optional[Path] = typer.Option(
        None, "-o", "--output",
        help="netCDF file to write (a directory when the file lists several variants)"),
    set_: Optional[List[str]] = typer.Option(None, "--set", help="override: key=TOML value"),
    variant: Optional[str] = typer.Option(None, "--variant", help="run only this variant"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
):
    """Run a scenario (each of its model variants) and write the results as netCDF."""
    from .scenario import load_variants
    try:
        overrides = _overrides(set_)
        if variant is not None:
            cases = [(variant, load_scenario(scenario, overrides, variant=variant))]
        else:
            cases = load_variants(scenario, overrides)
        several = len(cases) > 1
        if several:
            folder = output or Path("results") / scenario.stem
            if folder.suffix == ".nc":
                fail(f"--output {folder}: this file lists {len(cases)} variants; give a directory")
            outs = [folder / f"{sc.name}.nc" for _, sc in cases]
        else:
            outs = [output or Path("results") / f"{cases[0][1].name}.nc"]
            if outs[0].suffix != ".nc":
                fail(f"--output {outs[0]}: expected a .nc file")
            if outs[0].is_dir():
                fail(f"--output {outs[0]} is a directory")
    except ScenarioError as err:
        fail(str(err))
    for (label, sc), out in zip(cases, outs):
        ds = _run_one(sc, out, quiet)
        if ds.attrs["status"] == "interrupted":
            raise typer.Exit(130)


def _run_one(sc, out, quiet):
    from .results import write_netcdf
    from .simulation import simulate
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                  TextColumn("{task.fields[orbits]:.3f} orbit"), TimeElapsedColumn(),
                  console=console, disable=quiet, transient=True) as bar:
        task = bar.add_task(sc.name, total=1.0, orbits=0.0)
        omega = sc.physical_system().omega

        def progress(t, duration):
            bar.update(task, completed=t / duration, orbits=t * omega / 6.283185307179586)

        ds = simulate(sc, progress=progress)
    write_netcdf(ds, out)
    _summary(ds, out)
    return ds


@app.command()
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
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
):
    """Run a sweep (a grid or random samples of a base scenario), locally or on a Dask cluster."""
    from .sweep.command import sweep_command
    try:
        overrides = _overrides(set_)
    except ScenarioError as err:
        fail(str(err))
    sweep_command(sweep_file, out, scheduler, workers, quiet, fail, console, overrides)


def _summary(ds, out):
    status = ds.attrs["status"]
    end = float(ds["orbits"][-1]) if ds.sizes["time"] else 0.0
    c = Console()
    c.print(f"[bold]{ds.attrs['scenario_name']}[/bold]: {status} at {end:.4f} orbit "
            f"({ds.attrs['end_time_s']:.1f} s) in {ds.attrs['wall_time_s']:.1f} s wall", highlight=False)
    if ds.attrs.get("status_message"):
        c.print(f"  {ds.attrs['status_message']}", highlight=False)
    if ds.sizes["time"]:
        import numpy as np
        last = ds.isel(time=-1)
        c.print(f"  final: length {float(last['length']) / 1e3:.4f} km, "
                f"theta {np.degrees(float(last['theta'])):.3f} deg, "
                f"phi {np.degrees(float(last['phi'])):.3f} deg, "
                f"v_end {float(last['v_end']):.3f} m, "
                f"T0/(m Omega^2 L) {float(last['tension0_nd']):.4f}", highlight=False)
        c.print(f"  max |u_mid| {float(abs(ds['u_mid']).max()):.2f} m, "
                f"max |w_mid| {float(abs(ds['w_mid']).max()):.2f} m", highlight=False)
        if "jacobi" in ds and np.isfinite(ds["jacobi"]).all():
            j = ds["jacobi"].values
            c.print(f"  Jacobi integral drift {(j.max() - j.min()) / abs(j[0]):.2e} (relative)",
                    highlight=False)
    c.print(f"  written {out}", highlight=False)


def _load_result(path: Path):
    """A tethersim result to draw, or one line and exit 2."""
    from rich.markup import escape

    from .plotting.geometry import PlotInputError, check_dataset
    from .results import read_netcdf
    if not path.is_file():
        fail(f"{path}: no such file")
    try:
        ds = read_netcdf(path)
    except Exception as err:  # noqa: BLE001 - any unreadable file is bad input
        fail(f"{path}: not a netCDF result ({type(err).__name__})")
    try:
        check_dataset(ds)
    except PlotInputError as err:
        fail(escape(f"{path}: {err}"))
    return ds


@app.command()
def snapshot(
    result: Path = typer.Argument(..., help="netCDF result of `tethersim run`"),
    at: str = typer.Option("end", "--at", help="time in orbits, or 'end' for the last state"),
    output: Path = typer.Option(..., "-o", "--output", help="PNG file to write"),
    frame: str = typer.Option("lvlh", "--frame", help="lvlh, or body (the line O -> subsatellite)"),
    exaggerate: float = typer.Option(1.0, "--exaggerate", help="factor on lateral displacements"),
    trail: float = typer.Option(0.05, "--trail", help="trail length (orbits; 0 for none)"),
):
    """Draw the tether's 3-D shape at one time as PNG."""
    from rich.markup import escape

    from .plotting.geometry import PlotInputError
    from .plotting.snapshot import check_output, check_view, snapshot as draw
    try:
        check_output(output, (".png",))
        check_view(frame, exaggerate, trail)
        ds = _load_result(result)
        view = draw(ds, at, output, frame, exaggerate, trail)
    except PlotInputError as err:
        fail(escape(str(err)))
    t = float(view.ds["orbits"].values[view.index])
    Console().print(f"written {output} (t = {t:.4f} orbit)", highlight=False)


@app.command()
def animate(
    result: Path = typer.Argument(..., help="netCDF result of `tethersim run`"),
    output: Path = typer.Option(..., "-o", "--output", help=".gif or .mp4 file to write"),
    frame: str = typer.Option("lvlh", "--frame", help="lvlh, or body (the line O -> subsatellite)"),
    exaggerate: float = typer.Option(1.0, "--exaggerate", help="factor on lateral displacements"),
    fps: float = typer.Option(20.0, "--fps", help="frames per second"),
    start: Optional[float] = typer.Option(None, "--start", help="first time (orbits)"),
    end: Optional[float] = typer.Option(None, "--end", help="last time (orbits)"),
    every: int = typer.Option(1, "--every", help="draw every k-th stored sample"),
    trail: float = typer.Option(0.05, "--trail", help="trail length (orbits; 0 for none)"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
):
    """Animate the tether's 3-D shape over time (GIF, or MP4 with ffmpeg)."""
    from rich.markup import escape

    from .plotting.animate import animate as write, plan
    from .plotting.geometry import PlotInputError
    from .plotting.snapshot import check_output, check_view
    try:
        check_output(output, (".gif", ".mp4"))
        check_view(frame, exaggerate, trail)
        ds = _load_result(result)
        _, indices = plan(ds, output, frame, exaggerate, fps, start, end, every, trail)
    except PlotInputError as err:
        fail(escape(str(err)))
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                  TextColumn("{task.completed}/{task.total} frames"), TimeElapsedColumn(),
                  console=console, disable=quiet, transient=True) as bar:
        task = bar.add_task(output.name, total=len(indices))
        try:
            n = write(ds, output, frame, exaggerate, fps, start, end, every, trail,
                      progress=lambda done, total: bar.update(task, completed=done))
        except KeyboardInterrupt:
            fail("interrupted; nothing written", 130)
    Console().print(f"written {output} ({n} frames)", highlight=False)


from . import cli_figures  # noqa: E402,F401  (registers figures, plot, report)


def main():  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
