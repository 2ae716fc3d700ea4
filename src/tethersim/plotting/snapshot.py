"""A snapshot: the 3-D view of the tether at one time, written as PNG."""
from __future__ import annotations

from pathlib import Path

from ..output_files import OutputPathError, atomic_output, check_output_path
from .geometry import FRAMES, PlotInputError, check_dataset, time_index

SNAPSHOT_SUFFIXES = (".png",)


def check_output(path, suffixes) -> Path:
    """Refuse an output whose extension we do not write, or that cannot be written
    (output_files.check_output_path), as a PlotInputError."""
    try:
        return check_output_path(path, "-o", suffixes)
    except OutputPathError as err:
        raise PlotInputError(str(err)) from None


def check_view(frame: str, exaggerate: float, trail: float = 0.0) -> None:
    if not (trail >= 0 and trail < float("inf")):
        raise PlotInputError(f"--trail {trail:g}: expected a length in orbits >= 0")
    if frame not in FRAMES:
        raise PlotInputError(f"--frame {frame!r}: expected lvlh or body")
    if not (exaggerate > 0 and exaggerate < float("inf")):
        raise PlotInputError(f"--exaggerate {exaggerate:g}: expected a finite factor > 0")


def snapshot(ds, at="end", path=None, frame: str = "lvlh", exaggerate: float = 1.0,
             trail: float | None = None):
    """Draw `ds` at time `at` (orbits, or 'end'); write PNG to `path` if given.

    Returns the TetherView (its ``fig``, ``tether`` line, ...), for tests and notebooks.
    """
    from .view import TRAIL_ORBITS, TetherView
    check_dataset(ds)
    check_view(frame, exaggerate, trail or 0.0)
    if path is not None:
        path = check_output(path, SNAPSHOT_SUFFIXES)
    i = time_index(ds, at)
    view = TetherView(ds, frame, exaggerate, TRAIL_ORBITS if trail is None else trail)
    view.update(i)
    if path is not None:
        with atomic_output(path) as tmp:
            view.fig.savefig(tmp, dpi=view.fig.dpi, format=path.suffix[1:])
    return view
