"""An animation of the tether's 3-D shape, written frame by frame (GIF or MP4).

GIF: Pillow (tethersim.plotting.gifwriter, frames streamed to the file).
MP4: ffmpeg through matplotlib's FFMpegWriter (frames piped to ffmpeg): the
``ffmpeg`` on PATH, else the binary of the ``imageio-ffmpeg`` package
(``pip install "tethersim[video]"``).
"""
from __future__ import annotations

import shutil
from pathlib import Path

from .geometry import PlotInputError, check_dataset, frame_indices
from ..output_files import atomic_output
from .snapshot import check_output, check_view

ANIMATION_SUFFIXES = (".gif", ".mp4")


def ffmpeg_executable() -> str | None:
    """Path of an ffmpeg binary, or None."""
    found = shutil.which("ffmpeg")
    if found:
        return found
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:
        return None


def _writer(suffix: str, fps: float):
    if suffix == ".gif":
        from .gifwriter import StreamingGifWriter
        return StreamingGifWriter(fps=fps)
    exe = ffmpeg_executable()
    if exe is None:
        raise PlotInputError('MP4 needs ffmpeg: pip install "tethersim[video]" '
                             "(imageio-ffmpeg), or write a .gif")
    import matplotlib
    from matplotlib.animation import FFMpegWriter
    matplotlib.rcParams["animation.ffmpeg_path"] = exe
    return FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])


def plan(ds, path, frame="lvlh", exaggerate=1.0, fps=20.0, start=None, end=None, every=1,
         trail=None):
    """Check everything before anything is drawn; returns (path, time indices)."""
    check_dataset(ds)
    check_view(frame, exaggerate, trail or 0.0)
    path = check_output(path, ANIMATION_SUFFIXES)
    if not (fps > 0 and fps <= 1000):
        raise PlotInputError(f"--fps {fps:g}: expected a rate in (0, 1000] frames per second")
    indices = frame_indices(ds, start, end, every)
    if path.suffix.lower() == ".mp4" and ffmpeg_executable() is None:
        _writer(".mp4", fps)  # raises the one-line error
    return path, indices


def animate(ds, path, frame: str = "lvlh", exaggerate: float = 1.0, fps: float = 20.0,
            start=None, end=None, every: int = 1, trail: float | None = None, progress=None):
    """Write the animation of `ds` to `path` (.gif or .mp4); returns the number of frames.

    start, end: time window in orbits (default the whole run); every: draw every k-th
    stored sample; progress(done, total) is called after each frame.
    """
    from .view import TRAIL_ORBITS, TetherView
    path, indices = plan(ds, path, frame, exaggerate, fps, start, end, every, trail)
    suffix = path.suffix.lower()
    writer = _writer(suffix, fps)
    view = TetherView(ds, frame, exaggerate, TRAIL_ORBITS if trail is None else trail)
    with atomic_output(path) as tmp:
        with writer.saving(view.fig, str(tmp), dpi=view.fig.dpi):
            for n, i in enumerate(indices, 1):
                view.update(int(i))
                writer.grab_frame()
                if progress is not None:
                    progress(n, len(indices))
    return len(indices)
