"""A snapshot: the 3-D view of the tether at one time, written as PNG."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .geometry import FRAMES, PlotInputError, check_dataset, time_index

SNAPSHOT_SUFFIXES = (".png",)


def check_output(path, suffixes) -> Path:
    """Refuse an output whose extension we do not write, or that cannot be written."""
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise PlotInputError(f"-o {path}: expected a {' or '.join(suffixes)} file")
    if path.is_dir():
        raise PlotInputError(f"-o {path} is a directory")
    if path.parent != Path("") and path.parent.exists() and not path.parent.is_dir():
        raise PlotInputError(f"-o {path}: {path.parent} is not a directory")
    return path


def check_view(frame: str, exaggerate: float, trail: float = 0.0) -> None:
    if not (trail >= 0 and trail < float("inf")):
        raise PlotInputError(f"--trail {trail:g}: expected a length in orbits >= 0")
    if frame not in FRAMES:
        raise PlotInputError(f"--frame {frame!r}: expected lvlh or body")
    if not (exaggerate > 0 and exaggerate < float("inf")):
        raise PlotInputError(f"--exaggerate {exaggerate:g}: expected a finite factor > 0")


def atomic_target(path: Path, suffix: str):
    """A temporary file beside `path` (same extension), to be moved over it when done."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=f".part{suffix}", dir=path.parent)
    os.close(fd)
    return Path(tmp)


def publish(tmp: Path, path: Path) -> None:
    """Move the finished temporary file over `path`, with the usual permissions."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)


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
        tmp = atomic_target(path, path.suffix)
        try:
            view.fig.savefig(tmp, dpi=view.fig.dpi, format=path.suffix[1:])
            publish(tmp, path)
        finally:
            if tmp.exists():
                tmp.unlink()
    return view
